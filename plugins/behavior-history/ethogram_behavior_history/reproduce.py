"""Reproduce Michaud & Mataric 1998 §4 in the foraging pen: ``python -m
ethogram_behavior_history.reproduce CONFIG``.

Configurations (P2 §4.1, §4.2):

=====  ===============  ==========================================================  ======
name   arena            what                                                        trials
=====  ===============  ==========================================================  ======
a      pen-corners      3 blocks in 3 corners, home in the 4th                      80
b      pen-center       1 block in the centre                                       80
c      pen-divided      boxes divide the pen, block opposite home                   45
d      pen-center       (b), switched to (c) from trial 60                          100
e      pen-multi        block in the centre, 3 R1s, one learning Pioneer            80
e2     pen-multi        as (e) with two learning Pioneers                           80
=====  ===============  ==========================================================  ======

Each configuration runs through the experiment runner (one run directory per configuration
and variant, resumable), then the learners' final checkpoints are read and summarised: trials
of each task, final node counts, the predominant option at the first junction, the GOT tables
(like P2 Tables 1, 2) and figures like Figs. 10, 11, 12 and 16. ``--compare`` also runs the
same seeds with the forager without alternative behaviors (``none``) and with alternative
behaviors chosen at random (``random``, the kernel's ``random_choice``) and reports the mean
time per delivery. Tables and figures go to ``--docs`` (default:
``docs/reproductions/behavior-history`` of the current directory).

The scene and robot names are parameters of :func:`experiment` so that the same driver runs
on any scene following the kernel's conventions (the tests use a small one).
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs

from ethogram_behavior_history._learner import TASK_NAMES, BehaviorHistory
from ethogram_behavior_history.analysis import (
    choices_section,
    markdown_table,
    shape_section,
    specialisation_section,
    variants_section,
)

__all__ = [
    "Configuration",
    "CONFIGURATIONS",
    "VARIANTS",
    "experiment",
    "run_configuration",
    "summarise",
    "write_report",
    "main",
]

#: the scene and the robot specs the reproduction composes
SCENE = "foraging"
#: robot spec per variant: the learning forager, the forager without alternative behaviors,
#: the forager choosing alternative behaviors at random
VARIANTS = {"history": "pioneer-history", "none": "pioneer-forager",
            "random": "pioneer-random"}
R1 = "r1-wanderer"
#: control cycles after which a trial is cut if no delivery ended it (300 s simulated)
MAX_CYCLES = 3000
#: trials shown in the choice traces of the report (first and last), as in Fig. 15
TRACE_TRIALS = 20


@attrs.frozen
class Configuration:
    """One of P2's experimental configurations."""

    name: str
    title: str
    arena: str
    trials: int
    pioneers: int = 1
    r1s: int = 0
    #: ``(trial, arena)``: the arena changes from that (0-based runner) trial on
    switch: tuple[int, str] | None = None
    #: what P2 reports for it
    paper: str = ""


CONFIGURATIONS = {
    "a": Configuration("a", "three blocks in three corners", "pen-corners", 80,
                       paper="5 experiments of 60-115 trials; alternative behaviors used only "
                             "when needed (after missing a block or home)"),
    "b": Configuration("b", "one block in the centre", "pen-center", 80,
                       paper="22 experiments of 40-120 trials; Follow-side and Rest strategies "
                             "(Fig. 5); about 200-250 nodes by trial 60 (Fig. 10)"),
    "c": Configuration("c", "pen divided in two regions", "pen-divided", 45,
                       paper="11 experiments of about 45 trials; Turn-randomly, Rest and "
                             "Follow-side, Rest-Rest (Figs. 7, 8)"),
    "d": Configuration("d", "centre block, then divided pen from trial 60", "pen-center", 100,
                       switch=(60, "pen-divided"),
                       paper="the strategy changes within about 27 trials (trial 87) and the "
                             "node count re-stabilises (Figs. 11, 12)"),
    "e": Configuration("e", "multi-robot: centre block, 3 R1s, one learning Pioneer",
                       "pen-multi", 80, r1s=3,
                       paper="15 experiments of 60-80 trials with 2-3 R1s; Observe-Rest, Rest, "
                             "Turn-randomly strategies; nodes stop growing around trial 50 "
                             "(Fig. 16); GOT Table 2"),
    "e2": Configuration("e2", "multi-robot: centre block, 3 R1s, two learning Pioneers",
                        "pen-multi", 80, pioneers=2, r1s=3,
                        paper="two Pioneers can specialise differently (trees of 468 vs 256 "
                              "nodes)"),
}


