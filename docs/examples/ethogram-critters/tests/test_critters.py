"""The plugin's own tests: every component through ethogram's conformance checks."""

import pytest
from ethogram.testing import check_registered

from ethogram_critters import CritterAvoid, CritterBody, CritterWander, FirstActive, Whisker


@pytest.mark.parametrize(("kind", "name"), [
    ("body", "critter"), ("sensor", "whisker"), ("behavior", "critter_wander"),
    ("behavior", "critter_avoid"), ("arbiter", "first_active"), ("arena", "critter-pen"),
    ("robot", "critter-wanderer")])
def test_component_conforms(ethogram_installed_pm, kind, name):
    check_registered(ethogram_installed_pm, kind, name)


def test_components_are_installed(ethogram_installed_pm):
    pm = ethogram_installed_pm
    assert pm.bodies.get("critter") is CritterBody
    assert pm.sensors.get("whisker") is Whisker
    assert pm.arbiters.get("first_active") is FirstActive
    assert pm.arenas.get("critter-pen").is_file()
    assert pm.robots.get("critter-wanderer").is_file()


def test_first_active_records_who_it_suppressed():
    arbiter = FirstActive(priority=["b", "a"])
    arbiter.bind({"a": CritterWander(), "b": CritterAvoid()})
    decision = arbiter.select({}, [True, True], [object(), object()])
    assert decision.winner == "b"
    assert [(s.behavior, s.by) for s in decision.suppressed] == [("a", "b")]


def test_the_robot_spec_builds_with_its_whiskers(ethogram_installed_pm):
    from ethogram.spec import RobotSpec

    pm = ethogram_installed_pm
    spec = RobotSpec.from_toml(pm.robots.get("critter-wanderer"))
    spec.validate(pm)
    body = spec.build_body(pm)
    assert set(body.sensors()) == {"ir", "bump", "whiskers"}
    assert spec.build(pm).behaviors["critter_wander"].period == spec.control_period
