"""A component's own validators are reported like the kernel's checks: at the key, in words.

attrs' validators raise ``ValueError`` / ``TypeError`` with the field's ``Attribute`` among the
exception's arguments; printed as is, the error showed the ``Attribute(name='side', ...)``
repr, at the behavior's table instead of the parameter's key.
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import pytest

from ethogram import Behavior, BehaviorKind, Command, hookimpl
from ethogram.cli import main
from ethogram.errors import SpecError
from ethogram.spec import RobotSpec


@attrs.define
class Hug(Behavior):
    name: ClassVar[str] = "hug"
    symbol: ClassVar[str] = "W"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    side: str = attrs.field(default="left", validator=attrs.validators.in_(["left", "right"]))
    speed: float = attrs.field(default=0.2, validator=attrs.validators.gt(0))
    turns: int = attrs.field(default=1, validator=attrs.validators.instance_of(int))

    def command(self, observation):
        return Command(self.speed, self.speed)


class _Plugin:
    @staticmethod
    @hookimpl
    def ethogram_register_behaviors(registry):
        registry.add(Hug)


SPEC = """
[behaviors.hug]
{param}

[arbiter]
type = "subsumption"
layers = ["hug"]
"""


@pytest.mark.parametrize("param, key, message", [
    ('side = "up"', "behaviors.hug.side", "side must be one of 'left', 'right', got 'up'"),
    ("speed = -1.0", "behaviors.hug.speed", "speed must be > 0, got -1.0"),
])
def test_validator_errors_name_the_key_and_the_allowed_values(ethogram_pm, tmp_path, param,
                                                              key, message):
    ethogram_pm.add_plugin(_Plugin(), "hug")
    path = tmp_path / "robot.toml"
    path.write_text(SPEC.format(param=param))
    with pytest.raises(SpecError) as err:
        RobotSpec.from_toml(path).build(ethogram_pm)
    assert err.value.key == key
    assert err.value.problem == message
    assert "Attribute(" not in str(err.value)


def test_run_on_a_robot_spec_says_what_run_takes(tmp_path, capsys):
    path = tmp_path / "robot.toml"
    path.write_text(SPEC.format(param=""))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}: this is a robot spec; 'ethogram run' takes an "
                          f"experiment spec")
    assert "did you mean" not in err