def experiment(config: Configuration, variant: str = "history", *, seeds: Sequence[int],
               trials: int | None = None, max_cycles: int | None = None,
               scene: str = SCENE, robots: Mapping[str, str] | None = None,
               r1: str = R1, scene_params: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The experiment spec (as TOML-like data) of ``config`` for ``variant``.

    In the foraging scene one trial is one P2 trial — a search, a homing and a drop — so the
    episode ends when the learning Pioneer delivers (with two Pioneers: when either does), or
    after ``max_cycles`` (default :data:`MAX_CYCLES`).
    """
    robots = dict(VARIANTS if robots is None else robots)
    if scene_params is None and scene == SCENE:
        scene_params = {"end_on_delivery": "pioneer_0" if config.pioneers == 1 else "any"}
    if max_cycles is None and scene == SCENE:
        max_cycles = MAX_CYCLES
    if variant not in robots:
        raise ValueError(f"variant {variant!r}: not one of {', '.join(robots)}")
    exp: dict[str, Any] = {"name": f"p2-{config.name}-{variant}",
                           "trials": trials or config.trials, "seeds": list(seeds)}
    if max_cycles is not None:
        exp["max_cycles"] = max_cycles
    groups: dict[str, Any] = {"pioneer": {"spec": robots[variant], "count": config.pioneers}}
    if config.r1s:
        groups["r1"] = {"spec": r1, "count": config.r1s}
    data: dict[str, Any] = {
        "experiment": exp,
        "scene": {"type": scene, "arena": config.arena, **dict(scene_params or {})},
        "robots": groups,
        "record": {"checkpoint_every": 10, "events": False},
    }
    if config.switch is not None and config.switch[0] < exp["trials"]:
        data["schedule"] = [{"trial": config.switch[0], "scene": {"arena": config.switch[1]},
                             "note": f"configuration switched to {config.switch[1]}"}]
    return data


def configuration(name: str | Configuration) -> Configuration:
    """The configuration called ``name`` (a :class:`Configuration` is returned as it is)."""
    if isinstance(name, Configuration):
        return name
    try:
        return CONFIGURATIONS[name]
    except KeyError:
        raise ValueError(f"configuration {name!r}: not one of {', '.join(CONFIGURATIONS)}") from None


def run_configuration(name: str | Configuration, out_dir: str | Path, *,
                      seeds: Sequence[int] = (0,),
                      trials: int | None = None, variant: str = "history",
                      max_cycles: int | None = None, pm: Any = None, quiet: bool = False,
                      resume: bool = False, **spec_options: Any):
    """Run configuration ``name`` for ``variant`` into ``out_dir``; returns the RunResult.

    ``spec_options`` go to :func:`experiment` (``scene``, ``robots``, ``r1``,
    ``scene_params``).
    """
    from ethogram.runner import run_experiment
    from ethogram.spec import ExperimentSpec

    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = get_plugin_manager()
    config = configuration(name)
    data = experiment(config, variant, seeds=seeds, trials=trials, max_cycles=max_cycles,
                      **spec_options)
    spec = ExperimentSpec.from_dict(data, pm)
    progress = None if quiet else _progress(f"({config.name}) {variant}")
    return run_experiment(spec, pm, out_dir, resume=resume, progress=progress)


def _progress(label: str):
    def report(done: int, total: int, sim: float, wall: float) -> None:
        end = "\n" if done == total else "\r"
        print(f"{label}: trial {done}/{total}, {sim:.0f} s simulated in {wall:.1f} s",
              end=end, flush=True)

    return report


# --- reading a run -----------------------------------------------------------------------------


def learners_of(run_dir: str | Path) -> dict[tuple[int, str, str], BehaviorHistory]:
    """``(seed, agent, learner name) -> learner`` restored from each seed's last checkpoint."""
    from ethogram_behavior_history.figures import learners_in

    return learners_in(run_dir)


def predominant(learner: BehaviorHistory, task: str, last: int = TRACE_TRIALS
                ) -> tuple[str | None, str | None]:
    """At the first junction: the option with the best E_i now, and the option recommended
    most often there (by TM, UO or GOT) over the last ``last`` trials of the task."""
    junction = learner.first_junction(task)
    if junction is None:
        return None, None
    expected = learner.option_expectations(junction)
    best = max(expected, key=expected.get) if expected else None
    position = junction.path()
    trials = sorted({c.trial for c in learner.choice_trace(task)})[-last:]
    counts: dict[str, int] = {}
    for c in learner.choice_trace(task):
        if c.position == position and c.trial in trials and c.criterion != "default":
            counts[c.option] = counts.get(c.option, 0) + 1
    used = max(counts, key=counts.get) if counts else None
    return best, used


def summarise(run_dir: str | Path) -> list[dict[str, Any]]:
    """One row per (seed, learning robot, task): trials, nodes, paths, predominant options,
    mean duration of the last 10 trials (TT) and the GOT."""
    rows = []
    for (seed, agent, lname), learner in learners_of(run_dir).items():
        for task in sorted(learner.trees, key=_task_order):
            log = learner.trial_log(task)
            best, used = predominant(learner, task)
            recommended = [c for c in learner.choice_trace(task) if c.criterion != "default"]
            alternatives = sum(1 for c in recommended if c.option != "observe")
            rows.append({
                "seed": seed, "agent": agent, "learner": lname, "task": task,
                "trials": len(log),
                "alternatives_per_trial": alternatives / len(log) if log else 0.0,
                "nodes": log[-1]["nodes"] if log else 0,
                "max_nodes": max((r["nodes"] for r in log), default=0),
                "paths": log[-1]["paths"] if log else 0,
                "best_option": best, "most_recommended": used,
                "TT": log[-1]["TT"] if log else 0.0,
                "got": learner.got[task].rows(learner.options),
            })
    return rows


#: task trials the preferred option and the node count are taken over, before the switch of
#: configuration (d) and at the end of the run
SWITCH_WINDOW = 10


def across_switch(log: Sequence[Mapping[str, Any]], switch: int) -> tuple[Any, ...] | None:
    """Preferred option (most frequent best E_i at the first junction) and mean node count over
    the last :data:`SWITCH_WINDOW` task trials before run trial ``switch`` and at the end, and
    the most nodes after it: ``(before, end, changed, nodes before, most after, nodes end)``;
    ``None`` without trials on both sides."""
    from collections import Counter

    before = [r for r in log if r["run_trial"] < switch][-SWITCH_WINDOW:]
    after = [r for r in log if r["run_trial"] >= switch]
    if not before or not after:
        return None
    end = after[-SWITCH_WINDOW:]

    def preferred(records: Sequence[Mapping[str, Any]]) -> str | None:
        best = Counter(max(r["E_i"], key=r["E_i"].get) for r in records if r["E_i"])
        return best.most_common(1)[0][0] if best else None

    first, last = preferred(before), preferred(end)
    return (first, last, "yes" if first != last else "no",
            sum(r["nodes"] for r in before) / len(before), max(r["nodes"] for r in after),
            sum(r["nodes"] for r in end) / len(end))


def _task_order(task: str) -> tuple[int, str]:
    return ("SH".find(task) % 3, task)


def _metric_rows(run_dir: str | Path) -> list[dict[str, Any]]:
    from ethogram.runner import rundir

    return list(rundir.read_jsonl(Path(run_dir) / rundir.METRICS))


def delivery_times(run_dir: str | Path) -> dict[str, float]:
    """Simulated seconds per delivery over the run (all seeds), and deliveries per hour."""
    return _deliveries(_metric_rows(run_dir))


def deliveries_by_seed(run_dir: str | Path) -> dict[int, dict[str, float]]:
    """:func:`delivery_times` per seed."""
    return _by_seed(_metric_rows(run_dir))


def deliveries_by_quarter(run_dir: str | Path) -> list[dict[str, float]]:
    """:func:`delivery_times` over each quarter of the trials (all seeds): does it improve?"""
    return _by_quarter(_metric_rows(run_dir))


def delivery_summary(run_dir: str | Path) -> dict[str, Any]:
    """:func:`delivery_times` with ``by_seed`` and ``by_quarter``, from one read of the run."""
    rows = _metric_rows(run_dir)
    return {**_deliveries(rows), "by_seed": _by_seed(rows), "by_quarter": _by_quarter(rows)}


def _by_seed(rows: Sequence[Mapping[str, Any]]) -> dict[int, dict[str, float]]:
    return {seed: _deliveries([r for r in rows if r["seed"] == seed])
            for seed in sorted({r["seed"] for r in rows})}


def _by_quarter(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, float]]:
    if not rows:
        return []
    trials = max(r["trial"] for r in rows) + 1
    return [_deliveries([r for r in rows if q * trials <= 4 * r["trial"] < (q + 1) * trials])
            for q in range(4)]


