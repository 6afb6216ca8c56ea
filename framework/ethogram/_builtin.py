"""The kernel's own plugin: registered by the plugin manager exactly like a third-party one."""

from __future__ import annotations

from ethogram.hookspecs import hookimpl


@hookimpl
def ethogram_register_arbiters(registry):
    from ethogram.hierarchy import Hierarchy
    from ethogram.subsumption import Subsumption

    registry.add(Subsumption)
    registry.add(Hierarchy)


@hookimpl
def ethogram_register_learners(registry):
    from ethogram.learners import RandomChoice

    registry.add(RandomChoice)
