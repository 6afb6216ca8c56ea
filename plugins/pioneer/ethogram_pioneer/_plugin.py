"""pioneer's hook: the body (imported only when registries are built)."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_bodies(registry):
    from ethogram_pioneer.body import PioneerBody

    registry.add(PioneerBody)
