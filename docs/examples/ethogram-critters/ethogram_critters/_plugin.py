"""Registration only: ethogram calls these hooks when it builds its registries."""

from ethogram import hookimpl


@hookimpl
def ethogram_register_bodies(registry):
    from ethogram_critters.body import CritterBody

    registry.add(CritterBody)


@hookimpl
def ethogram_register_sensors(registry):
    from ethogram_critters.sensor import Whisker

    registry.add(Whisker)


@hookimpl
def ethogram_register_behaviors(registry):
    from ethogram_critters.behaviors import CritterAvoid, CritterWander

    registry.add(CritterWander)
    registry.add(CritterAvoid)


@hookimpl
def ethogram_register_arbiters(registry):
    from ethogram_critters.arbiter import FirstActive

    registry.add(FirstActive)


@hookimpl
def ethogram_register_arenas(registry):
    from ethogram_critters import DATA

    registry.add(DATA / "critter-pen.toml", name="critter-pen")


@hookimpl
def ethogram_register_robots(registry):
    from ethogram_critters import DATA

    registry.add(DATA / "critter-wanderer.toml", name="critter-wanderer")
