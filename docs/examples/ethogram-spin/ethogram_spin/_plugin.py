"""Registration only: ethogram calls this hook when it builds its registries."""

from ethogram import hookimpl


@hookimpl
def ethogram_register_behaviors(registry):
    from ethogram_spin.behaviors import Spin

    registry.add(Spin)
