"""End to end through the kernel's experiment runner: a small scene, the learner at a
forager's decision point, checkpoints in the run directory, ``ethogram plot`` figures."""

from __future__ import annotations

import json
import types
from typing import Any, ClassVar

import attrs
import gymnasium
import numpy as np
import pytest

from ethogram import Behavior, BehaviorKind, Command, hookimpl
from ethogram.runner import run_experiment
from ethogram.spec import ExperimentSpec
from ethogram_behavior_history import BehaviorHistory
from ethogram_behavior_history.figures import latest_checkpoints, learners_in

pytest.importorskip("matplotlib")


class ToyPen(gymnasium.Env):
    """A robot walks 4 m to its goal; obstacles on the way block it for a random while."""

    metadata: ClassVar[dict] = {"render_modes": []}

    #: "arenas" of the reproduction driver's configurations, by pen length
    ARENAS: ClassVar[dict] = {"pen-corners": 3.0, "pen-center": 4.0, "pen-divided": 6.0,
                              "pen-multi": 5.0}

    def __init__(self, robots: Any = None, length: float = 4.0, max_cycles: int = 400,
                 arena: str | None = None) -> None:
        if arena is not None:
            length = self.ARENAS[arena]
        self.length, self.max_cycles = float(length), int(max_cycles)
        self.observation_space = gymnasium.spaces.Dict({"near": gymnasium.spaces.Discrete(2)})
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        rng = self.np_random
        self.x = 0.0
        self.cycle = 0
        self.obstacles = sorted(float(v) for v in rng.uniform(0.5, self.length - 0.2, 3))
        self.blocked = [int(b) for b in rng.integers(3, 25, 3)]
        return self._obs(), {"events": ()}

    def _ahead(self) -> int | None:
        for i, p in enumerate(self.obstacles):
            if 0 <= p - self.x < 0.15 and self.blocked[i] > 0:
                return i
        return None

    def _obs(self):
        return {"near": int(self._ahead() is not None)}

    def step(self, action):
        self.cycle += 1
        speed = 0.5 * (float(action[0]) + float(action[1]))
        i = self._ahead()
        if i is not None:
            self.blocked[i] -= 2 if speed == 0 else 1  # waiting lets it clear sooner
            speed = min(speed, 0.0)
        self.x = max(0.0, self.x + speed * 0.1)
        done = self.x >= self.length
        events = ("delivered",) if done else ()
        return (self._obs(), float(done), done, self.cycle >= self.max_cycles,
                {"events": events})


class Search(Behavior):
    name = "pen_search"
    symbol = "S"
    kind = BehaviorKind.TASK

    def command(self, observation):
        return Command(0.5, 0.5)


class Avoid(Behavior):
    name = "pen_avoid"
    symbol = "A"
    kind = BehaviorKind.MAINTENANCE

    def applicable(self, observation):
        return bool(observation["near"])

    def command(self, observation):
        return Command(-0.2, -0.2)


@attrs.define
class Rest(Behavior):
    name: ClassVar[str] = "pen_rest"
    symbol: ClassVar[str] = "R"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float = 0.5

    def command(self, observation):
        return Command(0.0, 0.0)


@attrs.define
class Dash(Behavior):
    name: ClassVar[str] = "pen_dash"
    symbol: ClassVar[str] = "F"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float = 0.5

    def command(self, observation):
        return Command(1.0, 1.0)


ROBOT = """
[robot]
name = "pen-history"
[behaviors.pen_rest]
[behaviors.pen_avoid]
[behaviors.pen_dash]
[behaviors.pen_search]
[arbiter]
type = "subsumption"
layers = ["pen_rest", "pen_avoid", "pen_dash", "pen_search"]
[learners.history]
type = "behavior_history"
options = ["observe", "pen_rest", "pen_dash"]
when = "cycle"
"""


@pytest.fixture
def pm(ethogram_pm):
    @hookimpl
    def ethogram_register_behaviors(registry):
        for cls in (Search, Avoid, Rest, Dash):
            registry.add(cls)

    @hookimpl
    def ethogram_register_learners(registry):
        registry.add(BehaviorHistory)

    @hookimpl
    def ethogram_register_scenes(registry):
        registry.add(ToyPen, name="toy_pen")

    @hookimpl
    def ethogram_figures(run_dir, out_dir, metadata):
        from ethogram_behavior_history.figures import run_figures

        return run_figures(run_dir, out_dir, metadata)

    ethogram_pm.add_plugin(types.SimpleNamespace(
        ethogram_register_behaviors=ethogram_register_behaviors,
        ethogram_register_learners=ethogram_register_learners,
        ethogram_register_scenes=ethogram_register_scenes,
        ethogram_figures=ethogram_figures), "pen")
    return ethogram_pm


