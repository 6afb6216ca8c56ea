"""Evidence that the forager forages: deliveries per simulated hour, and the R1s' interference.

Run ``python -m ethogram_foraging.evidence [--minutes 60] [--seeds 10] [--jobs 2]
[--out results.md]``. With no learning (robot spec ``pioneer-forager``: P2's behaviors under
their pre-programmed activation conditions, the alternative-behaviors never activated), one
Pioneer forages for ``--minutes`` simulated minutes per seed in each of P2's pens
(``pen-corners``, ``pen-center``, ``pen-divided``, ``pen-multi``), alone; then in ``pen-multi``
the same seeds run again with three R1s (robot spec ``r1-wanderer``). Printed (and written to
``--out`` as Markdown):

* deliveries per simulated hour: median and range over the seeds, per arena;
* with and without the R1s: the Pioneer's share of control cycles in Avoidance, its mean time
  per delivery (simulated seconds per delivery, pooled over the seeds) and the deliveries;
* a variant of ``pen-corners`` with the blocks moved 0.7 m from the walls (the arena's blocks
  lie 0.3 m from both walls, where a robot that can only push often wedges them deeper into
  their corner).

``--figure ARENA:SEED --figure-out PNG`` draws the run up to the Pioneer's first delivery in
that arena and seed instead: the last ``--figure-frames`` frames, one every
``--figure-every`` simulated seconds, labelled with the behavior in control.

A run is one long episode (``max_cycles`` = the duration): the scene puts delivered blocks back
after 5 s and wedged blocks back after 30 s, as the experimenters did.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

__all__ = ["main", "run_one", "delivery_figure", "ARENAS", "CORNER_INSET"]

ARENAS = ("pen-corners", "pen-center", "pen-divided", "pen-multi")
#: block places of the ``pen-corners`` variant: 0.7 m from both walls of each corner
CORNER_INSET = ((2.9576, 0.7), (2.9576, 2.6528), (0.7, 2.6528))
CONTROL_PERIOD = 0.1


def run_one(arena: str, seed: int, minutes: float, r1s: int = 0,
            block_places: Sequence[Sequence[float]] | None = None) -> dict[str, Any]:
    """One Pioneer forager (and ``r1s`` R1s) for ``minutes`` simulated minutes."""
    from ethogram_foraging import foraging_v0
    from ethogram_foraging.drive import build_controllers, run_episode

    robots: dict[str, tuple[str, int]] = {"pioneer": ("pioneer", 1)}
    if r1s:
        robots["r1"] = ("r1", r1s)
    cycles = round(minutes * 60 / CONTROL_PERIOD)
    env = foraging_v0.parallel_env(arena=arena, robots=robots, max_cycles=cycles,
                                   control_period=CONTROL_PERIOD,
                                   block_places=None if block_places is None
                                   else [list(p) for p in block_places])
    controllers = build_controllers(env, seed=seed)
    t0 = time.perf_counter()
    episode = run_episode(env, controllers, seed=seed)
    wall = time.perf_counter() - t0
    control = episode.control["pioneer_0"]
    total = sum(control.values())
    return {"arena": arena, "seed": seed, "r1s": r1s, "cycles": episode.cycles,
            "hours": episode.cycles * CONTROL_PERIOD / 3600,
            "deliveries": episode.deliveries["pioneer_0"],
            "avoidance": control.get("avoidance", 0) / total if total else 0.0,
            "control": {k: v / total for k, v in sorted(control.items(), key=str)},
            "rescues": env.rescues, "wall": wall}


def delivery_figure(arena: str, seed: int, out: Path, every: float = 1.1, frames: int = 12,
                    columns: int = 4, width: int = 240) -> int:
    """Write to ``out`` the last ``frames`` frames (one every ``every`` simulated seconds)
    before the Pioneer's first delivery in ``arena`` with ``seed``, tiled ``columns`` wide;
    returns the cycle of the delivery. Raises ``RuntimeError`` if none happens in an hour."""
    from collections import deque

    import numpy as np

    from ethogram_foraging import foraging_v0
    from ethogram_foraging.drive import build_controllers, run_episode
    from ethogram_world2d.render import save_png

    env = foraging_v0.parallel_env(arena=arena, robots={"pioneer": ("pioneer", 1)},
                                   max_cycles=round(3600 / CONTROL_PERIOD),
                                   control_period=CONTROL_PERIOD, end_on_delivery="pioneer_0",
                                   render_mode="rgb_array", render_width=width)
    kept: deque = deque(maxlen=frames)
    episode = run_episode(env, build_controllers(env, seed=seed), seed=seed, frames=kept,
                          frame_every=max(1, round(every / CONTROL_PERIOD)))
    env.close()
    if not episode.deliveries["pioneer_0"]:
        raise RuntimeError(f"{arena}, seed {seed}: no delivery in a simulated hour; "
                           f"pick another seed")
    tiles = list(kept)
    h, w, _ = tiles[0].shape
    rows = -(-len(tiles) // columns)
    pad = 4
    sheet = np.full((rows * (h + pad) - pad, columns * (w + pad) - pad, 3), 60, np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, columns)
        sheet[r * (h + pad):r * (h + pad) + h, c * (w + pad):c * (w + pad) + w] = tile
    save_png(sheet, out)
    return episode.cycles


def _rate(rows: list[dict[str, Any]]) -> list[float]:
    return [r["deliveries"] / r["hours"] for r in rows]


def _fmt(values: list[float]) -> str:
    return f"{statistics.median(values):.1f} ({min(values):.1f}-{max(values):.1f})"


def _per_delivery(rows: list[dict[str, Any]]) -> str:
    deliveries = sum(r["deliveries"] for r in rows)
    if not deliveries:
        return "no delivery"
    return f"{sum(r['hours'] for r in rows) * 3600 / deliveries:.0f} s"


def main(argv: Sequence[str] | None = None) -> int:
    """Run every configuration, print the tables, write them to ``--out``."""
    parser = argparse.ArgumentParser(
        allow_abbrev=False, prog="python -m ethogram_foraging.evidence",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=60.0,
                        help="simulated minutes per seed and configuration (default 60)")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="write the tables as Markdown")
    parser.add_argument("--figure", default=None, metavar="ARENA:SEED",
                        help="draw the run up to the first delivery instead (needs --figure-out)")
    parser.add_argument("--figure-out", type=Path, default=None, help="PNG file of --figure")
    parser.add_argument("--figure-every", type=float, default=1.1,
                        help="simulated seconds between the figure's frames (default 1.1)")
    parser.add_argument("--figure-frames", type=int, default=12,
                        help="frames in the figure (default 12)")
    args = parser.parse_args(argv)
    if args.figure is not None:
        arena, _, seed = args.figure.rpartition(":")
        if not arena or not seed.isdigit() or args.figure_out is None:
            parser.error("--figure: give ARENA:SEED (e.g. pen-divided:2) and --figure-out PNG")
        cycle = delivery_figure(arena, int(seed), args.figure_out, every=args.figure_every,
                                frames=args.figure_frames)
        print(f"{args.figure_out}: {arena}, seed {seed}, delivered at "
              f"{cycle * CONTROL_PERIOD:.1f} s")
        return 0
    seeds = list(range(args.seeds))
    jobs: list[tuple[str, tuple]] = []
    for arena in ARENAS:
        jobs += [(arena, (arena, s, args.minutes, 0, None)) for s in seeds]
    jobs += [("pen-multi+r1", ("pen-multi", s, args.minutes, 3, None)) for s in seeds]
    jobs += [("pen-corners-inset", ("pen-corners", s, args.minutes, 0, CORNER_INSET))
             for s in seeds]
    started = time.perf_counter()
    results: dict[str, list[dict[str, Any]]] = {}
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            futures = [(label, pool.submit(run_one, *a)) for label, a in jobs]
            for label, f in futures:
                results.setdefault(label, []).append(f.result())
    else:
        for label, a in jobs:
            results.setdefault(label, []).append(run_one(*a))
    wall = time.perf_counter() - started
    sim = sum(r["hours"] for rows in results.values() for r in rows)

    lines = [
        "| arena | deliveries per simulated hour, median (range) | deliveries per seed | "
        "Avoidance share | blocks rescued |",
        "|---|---|---|---|---|",
    ]
    for label in (*ARENAS, "pen-corners-inset"):
        rows = results[label]
        name = f"{label} (blocks 0.7 m from the walls)" if label.endswith("inset") else label
        lines.append(f"| {name} | {_fmt(_rate(rows))} | "
                     f"{' '.join(str(r['deliveries']) for r in rows)} | "
                     f"{statistics.mean(r['avoidance'] for r in rows):.1%} | "
                     f"{sum(r['rescues'] for r in rows)} |")
    lines += [
        "",
        "| pen-multi | Avoidance share, median (range) | mean time per delivery | "
        "deliveries per simulated hour, median (range) | deliveries |",
        "|---|---|---|---|---|",
    ]
    for label, name in (("pen-multi", "Pioneer alone"), ("pen-multi+r1", "with 3 R1s")):
        rows = results[label]
        lines.append(f"| {name} | {_fmt([100 * r['avoidance'] for r in rows])} % | "
                     f"{_per_delivery(rows)} | {_fmt(_rate(rows))} | "
                     f"{sum(r['deliveries'] for r in rows)} |")
    header = (f"{len(seeds)} seeds (0..{len(seeds) - 1}) x {args.minutes:g} simulated minutes "
              f"per configuration; {sim:.1f} simulated hours in {wall:.0f} s of wall time "
              f"({sim * 3600 / wall:.0f}x real time, {args.jobs} process(es)).")
    text = "\n".join([header, "", *lines]) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