def _deliveries(rows: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    sim = sum(float(r.get("sim_time", 0.0)) for r in rows)
    delivered = sum(int(r.get("events.delivered", 0)) for r in rows)
    return {"sim_time": sim, "deliveries": float(delivered),
            "seconds_per_delivery": sim / delivered if delivered else float("nan"),
            "deliveries_per_hour": 3600.0 * delivered / sim if sim else 0.0,
            "trials": float(len(rows))}


# --- writing the report ------------------------------------------------------------------------


_table = markdown_table


def write_report(name: str | Configuration, run_dir: str | Path, docs_dir: str | Path, *,
                 command: str = "", comparison: Mapping[str, Mapping[str, Any]] | None = None,
                 link: str = "", variant_dirs: Mapping[str, str | Path] | None = None
                 ) -> list[Path]:
    """Figures, text report and Markdown section of configuration ``name`` from its run
    directory, into ``docs_dir``.

    ``variant_dirs`` (variant -> run directory, the history run among them) adds the
    comparison of the variants' seconds per delivery with confidence intervals and tests.

    The section goes to ``<name>.section`` and its overview row to ``<name>.overview`` (plain
    text files, not pages: :func:`write_page` assembles them into the learner's page). ``link``
    is the path from that page to ``docs_dir``, prefixed to the figures' file names.
    """
    from ethogram_behavior_history.figures import (
        plot_first_junction,
        plot_nodes,
        report,
        task_trial_at,
    )

    config = configuration(name)
    name = config.name
    docs = Path(docs_dir)
    docs.mkdir(parents=True, exist_ok=True)
    learners = learners_of(run_dir)
    rows = summarise(run_dir)
    written: list[Path] = []
    prefix = f"{link.rstrip('/')}/" if link else ""
    lines = [f"### Configuration ({name}): {config.title}", "",
             f"Arena `{config.arena}`" + (f", {config.r1s} R1s" if config.r1s else "")
             + f", {config.pioneers} learning Pioneer{'s' if config.pioneers > 1 else ''}."
             + (f" Switched to `{config.switch[1]}` from trial {config.switch[0]}."
                if config.switch else ""), "",
             f"P2 reports: {config.paper}.", ""]
    if command:
        lines += ["Produced by", "", "```", command, "```", ""]
    per_seed = deliveries_by_seed(run_dir)
    lines += ["#### Runs", "", "One run trial ends when the learning Pioneer delivers a block "
              "(with two Pioneers, when either does) or after 300 s simulated. A trial of a "
              "*task* (the learner's unit, below) is one uninterrupted period of Searching or "
              "Homing: losing the block ends a Homing trial and starts a Searching one.", "",
              _table([(seed, int(d["trials"]), int(d["deliveries"]), d["sim_time"],
                       d["seconds_per_delivery"]) for seed, d in per_seed.items()],
                     ["seed", "run trials", "deliveries", "simulated s",
                      "s per delivery"]), ""]
    lines += ["#### Per seed and task", "", _table(
        [(r["seed"], r["agent"], TASK_NAMES.get(r["task"], r["task"]), r["trials"], r["nodes"],
          r["max_nodes"], r["paths"], r["best_option"], r["most_recommended"],
          r["alternatives_per_trial"], r["TT"])
         for r in rows],
        ["seed", "robot", "task", "task trials", "final nodes", "max nodes", "paths",
         "best E_i at first junction", "most recommended there (last 20 trials)",
         "alternatives recommended per trial", "TT (cycles)"]), ""]
    lines += shape_section(learners) + choices_section(learners)
    lines += specialisation_section(learners)
    if config.switch:
        lines += [f"#### Across the switch (run trial {config.switch[0]})", "",
                  f"Over the last {SWITCH_WINDOW} task trials before the switch and the last "
                  f"{SWITCH_WINDOW} of the run: the option with the best E_i at the first "
                  "junction (most often), and the mean node count; the highest node count "
                  "after the switch in between.", "",
                  _table([(seed, agent, TASK_NAMES.get(task, task), *values)
                          for (seed, agent, _n), lr in learners.items()
                          for task in sorted(lr.trees, key=_task_order)
                          if (values := across_switch(lr.trial_log(task), config.switch[0]))],
                         ["seed", "robot", "task", "preferred before", "preferred at the end",
                          "changed", "nodes before", "most nodes after", "nodes at the end"]),
                  ""]
    tasks = sorted({r["task"] for r in rows}, key=_task_order)
    for task in tasks:
        tname = TASK_NAMES.get(task, task)
        logs = {f"seed {s} {a}": lr.trial_log(task) for (s, a, _n), lr in learners.items()
                if task in lr.trees}
        switch = ({label: task_trial_at(records, config.switch[0])
                   for label, records in logs.items()} if config.switch else None)
        stem = f"{name}-{tname.lower()}"
        nodes = plot_nodes(logs, docs / f"{stem}-nodes.png", task=task, switch=switch,
                           title=f"({name}) nodes in the tree - {tname} Task")
        junction = plot_first_junction(logs, docs / f"{stem}-first-junction.png", task=task,
                                       switch=switch,
                                       title=f"({name}) E(eval) at the first junction - "
                                             f"{tname} Task")
        written += [nodes, junction]
        lines += [f"#### {tname} task", "", f"![nodes per trial]({prefix}{nodes.name})", "",
                  f"![E(eval) at the first junction]({prefix}{junction.name})", ""]
        for (seed, agent, _n), learner in learners.items():
            if task not in learner.got:
                continue
            lines += [f"GOT of seed {seed}, {agent} (like P2 Tables 1 and 2):", "",
                      learner.got[task].to_markdown(learner.options), ""]
    if comparison:
        lines += ["#### Learner against no alternative behaviors and random choice", "",
                  "Same seeds and trials. The task is P2's foraging task, a search, a homing "
                  "and a drop: time per delivery is simulated seconds over the whole run "
                  "divided by the deliveries, also per seed and per quarter of the trials "
                  "(all seeds; a learner that improves gets faster from quarter to quarter).",
                  "",
                  _table([(variant, int(c["trials"]), int(c["deliveries"]),
                           c["seconds_per_delivery"], c["deliveries_per_hour"],
                           ", ".join(f"{d['seconds_per_delivery']:.0f}"
                                     for d in c.get("by_seed", {}).values()) or None,
                           ", ".join(f"{d['seconds_per_delivery']:.0f}"
                                     for d in c.get("by_quarter", ())) or None)
                          for variant, c in comparison.items()],
                         ["variant", "run trials", "deliveries", "s per delivery",
                          "deliveries per hour", "s per delivery, per seed",
                          "s per delivery, per quarter of the trials"]), ""]
    if variant_dirs and len(variant_dirs) > 1:
        rows = {v: _metric_rows(d) for v, d in variant_dirs.items()}
        lines += variants_section(rows, title="Deliveries per hour simulated over the whole "
                                  "run, per seed, with the 95 % t interval of the mean over "
                                  "seeds and a two-sided permutation test of each pair of "
                                  "variants (exact: every relabelling of the seeds), alone and "
                                  "after Holm's correction for testing every pair (a "
                                  "difference is claimed from the latter); the tests are on "
                                  "the rate, so that a seed without a delivery counts (0 per "
                                  "hour) instead of dropping out:")
        if config.switch:
            lines += variants_section(rows, first_trial=config.switch[0],
                                      title=f"The same from the switch (run trial "
                                            f"{config.switch[0]}) on:")
    text_path = docs / f"{name}-learners.txt"
    text_path.write_text("\n".join(report(lr, title=f"({name}) seed {s} {a} {n}")
                                   for (s, a, n), lr in learners.items()), encoding="utf-8")
    written.append(text_path)
    lines += [f"Trees in list notation, GOTs and choice traces (Fig. 15 style): "
              f"[{text_path.name}]({prefix}{text_path.name}).", ""]
    section = docs / f"{name}.section"
    section.write_text("\n".join(lines), encoding="utf-8")
    row = overview_row(name, run_dir)
    (docs / f"{name}.overview").write_text(row + "\n", encoding="utf-8")
    written += [section, docs / f"{name}.overview"]
    return written


#: what :mod:`ethogram_behavior_history.alternatives` writes beside a configuration's section
ALTERNATIVES_SUFFIX = "-alternatives.section"
#: the summary table (:mod:`ethogram_behavior_history.summary`) in the docs directory
SUMMARY_FILE = "summary.section"


def write_summary(out_dir: str | Path, docs_dir: str | Path) -> Path:
    """The summary table of every configuration run under ``out_dir``, into ``docs_dir``."""
    from ethogram_behavior_history.summary import summary_table

    path = Path(docs_dir) / SUMMARY_FILE
    path.write_text("\n".join([
        "#### Summary: P2's claims against these runs", "",
        "Each row is computed from the run directories by the rule in "
        "`ethogram_behavior_history.summary`; the sections below hold the numbers.", "",
        summary_table(out_dir), ""]), encoding="utf-8")
    return path


#: the marks between which :func:`write_page` puts the reproduction in the learner's page
PAGE_START = "<!-- reproduction: generated by ethogram_behavior_history.reproduce -->"
PAGE_END = "<!-- reproduction: end -->"


def write_page(page: str | Path, docs_dir: str | Path) -> Path:
    """Put the overview and the sections of every configuration reported in ``docs_dir``
    between :data:`PAGE_START` and :data:`PAGE_END` of ``page`` (appended if absent)."""
    page, docs = Path(page), Path(docs_dir)
    names = [n for n in CONFIGURATIONS if (docs / f"{n}.section").is_file()]
    rows = [(docs / f"{n}.overview").read_text(encoding="utf-8").strip() for n in names]
    header = _table([], OVERVIEW_HEADER)
    body = [PAGE_START, ""]
    summary = docs / SUMMARY_FILE
    if summary.is_file():
        body += [summary.read_text(encoding="utf-8").rstrip(), ""]
    body += ["Per configuration:", "", header, *rows, ""]
    for n in names:
        body += [(docs / f"{n}.section").read_text(encoding="utf-8").rstrip(), ""]
        extra = docs / f"{n}{ALTERNATIVES_SUFFIX}"
        if extra.is_file():  # written by ethogram_behavior_history.alternatives
            body += [extra.read_text(encoding="utf-8").rstrip(), ""]
    body.append(PAGE_END)
    text = page.read_text(encoding="utf-8") if page.is_file() else ""
    if PAGE_START in text and PAGE_END in text:
        before = text[: text.index(PAGE_START)]
        after = text[text.index(PAGE_END) + len(PAGE_END):]
        text = before + "\n".join(body) + after
    else:
        text = text.rstrip() + "\n\n" + "\n".join(body) + "\n"
    page.write_text(text, encoding="utf-8")
    return page


OVERVIEW_HEADER = ["config", "arena", "seeds", "run trials", "deliveries",
                   "Searching: final nodes (mean)", "Searching: best E_i at first junction",
                   "Homing: final nodes (mean)", "Homing: best E_i at first junction"]


def overview_row(name: str, run_dir: str | Path) -> str:
    """One Markdown table row of :data:`OVERVIEW_HEADER` for configuration ``name``: seeds, run
    trials, deliveries, and per task the mean final node count and the options with the best
    E_i at the first junction (one per seed and robot)."""
    runs = deliveries_by_seed(run_dir)
    summary = summarise(run_dir)
    cells: list[Any] = [f"({name})", CONFIGURATIONS[name].arena, len(runs),
                        int(sum(d["trials"] for d in runs.values())),
                        int(sum(d["deliveries"] for d in runs.values()))]
    for task in ("S", "H"):
        these = [r for r in summary if r["task"] == task]
        cells += [sum(r["nodes"] for r in these) / len(these) if these else None,
                  ", ".join(str(r["best_option"]) for r in these) or None]
    return _table([cells], OVERVIEW_HEADER).splitlines()[2]


# --- command line ------------------------------------------------------------------------------


def _seeds(text: str) -> list[int]:
    from ethogram.spec import parse_seeds

    value: Any = text
    if ":" not in text:
        value = [int(v) for v in text.split(",")]
    return parse_seeds(value, key="--seeds")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_behavior_history.reproduce",
                                     description="Reproduce P2 §4 in the foraging pen.")
    parser.add_argument("configs", nargs="+", choices=[*CONFIGURATIONS, "all"],
                        metavar="CONFIG", help="a b c d e e2, or all")
    parser.add_argument("--seeds", default="0:3", help="seeds: 0:5 or 0,3,7 (default 0:3)")
    parser.add_argument("--trials", type=int, default=None,
                        help="trials per seed (default: the configuration's)")
    parser.add_argument("--max-cycles", type=int, default=None,
                        help="cap on control cycles per trial (default: the scene's)")
    parser.add_argument("--out", type=Path, default=Path("runs/behavior-history"),
                        help="where run directories go")
    parser.add_argument("--docs", type=Path, default=Path("docs/reproductions/behavior-history"),
                        help="where the figures and text reports go")
    parser.add_argument("--page", type=Path, default=Path("docs/learners/behavior-history.md"),
                        help="the page the tables go to (between its reproduction marks)")
    parser.add_argument("--compare", action="store_true",
                        help="also run the forager without alternative behaviors and with "
                             "random choice on the same seeds")
    parser.add_argument("--resume", action="store_true",
                        help="continue interrupted runs (with --jobs: also keep the seeds a "
                             "finished run directory holds and run only the missing ones)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="run the seeds in N worker processes, one run directory per seed, "
                             "joined afterwards (ethogram_behavior_history.seeds; default 1: "
                             "one process, seeds in turn)")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing: write the reports from the run directories in --out")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    from ethogram.errors import UserError

    names = list(CONFIGURATIONS) if "all" in args.configs else list(dict.fromkeys(args.configs))
    seeds = _seeds(args.seeds)
    variants = ["history", "none", "random"] if args.compare else ["history"]
    if args.jobs < 1:
        print(f"error: --jobs {args.jobs}: expected a number of worker processes, 1 or more")
        return 2
    try:
        parallel = args.jobs > 1 and not args.report_only
        if parallel:
            from ethogram_behavior_history.seeds import run_parallel

            run_parallel([(n, v) for n in names for v in variants], seeds, args.out,
                         jobs=args.jobs, resume=args.resume, trials=args.trials,
                         max_cycles=args.max_cycles,
                         report=None if args.quiet else print)
        for name in names:
            comparison = {}
            for variant in variants:
                run_dir = args.out / f"{name}-{variant}"
                if not args.report_only and not parallel:
                    resume = args.resume and (run_dir / "metadata.json").is_file()
                    run_configuration(name, run_dir, seeds=seeds, trials=args.trials,
                                      variant=variant, max_cycles=args.max_cycles,
                                      quiet=args.quiet, resume=resume)
                if (run_dir / "metrics.jsonl").is_file():
                    comparison[variant] = delivery_summary(run_dir)
            command = ("python -m ethogram_behavior_history.reproduce " + name
                       + f" --seeds {args.seeds}"
                       + (f" --trials {args.trials}" if args.trials else "")
                       + (f" --max-cycles {args.max_cycles}" if args.max_cycles else "")
                       + (" --compare" if args.compare else ""))
            import os

            link = os.path.relpath(args.docs, args.page.parent).replace(os.sep, "/")
            written = write_report(name, args.out / f"{name}-history", args.docs,
                                   command=command, link=link,
                                   comparison=comparison if len(comparison) > 1 else None,
                                   variant_dirs={v: args.out / f"{name}-{v}"
                                                 for v in comparison})
            print(f"({name}): wrote {', '.join(str(p) for p in written)}")
        print(f"wrote {write_summary(args.out, args.docs)}")
        print(f"wrote {write_page(args.page, args.docs)}")
    except UserError as exc:
        print(f"error: {exc}")
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
