"""r1's hooks: the body, its two behaviors and the r1-wanderer robot spec."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_bodies(registry):
    from ethogram_r1.body import R1Body

    registry.add(R1Body)


@hookimpl
def ethogram_register_behaviors(registry):
    from ethogram_r1.behaviors import R1Escape, R1Forward

    registry.add(R1Forward)
    registry.add(R1Escape)


@hookimpl
def ethogram_register_robots(registry):
    from ethogram_r1 import WANDERER_SPEC

    registry.add(WANDERER_SPEC, name="r1-wanderer")
