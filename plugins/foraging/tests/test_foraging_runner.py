"""The shipped experiment runs under ``ethogram run``; the forager delivers in closed loop."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from ethogram.cli import main
from ethogram.errors import SpecError
from ethogram.runner.schedule import check_scene
from ethogram.spec import ExperimentSpec
from ethogram_foraging import FORAGE_EXPERIMENT, foraging_v0
from ethogram_foraging.drive import build_controllers, run_episode


def test_scene_is_registered_with_typed_parameters(ethogram_installed_pm):
    factory = ethogram_installed_pm.registry("scene").get("foraging")
    env = factory(arena="pen-center", robots={"pioneer": ("pioneer", 1)}, max_cycles=5)
    assert env.possible_agents == ["pioneer_0"]
    data = {"experiment": {"name": "x"}, "scene": {"type": "foraging", "max_cycles": "many"},
            "robots": {"pioneer": {"spec": "pioneer-forager"}}}
    spec = ExperimentSpec.from_dict(data, ethogram_installed_pm)
    with pytest.raises(SpecError, match="max_cycles"):
        check_scene(spec, ethogram_installed_pm)


def test_forage_experiment_runs_and_replays(tmp_path, capsys):
    out = tmp_path / "run"
    status = main(["run", str(FORAGE_EXPERIMENT), "--out", str(out), "--trials", "2", "--quiet",
                   "--set", "experiment.max_cycles=40", "--set", 'record.snapshots="all"'])
    assert status == 0, capsys.readouterr()
    lines = [json.loads(x) for x in (out / "metrics.jsonl").read_text().splitlines()]
    assert [m["cycles"] for m in lines] == [40, 40]
    assert all(m["robots"] == 4 for m in lines)
    png = tmp_path / "frame.png"
    assert main(["replay", str(out), "--trial", "1", "--out", str(png)]) == 0
    assert png.stat().st_size > 1000


def test_the_forager_delivers_and_the_trial_ends(ethogram_installed_pm):
    """Block between the Pioneer and home: search, homing, drop — one P2 trial."""
    env = foraging_v0.parallel_env(arena="pen-center", robots={"pioneer": ("pioneer", 1)},
                                   block_places=[[1.5, 1.5]], end_on_delivery="pioneer_0",
                                   max_cycles=600)
    controllers = build_controllers(env, seed=0, pm=ethogram_installed_pm)
    heading = math.atan2(0.15 - 1.5, 0.15 - 1.5)
    start = {"poses": {"pioneer_0": (2.2, 2.2, heading + 0.3)}}
    episode = run_episode(env, controllers, seed=0, symbols=True, options=start)
    assert episode.deliveries == {"pioneer_0": 1}
    assert episode.cycles < 600, "end_on_delivery ended the trial"
    trace = "".join(episode.symbols["pioneer_0"])
    assert "S" in trace and "H" in trace
    assert trace.index("S") < trace.index("H")


def test_a_maintenance_decision_point_activates_the_alternatives(ethogram_installed_pm):
    """What pioneer-history does with P2's learner, here with the kernel's random learner."""
    from ethogram.spec import RobotSpec, load_toml
    from ethogram_foraging import FORAGER_SPEC

    data = load_toml(FORAGER_SPEC)
    data["learners"] = {"random": {"type": "random_choice", "when": "maintenance",
                                   "options": ["observe", "follow_side", "rest",
                                               "turn_randomly"]}}
    spec = RobotSpec.from_dict(data, file=FORAGER_SPEC)
    env = foraging_v0.parallel_env(arena="pen-center", robots={"pioneer": ("pioneer", 1)},
                                   max_cycles=1500)
    controller = spec.build(ethogram_installed_pm, name="pioneer_0")
    controller.reset(3)
    episode = run_episode(env, {"pioneer_0": controller}, seed=3, symbols=True)
    trace = set(episode.symbols["pioneer_0"])
    assert {"A", "V"} <= trace
    assert trace & {"F", "R", "T"}, "the learner's choices reach the robot"


def test_closed_loop_is_deterministic_per_seed(ethogram_installed_pm):
    def once(seed):
        env = foraging_v0.parallel_env(max_cycles=300)
        controllers = build_controllers(env, seed=seed, pm=ethogram_installed_pm)
        episode = run_episode(env, controllers, seed=seed, symbols=True)
        return episode.symbols, episode.events, env.world.pose_array.tolist()

    assert once(5) == once(5)
    assert once(5) != once(6)


SWARM_SPEC = Path(__file__).resolve().parents[3] / "docs" / "examples" / "swarm.toml"


def _swarm_run(tmp_path, name, *extra):
    out = tmp_path / name
    args = ["run", str(SWARM_SPEC), "--out", str(out), "--quiet",
            "--set", "experiment.max_cycles=40", "--set", 'record.snapshots="none"',
            "--set", "robots.pioneer.count=32", "--set", "robots.r1.count=40", *extra]
    assert main(args) == 0
    return {f: (out / f).read_text() for f in ("metrics.jsonl", "events.jsonl",
                                               "learners.jsonl", "resume.json")}


def test_a_swarm_trial_runs_on_the_arrays_and_gives_what_the_dicts_give(tmp_path, monkeypatch):
    # 72 hand-written controllers, two groups of 32 or more: ethogram run steps them as one
    # batch on the scene's swarm path; forced onto the per-robot dicts, the same run writes
    # the same files byte for byte
    import ethogram.runner.arrays as swarm_path

    taken = []
    real = swarm_path.run_cycles
    monkeypatch.setattr(swarm_path, "run_cycles", lambda *a, **k: taken.append(1) or real(*a, **k))
    fast = _swarm_run(tmp_path, "arrays", "--trials", "2")
    assert len(taken) == 2  # both trials
    monkeypatch.setattr(swarm_path, "batch_for", lambda env, controllers: None)
    slow = _swarm_run(tmp_path, "dicts", "--trials", "2")
    assert len(taken) == 2
    assert fast == slow
    metrics = [json.loads(x) for x in fast["metrics.jsonl"].splitlines()]
    assert [m["cycles"] for m in metrics] == [40, 40] and all(m["robots"] == 72 for m in metrics)
    assert fast["events.jsonl"].count('"event"') > 0  # events were logged on both paths


def test_a_swarm_with_a_controller_stepped_alone_keeps_the_dicts(tmp_path, monkeypatch):
    # four Pioneers are too few for a group: their controllers would read array rows with
    # NaN under the R1s' keys, so the trial keeps the per-robot dicts
    import ethogram.runner.arrays as swarm_path

    taken = []
    real = swarm_path.run_cycles
    monkeypatch.setattr(swarm_path, "run_cycles", lambda *a, **k: taken.append(1) or real(*a, **k))
    _swarm_run(tmp_path, "few", "--trials", "1", "--set", "robots.pioneer.count=4")
    assert not taken
