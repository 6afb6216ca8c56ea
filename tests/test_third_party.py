"""A third party's plugin, written from docs/ alone, composes with the shipped robots.

``docs/examples/ethogram-critters`` adds a body, a sensor (attached through a robot spec), two
behaviors, an arbiter, an arena and a robot spec. Installed from its folder into a temporary
environment, as a user would, it must show up in ``ethogram plugins``, pass its own
conformance tests, validate, and run in the foraging scene beside a shipped Pioneer and R1.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "ethogram-critters"


@pytest.fixture(scope="module")
def installed(install_example):
    return install_example(EXAMPLE)


def run(env, *args, cwd=EXAMPLE):
    return subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True,
                          cwd=cwd)


def test_every_component_is_listed(installed):
    out = run(installed, "-m", "ethogram", "plugins", "--json")
    assert out.returncode == 0, out.stderr
    critters = {p["name"]: p for p in json.loads(out.stdout)}["critters"]
    assert critters["status"] == "ok"
    assert critters["components"] == {
        "behavior": ["critter_avoid", "critter_wander"], "sensor": ["whisker"],
        "arbiter": ["first_active"], "body": ["critter"], "arena": ["critter-pen"],
        "robot": ["critter-wanderer"]}


def test_the_plugins_own_tests_pass(installed):
    out = run(installed, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "10 passed" in out.stdout


def test_it_runs_in_the_foraging_scene_beside_shipped_robots(installed, tmp_path):
    out = run(installed, "-m", "ethogram", "validate", "experiment.toml")
    assert out.returncode == 0, out.stderr
    assert "5 robots" in out.stdout
    run_dir = tmp_path / "run"
    out = run(installed, "-m", "ethogram", "run", "experiment.toml", "--trials", "1",
              "--seeds", "0", "--set", "experiment.max_cycles=200", "--out", str(run_dir))
    assert out.returncode == 0, out.stderr
    meta = json.loads((run_dir / "metadata.json").read_text())
    assert meta["resolved"]["robots"].keys() >= {"pioneer", "r1", "critter", "orange"}
    code = ("from ethogram.scene import normalise_robots\n"
            "from ethogram_foraging import foraging_v0\n"
            "env = foraging_v0.parallel_env(arena='critter-pen', robots={\n"
            "  'pioneer': ('pioneer', 1), 'critter': {'body': 'critter', 'count': 2,\n"
            "  'params': {'color': [240, 140, 30]},\n"
            "  'sensors': {'whiskers': {'type': 'whisker'}}}})\n"
            "obs, _ = env.reset(seed=0)\n"
            "print(sorted(obs['critter_1']), env.world.pose_array[:3, :2].round(2).tolist())\n")
    out = run(installed, "-c", code)
    assert out.returncode == 0, out.stderr
    keys, poses = out.stdout.strip().split("] ", 1)
    assert keys == "['bump', 'ir', 'whiskers'"
    assert json.loads(poses) == [[1.5, 0.6], [3.3, 1.0], [1.0, 2.6]]  # the arena's named starts


def test_a_behavior_of_another_body_is_caught_by_validate(installed, tmp_path):
    spec = tmp_path / "wrong.toml"
    spec.write_text((EXAMPLE / "experiment.toml").read_text().replace(
        'spec = "orange-critter.toml"', f'spec = "{tmp_path / "pioneer-on-critter.toml"}"'))
    robot = (ROOT / "plugins" / "foraging" / "ethogram_foraging" / "robots" /
             "pioneer-forager.toml").read_text().replace('type = "pioneer"', 'type = "critter"')
    (tmp_path / "pioneer-on-critter.toml").write_text(robot)
    out = run(installed, "-m", "ethogram", "validate", str(spec))
    assert out.returncode == 2
    assert "behaviors.drop_block: reads observation 'block_in_front'" in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize(("name", "shown"), [
    ("critter", ["body, from plugin 'critters' (ethogram-critters 0.1.0)", "ir_range"]),
    ("whisker", ["sensor", "length", "mounts"]),
    ("critter_wander", ["behavior", "change_every"]),
    ("first_active", ["arbiter", "priority"]),
    ("critter-pen", ["arena", 'name = "critter-pen"']),
    ("critter-wanderer", ["robot", "[sensors.whiskers]"]),
])
def test_describe_shows_each_component(installed, name, shown):
    out = run(installed, "-m", "ethogram", "describe", name)
    assert out.returncode == 0, out.stderr
    for text in shown:
        assert text in out.stdout, (text, out.stdout)
