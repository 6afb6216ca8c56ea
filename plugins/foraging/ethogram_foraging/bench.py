"""Benchmarks of ``foraging_v0`` against MPE ``simple_spread`` (N = 3), measured in the same run.

Run ``python -m ethogram_foraging.bench`` (``--quick`` for a smoke run). Three lines:

* **env stepping**: the default scene (pen-multi, 2 Pioneers and 3 R1s), random wheel commands
  sampled from the action spaces, against MPE ``simple_spread`` with N = 3 and random actions —
  target >= 5x MPE's steps per second;
* **closed loop**: every robot driven by its behavior controller (``pioneer-forager``,
  ``r1-wanderer``), the control cycles included — target >= 3x;
* **simulated time / wall time** of the closed loop (P2's 80-trial multi-robot runs lasted
  1.5-2 hours of real time);
* **swarm closed loop**: the same loop at swarm scale on the swarm path — 1,000 robots in
  ``swarm-32`` (one ``pioneer-forager`` per ten robots, the rest ``r1-wanderer``), all
  controllers in one :class:`ethogram.batch.ControllerBatch`, observations and commands as
  arrays, one numba thread, timed after 20 cycles (the steady state) — times real time by
  this process's CPU time and by the wall clock, the CPU time
  per cycle split between the controllers, the world's step, its sensing and the scene's
  bookkeeping, and the batched controllers against the same controllers one at a time —
  target >= 20x real time on one core; then 10,000 robots in ``swarm-100`` (target >= 1x;
  building and resetting them takes about half a minute; ``--swarm-max 1000`` stops at
  1,000 robots, ``--swarm-max 0`` skips the swarm).

The three are timed in interleaved rounds (a chunk of MPE, a chunk of the env, a chunk of
the closed loop, then again), so that a change in the machine's load hits every side alike;
each figure is the fastest of its chunks (the least disturbed by other processes). The exit
status is 0 when both targets are met, 1 otherwise.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Callable, Sequence

__all__ = ["main", "env_steps", "closed_loop_steps", "mpe_steps", "interleaved", "STEP_TARGET",
           "LOOP_TARGET"]

#: env steps per second, as a multiple of MPE simple_spread N = 3 (issue target)
STEP_TARGET = 5.0
#: closed-loop steps per second, as a multiple of MPE simple_spread N = 3 (issue target)
LOOP_TARGET = 3.0


def _timed(fn: Callable[[], None], budget: float, chunks: int = 5) -> float:
    """Seconds per call of ``fn``: the fastest of ``chunks`` runs sharing ``budget`` seconds."""
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-7)
    per_chunk = max(1, int(budget / chunks / once))
    best = math.inf
    for _ in range(chunks):
        t0 = time.perf_counter()
        for _ in range(per_chunk):
            fn()
        best = min(best, (time.perf_counter() - t0) / per_chunk)
    return best


def _env_stepper() -> Callable[[], None]:
    """One env step of the default scene per call, random wheel commands."""
    from ethogram_foraging import foraging_v0

    env = foraging_v0.parallel_env(max_cycles=10**9)
    env.reset(seed=0)
    spaces = {a: env.action_space(a) for a in env.agents}
    for i, space in enumerate(spaces.values()):
        space.seed(i)
    # the actions are drawn beforehand: sampling a Box costs as much as a small env step
    actions = [{a: s.sample() for a, s in spaces.items()} for _ in range(256)]
    k = [0]

    def once() -> None:
        k[0] = (k[0] + 1) & 255
        env.step(actions[k[0]])

    for _ in range(20):
        once()
    return once


def _loop_stepper() -> Callable[[], None]:
    """One closed-loop cycle per call: every robot's controller acts, then the env steps."""
    from ethogram_foraging import foraging_v0
    from ethogram_foraging.drive import build_controllers

    env = foraging_v0.parallel_env(max_cycles=10**9)
    controllers = build_controllers(env, seed=0)
    state = {"obs": env.reset(seed=0)[0]}
    items = [(a, controllers[a].act) for a in env.possible_agents]

    def once() -> None:
        obs = state["obs"]
        state["obs"] = env.step({a: act(obs[a]) for a, act in items})[0]

    for _ in range(20):
        once()
    return once


def _mpe_stepper() -> Callable[[], None]:
    """One step of MPE ``simple_spread`` (N = 3) per call, random actions."""
    from ethogram_world2d.bench import mpe_simple_spread

    env = mpe_simple_spread(N=3, max_cycles=10**9)
    env.reset(seed=0)
    spaces = {a: env.action_space(a) for a in env.agents}
    for i, space in enumerate(spaces.values()):
        space.seed(i)

    def once() -> None:
        env.step({a: s.sample() for a, s in spaces.items()})

    for _ in range(20):
        once()
    return once


#: swarm closed loop, times real time on one core, by robot count (issue: swarm scale)
SWARM_TARGETS = {1000: 20.0, 10000: 1.0}
#: the swarm arena of each count: one robot per square metre
SWARM_ARENAS = {1000: "swarm-32", 10000: "swarm-100"}


