"""Benchmarks of the behavior-history learner: ``python -m ethogram_behavior_history.bench``.

Three measurements:

* **learner** — the learner alone on a synthetic symbol stream like a forager's (runs of
  Searching, Avoidance and alternative behaviors): microseconds per observed cycle, per
  recommendation, per end of trial, on a tree kept at d = 25 paths of hundreds of nodes.
* **resume bytes** — what making the run resumable writes per trial (the learner's state,
  rewritten into ``resume.json`` after every trial, plus its records appended to
  ``learners.jsonl``) at trial 10 and at trial 1,000 of the synthetic stream; the target is
  within 2x (the state is bounded by the deletion threshold, the history is appended).
* **pen-multi** — P2's configuration (e): one learning Pioneer and three R1s in the
  ``pen-multi`` arena, 80 trials, through the experiment runner (needs the ``foraging``
  scene). The issue's target: at most 2 minutes of wall time on one core.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from collections.abc import Sequence

import numpy as np

from ethogram.types import OBSERVE, BehaviorKind, TraceEntry

__all__ = ["bench_learner", "bench_resume_bytes", "bench_pen_multi", "main"]

#: configuration (e) of the speed target (issue: 80 trials, one learning Pioneer, 3 R1s)
PEN_MULTI_TRIALS = 80
PEN_MULTI_BUDGET = 120.0  # seconds


def _stream(rng: np.random.Generator, cycles: int) -> list[str]:
    out: list[str] = []
    while len(out) < cycles:
        out += ["S"] * int(rng.integers(5, 40)) + ["A"] * int(rng.integers(1, 8))
        if rng.random() < 0.3:
            out += [str(rng.choice(list("FRT")))] * int(rng.integers(5, 30))
    return out[:cycles]


def _paper_learner(seed: int):
    """The paper's forager learner, the stream's generator and a trace entry per symbol."""
    from ethogram_behavior_history import BehaviorHistory
    from ethogram_behavior_history._learner import PAPER_SYMBOLS
    from ethogram_behavior_history.streams import BEHAVIOR_NAMES

    learner = BehaviorHistory()
    learner.bind((OBSERVE, "follow_side", "rest", "turn_randomly"))
    learner.reset(np.random.default_rng(seed))
    entries = {s: TraceEntry(symbol=s, kind=BehaviorKind(PAPER_SYMBOLS[s]),
                             behavior=BEHAVIOR_NAMES[s]) for s in "SAFRT"}
    return learner, np.random.default_rng(seed + 1), entries


def bench_learner(trials: int = 200, cycles: int = 600, seed: int = 0) -> dict[str, float]:
    """Time the learner on ``trials`` synthetic trials of ``cycles`` cycles."""
    learner, rng, entries = _paper_learner(seed)
    streams = [_stream(rng, cycles) for _ in range(trials)]
    t_observe = t_choose = t_end = 0.0
    n_observe = n_choose = 0
    clock = time.perf_counter
    for k, stream in enumerate(streams):
        learner.begin_trial(k)
        previous = None
        for symbol in stream:
            if symbol == "A" and previous != "A":
                t0 = clock()
                learner.choose({})
                t_choose += clock() - t0
                n_choose += 1
            entry = entries[symbol]
            t0 = clock()
            learner.observe(entry)
            t_observe += clock() - t0
            n_observe += 1
            previous = symbol
        t0 = clock()
        learner.end_trial({})
        t_end += clock() - t0
    tree = learner.trees["S"]
    return {"observe_us": 1e6 * t_observe / n_observe, "choose_us": 1e6 * t_choose / n_choose,
            "end_trial_ms": 1e3 * t_end / trials, "nodes": float(tree.node_count()),
            "paths": float(tree.paths), "cycles": float(n_observe)}


#: bytes written per trial at trial 1,000 may be at most this many times those at trial 10
RESUME_BYTES_TARGET = 2.0


def bench_resume_bytes(trials: int = 1000, cycles: int = 600, seed: int = 0,
                       at: Sequence[int] = (10, 1000)) -> dict[int, dict[str, int]]:
    """Bytes the runner writes per trial to keep a run resumable, at the trials in ``at``.

    Per trial: the JSON of the learner's ``state_dict`` (``resume.json`` is rewritten with it)
    plus its ``records`` as the runner appends them to ``learners.jsonl``, one line each
    (:func:`ethogram.runner.rundir.dumps`, :func:`~ethogram.runner.rundir.learner_line`; agent
    and learner named as in configuration (e)). Returns, per trial in ``at``, ``total`` and its
    parts: ``state`` (of which ``trees``) and ``records``.
    """
    from ethogram.runner.rundir import dumps, learner_line
    learner, rng, entries = _paper_learner(seed)
    found = {}
    for k in range(1, trials + 1):
        learner.begin_trial(k - 1)
        previous = None
        for symbol in _stream(rng, cycles):
            if symbol == "A" and previous != "A":
                learner.choose({})
            learner.observe(entries[symbol])
            previous = symbol
        learner.end_trial({})
        records = learner.records()
        if k in at:
            state = learner.state_dict()
            lines = sum(len(learner_line(seed, k - 1, "pioneer_0", "history", r)) + 1
                        for r in records)
            found[k] = {"state": len(dumps(state)), "trees": len(dumps(state["trees"])),
                        "records": lines}
            found[k]["total"] = found[k]["state"] + lines
    return found


def bench_pen_multi(trials: int = PEN_MULTI_TRIALS, seed: int = 0) -> dict[str, float] | None:
    """Configuration (e) through the runner; ``None`` if the foraging scene is not installed."""
    import tempfile

    from ethogram.plugins import get_plugin_manager
    from ethogram_behavior_history.reproduce import SCENE, run_configuration

    pm = get_plugin_manager()
    if SCENE not in pm.registry("scene"):
        return None

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = run_configuration("e", Path(tmp) / "run", seeds=[seed], trials=trials,
                                   quiet=True, pm=pm)
        wall = time.perf_counter() - t0
    return {"wall_s": wall, "trials": float(trials), "sim_s": result.sim_time,
            "cycles_per_s": result.sim_time / 0.1 / wall if wall > 0 else 0.0}


def main(argv: Sequence[str] | None = None) -> int:
    """Print the benchmarks; exit status 1 if configuration (e) misses its 2-minute budget."""
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_behavior_history.bench",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=["learner", "resume-bytes", "pen-multi"],
                        default=None)
    parser.add_argument("--trials", type=int, default=None,
                        help="trials of configuration (e) (default 80; 8 with --quick)")
    parser.add_argument("--quick", action="store_true", help="smaller sizes (smoke run)")
    args = parser.parse_args(argv)
    if args.trials is None:
        args.trials = 8 if args.quick else PEN_MULTI_TRIALS
    status = 0
    if args.only in (None, "learner"):
        r = bench_learner(trials=20 if args.quick else 200)
        print(f"behavior-history learner: {r['observe_us']:.2f} us per observed cycle, "
              f"{r['choose_us']:.1f} us per recommendation, {r['end_trial_ms']:.2f} ms per end "
              f"of trial (tree of {r['nodes']:.0f} nodes, {r['paths']:.0f} paths, "
              f"{r['cycles']:.0f} cycles)")
    if args.only in (None, "resume-bytes"):
        last = 100 if args.quick else 1000
        mid = last // 10
        sizes = bench_resume_bytes(trials=last, at=(10, mid, last))
        ratio = sizes[last]["total"] / sizes[10]["total"]
        verdict = "ok" if ratio <= RESUME_BYTES_TARGET else "OVER TARGET"

        def parts(k: int) -> str:
            p = sizes[k]
            return (f"{p['total']} B at trial {k} (state {p['state']} B, of which trees "
                    f"{p['trees']} B; learners.jsonl {p['records']} B)")

        print(f"behavior-history resume bytes written per trial: {parts(10)}, {parts(last)}: "
              f"{ratio:.2f}x ({verdict}, target {RESUME_BYTES_TARGET:.0f}x); {parts(mid)}, "
              f"{sizes[last]['total'] / sizes[mid]['total']:.2f}x from there (the tree fills "
              f"to its d paths first)")
        if ratio > RESUME_BYTES_TARGET and not args.quick:
            status = 1
    if args.only in (None, "pen-multi"):
        r = bench_pen_multi(args.trials)
        if r is None:
            print("behavior-history pen-multi: skipped (the foraging scene is not installed)")
        else:
            verdict = "ok" if r["wall_s"] <= PEN_MULTI_BUDGET else "OVER BUDGET"
            print(f"behavior-history pen-multi (e): {args.trials} trials, 1 learning Pioneer + "
                  f"3 R1s: {r['wall_s']:.1f} s wall ({verdict}, budget "
                  f"{PEN_MULTI_BUDGET:.0f} s), {r['sim_s']:.0f} s simulated, "
                  f"{r['cycles_per_s']:.0f} control cycles/s")
            if r["wall_s"] > PEN_MULTI_BUDGET and args.trials == PEN_MULTI_TRIALS:
                status = 1
    return status


if __name__ == "__main__":
    raise SystemExit(main())
