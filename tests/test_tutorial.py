"""The tutorial's plugin, installed from its folder into a temporary environment, works end to end.

This is what a new user does after reading docs/tutorial.md: pip-install the plugin, see it in
``ethogram plugins``, validate a robot spec that uses its behavior by name, run the robot.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "ethogram-spin"


@pytest.fixture(scope="module")
def installed(install_example):
    return install_example(EXAMPLE)


def run(env, *args):
    return subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True,
                          cwd=EXAMPLE)


def test_plugin_shows_up_in_ethogram_plugins(installed):
    out = run(installed, "-m", "ethogram", "plugins", "--json")
    assert out.returncode == 0, out.stderr
    spin = {p["name"]: p for p in json.loads(out.stdout)}["spin"]
    assert spin["status"] == "ok"
    assert spin["distribution"] == "ethogram-spin"
    assert spin["version"] == "0.1.0"
    assert spin["components"] == {"behavior": ["spin"]}


def test_robot_spec_uses_the_behavior_by_name(installed):
    out = run(installed, "-m", "ethogram", "validate", "robot.toml")
    assert out.returncode == 0, out.stderr
    assert "ok (robot 'spinner': 2 behaviors" in out.stdout


def test_the_robot_runs(installed):
    code = (
        "from ethogram import get_plugin_manager\n"
        "from ethogram.spec import RobotSpec\n"
        "c = RobotSpec.from_toml('robot.toml').build(get_plugin_manager())\n"
        "c.reset(1)\n"
        "print(''.join(c.trace.symbol or '.' for _ in range(60) if c.act({}) is not None))\n"
    )
    out = run(installed, "-c", code)
    assert out.returncode == 0, out.stderr
    symbols = out.stdout.strip()
    assert len(symbols) == 60 and set(symbols) <= {"P", "."} and "P" in symbols


def test_the_plugins_own_tests_pass(installed):
    out = run(installed, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "2 passed" in out.stdout