def test_run_checkpoint_and_plot(pm, tmp_path):
    (tmp_path / "robot.toml").write_text(ROBOT)
    data = {
        "experiment": {"name": "pen", "trials": 12, "seeds": [0, 1], "max_cycles": 300},
        "scene": {"type": "toy_pen"},
        "robots": {"pioneer": {"spec": str(tmp_path / "robot.toml")}},
        "schedule": [{"trial": 8, "scene": {"length": 6.0}, "note": "longer pen"}],
        "record": {"checkpoint_every": 5},
    }
    spec = ExperimentSpec.from_dict(data, pm, file=tmp_path / "pen.toml")
    result = run_experiment(spec, pm, tmp_path / "run")
    assert result.status == "completed"
    checkpoints = latest_checkpoints(tmp_path / "run")
    assert [p.name for p in checkpoints.values()] == ["seed-0-trial-11.json",
                                                      "seed-1-trial-11.json"]
    state = json.loads(checkpoints[0].read_text())["learners"]["pioneer_0"]["history"]
    assert "log" not in state and "choices" not in state  # bounded: they are in learners.jsonl
    learner = learners_in(tmp_path / "run")[(0, "pioneer_0", "history")]
    log = learner.trial_log("S")
    assert len(log) == 12 and [r["run_trial"] for r in log] == list(range(12))
    assert learner.choice_trace()  # it recommended
    from ethogram.runner.rundir import read_metadata

    # what `ethogram plot RUN_DIR` calls, with the metadata the runner stored
    results = pm.hook.ethogram_figures(run_dir=tmp_path / "run", out_dir=tmp_path / "figures",
                                       metadata=read_metadata(tmp_path / "run"))
    names = {p.name for r in results if r for p in r}
    assert {"behavior-history-searching-nodes.png", "behavior-history-searching-first-junction.png",
            "behavior-history-report.txt"} <= names
    report = (tmp_path / "figures" / "behavior-history-report.txt").read_text()
    assert "seed 0 pioneer_0 history" in report and "Searching task tree (S)" in report


def test_same_seed_same_learned_state(pm, tmp_path):
    (tmp_path / "robot.toml").write_text(ROBOT)
    states = []
    for k in range(2):
        data = {"experiment": {"name": "pen", "trials": 6, "seeds": [3], "max_cycles": 300},
                "scene": {"type": "toy_pen"},
                "robots": {"pioneer": {"spec": str(tmp_path / "robot.toml")}}}
        spec = ExperimentSpec.from_dict(data, pm, file=tmp_path / "pen.toml")
        run_experiment(spec, pm, tmp_path / f"run{k}")
        states.append((tmp_path / f"run{k}" / "checkpoints" / "seed-3-trial-5.json").read_text())
    assert states[0] == states[1]


RANDOM = ROBOT.replace('type = "behavior_history"', 'type = "random_choice"')
NONE = ROBOT.split("[learners.history]")[0]