class _Clock:
    """CPU seconds spent in one method of an object, counted while the bench runs it."""

    def __init__(self, owner: object, method: str) -> None:
        self.seconds = 0.0
        inner = getattr(owner, method)

        def timed(*args, **kwargs):
            c0 = time.process_time()
            try:
                return inner(*args, **kwargs)
            finally:
                self.seconds += time.process_time() - c0

        setattr(owner, method, timed)  # on the instance: the class is untouched


#: cycles run before a swarm closed loop is timed: the robots start still and scattered, and
#: the first ten or so cycles, while they set off and meet, cost up to half as much again
#: as the cycles after (10,000 robots: 96-135 ms a cycle in cycles 0-15, 88-97 ms after)
SWARM_WARMUP = 20


def swarm_loop(n: int, steps: int = 20, control_period: float = 0.1, arena: str | None = None,
               warmup: int = SWARM_WARMUP) -> dict[str, float]:
    """The closed loop at ``n`` robots (a tenth Pioneer foragers) in its swarm arena, on the
    swarm path: every controller in one :class:`ethogram.batch.ControllerBatch`, observations
    and commands as arrays (``observe_arrays`` / ``step_arrays``).

    Returns seconds and shares per cycle (the mean over ``steps`` cycles after ``warmup``
    cycles, :data:`SWARM_WARMUP`: the steady state a long trial spends its time in):
    ``real_time`` by the wall clock, ``cpu_real_time`` by this process's CPU time,
    the CPU milliseconds of the controllers, the world's step, its sensing and the scene's
    bookkeeping, ``build`` (seconds to build the controllers) and ``one_by_one`` (CPU
    milliseconds of the controllers stepped one at a time on their dicts, three cycles of the
    same swarm: the baseline of the batched path). ``arena``: default the count's
    :data:`SWARM_ARENAS` member.
    """
    import gc

    from ethogram.batch import ControllerBatch
    from ethogram_foraging import foraging_v0
    from ethogram_foraging.drive import build_controllers

    foragers = n // 10
    env = foraging_v0.parallel_env(arena=arena or SWARM_ARENAS[n], max_cycles=10**9,
                                   robots={"pioneer": ("pioneer", foragers),
                                           "r1": ("r1", n - foragers)})
    c0 = time.process_time()
    controllers = build_controllers(env, seed=0)
    build = time.process_time() - c0
    env.reset(seed=0)
    agents = env.possible_agents
    batch = ControllerBatch([controllers[a] for a in agents])
    # the swarm's long-lived objects (bodies, controllers, arrays) are moved out of the
    # collector's sight: the per-cycle event lists trigger collections that would walk them
    gc.collect()
    gc.freeze()
    try:
        arrays = env.observe_arrays()
        for _ in range(warmup):
            arrays = env.step_arrays(batch.act(arrays))[0]
        world, sensing = _Clock(env.world, "step"), _Clock(env.world, "observe_arrays")
        wall = control = total = 0.0
        for _ in range(steps):
            t0, c0 = time.perf_counter(), time.process_time()
            commands = batch.act(arrays)
            c1 = time.process_time()
            arrays = env.step_arrays(commands)[0]
            wall += time.perf_counter() - t0
            control += c1 - c0
            total += time.process_time() - c0
        in_world, in_sensing = world.seconds, sensing.seconds
        # the baseline: the same controllers one at a time on the scene's dicts
        batch.sync()
        obs = env.step({a: controllers[a].act(row) for a, row in
                        zip(agents, _rows(arrays, n), strict=True)})[0]
        one = 0.0
        for _ in range(3):
            c0 = time.process_time()
            actions = {a: controllers[a].act(obs[a]) for a in agents}
            one += time.process_time() - c0
            obs = env.step(actions)[0]
    finally:
        gc.unfreeze()
    cpu = max(total, 1e-9) / steps
    ms = 1000.0 / steps
    return {"real_time": control_period * steps / wall, "cpu_real_time": control_period / cpu,
            "controllers": control * ms, "world": in_world * ms, "sensing": in_sensing * ms,
            "scene": (total - control - in_world - in_sensing) * ms,
            "build": build, "one_by_one": one * 1000.0 / 3}


def _rows(arrays: dict, n: int) -> list[dict]:
    from ethogram.batch import row_view

    return [row_view(arrays, r) for r in range(n)]


