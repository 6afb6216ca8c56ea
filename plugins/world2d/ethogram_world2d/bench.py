"""Benchmarks of the hot paths: the batched sensor sweep and the world step.

Run ``python -m ethogram_world2d.bench``. Each benchmark prints one line: the measured figure,
the baseline measured in the same run on the same machine, their ratio and the target:

1. **sensor sweep** — 10 robots x 8 rays in ``pen-multi``: one compiled call over all rays
   (:func:`ethogram_world2d.raycast.batched_sweep`) against one pymunk
   ``segment_query_first`` per ray on the same world
   (:func:`~ethogram_world2d.raycast.reference_sweep`); the readings must agree within 1e-6 m.
   Target: at least 5x.
2. **world step** — 10 Pioneer-class robots (7 sonars of 3 rays, the colour camera, the
   bumper) in ``pen-multi``, random wheel commands, ``step`` + ``observe`` per step, against
   PettingZoo MPE ``simple_spread`` with N = 10 (package ``mpe2``) stepped with random
   actions. Target: at least 20x the baseline's steps per second.
3. **swarm scaling** — the table of :mod:`ethogram_world2d.scaling` (1 to 10,000 robots, R1
   and Pioneer bodies, swarm physics, one numba thread), its target lines (10,000 R1s at 2x
   real time; flat per robot), its same-run ratio lines (physics profiles, broad phase, two
   cores against one) and the curve as a PNG.

Both sides are warmed up first (numba kernels loaded, caches hot) and timed the same way:
the fastest of five runs sharing the budget. The world runs in its default configuration
(control period 0.1 s, 2 physics sub-steps); ``--substeps`` changes it. Returns 0 when every
target is met (and the readings agree), 1 otherwise.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ethogram_world2d.scaling import pioneer_class_body

__all__ = ["main", "sweep_benchmark", "step_benchmark", "mpe_baseline", "mpe_simple_spread",
           "bench_world"]

SWEEP_TARGET = 5.0
STEP_TARGET = 20.0
#: where the benchmark robots stand in the P2 pen: two rows of five, clear of the centre block
_GRID = [(0.45 + 0.69 * k, y, 0.7 * k) for y in (0.7, 2.65) for k in range(5)]


def bench_world(body_factory, n: int = 10, arena: str = "pen-multi", seed: int = 0,
                substeps: int = 2):
    """A reset world with ``n`` robots from ``body_factory()`` on a grid in ``arena``."""
    from ethogram_world2d import Arena, World

    world = World(Arena.named(arena), control_period=0.1, substeps=substeps)
    for i in range(n):
        x, y, th = _GRID[i % len(_GRID)]
        world.add_robot(f"robot_{i}", body_factory(), (x, y + 0.3 * (i // len(_GRID)), th))
    world.reset(seed)
    return world


def _ring_body():
    from ethogram_world2d import DriveBody, SonarSensor

    class RingBody(DriveBody):
        name = "bench_ring"

        def make_sensors(self):
            mounts = [(0.2 * math.cos(a), 0.2 * math.sin(a), a)
                      for a in np.linspace(-math.pi, math.pi, 8, endpoint=False)]
            return {"ring": SonarSensor(mounts=mounts, beam_rays=1, r_max=3.0, miss_prob=0.0)}

    return RingBody(radius=0.2, footprint=())


def _timed(fn, budget: float, chunks: int = 5) -> tuple[float, int]:
    """Seconds per call of ``fn``: the fastest of ``chunks`` runs sharing about ``budget``
    seconds (the minimum is the figure least disturbed by other processes, as ``timeit``
    recommends), and the number of calls made."""
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-7)
    per_chunk = max(1, int(budget / chunks / once))
    best = math.inf
    total = 1
    for _ in range(chunks):
        t0 = time.perf_counter()
        for _ in range(per_chunk):
            fn()
        best = min(best, (time.perf_counter() - t0) / per_chunk)
        total += per_chunk
    return best, total


def sweep_benchmark(budget: float = 1.0, robots: int = 10) -> dict[str, float]:
    """Batched vs per-ray pymunk sweep; returns seconds per sweep and the largest difference."""
    from ethogram_world2d.raycast import batched_sweep, reference_sweep

    world = bench_world(_ring_body, robots)
    rng = np.random.default_rng(1)
    for _ in range(5):  # move everyone a little so that rays hit robots, walls and the block
        world.step(rng.uniform(-0.2, 0.3, (robots, 2)))
    fast = batched_sweep(world)
    slow = reference_sweep(world)
    fast_s, _ = _timed(lambda: batched_sweep(world), budget)
    slow_s, _ = _timed(lambda: reference_sweep(world), budget)
    return {"fast": fast_s, "slow": slow_s, "rays": float(len(fast)),
            "difference": float(np.max(np.abs(fast - slow))) if len(fast) else 0.0}


def step_benchmark(budget: float = 1.0, robots: int = 10, substeps: int = 2
                   ) -> dict[str, float]:
    """Steps per second of ``step`` + ``observe`` with Pioneer-class bodies."""
    world = bench_world(pioneer_class_body, robots, substeps=substeps)
    rng = np.random.default_rng(2)

    def once():
        world.step(rng.uniform(-0.3, 0.6, (robots, 2)))
        world.observe()

    for _ in range(20):
        once()
    seconds, count = _timed(once, budget)
    return {"steps_per_s": 1.0 / seconds, "steps": float(count)}


def mpe_simple_spread(**kwargs: Any) -> Any:
    """MPE ``simple_spread_v3``'s parallel env, the baseline of the scene benchmarks.

    A clear exit (status 2) when ``mpe2`` is missing or too new: mpe2 1.2 renamed the
    environment ``simple_spread_v4`` and changed its episode end and observation filtering,
    and a benchmark ratio is only meaningful against the baseline its target was set on.
    """
    try:
        from mpe2 import simple_spread_v3
    except ImportError as exc:
        print(f"benchmark baseline: MPE simple_spread_v3 is not importable ({exc}); install "
              "it with: pip install 'mpe2<1.2'  (or the plugin's [bench] extra)",
              file=sys.stderr)
        raise SystemExit(2) from None
    return simple_spread_v3.parallel_env(**kwargs)


def mpe_baseline(budget: float = 1.0, agents: int = 10) -> dict[str, float]:
    """Steps per second of MPE ``simple_spread`` (N agents), random actions."""
    env = mpe_simple_spread(N=agents, max_cycles=10**9, continuous_actions=False)
    env.reset(seed=0)
    for agent in env.possible_agents:
        env.action_space(agent).seed(0)

    def once():
        env.step({a: env.action_space(a).sample() for a in env.agents})

    for _ in range(5):
        once()
    seconds, count = _timed(once, budget)
    env.close()
    return {"steps_per_s": 1.0 / seconds, "steps": float(count)}


def main(argv: Sequence[str] | None = None) -> int:
    """Run both benchmarks and print one line each; 0 when every target is met."""
    parser = argparse.ArgumentParser(allow_abbrev=False, prog="python -m ethogram_world2d.bench",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=float, default=2.0,
                        help="seconds of timing per measured side (default 2)")
    parser.add_argument("--robots", type=int, default=10, help="robots (default 10)")
    parser.add_argument("--substeps", type=int, default=2,
                        help="physics sub-steps per 0.1 s control period (default 2, the "
                             "world's default)")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: 0.2 s of timing per side (figures are rough), the "
                             "scaling curve to 1,000 robots")
    parser.add_argument("--scale-max", type=int, default=None,
                        help="largest robot count of the scaling curve (default 10000; 0 "
                             "skips it)")
    parser.add_argument("--png", type=Path, default=Path("runs/bench/world2d-scaling.png"),
                        help="where the scaling curve is drawn")
    args = parser.parse_args(argv)
    if args.quick:
        args.budget = min(args.budget, 0.2)
    if args.scale_max is None:
        args.scale_max = 1000 if args.quick else 10000
    ok = True

    sweep = sweep_benchmark(args.budget, args.robots)
    ratio = sweep["slow"] / sweep["fast"]
    same = sweep["difference"] <= 1e-6
    ok &= ratio >= SWEEP_TARGET and same
    print(f"sensor sweep ({args.robots} robots x 8 rays, pen-multi): batched "
          f"{sweep['fast'] * 1e6:.1f} us/sweep; baseline pymunk segment_query_first per ray "
          f"{sweep['slow'] * 1e6:.1f} us/sweep; ratio {ratio:.1f}x; target >= "
          f"{SWEEP_TARGET:g}x; max |difference| {sweep['difference']:.1e} m "
          f"({'same readings' if same else 'READINGS DIFFER'})")

    step = step_benchmark(args.budget, args.robots, args.substeps)
    base = mpe_baseline(args.budget, args.robots)
    ratio = step["steps_per_s"] / base["steps_per_s"]
    ok &= ratio >= STEP_TARGET
    print(f"world step ({args.robots} pioneers: 7 sonars x 3 rays, camera, bumper; "
          f"pen-multi; {args.substeps} sub-steps): {step['steps_per_s']:,.0f} steps/s; "
          f"baseline MPE simple_spread N={args.robots} {base['steps_per_s']:,.0f} steps/s; "
          f"ratio {ratio:.1f}x; target >= {STEP_TARGET:g}x")

    if args.scale_max:
        from ethogram_world2d import scaling

        counts = [n for n in scaling.COUNTS if n <= args.scale_max]
        ok &= scaling.run(counts, args.scale_max, min(args.budget, 1.0), args.png)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
