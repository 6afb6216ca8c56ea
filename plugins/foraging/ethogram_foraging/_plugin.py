"""foraging's hooks: the repertoire, the ``foraging`` scene, the ``pioneer-forager`` robot
spec and the ``forage`` experiment."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_behaviors(registry):
    from ethogram_foraging.behaviors import FORAGER_BEHAVIORS

    for cls in FORAGER_BEHAVIORS.values():
        registry.add(cls)


@hookimpl
def ethogram_register_scenes(registry):
    from ethogram_foraging._factory import foraging

    registry.add(foraging, name="foraging")


@hookimpl
def ethogram_register_robots(registry):
    from ethogram_foraging import FORAGER_SPEC

    registry.add(FORAGER_SPEC, name="pioneer-forager")


@hookimpl
def ethogram_register_experiments(registry):
    from ethogram_foraging import FORAGE_EXPERIMENT

    registry.add(FORAGE_EXPERIMENT, name="forage")