def swarm_lines(n: int, target: float, load: float, arena: str | None = None,
                steps: int = 20) -> tuple[list[str], bool]:
    """The benchmark's lines for the closed loop at ``n`` robots; whether the target is met
    (by CPU time: what one idle core gives; the wall clock on a shared machine says less).

    One core: numba runs one thread meanwhile (from 2,000 range readings the sensing call
    would split its casts between threads, and the CPU time would count both)."""
    import numba

    arena = arena or SWARM_ARENAS[n]
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        got = swarm_loop(n, steps=steps, arena=arena)
    finally:
        numba.set_num_threads(threads)
    met = got["cpu_real_time"] >= target
    parts = {k: got[k] for k in ("controllers", "world", "sensing", "scene")}
    cycle = sum(parts.values())
    shares = ", ".join(f"{k} {v:.1f} ms ({v / cycle:.0%})" for k, v in parts.items())
    lines = [
        f"swarm closed loop ({n:,} robots in {arena}: {n // 10:,} pioneer-foragers, "
        f"{n - n // 10:,} r1-wanderers, batched controllers included; load average "
        f"{load:.1f}): {got['cpu_real_time']:.2f}x real time by CPU time, "
        f"{got['real_time']:.2f}x by the wall clock; target >= {target:g}x, one core; "
        f"{'met' if met else 'NOT MET'} (CPU time)",
        f"  CPU per cycle: {shares}; building the {n:,} controllers {got['build']:.1f} s",
        f"  controllers batched ({n:,} robots): {got['controllers']:.1f} ms per cycle; "
        f"baseline one controller at a time {got['one_by_one']:.1f} ms; ratio "
        f"{got['one_by_one'] / max(got['controllers'], 1e-9):.1f}x",
    ]
    return lines, met


def env_steps(budget: float) -> float:
    """Steps per second of the default scene with random wheel commands."""
    return 1.0 / _timed(_env_stepper(), budget)


def closed_loop_steps(budget: float) -> float:
    """Steps per second of the default scene with every robot driven by its controller."""
    return 1.0 / _timed(_loop_stepper(), budget)


def mpe_steps(budget: float) -> float:
    """Steps per second of MPE ``simple_spread`` (N = 3), random actions."""
    return 1.0 / _timed(_mpe_stepper(), budget)


def interleaved(fns: dict[str, Callable[[], None]], budget: float, rounds: int = 5
                ) -> dict[str, float]:
    """Calls per second of each function, timed in ``rounds`` interleaved rounds of one chunk
    each, the fastest chunk of each; each function gets about ``budget`` seconds in all."""
    per_chunk = {}
    for name, fn in fns.items():
        start = time.perf_counter()
        fn()
        once = max(time.perf_counter() - start, 1e-7)
        per_chunk[name] = max(1, int(budget / rounds / once))
    best = dict.fromkeys(fns, math.inf)
    for _ in range(rounds):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(per_chunk[name]):
                fn()
            best[name] = min(best[name], (time.perf_counter() - t0) / per_chunk[name])
    return {name: 1.0 / seconds for name, seconds in best.items()}


def main(argv: Sequence[str] | None = None) -> int:
    """Print the three benchmark lines; 0 when both targets are met."""
    parser = argparse.ArgumentParser(allow_abbrev=False, prog="python -m ethogram_foraging.bench",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=float, default=3.0,
                        help="seconds of timing per measured side (default 3)")
    parser.add_argument("--quick", action="store_true", help="a short smoke run (0.3 s each)")
    parser.add_argument("--swarm-max", type=int, default=10000, choices=(0, 1000, 10000),
                        help="largest swarm closed loop: 0 skips it, 1000 stops before the "
                             "10,000-robot line (default 10000)")
    args = parser.parse_args(argv)
    budget = 0.3 if args.quick else args.budget
    control_period = 0.1

    rates = interleaved({"mpe": _mpe_stepper(), "env": _env_stepper(),
                         "loop": _loop_stepper()}, budget)
    base, steps, loop = rates["mpe"], rates["env"], rates["loop"]
    ratio, loop_ratio = steps / base, loop / base
    print(f"foraging env step (pen-multi, 2 pioneers + 3 R1s, random wheel commands): "
          f"{steps:,.0f} steps/s; baseline MPE simple_spread N=3 random actions "
          f"{base:,.0f} steps/s; ratio {ratio:.1f}x; target >= {STEP_TARGET:g}x")
    print(f"foraging closed loop (every robot driven by its behavior controller): "
          f"{loop:,.0f} steps/s; baseline MPE simple_spread N=3 {base:,.0f} steps/s; "
          f"ratio {loop_ratio:.1f}x; target >= {LOOP_TARGET:g}x")
    print(f"foraging simulated time / wall time (closed loop, {control_period:g} s per step): "
          f"{loop * control_period:,.0f}x (an 80-trial P2 run of 1.5-2 h real time takes "
          f"{5400 / (loop * control_period):.0f}-{7200 / (loop * control_period):.0f} s)")
    ok = ratio >= STEP_TARGET and loop_ratio >= LOOP_TARGET
    if not args.quick:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
        for n, target in SWARM_TARGETS.items():
            if n > args.swarm_max:
                print(f"swarm closed loop ({n:,} robots, {SWARM_ARENAS[n]}): not run (give "
                      f"--swarm-max {n}); target >= {target:g}x real time, one core")
                continue
            lines, met = swarm_lines(n, target, load)
            ok &= met
            print("\n".join(lines))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
