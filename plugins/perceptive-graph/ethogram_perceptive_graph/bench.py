"""Benchmarks: ``python -m ethogram_perceptive_graph.bench`` (also run by ``make bench``).

Two figures, each with a baseline measured in the same run:

* **decision** - one ``choose`` of an A2 learner on P1's inputs, against a plain dict lookup
  of a precomputed box -> choice table (the cheapest policy over the same boxes);
* **learning step** - one full A2 learning step on the navigation scene: signals, the kernel
  controller with its hierarchy arbiter and the learner, physics and the 8 IR sensors; the
  target is P1's criterion in at most two minutes for a whole A2 attempt (the issue's speed
  target): in the arena of P1 Fig. 7 the 10 committed attempts took 0.60 to 1.78 million
  learning steps (median 1.15 million, docs/reproductions/perceptive-graph/paper-criterion),
  so the longest needs >= 14,900 steps per CPU second. Skipped when the navigation scene is
  not installed.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

__all__ = ["main", "bench_decision", "bench_learning_step"]

#: learning steps of the median and of the longest A2 attempt to P1's criterion (10 attempts,
#: docs/reproductions/perceptive-graph/paper-criterion)
A2_ATTEMPT_STEPS = 1_152_955
A2_LONGEST_ATTEMPT_STEPS = 1_783_389
#: learning steps per CPU second that bring every attempt under two minutes (issue 5)
LEARNING_STEP_TARGET = A2_LONGEST_ATTEMPT_STEPS / 120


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


def bench_learning_step(steps: int = 50_000) -> tuple[float, float] | None:
    """A2 learning steps per wall-clock second and per CPU second (``None``: no scene).

    CPU time is reported too because on a shared machine the wall clock measures the
    neighbours as much as the code.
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
    rng = np.random.default_rng(1)
    started = time.perf_counter()
    cpu = time.process_time()
    done = 0
    while done < steps:
        records = train(controller, env, stage, criterion=steps - done, max_trials=1,
                        max_steps=0, rng=rng)
        done += max(records[-1]["steps"], 1)
    env.close()
    return done / (time.perf_counter() - started), done / (time.process_time() - cpu)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ethogram_perceptive_graph.bench")
    parser.add_argument("--steps", type=int, default=50_000, help="learning steps to time")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run of 5,000 learning steps (figures are rough)")
    args = parser.parse_args(argv)
    if args.quick:
        args.steps = min(args.steps, 5_000)
    decision, baseline = bench_decision()
    print(f"perceptive-graph decision (A2, 64 boxes): {decision:.2f} us, baseline table lookup "
          f"{baseline:.2f} us, ratio {decision / baseline:.1f}x")
    rates = bench_learning_step(args.steps)
    if rates is None:
        print("perceptive-graph learning step: skipped (ethogram-navigation not installed)")
    else:
        wall, cpu = rates
        verdict = "ok" if cpu >= LEARNING_STEP_TARGET else "BELOW TARGET"
        print(f"perceptive-graph learning step (A2 on navigation, Khepera): {wall:,.0f} steps/s "
              f"wall clock, {cpu:,.0f} per CPU second, target >= {LEARNING_STEP_TARGET:,.0f} per "
              f"CPU second ({verdict}); A2 attempts: the median ({A2_ATTEMPT_STEPS:,} steps) "
              f"{A2_ATTEMPT_STEPS / cpu:.0f} CPU s, the longest ({A2_LONGEST_ATTEMPT_STEPS:,}) "
              f"{A2_LONGEST_ATTEMPT_STEPS / cpu:.0f} CPU s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
