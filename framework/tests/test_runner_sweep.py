"""``ethogram sweep`` and ``compare``: grids on a process pool (or Ray), tidy tables, rankings."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import pytest

from ethogram.cli import main
from ethogram.errors import UserError
from ethogram.runner import commands, rundir
from ethogram.runner.compare import (BASELINE, candidates, find_point, learner_folders,
                                     swap_learner)
from ethogram.runner.sweep import PluginFile, grid, summarise
from ethogram.spec import ExperimentSpec

from .conftest import TOY_FILE, load_toy

toy = load_toy()
FACTORY = PluginFile((str(TOY_FILE),), load_entrypoints=False)


@pytest.fixture
def cli(monkeypatch):
    monkeypatch.setattr(commands, "PM_FACTORY", FACTORY)
    return lambda *argv: main([str(a) for a in argv])


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_grid_is_the_cartesian_product_in_order():
    assert grid([("a", [1, 2]), ("b", ["x", "y"])]) == [
        {"a": 1, "b": "x"}, {"a": 1, "b": "y"}, {"a": 2, "b": "x"}, {"a": 2, "b": "y"}]
    assert grid([]) == [{}]
    with pytest.raises(UserError, match="same path is given twice"):
        grid([("a", [1]), ("a", [2])])


def test_summary_averages_the_last_trials_then_the_seeds():
    rows = [{"cell": c, "seed": s, "trial": t, "reward": float(10 * s + t + (100 if c else 0))}
            for c in (0, 1) for s in (0, 1) for t in range(20)]
    for row in rows:
        if row["trial"] == 3:
            row["events.bump"] = 1
    zero, one = summarise(rows, ["cell"])
    # last 10% of 20 trials = trials 18, 19: seed 0 -> 18.5, seed 1 -> 28.5
    assert zero["reward"] == pytest.approx(23.5) and one["reward"] == pytest.approx(123.5)
    assert zero["reward.std"] == pytest.approx(7.0710678) and zero["runs"] == 2
    assert zero["events.bump"] == 0.0  # an event missing from a row counts 0
    assert summarise(rows, ["cell"], first=True)[0]["reward"] == pytest.approx(5.5)


def test_sweep_runs_the_grid_in_parallel_and_writes_one_tidy_table(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=3)
    argv = ["sweep", spec_file, "--seeds", "0:2", "--set", "scene.goal=1.0,3.0",
            "--set", "learners.pick.type=random_choice,toy_tally", "--quiet"]
    assert cli(*argv, "--jobs", "2", "--out", tmp_path / "pool") == 0
    out = capsys.readouterr().out
    assert "4 cells x 2 seeds = 8 runs" in out
    rows = read_csv(tmp_path / "pool" / "results.csv")
    assert len(rows) == 4 * 2 * 3
    assert list(rows[0])[:4] == ["scene.goal", "learners.pick.type", "seed", "trial"]
    assert {(r["scene.goal"], r["learners.pick.type"]) for r in rows} == {
        (g, t) for g in ("1.0", "3.0") for t in ("random_choice", "toy_tally")}
    summary = read_csv(tmp_path / "pool" / "summary.csv")
    assert len(summary) == 4 and all(s["runs"] == "2" for s in summary)
    near = [float(s["events.delivered"]) for s in summary if s["scene.goal"] == "1.0"]
    far = [float(s["events.delivered"]) for s in summary if s["scene.goal"] == "3.0"]
    assert min(near) > max(far)  # a nearer goal, more deliveries
    # the same grid in one process gives the same runs, byte for byte
    assert cli(*argv, "--jobs", "1", "--out", tmp_path / "serial") == 0
    for run in sorted((tmp_path / "pool").glob("*/seed-*")):
        twin = tmp_path / "serial" / run.relative_to(tmp_path / "pool")
        assert (run / rundir.METRICS).read_bytes() == (twin / rundir.METRICS).read_bytes()
    # each cell's run used its own values
    meta = json.loads((tmp_path / "pool" / "000-scene.goal=1.0,learners.pick.type=random_choice"
                       / "seed-1" / rundir.METADATA).read_text())
    assert meta["seeds"] == [1] and meta["resolved"]["scene"]["goal"] == 1.0
    # a second sweep into the same --out finishes nothing twice
    before = (run / rundir.METRICS).read_bytes()
    assert cli(*argv, "--jobs", "1", "--out", tmp_path / "pool") == 0
    assert (run / rundir.METRICS).read_bytes() == before


@pytest.mark.parametrize(("extra", "message"), [
    (("--backend", "slurm"), "error: --backend: unknown backend 'slurm'; choose one of local, ray"),
    (("--jobs", "0"), "error: --jobs: expected a positive integer, got 0"),
    (("--set", "scene.goal=9.0"), "goal must be in (0, length]"),
])
def test_sweep_bad_input_is_one_line_exit_2(tmp_path, cli, capsys, extra, message):
    spec_file = toy.write_specs(tmp_path, trials=1)
    assert cli("sweep", spec_file, "--quiet", "--out", tmp_path / "o", *extra) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_ray_backend_without_ray_says_how_to_get_it(tmp_path, cli, capsys):
    if importlib.util.find_spec("ray") is not None:
        pytest.skip("ray is installed; see test_ray_backend_runs_the_grid")
    spec_file = toy.write_specs(tmp_path, trials=1)
    assert cli("sweep", spec_file, "--backend", "ray", "--quiet", "--out", tmp_path / "o") == 2
    assert "pip install 'ethogram[ray]'" in capsys.readouterr().err


def test_ray_backend_runs_the_grid(tmp_path, cli):
    pytest.importorskip("ray")
    spec_file = toy.write_specs(tmp_path, trials=2)
    argv = ["sweep", spec_file, "--seeds", "0:2", "--set", "scene.goal=1.0,3.0", "--quiet"]
    assert cli(*argv, "--backend", "ray", "--out", tmp_path / "ray") == 0
    assert cli(*argv, "--jobs", "1", "--out", tmp_path / "local") == 0
    assert (tmp_path / "ray" / "results.csv").read_bytes() == \
        (tmp_path / "local" / "results.csv").read_bytes()


# --- compare ----------------------------------------------------------------------------------


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(toy.PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return ethogram_pm


def test_learners_are_swapped_at_the_decision_point(tmp_path, pm):
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path), pm)
    assert find_point(spec, None) == ("walker", "pick") == find_point(spec, "walker.pick")
    with pytest.raises(UserError, match="no such decision point; did you mean 'pick'"):
        find_point(spec, "pik")
    swapped = swap_learner(spec, pm, "walker", "pick", "toy_tally")
    ref, options, when = swapped.robots["walker"].spec.learners["pick"]
    assert (ref.type, dict(ref.params), options, when) == (
        "toy_tally", {}, ("observe", "dash", "wait"), "maintenance")
    removed = swap_learner(spec, pm, "walker", "pick", None)
    assert "pick" not in removed.robots["walker"].spec.learners
    serving, rejected, used = candidates(spec, pm, "walker", "pick")
    assert serving == [None, "random_choice", "toy_tally"] and rejected == {}
    assert used == {"random_choice": {}, "toy_tally": {}}


def test_a_learner_that_cannot_serve_is_skipped_with_the_reason(tmp_path, pm):
    import attrs

    from ethogram import Learner, hookimpl

    @attrs.define
    class Picky(Learner):
        name = "picky"
        needed: float  # a required parameter: cannot be built with defaults

        def choose(self, observation):
            return self.options[0]

        def state_dict(self):
            return {}

        def load_state_dict(self, state):
            pass

    class Extra:
        @hookimpl
        def ethogram_register_learners(self, registry):
            registry.add(Picky)

    pm.add_plugin(Extra(), "extra")
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path), pm)
    serving, rejected, _used = candidates(spec, pm, "walker", "pick")
    assert "picky" not in serving and "missing required parameter" in rejected["picky"]
    with pytest.raises(UserError, match="unknown learner 'toy_taly'; did you mean 'toy_tally'"):
        candidates(spec, pm, "walker", "pick", ["toy_taly"])


def test_compare_on_one_seed_says_it_has_no_interval(tmp_path, cli, capsys):
    """A t interval needs two seeds: one seed prints why there is none, not ``nan .. nan``."""
    spec_file = toy.write_specs(tmp_path, trials=2)
    assert cli("compare", spec_file, "--seeds", "0", "--metric", "events.bump", "--jobs", "1",
               "--quiet", "--out", tmp_path / "cmp") == 0
    out = capsys.readouterr().out
    assert "n/a: 1 seed" in out and "nan" not in out


def test_compare_ranks_every_learner_and_the_baseline(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=4)
    assert cli("compare", spec_file, "--seeds", "0:2", "--metric", "events.bump", "--minimize",
               "--last", "0.5",
               "--jobs", "2", "--quiet", "--out", tmp_path / "cmp") == 0
    out = capsys.readouterr().out
    assert "decision point walker.pick, 3 learners x 2 seeds, ranked by events.bump" in out
    assert "events.bump 95% CI" in out and "p vs none" in out
    assert "differ from no learning at p < 0.05: " in out  # 2 seeds each: p >= 1/3, none
    assert "rank against the next (p, two-sided permutation test over seeds): " in out
    assert "pairs apart at p < 0.05: none" in out
    ranking = read_csv(tmp_path / "cmp" / "compare.csv")
    assert [r["rank"] for r in ranking] == ["1", "2", "3"]
    assert {r["learner"] for r in ranking} == {BASELINE, "random_choice", "toy_tally"}
    bumps = [float(r["events.bump"]) for r in ranking]
    assert bumps == sorted(bumps)
    assert (tmp_path / "cmp" / "figures" / "learning-events_bump.png").is_file()
    for row in ranking:
        runs = list((tmp_path / "cmp").glob(f"*-{row['learner']}/seed-*"))
        assert len(runs) == 2
    baseline_events = [e for run in (tmp_path / "cmp").glob(f"*-{BASELINE}/seed-*")
                       for e in rundir.read_jsonl(run / rundir.EVENTS)]
    assert not any("learner" in e for e in baseline_events)  # nobody chose anything
    # --report-only ranks the finished runs again, here over every trial, running nothing
    before = {p: p.stat().st_mtime_ns for p in (tmp_path / "cmp").rglob("metrics.jsonl")}
    timing = {p.with_name("timing.jsonl"): p.with_name("timing.jsonl").read_text()
              for p in before}
    assert cli("compare", spec_file, "--seeds", "0:2", "--metric", "events.bump", "--minimize",
               "--last", "1", "--report-only", "--quiet", "--out", tmp_path / "cmp") == 0
    assert "mean over every trial" in capsys.readouterr().out
    assert before == {p: p.stat().st_mtime_ns for p in (tmp_path / "cmp").rglob("metrics.jsonl")}
    assert cli("compare", spec_file, "--seeds", "0:3", "--metric", "events.bump",
               "--report-only", "--quiet", "--out", tmp_path / "cmp") == 2
    assert "seed-2 is not a finished run of this command" in capsys.readouterr().err
    # a stored comparison grows: another --learners set (other positions) and one more seed
    # resume the runs it holds and run only the new seed
    folders = sorted(p.name for p in (tmp_path / "cmp").iterdir() if p.is_dir()
                     and p.name != "figures")
    tally = next(f for f in folders if f.endswith("-toy_tally"))
    assert tally != "001-toy_tally"  # its position without random_choice
    assert cli("compare", spec_file, "--seeds", "0:3", "--metric", "events.bump", "--learners",
               "toy_tally,none", "--quiet", "--resume", "--out", tmp_path / "cmp") == 0
    assert "2 learners x 3 seeds" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "cmp").iterdir() if p.is_dir()
                  and p.name != "figures") == folders
    # a learner new to the stored comparison takes an index no folder has
    assert learner_folders(tmp_path / "cmp", ["toy_tally", "newcomer"])["newcomer"].name == (
        f"{max(int(f[:3]) for f in folders) + 1:03d}-newcomer")
    after = {p: p.read_text() for p in (tmp_path / "cmp").rglob("timing.jsonl")}
    assert all(after[p] == text for p, text in timing.items())  # seeds 0-1 were not run again
    assert sorted(p.parent.parent.name for p in set(after) - {*timing}) == [
        next(f for f in folders if f.endswith("-none")), tally]  # seed 2 of each, in place
    assert {p.parent.name for p in set(after) - {*timing}} == {"seed-2"}


def test_compare_tests_every_pair_and_each_rank_against_the_next():
    from ethogram.runner.compare import describe_pairs, pairwise

    rows = [{"learner": name, "seed": seed, "trial": 0, "score": value}
            for name, values in (("a", [9, 8, 9, 8]), ("b", [5, 6, 5, 6]), ("c", [5, 6, 6, 5]))
            for seed, value in enumerate(values)]
    summary = [{"learner": "a"}, {"learner": "b"}, {"learner": "c"}]
    pairs = pairwise(summary, rows, "score", 1.0)
    assert [(a, b) for a, b, _p in pairs] == [("a", "b"), ("a", "c"), ("b", "c")]
    p = {(a, b): v for a, b, v in pairs}
    assert p[("a", "b")] == pytest.approx(2 / 70)  # the two extreme relabellings of 8 seeds
    assert p[("b", "c")] == pytest.approx(1.0)
    steps, apart, family = describe_pairs(pairs)
    assert steps.endswith("a / b 0.029, b / c 1")
    assert apart == "pairs apart at p < 0.05: a above b (0.029), a above c (0.029)"
    # three pairs tested: 3 x 0.029 = 0.086, so no pair is apart once that is accounted for
    assert family == ("pairs apart at p < 0.05 after Holm's correction for the 3 pairs "
                      "(Holm p): none")
    strong = describe_pairs([("a", "b", 0.001), ("a", "c", 0.02), ("b", "c", 0.5)])[2]
    assert strong.endswith("(Holm p): a above b (0.003), a above c (0.04)")


def test_compare_bad_input_is_one_line(tmp_path, cli, capsys):
    spec_file = toy.write_specs(tmp_path, trials=1)
    assert cli("compare", spec_file, "--metric", "happiness", "--quiet",
               "--out", tmp_path / "c") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--metric happiness: not a metric of these runs" in err
    assert not (tmp_path / "c").exists()  # refused before running anything
    assert cli("compare", spec_file, "--last", "0", "--quiet", "--out", tmp_path / "c") == 2
    assert "--last 0.0: expected a share of the trials in (0, 1]" in capsys.readouterr().err
    corridor = tmp_path / "corridor.toml"
    walker = tmp_path / "walker.toml"
    walker.write_text(walker.read_text().split("[learners.pick]")[0])
    assert cli("compare", corridor, "--quiet", "--out", tmp_path / "d") == 2
    assert "has a [learners.<name>] decision point, so there is nothing to compare" in \
        capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def test_compare_skips_a_learner_that_cannot_read_the_scene(tmp_path):
    from typing import ClassVar

    from ethogram import hookimpl
    from ethogram.learners import RandomChoice

    class Blind(RandomChoice):
        name: ClassVar[str] = "blind"

        def choose(self, observation):
            return self.options[int(observation["sonar"][0]) % len(self.options)]

    class Plugin:
        @staticmethod
        @hookimpl
        def ethogram_register_learners(registry):
            registry.add(Blind)

    pm = FACTORY()
    pm.add_plugin(Plugin, "blind")
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path, trials=1), pm)
    group, point = find_point(spec, None)
    serving, rejected, _used = candidates(spec, pm, group, point)
    assert "blind" not in serving and "random_choice" in serving
    assert rejected["blind"].startswith("fails on this scene's observations (KeyError: 'sonar')")


class _Tuned:
    """A learner that needs parameters to learn on the toy line scene and ships them."""

    @staticmethod
    def make():
        from typing import ClassVar

        import attrs

        from ethogram import hookimpl
        from ethogram.learners import RandomChoice

        @attrs.define
        class Tuned(RandomChoice):
            name: ClassVar[str] = "tuned"
            depth: int = 0

            def __attrs_post_init__(self):
                if self.depth < 1:
                    raise ValueError("depth: must be at least 1; tuned learns nothing without")

            @classmethod
            def settings_for(cls, scene, observation):
                return {"depth": 3} if scene == "toy_line" else None

        @attrs.define
        class Mute(RandomChoice):
            name: ClassVar[str] = "mute"

            @classmethod
            def settings_for(cls, scene, observation):
                raise ValueError("this scene has no critic for mute to listen to")

        @attrs.define
        class Broken(RandomChoice):  # its shipped settings are damaged
            name: ClassVar[str] = "broken"

            @classmethod
            def settings_for(cls, scene, observation):
                return {}["toy_line"]

        @attrs.define
        class Listy(RandomChoice):
            name: ClassVar[str] = "listy"

            @classmethod
            def settings_for(cls, scene, observation):
                return ["depth", 3]

        class Plugin:
            @staticmethod
            @hookimpl
            def ethogram_register_learners(registry):
                for cls in (Tuned, Mute, Broken, Listy):
                    registry.add(cls)

        return Plugin


def test_compare_runs_a_learner_with_the_settings_it_ships_for_the_scene(tmp_path):
    from ethogram.runner.compare import compare_jobs, describe_settings

    pm = FACTORY()
    pm.add_plugin(_Tuned.make(), "tuned")
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path, trials=1), pm)
    group, point = find_point(spec, None)
    serving, rejected, used = candidates(spec, pm, group, point)
    # without its settings "tuned" would not build; with them it serves
    assert "tuned" in serving and used["tuned"] == {"depth": 3}
    assert rejected["mute"] == "this scene has no critic for mute to listen to"
    # a learner whose settings_for breaks is skipped with the reason, not a traceback
    assert rejected["broken"] == "its settings_for failed (KeyError: 'toy_line')"
    assert rejected["listy"] == ("its settings_for returned list ['depth', 3], not a table of "
                                 "parameters")
    assert describe_settings(used) == ["tuned ran with depth = 3"]
    jobs = compare_jobs(tmp_path / "line.toml", spec, serving, group, point, [0],
                        tmp_path / "out", 1, {}, used)
    job = next(j for j in jobs if j.labels["learner"] == "tuned")
    assert job.learner == (group, point, "tuned", {"depth": 3})
    ref = swap_learner(spec, pm, *job.learner).robots[group].spec.learners[point][0]
    assert (ref.type, dict(ref.params)) == ("tuned", {"depth": 3})


def test_confidence_intervals_and_permutation_test():
    import math

    from ethogram.runner.stats import permutation_p, t_interval

    mean, low, high = t_interval([1.0, 2.0, 3.0])
    assert mean == 2.0 and high - 2.0 == pytest.approx(4.303 * 1.0 / math.sqrt(3))
    assert math.isnan(t_interval([5.0])[1])
    # 3 against 3 fully separated: 2 of the C(6, 3) = 20 labellings are as extreme
    assert permutation_p([1, 2, 3], [10, 11, 12]) == pytest.approx(2 / 20)
    assert permutation_p([1, 2, 3], [1, 2, 3]) == 1.0
    big = permutation_p(list(range(15)), [v + 20 for v in range(15)])   # sampled
    assert 0 < big < 0.001
    # sampled (C(17, 8) = 24310 > EXACT_LIMIT): close to the exact value, and the same
    # whichever group comes first or however each is ordered
    a, b = [0.3, 0.5, 0.4, 0.6, 0.2, 0.5, 0.45, 0.35, 0.55], [0.1 * v for v in range(8)]
    sampled = permutation_p(a, b)
    assert sampled == permutation_p(b, a) == permutation_p(a[::-1], sorted(b, reverse=True))
    import itertools

    pooled, observed = a + b, abs(sum(a) / 9 - sum(b) / 8)
    exact = sum(abs(sum(pooled[i] for i in c) / 9 - (sum(pooled) - sum(pooled[i] for i in c))
                    / 8) >= observed - 1e-12
                for c in itertools.combinations(range(17), 9)) / math.comb(17, 9)
    assert sampled == pytest.approx(exact, abs=0.005)


def test_holm_multiplies_the_kth_smallest_p_by_the_remaining_count_monotonically():
    import math

    from ethogram.runner.stats import holm

    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])  # 3x, 2x, then max
    assert holm([0.2, 0.9]) == pytest.approx([0.4, 0.9])
    assert holm([0.6, 0.7]) == pytest.approx([1.0, 1.0])  # capped at 1
    out = holm([0.01, math.nan, 0.02])  # nan is not a test: m = 2
    assert out[0] == pytest.approx(0.02) and math.isnan(out[1]) and out[2] == pytest.approx(0.02)
    assert holm([]) == []
