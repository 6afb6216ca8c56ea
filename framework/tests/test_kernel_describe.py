"""``ethogram describe``: kind, plugin, docstring, parameters with type, default, unit and
allowed values, read from what the component declares."""

from __future__ import annotations

import json
import re
from typing import ClassVar, Literal

import attrs
import pytest

from ethogram import Behavior, BehaviorKind, Command, hookimpl
from ethogram.cli import main
from ethogram.describe import allowed_values, describe
from ethogram.errors import UserError


@attrs.define
class Hug(Behavior):
    """Keep a wall on one side."""

    name: ClassVar[str] = "hug"
    symbol: ClassVar[str] = "W"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    side: Literal["left", "right"] = attrs.field(
        default="left", validator=attrs.validators.in_(("left", "right")))
    distance: float = attrs.field(default=0.3, validator=attrs.validators.gt(0),
                                  metadata={"unit": "m"})
    speeds: list[float] = attrs.field(
        factory=list, validator=attrs.validators.deep_iterable(attrs.validators.le(1.0)),
        metadata={"unit": "m/s"})
    gain: float = attrs.field(kw_only=True)

    def command(self, observation):
        return Command(0.1, 0.1)


@pytest.fixture
def pm(ethogram_pm, tmp_path, monkeypatch):
    robot = tmp_path / "hug.toml"
    robot.write_text('[behaviors.hug]\ngain = 1.0\n[arbiter]\ntype = "subsumption"\n'
                     'layers = ["hug"]\n')

    class HugPlugin:
        @staticmethod
        @hookimpl
        def ethogram_register_behaviors(registry):
            registry.add(Hug)

        @staticmethod
        @hookimpl
        def ethogram_register_robots(registry):
            registry.add(robot, name="hug")

    ethogram_pm.add_plugin(HugPlugin(), "hugs", distribution="ethogram-hugs", version="0.2")
    monkeypatch.setattr("ethogram.plugins.get_plugin_manager", lambda **kw: ethogram_pm)
    return ethogram_pm


def test_a_behavior_is_described_from_its_fields(pm):
    (found,) = describe(pm, "hug", kind="behavior")
    assert found["kind"] == "behavior" and found["plugin"] == "hugs"
    assert found["distribution"] == "ethogram-hugs" and found["version"] == "0.2"
    assert found["doc"] == "Keep a wall on one side."
    assert found["attributes"] == {"symbol": "W", "behavior_kind": "task"}
    params = {p["name"]: p for p in found["parameters"]}
    assert params["side"] == {"name": "side", "type": "one of 'left', 'right'",
                              "required": False, "default": "left", "unit": None,
                              "allowed": ["one of 'left', 'right'"]}
    assert params["distance"]["unit"] == "m" and params["distance"]["allowed"] == ["> 0"]
    assert params["speeds"]["default"] == [] and params["speeds"]["allowed"] == ["each <= 1.0"]
    assert params["gain"]["required"] and params["gain"]["default"] is None


def test_a_name_of_two_kinds_shows_both_or_the_one_asked_for(pm, capsys):
    assert [d["kind"] for d in describe(pm, "hug")] == ["behavior", "robot"]
    assert main(["describe", "hug", "--kind", "robot", "--json"]) == 0
    (robot,) = json.loads(capsys.readouterr().out)
    assert robot["kind"] == "robot" and 'layers = ["hug"]' in robot["text"]
    assert main(["describe", "hug"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("hug — behavior, from plugin 'hugs' (ethogram-hugs 0.2)\n")
    assert "\nhug — robot, from plugin 'hugs'" in out
    assert re.search(r"^  distance +a number +0.3 +m +> 0$", out, re.M), out


def test_an_unknown_name_suggests_the_nearest_and_exits_2(pm, capsys):
    with pytest.raises(UserError, match=r"unknown component 'hgu'; did you mean 'hug' "):
        describe(pm, "hgu")
    assert main(["describe", "subsumptoin"]) == 2
    err = capsys.readouterr().err
    assert err == ("error: unknown component 'subsumptoin'; did you mean 'subsumption' "
                   "(arbiter)? 'ethogram plugins' lists every installed name\n")


def test_allowed_values_read_literals_and_nested_validators():
    v = attrs.validators
    assert allowed_values(Literal["a", "b"] | None) == ["one of 'a', 'b'"]
    assert allowed_values(float, v.and_(v.ge(0), v.lt(5))) == [">= 0", "< 5"]
    assert allowed_values(float | None, v.optional(v.in_([1, 2]))) == ["one of 1, 2"]
    assert allowed_values(float, v.instance_of(float)) == []
