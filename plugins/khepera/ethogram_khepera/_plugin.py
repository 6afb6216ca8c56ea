"""khepera's hooks: the body and B1..B5 (imported only when registries are built)."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_bodies(registry):
    from ethogram_khepera.body import KheperaBody

    registry.add(KheperaBody)


@hookimpl
def ethogram_register_behaviors(registry):
    from ethogram_khepera.behaviors import BASIC_BEHAVIORS

    for cls in BASIC_BEHAVIORS:
        registry.add(cls)