def test_reproduction_driver_compares_variants_and_writes_the_report(pm, tmp_path):
    from ethogram_behavior_history.reproduce import (
        deliveries_by_quarter,
        delivery_times,
        PAGE_END,
        PAGE_START,
        run_configuration,
        summarise,
        write_page,
        write_report,
    )

    config, options = _setup(tmp_path, switch=3)
    robots = options["robots"]
    comparison = {}
    for variant in robots:
        result = run_configuration(config, tmp_path / f"d-{variant}", seeds=[0, 1], trials=5,
                                   variant=variant, pm=pm, quiet=True, scene="toy_pen",
                                   robots=robots)
        assert result.status == "completed"
        comparison[variant] = {**delivery_times(tmp_path / f"d-{variant}"),
                               "by_quarter": deliveries_by_quarter(tmp_path / f"d-{variant}")}
    assert comparison["history"]["trials"] == 10
    # 5 trials per seed: quarters of trials 0-1, 2, 3, 4, each over both seeds
    assert [q["trials"] for q in comparison["history"]["by_quarter"]] == [4, 2, 2, 2]
    assert (sum(q["deliveries"] for q in comparison["none"]["by_quarter"])
            == comparison["none"]["deliveries"])
    assert all(c["deliveries"] > 0 for c in comparison.values())
    rows = summarise(tmp_path / "d-history")
    assert [(r["seed"], r["agent"], r["task"], r["trials"]) for r in rows] == [
        (0, "pioneer_0", "S", 5), (1, "pioneer_0", "S", 5)]
    assert all(r["nodes"] > 0 and r["best_option"] is not None for r in rows)
    assert summarise(tmp_path / "d-none") == []  # no behavior-history learner there
    written = write_report(config, tmp_path / "d-history", tmp_path / "docs" / "repro",
                           command="python -m ...", comparison=comparison, link="../repro",
                           variant_dirs={v: tmp_path / f"d-{v}" for v in robots})
    section = (tmp_path / "docs" / "repro" / "d.section").read_text()
    for heading in ("#### What the trees hold", "#### How the choices were made",
                    "Seconds per delivery over the whole run", "The same from the switch"):
        assert heading in section, heading
    assert "| history vs none |" in section and "95 % t interval" in section
    from ethogram_behavior_history.reproduce import write_summary

    summary = write_summary(tmp_path, tmp_path / "docs" / "repro").read_text()
    assert "| P2's claim | P2's figure | ours | reproduced? |" in summary
    assert "(not in P2) the learner against no alternative behaviors and random choice, (d)" \
        in summary
    assert "### Configuration (d)" in section and "| random |" in section
    assert "per quarter of the trials |" in section
    assert "#### Across the switch (run trial 3)" in section and "| preferred before |" in section
    assert "evalGOT" in section and "| seed | run trials | deliveries |" in section
    assert "![nodes per trial](../repro/d-searching-nodes.png)" in section
    assert {p.name for p in written} >= {"d.section", "d.overview", "d-searching-nodes.png",
                                         "d-searching-first-junction.png", "d-learners.txt"}
    assert (tmp_path / "docs" / "repro" / "d.overview").read_text().startswith(
        "| (d) | pen-center | 2 | 10 |")
    metadata = json.loads((tmp_path / "d-history" / "metadata.json").read_text())
    assert [c["trial"] for c in metadata["schedule"]] == [3]
    # the page keeps its own text around the generated part, which is replaced, not appended
    page = tmp_path / "docs" / "learner" / "page.md"
    page.parent.mkdir()
    page.write_text(f"# Learner\n\nintro\n\n{PAGE_START}\nold\n{PAGE_END}\n\nafter\n")
    for _ in range(2):
        write_page(page, tmp_path / "docs" / "repro")
    text = page.read_text()
    assert text.startswith("# Learner\n\nintro\n\n") and text.endswith("\n\nafter\n")
    assert "\nold\n" not in text and text.count("### Configuration (d)") == 1
    assert "| config | arena | seeds |" in text and "| (d) | pen-center |" in text
    assert text.index("#### Summary: P2's claims") < text.index("| config | arena | seeds |")


def test_across_the_switch_the_preferred_option_and_node_counts_are_compared():
    from ethogram_behavior_history.reproduce import SWITCH_WINDOW, across_switch

    def record(run_trial, best, nodes):
        return {"run_trial": run_trial, "nodes": nodes,
                "E_i": {"observe": 50.0, best: 80.0} if best != "observe" else {"observe": 60.0}}

    log = ([record(t, "rest", 100) for t in range(50)] + [record(50, "observe", 300)]
           + [record(t, "rest", 120) for t in range(51, 60)]
           + [record(t, "turn_randomly", 400) for t in range(60, 70)]
           + [record(t, "follow_side", 200) for t in range(70, 70 + SWITCH_WINDOW)])
    before, end, changed, nodes_before, most_after, nodes_end = across_switch(log, 60)
    assert (before, end, changed) == ("rest", "follow_side", "yes")
    assert nodes_before == pytest.approx((300 + 9 * 120) / 10)  # the last 10 before
    assert (most_after, nodes_end) == (400, 200)
    assert across_switch(log, 0) is None  # nothing before the switch


# --- seeds run apart and joined (reproduce --jobs), format-1 checkpoints -------------------


def _files(run_dir):
    """Every file of a run directory but the wall-clock one, by relative path."""
    return {p.relative_to(run_dir).as_posix(): p.read_bytes() for p in sorted(run_dir.rglob("*"))
            if p.is_file() and p.name not in ("timing.jsonl", ".lock")}


def _setup(tmp_path, switch=2):
    """Configuration (d) on the toy pen, switched at ``switch``, and its three robot specs."""
    from ethogram_behavior_history.reproduce import CONFIGURATIONS

    robots = {}
    for variant, text in (("history", ROBOT), ("none", NONE), ("random", RANDOM)):
        path = tmp_path / f"{variant}.toml"
        path.write_text(text)
        robots[variant] = str(path)
    config = attrs.evolve(CONFIGURATIONS["d"], switch=(switch, "pen-divided"))
    return config, {"scene": "toy_pen", "robots": robots}


