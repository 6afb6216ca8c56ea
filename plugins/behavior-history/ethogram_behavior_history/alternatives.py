"""What each alternative behavior does where it is chosen: ``python -m
ethogram_behavior_history.alternatives CONFIG``.

The reproduction of P2's configuration (b) does not find P2's Follow-side strategy (Fig. 5,
Table 1: Follow-side best for Searching at 56 %). Whether that is the learner's doing or the
behavior's can be told apart without the learner: run the forager with its alternative
behaviors chosen uniformly at random (``pioneer-random``, the kernel's ``random_choice``) at
the same decision moments, and follow every choice for the option's preset time (P2 §3:
Follow-side 10 s, Rest 5 s, Turn-randomly 10 s; Observe is followed for 10 s too):

* where the robot was (distance to the nearest wall, in a corner or not, from the scene's
  poses) and what it saw (block in the camera when chosen),
* how much of the window the chosen behavior really had control (Follow-side has an output
  only while a wall is within its ``range``; Avoidance and Rest subsume it),
* whether the block came into view during the window, and whether Searching-block had
  control then (a subsuming Follow-side keeps the robot off a block it sees),
* how long the task trial went on after the choice, and how often it succeeded (Searching: the
  block found; Homing: the block dropped at home; else the block was lost or the run trial
  timed out).

It drives the scene and the controllers directly (no run directory) with the runner's
seeding, so one seed gives one answer; it is a measurement, not a reproduction.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ethogram.types import OBSERVE

__all__ = ["WINDOW", "measure", "summarise_activations", "format_table", "findings", "section",
           "main"]

#: seconds an option is followed after it is chosen (its preset time; Observe: 10 s)
WINDOW = {"follow_side": 10.0, "rest": 5.0, "turn_randomly": 10.0, OBSERVE: 10.0}
#: (task, what follows it) of a task trial that succeeded
SUCCESS = {("S", "H"), ("H", None)}
#: metres from two walls within which a robot is "in a corner"
CORNER = 0.9


def _task(active: Sequence[str]) -> str | None:
    if "searching_block" in active:
        return "S"
    if "homing" in active or "drop_block" in active:
        return "H"
    return None


def measure(config: Any, *, seeds: Sequence[int] = (0,), trials: int = 20,
            variant: str = "random", pm: Any = None) -> list[dict[str, Any]]:
    """One record per choice of the learning Pioneers of ``config`` (a configuration name of
    :mod:`ethogram_behavior_history.reproduce` or a Configuration), ``trials`` run trials per
    seed, the robots of ``variant``."""
    from ethogram.runner.experiment import make_scene, scene_kwargs
    from ethogram.runner.schedule import parse_schedule
    from ethogram.runner.seeding import robot_generator, trial_seed
    from ethogram.spec import ExperimentSpec

    from ethogram_behavior_history.reproduce import configuration, experiment

    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = get_plugin_manager()
    config = configuration(config)
    spec = ExperimentSpec.from_dict(experiment(config, variant, seeds=seeds, trials=trials), pm)
    factory = spec.scene.resolve(pm, "scene")
    schedule = parse_schedule(spec, pm)
    records: list[dict[str, Any]] = []
    for seed in spec.seeds:
        controllers: dict[str, Any] = {}
        for trial in range(spec.trials):
            conditions = schedule.at(trial)
            kwargs = scene_kwargs(spec, factory, conditions)
            env = make_scene(spec.scene.type, factory, kwargs, spec.file)
            for group, (rspec, count) in conditions.groups.items():
                for i in range(count):
                    agent = f"{group}_{i}"
                    if agent not in controllers:
                        controllers[agent] = rspec.build(pm, name=agent)
                        controllers[agent].reset(robot_generator(seed, agent))
            records += _trial(env, controllers, seed, trial, trial_seed(seed, trial),
                              spec.max_cycles, kwargs.get("arena"))
            env.close()
    return records


def _trial(env: Any, controllers: Mapping[str, Any], seed: int, trial: int, ts: int,
           limit: int | None, arena_name: Any) -> list[dict[str, Any]]:
    obs, _ = env.reset(seed=ts)
    width, height = env.arena.width, env.arena.height
    agents = list(env.possible_agents)
    learners = [a for a in env.agents if a.startswith("pioneer")]
    for agent in env.agents:
        controllers[agent].begin_trial(trial)
    period = controllers[learners[0]].control_period if learners else 0.1
    done: list[dict[str, Any]] = []
    open_: dict[str, list[dict[str, Any]]] = {a: [] for a in learners}
    in_task: dict[str, list[dict[str, Any]]] = {a: [] for a in learners}
    task = dict.fromkeys(learners)
    cycle = 0
    live = list(env.agents)
    while live and (limit is None or cycle < limit):
        actions = {}
        poses = env.state()
        for agent in live:
            controller = controllers[agent]
            actions[agent] = controller.act(obs[agent])
            if agent not in open_:
                continue
            trace = controller.trace
            now = _task(trace.active)
            if now != task[agent]:
                # success: a Searching trial that found the block (Homing follows), a Homing
                # trial that dropped it at home (no task for the 10 s after a drop)
                _close_task(in_task[agent], cycle, found=(task[agent], now) in SUCCESS)
                task[agent] = now
            seen = bool(obs[agent]["camera"][0][0] > 0.5)
            for window in open_[agent]:
                window["left"] -= 1
                window["control"] += trace.behavior == window["option"]
                window["searching"] += trace.behavior == "searching_block"
                window["block_seen"] |= seen
            open_[agent] = [w for w in open_[agent] if w["left"] > 0]
            for choice in trace.choices:
                if choice.option not in WINDOW or now is None:
                    continue
                x, y = (float(v) for v in poses[agents.index(agent)][:2])
                near = sorted((x, width - x, y, height - y))
                cycles = max(1, round(WINDOW[choice.option] / period))
                record = {"seed": seed, "trial": trial, "agent": agent, "arena": arena_name,
                          "task": now, "option": choice.option, "cycle": cycle, "x": x, "y": y,
                          "wall": near[0], "corner": near[1] < CORNER,
                          "sonar": float(min(obs[agent]["sonar"])), "seen_at_choice": seen,
                          "window": cycles, "left": cycles, "control": 0, "searching": 0,
                          "block_seen": False, "after": None, "found": None}
                open_[agent] = [w for w in open_[agent] if w["option"] != choice.option]
                open_[agent].append(record)
                in_task[agent].append(record)
                done.append(record)
        obs, rew, term, trunc, infos = env.step(actions)
        for agent in live:
            happened = (infos.get(agent) or {}).get("events", ())
            controllers[agent].feedback(float(rew.get(agent, 0.0)),
                                        failure="failure" in happened)
            if "delivered" in happened and agent in in_task and task[agent] == "H":
                _close_task(in_task[agent], cycle + 1, found=True)
            if (term.get(agent) or trunc.get(agent)) and agent in obs:
                controllers[agent].conclude(obs[agent])
        cycle += 1
        live = list(env.agents)
    for agent in learners:
        _close_task(in_task[agent], cycle, found=False)
    for agent in controllers:
        if agent in env.possible_agents:
            controllers[agent].end_trial({"cycles": float(cycle)})
    for record in done:
        del record["left"]
    return done


def _close_task(records: list[dict[str, Any]], cycle: int, *, found: bool) -> None:
    for record in records:
        record["after"] = cycle - record["cycle"]
        record["found"] = found
    records.clear()


def summarise_activations(records: Sequence[Mapping[str, Any]], task: str = "S"
                          ) -> list[dict[str, Any]]:
    """Per option, over the choices made in ``task``: how many, where, how much control the
    option had in its window, how often the block came into view and Searching-block took
    control, how long the task trial went on after it, and how often it ended found."""
    rows = []
    for option in WINDOW:
        these = [r for r in records if r["task"] == task and r["option"] == option]
        if not these:
            continue
        n = len(these)
        after = sorted(r["after"] for r in these if r["after"] is not None)
        rows.append({
            "option": option, "choices": n,
            "in a corner (%)": 100.0 * sum(r["corner"] for r in these) / n,
            "wall distance (m)": sum(r["wall"] for r in these) / n,
            "block in view when chosen (%)": 100.0 * sum(r["seen_at_choice"] for r in these) / n,
            "option in control (% of window)":
                100.0 * sum(r["control"] / r["window"] for r in these) / n,
            "block in view during window (%)": 100.0 * sum(r["block_seen"] for r in these) / n,
            "Searching-block in control (% of window)":
                100.0 * sum(r["searching"] / r["window"] for r in these) / n,
            "task went on, median s": after[len(after) // 2] / 10.0 if after else math.nan,
            "task trial succeeded (%)":
                100.0 * sum(bool(r["found"]) for r in these) / n,
        })
    return rows


def format_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """A Markdown table of :func:`summarise_activations` rows."""
    if not rows:
        return "(no choices)"
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join(f"{v:.1f}" if isinstance(v, float) else str(v)
                                       for v in row.values()) + " |")
    return "\n".join(lines)


def findings(rows: Sequence[Mapping[str, Any]], option: str = "follow_side") -> str:
    """One paragraph comparing ``option`` with Observe in :func:`summarise_activations` rows
    of the Searching task (empty if either is missing)."""
    by = {r["option"]: r for r in rows}
    if option not in by or OBSERVE not in by:
        return ""
    f, o = by[option], by[OBSERVE]
    return (f"Chosen at random ({f['choices']} times against {o['choices']} for Observe, "
            f"{f['in a corner (%)']:.0f} % of them in a corner), {option} had control "
            f"{f['option in control (% of window)']:.0f} % of its {WINDOW[option]:.0f} s; the "
            f"block came into view in {f['block in view during window (%)']:.0f} % of those "
            f"windows against {o['block in view during window (%)']:.0f} % of the 10 s after "
            f"Observe; Searching-block had control {f['Searching-block in control (% of window)']:.0f}"
            f" % of the window against {o['Searching-block in control (% of window)']:.0f} %; "
            f"the Searching trial went on a median {f['task went on, median s']:.0f} s after "
            f"the choice against {o['task went on, median s']:.0f} s after Observe.")


def section(config: str, records: Sequence[Mapping[str, Any]], command: str) -> str:
    """The Markdown the reproduction page shows after ``config``'s section."""
    searching = summarise_activations(records, "S")
    lines = [f"#### What each option does where it is chosen ({config})", "",
             "The learner left out: the forager with its alternative behaviors chosen uniformly "
             "at random at the same decision moments (`pioneer-random`), every choice followed "
             "for the option's preset time (Observe: 10 s). Produced by", "", "```", command,
             "```", ""]
    text = findings(searching)
    if text:
        lines += [text, ""]
    for task, name in (("S", "Searching"), ("H", "Homing")):
        lines += [f"{name} task:", "", format_table(summarise_activations(records, task)), ""]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    from ethogram_behavior_history.reproduce import (
        ALTERNATIVES_SUFFIX,
        CONFIGURATIONS,
        VARIANTS,
        _seeds,
    )

    parser = argparse.ArgumentParser(prog="python -m ethogram_behavior_history.alternatives",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("config", choices=list(CONFIGURATIONS), metavar="CONFIG")
    parser.add_argument("--seeds", default="0:2", help="seeds: 0:5 or 0,3,7 (default 0:2)")
    parser.add_argument("--trials", type=int, default=20, help="run trials per seed")
    parser.add_argument("--variant", default="random", choices=list(VARIANTS))
    parser.add_argument("--docs", type=Path, default=None,
                        help="also write the section to DOCS/CONFIG" + ALTERNATIVES_SUFFIX
                             + " (the reproduction page includes it; default: print only)")
    args = parser.parse_args(argv)
    records = measure(args.config, seeds=_seeds(args.seeds), trials=args.trials,
                      variant=args.variant)
    command = (f"python -m ethogram_behavior_history.alternatives {args.config} --seeds "
               f"{args.seeds} --trials {args.trials} --variant {args.variant}"
               + (" --docs docs/reproductions/behavior-history" if args.docs else ""))
    text = section(args.config, records, command)
    print(text)
    if args.docs is not None:
        args.docs.mkdir(parents=True, exist_ok=True)
        (args.docs / f"{args.config}{ALTERNATIVES_SUFFIX}").write_text(text + "\n",
                                                                        encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
