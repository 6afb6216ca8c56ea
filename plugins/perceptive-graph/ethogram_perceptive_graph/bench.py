"""Benchmarks: ``python -m ethogram_perceptive_graph.bench`` (also run by ``make bench``).

Two figures, each with a baseline measured in the same run:

* **decision** - one ``choose`` of an A2 learner on P1's inputs, against a plain dict lookup
  of a precomputed box -> choice table (the cheapest policy over the same boxes);
* **learning step** - one full A2 learning step on the navigation scene: signals, the kernel
  controller with its hierarchy arbiter and the learner, physics and the 8 IR sensors; the
  target is P1's criterion in at most two minutes for a whole A2 attempt (the issue's speed
  target): in the arena of P1 Fig. 7 the 10 committed attempts took 0.60 to 1.78 million
  learning steps (median 1.15 million, docs/reproductions/perceptive-graph/paper-criterion),
  so the longest needs >= 14,900 steps per CPU second. Timed twice: from an empty graph,
  and after a warm-up of learning (the two differ little once the scene's compiled kernels
  are built, which is done before timing). Skipped when the navigation scene is not installed.

``--attempt SEED`` checks the target itself: it runs that seed's A2 attempt of the
reproduction to P1's criterion and prints its wall-clock and CPU time against two minutes.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

__all__ = ["main", "bench_decision", "bench_learning_step", "bench_attempt"]

#: learning steps of the median and of the longest A2 attempt to P1's criterion (10 attempts,
#: docs/reproductions/perceptive-graph/paper-criterion)
A2_ATTEMPT_STEPS = 1_152_955
A2_LONGEST_ATTEMPT_STEPS = 1_783_389
#: learning steps per CPU second that bring every attempt under two minutes (issue 5)
ATTEMPT_SECONDS = 120
LEARNING_STEP_TARGET = A2_LONGEST_ATTEMPT_STEPS / ATTEMPT_SECONDS


def bench_decision(n: int = 200_000) -> tuple[float, float]:
    """Microseconds per ``choose`` and per baseline table lookup."""
    from ethogram_perceptive_graph.learner import PerceptiveGraphLearner

    rng = np.random.default_rng(0)
    learner = PerceptiveGraphLearner()
    learner.bind(("forward", "move_right", "turn_right"))
    # a slow random walk: the state changes every ~10 steps, as on the robot
    values = np.clip(np.cumsum(rng.normal(0, 25, (n, 3)), axis=0) % 2046 - 1023, 0, 1023)
    observations = [{"d_left": float(a), "d_forward": float(b), "d_right": float(c)}
                    for a, b, c in values]
    choose = learner.choose
    started = time.perf_counter()
    for obs in observations:
        choose(obs)
    decision = (time.perf_counter() - started) / n * 1e6
    area = learner._areas[0]
    table = {j: "forward" for j in range(area.n_boxes)}
    box = area.box
    started = time.perf_counter()
    for obs in observations:
        table[box(obs)]
    baseline = (time.perf_counter() - started) / n * 1e6
    return decision, baseline


def bench_learning_step(steps: int = 50_000, warmup: int = 0) -> tuple[float, float] | None:
    """A2 learning steps per wall-clock second and per CPU second (``None``: no scene).

    CPU time is reported too because on a shared machine the wall clock measures the
    neighbours as much as the code. ``warmup`` learning steps are run first, untimed, so that
    the rate is that of a graph that has learned, as over most of an attempt (the two rates
    differ little: by 3 to 18 % in the runs of the committed docs). The scene is reset once
    before anything is timed: its first reset builds the world's numba kernels (or loads them
    from numba's cache), which is set-up, not learning.
    """
    try:
        import ethogram_navigation  # noqa: F401
    except ImportError:
        return None
    from ethogram import get_plugin_manager

    from ethogram_perceptive_graph.reproduce import STAGES, build_controller, make_env, train

    stage = STAGES["a2"]
    controller = build_controller(get_plugin_manager(), stage.agent)
    controller.reset(np.random.default_rng(0))
    env = make_env(stage, 0)
    env.reset(seed=0)  # the scene's compiled kernels are built (or loaded) here, untimed
    rng = np.random.default_rng(1)
    done = 0
    while done < warmup:
        records = train(controller, env, stage, criterion=warmup - done, max_trials=1,
                        max_steps=0, rng=rng)
        done += max(records[-1]["steps"], 1)
    started = time.perf_counter()
    cpu = time.process_time()
    done = 0
    while done < steps:
        records = train(controller, env, stage, criterion=steps - done, max_trials=1,
                        max_steps=0, rng=rng)
        done += max(records[-1]["steps"], 1)
    env.close()
    return done / (time.perf_counter() - started), done / (time.process_time() - cpu)


def bench_attempt(seed: int) -> dict[str, float]:
    """One real A2 attempt of the reproduction to P1's criterion: trials, steps, wall and CPU s."""
    from ethogram_perceptive_graph.reproduce import PAPER_CRITERION, run_attempt

    stage = run_attempt(seed, ["a2"], criterion=PAPER_CRITERION, max_trials=400,
                        a0_max_trials=0, a0_max_steps=0)["stages"]["a2"]
    return {k: stage[k] for k in ("trials_to_success", "success", "steps", "wall_time",
                                  "cpu_time")}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_perceptive_graph.bench")
    parser.add_argument("--steps", type=int, default=50_000, help="learning steps to time")
    parser.add_argument("--warmup", type=int, default=100_000,
                        help="untimed learning steps before the second measurement")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run of 5,000 learning steps (figures are rough)")
    parser.add_argument("--attempt", type=int, metavar="SEED", default=None,
                        help="instead, run the A2 attempt of this seed to P1's criterion and "
                             "time it against the two minutes (seed 7: the longest committed "
                             "attempt, 1.78 million steps)")
    args = parser.parse_args(argv)
    if args.attempt is not None:
        a = bench_attempt(args.attempt)
        verdict = "ok" if a["wall_time"] <= ATTEMPT_SECONDS else "OVER"
        print(f"perceptive-graph A2 attempt, seed {args.attempt}: "
              f"{'success' if a['success'] else 'no success'} after {a['trials_to_success']} "
              f"trials, {a['steps']:,} learning steps, {a['wall_time']:.0f} s wall clock "
              f"(target <= {ATTEMPT_SECONDS} s: {verdict}), {a['cpu_time']:.0f} CPU s, "
              f"{a['steps'] / a['cpu_time']:,.0f} steps per CPU s")
        return 0
    if args.quick:
        args.steps = min(args.steps, 5_000)
        args.warmup = min(args.warmup, 10_000)
    decision, baseline = bench_decision()
    print(f"perceptive-graph decision (A2, 64 boxes): {decision:.2f} us, baseline table lookup "
          f"{baseline:.2f} us, ratio {decision / baseline:.1f}x")
    fresh = bench_learning_step(args.steps)
    if fresh is None:
        print("perceptive-graph learning step: skipped (ethogram-navigation not installed)")
        return 0
    warm = bench_learning_step(args.steps, warmup=args.warmup)
    print(f"perceptive-graph learning step (A2 on navigation, Khepera), {args.steps:,} steps: "
          f"from an empty graph {fresh[0]:,.0f} per s wall clock, {fresh[1]:,.0f} per CPU s; "
          f"after {args.warmup:,} steps of learning {warm[0]:,.0f} per s, {warm[1]:,.0f} per CPU "
          f"s (ratio {warm[1] / fresh[1]:.2f})")
    cpu = warm[1]
    verdict = "ok" if cpu >= LEARNING_STEP_TARGET else "BELOW TARGET"
    print(f"perceptive-graph A2 attempts at the learned rate: the median ({A2_ATTEMPT_STEPS:,} "
          f"steps) {A2_ATTEMPT_STEPS / cpu:.0f} CPU s, the longest "
          f"({A2_LONGEST_ATTEMPT_STEPS:,}) {A2_LONGEST_ATTEMPT_STEPS / cpu:.0f} CPU s; target >= "
          f"{LEARNING_STEP_TARGET:,.0f} per CPU s ({verdict}); an attempt's first steps run at "
          f"the empty-graph rate: --attempt 7 times the longest attempt for real")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
