"""The swarm-scale benchmark: steps per second from 1 to 10,000 robots, R1 and Pioneer bodies.

Run ``python -m ethogram_world2d.bench`` (it ends with this table) or
``python -m ethogram_world2d.scaling``. Each row is an open square arena of one robot per
square metre (side ``ceil(sqrt(n))`` m, walls, nothing else), robots placed by
:func:`ethogram_world2d.placement.free_poses`, random wheel commands as one array, and per
period ``World.step`` + ``World.observe_arrays`` (the swarm path: no dict per robot), under
the ``"swarm"`` physics profile the swarm arenas name (:mod:`ethogram_world2d.physics`). The
figures: steps/s, robot-steps/s (robots x steps/s) and times real time (steps/s x the 0.1 s
control period), each from the wall clock and from this process's CPU time (what one core
gives it alone; on a shared machine the wall clock also counts the neighbours' turns). Four
lines compare against targets or baselines of the same run:

* **real time** — times real time at 10,000 R1s (target: at least 2x on one core);
* **flat per robot** — robot-steps/s at the largest R1 count against the same at 100 (target:
  within 2x, i.e. a ratio of at least 0.5);
* **physics profile** — a step at 1,000 R1s under the swarm profile against the reference
  profile (drive joints, bounding-box tree) on the same placement;
* **broad phase** — the sensing call at 1,000 R1s with the grid against the all-shapes kernel
  on the same world (:attr:`ethogram_world2d.geometry.GeometryBuilder.GRID_MIN` raised);
* **two cores** — the largest R1 count again with numba's threads at 2 (the sensing call
  splits its ray casts, :func:`ethogram_world2d._broadphase.cast_beams_threads`) against the
  one-core row (everything above runs with one thread).

The R1- and Pioneer-class bodies (:func:`r1_class_body`, :func:`pioneer_class_body`, which
:mod:`.bench` uses too) are built here with the shipped bodies' sensor layouts, so world2d's
benchmark needs no body plugin. ``--png PATH`` draws the curve (needs matplotlib, the
``[bench]`` extra).
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["r1_class_body", "pioneer_class_body", "swarm_world", "scale_row", "scaling_table",
           "main", "COUNTS"]

#: robot counts of the curve
COUNTS = (1, 10, 100, 1000, 10000)
#: the target at 10,000 R1s, times real time (issue: swarm scale, one core)
REAL_TIME_TARGET = 2.0
#: robot-steps/s at the largest count over the same at 100 (within 2x)
FLAT_TARGET = 0.5


def r1_class_body():
    """An R1-class body: 27 x 20 cm, three front IR detectors, front contact, floor sensor
    (``ethogram_r1.R1Body``'s layout)."""
    from ethogram_world2d import ContactSensor, DriveBody, FloorSensor, InfraredSensor

    class R1Class(DriveBody):
        name = "bench_r1"

        def make_sensors(self):
            mounts = ((0.15, 0.08, math.radians(35.0)), (0.15, 0.0, 0.0),
                      (0.15, -0.08, math.radians(-35.0)))
            return {"ir": InfraredSensor(mounts=mounts, d_min=0.02, d_max=0.2, noise_rel=0.1,
                                         noise_abs=5.0),
                    "contact": ContactSensor(bearing=0.0, arc=math.radians(120.0)),
                    "floor": FloorSensor(mount=(0.14, 0.0), noise_sd=0.15)}

    return R1Class(radius=math.hypot(0.15, 0.1), wheel_base=0.18, max_wheel_speed=0.25,
                   mass=2.5, wheel_noise=0.05,
                   footprint=((-0.12, -0.1), (0.15, -0.1), (0.15, 0.1), (-0.12, 0.1)))


def swarm_world(body_factory, n: int, seed: int = 0, substeps: int = 2,
                physics: str = "swarm"):
    """A reset world of ``n`` robots in an open square of one robot per square metre."""
    from ethogram_world2d import Arena, World

    side = float(max(2, math.ceil(math.sqrt(n))))
    arena = Arena.from_dict({"arena": {"name": f"open-{side:g}", "width": side,
                                       "height": side}})
    bodies = [body_factory() for _ in range(n)]
    world = World(arena, control_period=0.1, substeps=substeps, physics=physics)
    poses = arena.free_poses([b.radius for b in bodies], seed=seed)
    for i, (body, pose) in enumerate(zip(bodies, poses, strict=True)):
        world.add_robot(f"robot_{i}", body, pose)
    world.reset(seed)
    return world


def scale_row(body_factory, n: int, budget: float = 1.0, top: float = 0.25,
              physics: str = "swarm") -> dict[str, float]:
    """Steps/s of ``step`` + ``observe_arrays`` at ``n`` robots: the fastest of three runs
    sharing ``budget`` seconds (at least one step each), by the wall clock and by this
    process's CPU time (``cpu_*``)."""
    world = swarm_world(body_factory, n, physics=physics)
    rng = np.random.default_rng(1)

    def once():
        world.step(rng.uniform(-0.5 * top, top, (n, 2)))
        world.observe_arrays()

    once()
    start = time.perf_counter()
    once()
    per = max(1, int(budget / 3 / max(time.perf_counter() - start, 1e-7)))
    best = cpu = math.inf
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(per):
            once()
        best = min(best, (time.perf_counter() - t0) / per)
        cpu = min(cpu, max(time.process_time() - c0, 1e-9) / per)
    return {"robots": float(n), "steps_per_s": 1.0 / best, "robot_steps_per_s": n / best,
            "real_time": 0.1 / best, "cpu_robot_steps_per_s": n / cpu, "cpu_real_time": 0.1 / cpu}


def sensing_ratio(n: int = 1000, budget: float = 1.0) -> tuple[float, float]:
    """Seconds per sensing call at ``n`` R1s with the grid and with the all-shapes kernel."""
    from ethogram_world2d.geometry import GeometryBuilder

    times = []
    saved = GeometryBuilder.GRID_MIN
    try:
        for grid_min in (saved, 10**12):
            GeometryBuilder.GRID_MIN = grid_min
            world = swarm_world(r1_class_body, n)
            world.observe_arrays()
            reps = 0
            t0 = time.perf_counter()
            best = math.inf
            while reps < 3 or time.perf_counter() - t0 < budget / 2:
                t1 = time.perf_counter()
                world.observe_arrays()
                best = min(best, time.perf_counter() - t1)
                reps += 1
            times.append(best)
    finally:
        GeometryBuilder.GRID_MIN = saved
    return times[0], times[1]


def profile_ratio(n: int = 1000, budget: float = 1.0) -> tuple[float, float]:
    """CPU seconds of one ``World.step`` at ``n`` R1s under the swarm and the reference
    physics profiles (same placement, same commands; the fastest of runs sharing
    ``budget``)."""
    times = []
    for physics in ("swarm", "reference"):
        world = swarm_world(r1_class_body, n, physics=physics)
        rng = np.random.default_rng(3)
        world.step(rng.uniform(-0.125, 0.25, (n, 2)))
        best, steps = math.inf, 0
        t0 = time.perf_counter()
        while steps < 3 or time.perf_counter() - t0 < budget / 2:
            commands = rng.uniform(-0.125, 0.25, (n, 2))
            c0 = time.process_time()
            world.step(commands)
            best = min(best, max(time.process_time() - c0, 1e-9))
            steps += 1
        times.append(best)
    return times[0], times[1]


def pioneer_class_body():
    """A Pioneer-class body: 45 x 36 cm footprint, 7 sonars of 3 rays, colour camera, bumper.

    The same layout as ``ethogram_pioneer.PioneerBody``, built here so that world2d's
    benchmark does not depend on a body plugin.
    """
    from ethogram_world2d import BlobCamera, ContactSensor, DriveBody, SonarSensor

    class PioneerClass(DriveBody):
        name = "bench_pioneer"

        def make_sensors(self):
            angles = (90.0, 30.0, 15.0, 0.0, -15.0, -30.0, -90.0)
            where = ((0.0, 0.18), (0.2, 0.09), (0.225, 0.045), (0.225, 0.0), (0.225, -0.045),
                     (0.2, -0.09), (0.0, -0.18))
            mounts = [(x, y, math.radians(a)) for (x, y), a in zip(where, angles, strict=True)]
            return {"sonar": SonarSensor(mounts=mounts),
                    "camera": BlobCamera(mount=(0.15, 0.0, 0.0)),
                    "bump": ContactSensor()}

    return PioneerClass(radius=0.27, wheel_base=0.33, max_wheel_speed=0.6, mass=8.0,
                        latency=0.2, footprint=((-0.2, -0.18), (0.17, -0.18), (0.225, -0.1),
                                                (0.225, 0.1), (0.17, 0.18), (-0.2, 0.18)))


def scaling_table(counts: Sequence[int] = COUNTS, pioneer_max: int = 10000, budget: float = 1.0
                  ) -> dict[str, list[dict[str, float]]]:
    """The curve's rows for R1- and Pioneer-class bodies."""
    rows = {"R1": [scale_row(r1_class_body, n, budget) for n in counts]}
    rows["Pioneer"] = [scale_row(pioneer_class_body, n, budget, top=0.6) for n in counts
                       if n <= pioneer_max]
    return rows


def draw(rows: dict[str, list[dict[str, float]]], path: Path) -> Path:
    """The curve as a PNG: robot-steps/s and times real time against robots, log-log."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6))
    for body, data in rows.items():
        n = [r["robots"] for r in data]
        left.plot(n, [r["robot_steps_per_s"] for r in data], "o-", label=body)
        right.plot(n, [r["real_time"] for r in data], "o-", label=body)
    right.axhline(1.0, color="grey", lw=0.8, ls="--")
    for ax, title in ((left, "robot-steps / s"), (right, "x real time (0.1 s period)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("robots (one per m²)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _verdict(ok: bool) -> str:
    return "met" if ok else "NOT MET"


def report(rows: dict[str, list[dict[str, float]]], grid_s: float, all_s: float,
           grid_n: int = 1000, profile: tuple[float, float] | None = None) -> bool:
    """Print the table and the target and ratio lines; whether the targets are met (by the
    wall clock)."""
    import os

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print("swarm scaling (open square, one robot per m², step + observe_arrays, 2 sub-steps, "
          f"swarm physics; one core; load average {load:.1f}):")
    print("| body | robots | steps/s | robot-steps/s | x real time | CPU: robot-steps/s | "
          "CPU: x real time |")
    print("|---|---|---|---|---|---|---|")
    for body, data in rows.items():
        for r in data:
            print(f"| {body} | {r['robots']:,.0f} | {r['steps_per_s']:,.1f} | "
                  f"{r['robot_steps_per_s']:,.0f} | {r['real_time']:,.1f} | "
                  f"{r['cpu_robot_steps_per_s']:,.0f} | {r['cpu_real_time']:,.1f} |")
    r1 = {int(r["robots"]): r for r in rows["R1"]}
    ok = True
    if 10000 in r1:
        fast, cpu = r1[10000]["real_time"], r1[10000]["cpu_real_time"]
        ok &= fast >= REAL_TIME_TARGET
        print(f"real time (10,000 R1s, step + observe_arrays, one core): {fast:.2f}x real time "
              f"by the wall clock, {cpu:.2f}x by CPU time; target >= {REAL_TIME_TARGET:g}x; "
              f"{_verdict(fast >= REAL_TIME_TARGET)} (wall), {_verdict(cpu >= REAL_TIME_TARGET)}"
              f" (CPU)")
    if 100 in r1 and max(r1) > 100:
        big = max(r1)
        flat = r1[big]["robot_steps_per_s"] / r1[100]["robot_steps_per_s"]
        flat_cpu = r1[big]["cpu_robot_steps_per_s"] / r1[100]["cpu_robot_steps_per_s"]
        ok &= flat >= FLAT_TARGET
        print(f"flat per robot: R1 robot-steps/s at {big:,} robots {r1[big]['robot_steps_per_s']:,.0f}"
              f"; baseline the same at 100 robots {r1[100]['robot_steps_per_s']:,.0f}; ratio "
              f"{flat:.2f} (CPU time: {flat_cpu:.2f}); target >= {FLAT_TARGET:g} (within 2x); "
              f"{_verdict(flat >= FLAT_TARGET)}")
    if profile is not None:
        swarm_s, reference_s = profile
        print(f"physics profile ({grid_n:,} R1s, one World.step, CPU time): swarm "
              f"{swarm_s * 1e3:.2f} ms; baseline reference profile (drive joints, tree) "
              f"{reference_s * 1e3:.2f} ms; ratio {reference_s / swarm_s:.1f}x")
    ratio = all_s / grid_s
    print(f"broad phase ({grid_n:,} R1s, one sensing call): grid {grid_s * 1e3:.2f} ms; "
          f"baseline all-shapes kernel {all_s * 1e3:.2f} ms; ratio {ratio:.1f}x")
    return ok


def run(counts: Sequence[int] = COUNTS, pioneer_max: int = 10000, budget: float = 1.0,
        png: Path | None = None) -> bool:
    """The table, the ratio lines and (with ``png``) the curve; whether the targets are met."""
    import numba

    cores = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(1)  # the table and its targets: one core
    try:
        rows = scaling_table(counts, pioneer_max, budget)
        grid_n = min(1000, max(counts))
        grid_s, all_s = sensing_ratio(grid_n, budget)
        ok = report(rows, grid_s, all_s, grid_n, profile_ratio(grid_n, budget))
        big = max(counts)
        if cores >= 2 and big >= 1000:
            numba.set_num_threads(2)
            two = scale_row(r1_class_body, big, budget)
            one = next(r for r in rows["R1"] if r["robots"] == big)
            print(f"two cores ({big:,} R1s, the sensing casts split between 2 numba threads; "
                  f"NUMBA_NUM_THREADS=2): {two['real_time']:.2f}x real time by the wall clock "
                  f"(CPU time of both threads: {two['cpu_real_time']:.2f}x); baseline one core "
                  f"(NUMBA_NUM_THREADS=1) {one['real_time']:.2f}x; ratio "
                  f"{two['real_time'] / one['real_time']:.2f}x")
    finally:
        numba.set_num_threads(cores)
    if png is not None:
        try:
            print(f"scaling curve: {draw(rows, png)}")
        except ImportError:
            print("scaling curve: not drawn (matplotlib is missing: pip install "
                  "'ethogram-world2d[bench]')")
    return ok


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_world2d.scaling",
        description=__doc__.split("\n\n")[0])
    parser.add_argument("--max", type=int, default=10000, help="largest robot count")
    parser.add_argument("--pioneer-max", type=int, default=10000,
                        help="largest Pioneer count (default 10000)")
    parser.add_argument("--budget", type=float, default=1.0, help="seconds of timing per row")
    parser.add_argument("--png", type=Path, default=Path("runs/bench/world2d-scaling.png"),
                        help="where to draw the curve (default runs/bench/world2d-scaling.png)")
    args = parser.parse_args(argv)
    counts = [n for n in COUNTS if n <= args.max]
    return 0 if run(counts, args.pioneer_max, args.budget, args.png) else 1


if __name__ == "__main__":
    raise SystemExit(main())
