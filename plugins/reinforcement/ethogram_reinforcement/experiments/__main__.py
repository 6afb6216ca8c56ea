"""``python -m ethogram_reinforcement.experiments {aliasing,multigoal,social,planning,all}``."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

DEFAULT_OUT = Path("docs/reproductions/reinforcement")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_reinforcement.experiments",
                                     description="Reproduce the claims of P3 (Rochester).")
    parser.add_argument("experiment", choices=("aliasing", "multigoal", "social", "planning",
                                               "all"))
    parser.add_argument("--seeds", type=int, default=None, help="number of seeds")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output directory")
    parser.add_argument("--trials", type=int, default=1500, help="aliasing: training trials")
    parser.add_argument("--steps", type=int, default=120_000,
                        help="multigoal: steps of the two-goal runs (four goals: a quarter)")
    parser.add_argument("--pulls", type=int, default=5000, help="planning: choices per run")
    args = parser.parse_args(argv)
    todo = ("aliasing", "multigoal", "social", "planning") if args.experiment == "all" \
        else (args.experiment,)
    for name in todo:
        start = time.perf_counter()
        if name == "aliasing":
            from ethogram_reinforcement.experiments import aliasing

            aliasing.run(seeds=args.seeds or 5, trials=args.trials, out=args.out)
        elif name == "multigoal":
            from ethogram_reinforcement.experiments import multigoal

            multigoal.run(seeds=args.seeds or 5, steps=args.steps, out=args.out)
        elif name == "social":
            from ethogram_reinforcement.experiments import social

            social.run(seeds=args.seeds or 20, out=args.out)
        else:
            from ethogram_reinforcement.experiments import planning

            planning.run(seeds=args.seeds or 20, pulls=args.pulls, out=args.out)
        print(f"{name}: {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
