"""Every registration hook fills its typed registry, and checks what it is given."""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

import gymnasium
import pytest

from ethogram import Body, Sensor, hookimpl
from ethogram.testing import check_body, check_sensor


class Bumper(Sensor):
    name: ClassVar[str] = "bumper"
    _space = gymnasium.spaces.Discrete(2)

    @property
    def space(self):
        return self._space

    def read(self, robot):
        return int(robot["touching"])

    @classmethod
    def conformance_robot(cls):
        return {"touching": True}


class Disc(Body):
    name: ClassVar[str] = "disc"
    radius = 0.1
    wheel_base = 0.15
    max_wheel_speed = 0.3

    def __init__(self):
        self._sensors = {"bump": Bumper()}

    def sensors(self):
        return self._sensors


def _scene(**kwargs):
    return kwargs


def make_plugin(tmp_path: Path):
    arena = tmp_path / "arena.toml"
    arena.write_text("[arena]\n")
    robot = tmp_path / "robot.toml"
    robot.write_text("[behaviors.x]\n")

    class Everything:
        @staticmethod
        @hookimpl
        def ethogram_register_sensors(registry):
            registry.add(Bumper)

        @staticmethod
        @hookimpl
        def ethogram_register_bodies(registry):
            registry.add(Disc)

        @staticmethod
        @hookimpl
        def ethogram_register_scenes(registry):
            registry.add(_scene, name="nothing")

        @staticmethod
        @hookimpl
        def ethogram_register_arenas(registry):
            registry.add(arena, name="flat")

        @staticmethod
        @hookimpl
        def ethogram_register_robots(registry):
            registry.add(robot, name="blob")

    return Everything


@pytest.mark.parametrize("kind, name, expected", [
    ("sensor", "bumper", Bumper),
    ("body", "disc", Disc),
    ("scene", "nothing", _scene),
    ("arena", "flat", "arena.toml"),
    ("robot", "blob", "robot.toml"),
])
def test_each_registration_hook_fills_its_registry(ethogram_pm, tmp_path, kind, name, expected):
    ethogram_pm.add_plugin(make_plugin(tmp_path), "everything", distribution="ethogram-all")
    got = ethogram_pm.registry(kind).get(name)
    if isinstance(expected, str):
        assert got == tmp_path / expected
    else:
        assert got is expected
    entry = ethogram_pm.registry(kind).entry(name)
    assert (entry.plugin, entry.distribution) == ("everything", "ethogram-all")
    assert ethogram_pm.infos["everything"].components[kind] == [name]


def test_a_missing_data_file_breaks_the_plugin(ethogram_pm, tmp_path):
    class Missing:
        @staticmethod
        @hookimpl
        def ethogram_register_arenas(registry):
            registry.add(tmp_path / "nope.toml", name="nope")

    ethogram_pm.add_plugin(Missing, "missing")
    ethogram_pm.arenas  # noqa: B018 - builds the registries
    assert "which is not a file" in ethogram_pm.infos["missing"].error


def test_bodies_and_sensors_conform():
    check_sensor(Bumper)
    check_body(Disc)
    assert Disc().observation_space == gymnasium.spaces.Dict({"bump": Bumper._space})


def test_arbiters_and_learners_from_a_plugin(ethogram_pm):
    from ethogram.learners import RandomChoice
    from ethogram.subsumption import Subsumption

    class Mine(Subsumption):
        name: ClassVar[str] = "my_subsumption"

    class Lucky(RandomChoice):
        name: ClassVar[str] = "lucky"

    class Plugin:
        @staticmethod
        @hookimpl
        def ethogram_register_arbiters(registry):
            registry.add(Mine)

        @staticmethod
        @hookimpl
        def ethogram_register_learners(registry):
            registry.add(Lucky)

    ethogram_pm.add_plugin(Plugin, "mine")
    assert ethogram_pm.arbiters.names() == ["hierarchy", "my_subsumption", "subsumption"]
    assert ethogram_pm.learners.get("lucky") is Lucky


def test_unknown_kind():
    from ethogram.plugins import get_plugin_manager

    with pytest.raises(ValueError, match="unknown component kind 'gadget'"):
        get_plugin_manager(load_entrypoints=False, environ={}).registry("gadget")