def test_seeds_run_apart_and_joined_equal_a_sequential_run(pm, tmp_path):
    from ethogram_behavior_history.reproduce import run_configuration, summarise
    from ethogram_behavior_history.seeds import finished_seeds, run_parallel, seed_dir

    config, options = _setup(tmp_path)
    run_configuration(config, tmp_path / "seq" / "d-history", seeds=[0, 1, 2], trials=4,
                      pm=pm, quiet=True, **options)
    joined = run_parallel([(config, "history")], [0, 1, 2], tmp_path / "par", jobs=2,
                          trials=4, report=None, pm=pm, **options)
    whole = joined[("d", "history")]
    assert whole == tmp_path / "par" / "d-history"
    assert _files(whole) == _files(tmp_path / "seq" / "d-history")
    assert finished_seeds(whole) == [0, 1, 2]
    assert summarise(whole) == summarise(tmp_path / "seq" / "d-history")
    assert (seed_dir(tmp_path / "par", "d", "history", 1) / "metadata.json").is_file()
    # a joined directory resumes as a finished run of its seeds: nothing left to do
    result = run_configuration(config, whole, seeds=[0, 1, 2], trials=4, pm=pm, quiet=True,
                               resume=True, **options)
    assert result.status == "completed" and _files(whole) == _files(tmp_path / "seq" / "d-history")


def test_a_run_extended_by_seeds_keeps_the_seeds_it_has(pm, tmp_path):
    from ethogram.errors import UserError
    from ethogram_behavior_history.reproduce import run_configuration
    from ethogram_behavior_history.seeds import run_parallel, seed_dir

    config, options = _setup(tmp_path)
    run_configuration(config, tmp_path / "seq" / "d-none", seeds=[0, 1, 2], trials=3,
                      variant="none", pm=pm, quiet=True, **options)
    run_configuration(config, tmp_path / "ext" / "d-none", seeds=[0, 1], trials=3,
                      variant="none", pm=pm, quiet=True, **options)
    with pytest.raises(UserError, match="exists and is not empty; continue it with --resume"):
        run_parallel([(config, "none")], [0, 1, 2], tmp_path / "ext", jobs=2, trials=3,
                     report=None, pm=pm, **options)
    seen = []
    run_parallel([(config, "none")], [0, 1, 2], tmp_path / "ext", jobs=2, trials=3,
                 resume=True, report=seen.append, pm=pm, **options)
    assert seen == ["(d) none: seed 2 completed"]  # seeds 0 and 1 were not run again
    assert not seed_dir(tmp_path / "ext", "d", "none", 0).exists()
    assert _files(tmp_path / "ext" / "d-none") == _files(tmp_path / "seq" / "d-none")
    # parts of another experiment (other trials) are refused, not mixed in
    run_configuration(config, tmp_path / "other" / "d-none", seeds=[0], trials=2,
                      variant="none", pm=pm, quiet=True, **options)
    run_configuration(config, seed_dir(tmp_path / "other", "d", "none", 1), seeds=[1], trials=3,
                      variant="none", pm=pm, quiet=True, **options)
    with pytest.raises(UserError, match="not a run of the same experiment .* trials"):
        run_parallel([(config, "none")], [0, 1], tmp_path / "other", jobs=2, trials=3,
                     resume=True, report=None, pm=pm, **options)


def test_format_1_checkpoints_restore_the_same_learner(pm, tmp_path):
    """Run directories written before the trace left the state (format 1: choices and trial
    log inside each checkpoint, no learners.jsonl) report the same learner."""
    from ethogram_behavior_history._tree import HistoryTree
    from ethogram_behavior_history.figures import learners_in
    from ethogram_behavior_history.reproduce import run_configuration

    config, options = _setup(tmp_path)
    new = tmp_path / "new"
    run_configuration(config, new, seeds=[0], trials=4, pm=pm, quiet=True, **options)
    learner = learners_in(new)[(0, "pioneer_0", "history")]
    old = tmp_path / "old"
    old.mkdir()
    for name in ("metadata.json", "metrics.jsonl", "resume.json"):
        (old / name).write_bytes((new / name).read_bytes())
    (old / "checkpoints").mkdir()
    for path in (new / "checkpoints").glob("*.json"):
        data = json.loads(path.read_text())
        state = data["learners"]["pioneer_0"]["history"]
        assert state.pop("unsent") == []
        state["format"] = 1
        for task, segments in state["trees"].items():  # format 1 stores trees as node rows
            tree, _ = HistoryTree.from_segments(task, segments)
            state["trees"][task] = {"nodes": tree.to_data(),
                                    "ends": tree.end_order(tree.row_index())}
        state["choices"] = [list(c) for c in learner.choices]
        state["log"] = {task: learner.trial_log(task) for task in learner.trees}
        (old / "checkpoints" / path.name).write_text(json.dumps(data))
    restored = learners_in(old)[(0, "pioneer_0", "history")]
    assert restored.choices == learner.choices and learner.choices
    assert restored.log == learner.log and restored.describe() == learner.describe()
