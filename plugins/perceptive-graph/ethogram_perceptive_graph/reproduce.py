"""Reproduce Davesne & Barret's experiment (P1 §3.2-3.3): ``python -m
ethogram_perceptive_graph.reproduce --attempts 10``.

The two-stage protocol, per attempt (one seed each):

1. **stage 1** - in the goal arena with its goal switched off (P1 §3.2: "the free space of
   the environment (fig. 7)"), A2 and A2' (avoid obstacles, ``!BUMP``) from free space; then
   A1 and A1' (follow the wall on the left / right, ``!BUMP & FWL`` / ``!BUMP & FWR``) from a
   pose near an outer wall, each using the A2 / A2' just trained (loaded from its saved
   state, and still learning); a training period succeeds after ``criterion`` consecutive
   learning steps without a failure (P1: 500,000);
2. **stage 2** - A0 (``!BUMP & !BLK``) over "go to the goal", A1 and A1', from the start pose
   of the goal arena; it succeeds at the first trial that reaches the goal without a failure.

One learning step is one control cycle (one basic behavior for one physics step). A trial
ends at the first failure of the trained agent's constraint - whichever agent on the active
path the hierarchy blames for it - and the robot is placed again (free space, near a wall, or
the start pose); the learners keep their graphs. A lower agent's own failure that leaves the
trained agent's constraint intact (in stage 2: a wall follower losing its wall) is blamed on it
and the trial goes on. Written to ``--out``: ``results.json`` (every trial of every
attempt), ``results.md`` (the table), ``fig8_<agent>.png`` / ``fig9_<agent>.png``, and
``states/seed<N>-<stage>.json`` (every agent's learned state after each stage of the attempt,
which ``--resume`` starts from).

Rejected: driving it through the kernel's experiment runner. The runner never shows the
controller the observation that ends an episode, so the hierarchy could not blame a bump that
terminates it (see the plugin README), and it has no place for the per-step FWL / FWR / BLK
signals.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from ethogram_perceptive_graph.learner import PerceptiveGraphLearner
from ethogram_perceptive_graph.signals import (TRAPPED_STEPS, ConflictDetector, P1Signals,
                                               context_of)

__all__ = ["Stage", "STAGES", "build_controller", "train", "run_attempt", "stage_rng", "main",
           "PAPER_CRITERION", "PAPER"]

#: P1 §3.2: "A training period is considered successful when 500000 consecutive learning
#: steps are done without a failure"
PAPER_CRITERION = 500_000
#: P1 §3.3, the numbers to compare with
PAPER = {
    "a2": "10/10 successes after 32 to 56 trials; nodes near the 257 maximum",
    "a1": "20 to 25 trials",
    "a0": "about 300 trials to reach the goal without a failure",
}
#: learning steps between two points of a goal trial's recorded path
PATH_EVERY = 10
#: learning steps after which a stage-2 trial that has not reached the goal times out
A0_MAX_STEPS = 10_000
#: the maximal node count of a lower agent (P1 §3.3: 64 + 3 x 64 + 1)
MAX_LOWER_NODES = 257
ROBOT = "khepera-goal-seeker"
#: P1's simulator refuses a move into an obstacle (that is a bump); turning on the spot is
#: never refused - the scene's ``bump_when="moving"`` (see the README, "Deviations")
BUMP_WHEN = "moving"


@attrs.frozen
class Stage:
    """One training period: which agent is the root, where the robot starts."""

    agent: str
    arena: str
    start: str | None
    #: agents whose learned state comes from earlier stages
    uses: tuple[str, ...] = ()
    #: the period succeeds at the first trial that reaches the goal (stage 2)
    goal: bool = False


STAGES: dict[str, Stage] = {
    # P1 §3.2: stage 1 starts "in the free space of the environment (fig. 7)" - the goal
    # arena, its goal region then plain floor
    "a2": Stage("a2", "khepera-goal", "random"),
    "a2_prime": Stage("a2_prime", "khepera-goal", "random"),
    "a1": Stage("a1", "khepera-goal", "wall_left", ("a2",)),
    "a1_prime": Stage("a1_prime", "khepera-goal", "wall_right", ("a2_prime",)),
    "a0": Stage("a0", "khepera-goal", None, ("a1", "a1_prime", "a2", "a2_prime"), goal=True),
}


def _subtree(tasks: Mapping[str, Any], root: str) -> list[str]:
    seen, todo = [], [root]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.append(name)
        todo += [c for c in tasks[name]["choices"] if c in tasks]
    return seen


def build_controller(pm: Any, root: str, robot: str = ROBOT) -> Any:
    """A controller of the Fig. 6 robot spec cut to the sub-hierarchy under ``root``."""
    from ethogram.spec import RobotSpec, load_toml

    path = pm.registry("robot").get(robot)
    data = load_toml(path)
    tasks = data["arbiter"]["tasks"]
    if root not in tasks:
        raise ValueError(f"{root!r} is not a task of robot {robot!r} ({', '.join(tasks)})")
    keep = _subtree(tasks, root)
    data["arbiter"] = dict(data["arbiter"], root=root,
                           tasks={n: t for n, t in tasks.items() if n in keep})
    return RobotSpec.from_dict(data, file=path).build(pm)


def make_env(stage: Stage, seed: int) -> Any:
    """The navigation scene for a stage (wheel commands; no time limit, no truncation)."""
    from ethogram_navigation import NavigationEnv

    return NavigationEnv(arena=stage.arena, start=stage.start, max_steps=None,
                         goal="goal" if stage.goal else None, bump_when=BUMP_WHEN)


def train(controller: Any, env: Any, stage: Stage, *, criterion: int, max_trials: int,
          max_steps: int, rng: np.random.Generator, progress: bool = False,
          blk_window: int = TRAPPED_STEPS) -> list[dict[str, Any]]:
    """Trials until success (or ``max_trials``); one record per trial.

    In a goal stage BLK is sent once the robot has gone ``blk_window`` learning steps without
    progress toward the goal (:class:`ConflictDetector`'s ``window``).

    Each record: ``trial``, ``steps`` (consecutive learning steps without failure),
    ``outcome`` (``failure``, ``success``, ``goal`` or ``timeout``), ``blamed`` (the agent
    the hierarchy blamed), ``broke`` (for a failure: the literals of the trained agent's
    constraint that failed, e.g. ``["!bump"]`` or ``["!blk"]``), ``nodes`` (the trained
    agent's node count at the end of the trial);
    a trial that reaches the goal also has ``path``, the robot's ``[x, y]`` every
    :data:`PATH_EVERY` learning steps from the start (as drawn in P1 Fig. 7).
    """
    from ethogram.hierarchy import Literal

    hierarchy = controller.arbiter
    root = tuple(Literal.parse(x) for x in hierarchy.tasks[hierarchy.root].get("constraint", ()))
    learners = controller.learners()
    agent = learners[stage.agent]
    signals = P1Signals()
    if stage.goal:
        signals.blk = ConflictDetector(agent, goal_context="go_to_goal", left_context="a1",
                                       right_context="a1_prime", window=blk_window)
    records = []
    act = controller.act
    step = env.step
    for trial in range(max_trials):
        obs, _info = env.reset(seed=int(rng.integers(2**31)))
        controller.begin_trial(trial)
        signals.reset()
        context = None
        steps = 0
        outcome = "timeout"
        limit = max_steps if stage.goal else criterion
        path: list[list[float]] | None = [] if stage.goal else None
        while True:
            if path is not None and steps % PATH_EVERY == 0:
                pose = env.pose
                path.append([round(pose.x, 4), round(pose.y, 4)])
            signals(obs, context)
            command = act(obs)
            if hierarchy.blamed is not None and not all(lit.holds(obs) for lit in root):
                outcome = "failure"  # the trained agent's own constraint broke
                broke = [str(lit) for lit in root if not lit.holds(obs)]
                break
            if steps >= limit:
                outcome = "timeout" if stage.goal else "success"
                break
            obs, _r, terminated, truncated, info = step(command)
            steps += 1
            context = context_of(controller.trace.decision)
            if terminated and "goal" in info.get("events", ()):
                outcome = "goal"
                break
        blamed = hierarchy.blamed if outcome == "failure" else None
        records.append({"trial": trial + 1, "steps": steps, "outcome": outcome,
                        "blamed": blamed, "nodes": len(agent.graph)})
        if outcome == "failure":
            records[-1]["broke"] = broke
        if outcome == "goal" and path is not None:
            pose = env.pose
            records[-1]["path"] = path + [[round(pose.x, 4), round(pose.y, 4)]]
        if progress:
            print(f"  {stage.agent} trial {trial + 1}: {steps} steps, {outcome}"
                  f"{' (' + blamed + ')' if blamed else ''}, "
                  f"{len(agent.graph)} nodes", file=sys.stderr, flush=True)
        if outcome in ("success", "goal"):
            break
    return records


def stage_rng(seed: int, stage: str) -> np.random.Generator:
    """The random numbers of one stage of an attempt: its own stream, seeded by the attempt's
    seed and the stage, so that a stage draws the same whether the stages before it ran in the
    same process or were resumed from their saved states."""
    return np.random.default_rng([seed, list(STAGES).index(stage)])


def run_attempt(seed: int, stages: Sequence[str], *, criterion: int, max_trials: int,
                a0_max_trials: int, a0_max_steps: int, progress: bool = False,
                blk_window: int = TRAPPED_STEPS,
                learned: dict[str, Any] | None = None,
                saved: Callable[[str, dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """One attempt of the protocol: every stage in order, each from the previous' learners.

    ``learned`` (a dict, filled in place) receives every agent's final ``state_dict``; agents
    already in it start from that state. ``saved(stage, learned)``, if given, is called after
    each stage (the reproduction writes the states there, so that ``--resume`` can start again
    from any stage).
    """
    from ethogram import get_plugin_manager

    pm = get_plugin_manager()
    learned = {} if learned is None else learned
    out: dict[str, Any] = {"seed": seed, "stages": {}}
    for name in stages:
        stage = STAGES[name]
        rng = stage_rng(seed, name)
        controller = build_controller(pm, stage.agent)
        controller.reset(rng.spawn(1)[0])
        state = {a: learned[a] for a in stage.uses if a in learned}
        if state:
            controller.load_state_dict(state)
        env = make_env(stage, seed)
        started = time.perf_counter()
        cpu = time.process_time()
        records = train(controller, env, stage, criterion=criterion,
                        max_trials=a0_max_trials if stage.goal else max_trials,
                        max_steps=a0_max_steps, rng=rng, progress=progress,
                        blk_window=blk_window)
        wall = time.perf_counter() - started
        cpu = time.process_time() - cpu
        env.close()
        for agent_name, learner in controller.learners().items():
            learned[agent_name] = learner.state_dict()
        if saved is not None:
            saved(name, learned)
        agents = {n: lr.summary() for n, lr in controller.learners().items()
                  if isinstance(lr, PerceptiveGraphLearner)}
        total = sum(r["steps"] for r in records)
        out["stages"][name] = {
            "trials": records,
            "success": records[-1]["outcome"] in ("success", "goal"),
            "trials_to_success": len(records),
            "steps": total,
            "wall_time": wall,
            "steps_per_second": total / wall if wall > 0 else 0.0,
            # CPU time: on a shared machine, wall time says more about the neighbours
            "cpu_time": cpu,
            "steps_per_cpu_second": total / cpu if cpu > 0 else 0.0,
            "agents": agents,
            "blamed": _count(r["blamed"] for r in records),
        }
        if stage.goal:
            out["stages"][name].update(blk_window=blk_window, max_steps=a0_max_steps)
    return out


def _count(values) -> dict[str, int]:
    out: dict[str, int] = {}
    for v in values:
        if v is not None:
            out[v] = out.get(v, 0) + 1
    return out


def _table(results: Sequence[Mapping[str, Any]], stages: Sequence[str], criterion: int) -> str:
    lines = ["| agent | successes | trials to success (min-median-max) | final nodes "
             "(min-max) | losing choices (median) | blamed on (total) | constraint broken "
             "(total) | steps per CPU s | paper |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name in stages:
        runs = [r["stages"][name] for r in results if name in r["stages"]]
        if not runs:
            continue
        wins = [r for r in runs if r["success"]]
        trials = sorted(r["trials_to_success"] for r in wins)
        nodes = [r["agents"][name]["nodes"] for r in runs]
        losing = [r["agents"][name]["losing_choice_nodes"] for r in runs]
        blamed: dict[str, int] = {}
        for r in runs:
            for k, v in r["blamed"].items():
                blamed[k] = blamed.get(k, 0) + v
        broke = _count(lit for r in runs for t in r["trials"] for lit in t.get("broke", ()))
        rate = statistics.median(r.get("steps_per_cpu_second", r["steps_per_second"])
                                 for r in runs)
        span = (f"{trials[0]}-{statistics.median(trials):g}-{trials[-1]}" if trials else "-")
        paper = PAPER.get(name.removesuffix("_prime"), "")
        lines.append(f"| {name} | {len(wins)}/{len(runs)} | {span} | {min(nodes)}-{max(nodes)} "
                     f"| {statistics.median(losing):g} | "
                     f"{', '.join(f'{k} {v}' for k, v in sorted(blamed.items()))} | "
                     f"{', '.join(f'{k} {v}' for k, v in sorted(broke.items())) or '-'} | "
                     f"{rate:,.0f} | {paper} |")
    return "\n".join(lines) + "\n"


def write_report(results: Sequence[Mapping[str, Any]], stages: Sequence[str], out: Path,
                 criterion: int, command: str) -> list[Path]:
    """results.json, results.md and the Fig. 8 / Fig. 9 style plots."""
    from ethogram_perceptive_graph.figures import (plot_goal_paths, plot_learning_curves,
                                                   plot_steps_vs_nodes)

    out.mkdir(parents=True, exist_ok=True)
    written = [out / "results.json"]
    written[0].write_text(json.dumps({"criterion": criterion, "command": command,
                                      "attempts": list(results)}, indent=1) + "\n")
    figures = []
    for name in stages:
        attempts = [r["stages"][name]["trials"] for r in results if name in r["stages"]]
        if not attempts:
            continue
        stage = STAGES[name]
        # the goal stage's dashed line is its time-out (records from before it was kept: the
        # default)
        limit = criterion if not stage.goal else max(
            r["stages"][name].get("max_steps", A0_MAX_STEPS) for r in results
            if name in r["stages"])
        figures.append(plot_learning_curves(attempts, out / f"fig8_{name}.png", agent=name,
                                            criterion=limit,
                                            line="time-out" if stage.goal else "success"))
        figures.append(plot_steps_vs_nodes(attempts, out / f"fig9_{name}.png", agent=name,
                                           max_nodes=None if stage.goal else MAX_LOWER_NODES))
        paths = {r["seed"]: t["path"] for r in results if name in r["stages"]
                 for t in r["stages"][name]["trials"] if "path" in t}
        if paths:
            figures.append(plot_goal_paths(paths, stage.arena, out / f"fig7_{name}.png"))
    # runs from before the window was an option used the default
    windows = sorted({stage.get("blk_window", TRAPPED_STEPS) for r in results
                      for name, stage in r["stages"].items() if STAGES[name].goal})
    blk = (f" (BLK after {' / '.join(f'{w:,}' for w in windows)} learning "
           f"step{'s' if windows != [1] else ''} without progress toward the goal)"
           if windows else "")
    md = out / "results.md"
    md.write_text(
        "# P1 reproduction: results\n\n"
        f"Command: `{command}`\n\n"
        f"{len(results)} attempts (seeds {', '.join(str(r['seed']) for r in results)}); "
        f"stage-1 criterion: {criterion:,} consecutive learning steps without failure; "
        f"stage 2: the first trial that reaches the goal without failure{blk}.\n\n"
        + _table(results, stages, criterion) + "\n"
        + "".join(f"![{p.stem}]({p.name})\n\n" for p in figures))
    return [*written, md, *figures]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_perceptive_graph.reproduce",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--attempts", type=int, default=10, help="learning attempts (seeds)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first attempt")
    parser.add_argument("--criterion", type=int, default=PAPER_CRITERION,
                        help="stage-1 success: consecutive learning steps without failure")
    parser.add_argument("--max-trials", type=int, default=400,
                        help="stage-1 trials before an attempt is declared failed")
    parser.add_argument("--a0-max-trials", type=int, default=1500)
    parser.add_argument("--a0-max-steps", type=int, default=A0_MAX_STEPS,
                        help="a stage-2 trial that has not reached the goal by then times out")
    parser.add_argument("--blk-window", type=int, default=TRAPPED_STEPS, metavar="STEPS",
                        help="stage 2: BLK is sent once the robot has gone this many learning "
                             f"steps without progress toward the goal (default {TRAPPED_STEPS}; "
                             "P1's experimenter sent it by hand)")
    parser.add_argument("--stages", default=",".join(STAGES),
                        help=f"comma-separated, in order (default: {','.join(STAGES)})")
    parser.add_argument("--jobs", type=int, default=1, help="attempts run in parallel")
    parser.add_argument("--out", type=Path, default=Path("docs/reproductions/perceptive-graph"))
    parser.add_argument("--progress", action="store_true", help="one line per trial on stderr")
    parser.add_argument("--resume", action="store_true",
                        help="continue the protocol in --out: the attempts named by --seed / "
                             "--attempts start from the learned states saved in --out/states "
                             "and get the new --stages added to their records; the other "
                             "attempts of its results.json are kept as they are")
    parser.add_argument("--add", action="store_true",
                        help="add these attempts to the ones in --out's results.json (other "
                             "seeds, the same criterion and stages) and report them all")
    args = parser.parse_args(argv)
    if args.blk_window < 1:
        parser.error(f"--blk-window: {args.blk_window} is not a number of steps; give 1 or "
                     f"more (default {TRAPPED_STEPS})")
    if args.add and args.resume:
        parser.error("--add and --resume: one at a time (--add runs new attempts, --resume "
                     "new stages of the attempts there)")
    stages = [s.strip() for s in args.stages.split(",") if s.strip()]
    unknown = [s for s in stages if s not in STAGES]
    if unknown:
        parser.error(f"--stages: unknown stage {unknown[0]!r}; stages: {', '.join(STAGES)}")
    seeds = list(range(args.seed, args.seed + args.attempts))
    states = args.out / "states"
    kwargs = {"criterion": args.criterion, "max_trials": args.max_trials,
              "a0_max_trials": args.a0_max_trials, "a0_max_steps": args.a0_max_steps,
              "progress": args.progress, "blk_window": args.blk_window, "states": states}
    command = "python -m ethogram_perceptive_graph.reproduce " + " ".join(
        sys.argv[1:] if argv is None else argv)
    earlier: dict[int, dict[str, Any]] = {}
    others: list[dict[str, Any]] = []
    if args.resume:
        try:
            saved = json.loads((args.out / "results.json").read_text())
        except FileNotFoundError:
            parser.error(f"--resume: no results.json in {args.out}; run the earlier stages "
                         f"with --out {args.out} first")
        earlier = {a["seed"]: a for a in saved["attempts"]}
        missing = [s for s in seeds if s not in earlier]
        if missing:
            parser.error(f"--resume: seed {missing[0]} is not in {args.out / 'results.json'} "
                         f"(seeds there: {', '.join(map(str, earlier))})")
        command = saved["command"] + "; then " + command
        # the attempts not named are reported as they were
        others = [a for a in saved["attempts"] if a["seed"] not in seeds]
        args.criterion = saved["criterion"]
        kwargs["criterion"] = args.criterion
    if args.add:
        try:
            saved = json.loads((args.out / "results.json").read_text())
        except FileNotFoundError:
            parser.error(f"--add: no results.json in {args.out} to add attempts to")
        others = [a for a in saved["attempts"] if a["seed"] not in seeds]
        if saved["criterion"] != args.criterion:
            parser.error(f"--add: the attempts in {args.out} ran with --criterion "
                         f"{saved['criterion']}; give the same")
        theirs = list(others[0]["stages"]) if others else stages
        if theirs != stages:
            parser.error(f"--add: the attempts in {args.out} ran --stages {','.join(theirs)}; "
                         f"give the same")
        command = saved["command"] + "; then " + command
    jobs = [(s, stages, dict(kwargs, earlier=earlier.get(s))) for s in seeds]
    if args.resume:  # the report's stages: the earlier ones kept, then the new ones
        kept = []
        for name in earlier[seeds[0]]["stages"]:
            if name in stages:
                break
            kept.append(name)
        stages = kept + stages
    results: list[dict[str, Any]] = []
    if args.jobs > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(args.jobs) as pool:
            for result in pool.map(_attempt, jobs):
                results.append(result)  # the report is rewritten after every attempt
                written = write_report(_by_seed(others, results), stages, args.out,
                                       args.criterion, command.strip())
    else:
        for job in jobs:
            results.append(_attempt(job))
            written = write_report(_by_seed(others, results), stages, args.out,
                                   args.criterion, command.strip())
    for path in written:
        print(path)
    return 0


def _by_seed(*groups: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Attempts of several runs in one list, in the order of their seeds."""
    return sorted((a for group in groups for a in group), key=lambda a: a["seed"])


def _attempt(job: tuple[int, Sequence[str], Mapping[str, Any]]) -> dict[str, Any]:
    seed, stages, kwargs = job
    kwargs = dict(kwargs)
    states: Path = kwargs.pop("states")
    earlier = kwargs.pop("earlier")
    learned: dict[str, Any] = {}
    if earlier is not None:
        # keep the earlier stages up to the first one run again; start from their states
        kept = {}
        for name, record in earlier["stages"].items():
            if name in stages:
                break
            kept[name] = record
        stages = [s for s in stages if s not in kept]
        if kept:
            path = states / f"seed{seed}-{list(kept)[-1]}.json"
            learned = json.loads(path.read_text())
        earlier = dict(earlier, stages=kept)
    def save(stage: str, state: Mapping[str, Any]) -> None:
        # every agent's learned state after each stage of the attempt (for --resume)
        states.mkdir(parents=True, exist_ok=True)
        (states / f"seed{seed}-{stage}.json").write_text(
            json.dumps(state, separators=(",", ":")) + "\n")

    started = time.perf_counter()
    result = run_attempt(seed, stages, learned=learned, saved=save, **kwargs)
    if earlier is not None:
        result = dict(earlier, stages={**earlier["stages"], **result["stages"]})
    done = ", ".join(
        f"{n} {s['trials_to_success']} trials{'' if s['success'] else ' (no success)'}"
        for n, s in result["stages"].items() if n in stages)
    print(f"attempt seed {seed}: {done} ({time.perf_counter() - started:.0f} s)",
          file=sys.stderr, flush=True)
    return result


if __name__ == "__main__":
    raise SystemExit(main())
