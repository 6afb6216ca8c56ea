"""Start poses for many robots: free, never overlapping, found at once.

Why not rejection sampling (draw a point, retry while it collides): its cost grows with the
square of the count and it gives up long before a dense arena is full — 100 robots did not fit
an 11 m x 11 m square that holds over a thousand. Here the candidates are the sites of a
hexagonal lattice (the densest packing of equal discs) whose spacing is the crowd's mean free
spacing when there is room, each site jittered within the spacing's slack so that the layout
does not look like a lattice, and never closer than two radii plus the clearance. Sites on an
obstacle, a block, a region to keep out of or a disc to avoid (the robots another group has
already placed) are dropped; the robots take a random subset of the rest. When even the tight
lattice has too few free sites the error says how many fit.

Everything is numpy over all sites at once (10,000 poses in a 100 m x 100 m arena take a few
milliseconds) and depends only on the generator given.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ethogram import Pose
from ethogram.errors import UserError

if TYPE_CHECKING:
    from ethogram_world2d.arena import Arena, Shape

__all__ = ["PlacementError", "free_poses", "shape_distance"]


class PlacementError(UserError, ValueError):
    """The robots asked for do not fit in the arena (the message says how many do)."""


def shape_distance(shape: Shape, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance from each point to ``shape`` (0 inside it), vectorised over the points."""
    if shape.kind == "circle":
        return np.maximum(np.hypot(x - shape.x, y - shape.y) - shape.radius, 0.0)
    verts = np.asarray(shape.vertices(), dtype=float)
    if len(verts) >= 3:  # a convex polygon: counter-clockwise order, then inside = left of all
        a = verts
        signed = np.sum(a[:, 0] * np.roll(a[:, 1], -1) - np.roll(a[:, 0], -1) * a[:, 1])
        if signed < 0:
            verts = verts[::-1]
    best = np.full(np.shape(x), np.inf)
    inside = np.ones(np.shape(x), dtype=bool)
    for k in range(len(verts)):
        (ax, ay), (bx, by) = verts[k], verts[(k + 1) % len(verts)]
        ex, ey = bx - ax, by - ay
        inside &= ex * (y - ay) - ey * (x - ax) >= 0.0
        t = np.clip(((x - ax) * ex + (y - ay) * ey) / max(ex * ex + ey * ey, 1e-300), 0.0, 1.0)
        best = np.minimum(best, np.hypot(x - ax - t * ex, y - ay - t * ey))
    return np.where(inside, 0.0, best)


def _sites(x0: float, y0: float, x1: float, y1: float, spacing: float
           ) -> tuple[np.ndarray, np.ndarray]:
    """Hexagonal lattice sites of ``spacing`` in the box (rows ``spacing sqrt(3)/2`` apart,
    every other row shifted by half a spacing)."""
    if x1 < x0 or y1 < y0:
        return np.zeros(0), np.zeros(0)
    row = spacing * math.sqrt(3.0) / 2.0
    ys = y0 + row * np.arange(int((y1 - y0) / row) + 1)
    xs, yy = [], []
    for k, y in enumerate(ys):
        start = x0 + (spacing / 2.0 if k % 2 else 0.0)
        cols = start + spacing * np.arange(max(0, int((x1 - start) / spacing) + 1))
        xs.append(cols)
        yy.append(np.full(len(cols), y))
    return (np.concatenate(xs) if xs else np.zeros(0)), (np.concatenate(yy) if yy
                                                        else np.zeros(0))


def free_poses(arena: Arena, radii: Sequence[float], *, rng: np.random.Generator | None = None,
               seed: int | None = None, clearance: float = 0.05,
               avoid: Iterable[tuple[float, float, float]] = (),
               avoid_regions: Iterable[str] = ()) -> list[Pose]:
    """Free start poses, one per radius, that overlap nothing and each other.

    Robots of different radii are placed by size, largest first, each size on its own
    lattice around the robots placed before it (so that small robots fill the gaps).

    Args:
        arena: where.
        radii: each robot's radius (its farthest point from its centre), metres.
        rng: the generator to draw from (else one seeded with ``seed``, default 0).
        clearance: the least gap, metres, between a robot and anything else.
        avoid: discs ``(x, y, radius)`` to keep clear of too (robots placed before).
        avoid_regions: region kinds (``"home"``...) or names no robot may start in.

    Returns:
        Poses with random headings, in the order of ``radii``.

    Raises:
        PlacementError: when fewer robots fit; the message says how many do.
    """
    radii = [float(r) for r in radii]
    if any(not (r > 0 and math.isfinite(r)) for r in radii):
        raise ValueError(f"radii: every radius must be positive, got {radii}")
    if not clearance >= 0:
        raise ValueError(f"clearance: must not be negative, got {clearance!r}")
    rng = rng if rng is not None else np.random.default_rng(0 if seed is None else seed)
    avoid = list(avoid)
    out: list[Pose | None] = [None] * len(radii)
    for size in sorted(set(radii), reverse=True):
        mine = [i for i, r in enumerate(radii) if r == size]
        found = _same_size(arena, size, len(mine), rng, clearance, avoid, avoid_regions)
        for i, pose in zip(mine, found, strict=True):
            out[i] = pose
            avoid.append((pose.x, pose.y, size))
    return out  # type: ignore[return-value]


def _near(x: np.ndarray, y: np.ndarray, bounds: tuple[float, float, float, float],
          margin: float) -> np.ndarray:
    """Indices of the sites within ``margin`` of the box ``bounds`` (its edges included)."""
    x0, y0, x1, y1 = bounds
    return np.flatnonzero((x >= x0 - margin) & (x <= x1 + margin)
                          & (y >= y0 - margin) & (y <= y1 + margin))


def _same_size(arena: Arena, big: float, n: int, rng: np.random.Generator, clearance: float,
               avoid: list[tuple[float, float, float]], avoid_regions: Iterable[str]
               ) -> list[Pose]:
    """:func:`free_poses` for ``n`` robots of radius ``big``."""
    if n == 0:
        return []
    need = 2.0 * big + clearance  # the least distance between two centres
    edge = big + clearance
    box = (edge, edge, arena.width - edge, arena.height - edge)
    loose = math.sqrt(max(box[2] - box[0], 0.0) * max(box[3] - box[1], 0.0)
                      * 2.0 / math.sqrt(3.0) / n)
    keep_out = [r.shape for r in arena.regions
                if r.kind in set(avoid_regions) or r.name in set(avoid_regions)]
    found = 0
    for spacing in ([0.9 * loose] if 0.9 * loose > need else []) + [need]:
        x, y = _sites(*box, spacing)
        slack = (spacing - need) / 2.0  # each site may move this far: neighbours stay apart
        if slack > 0 and len(x):
            angle = rng.uniform(0.0, 2.0 * math.pi, len(x))
            reach = slack * np.sqrt(rng.uniform(0.0, 1.0, len(x)))
            x = np.clip(x + reach * np.cos(angle), box[0], box[2])
            y = np.clip(y + reach * np.sin(angle), box[1], box[3])
        free = np.ones(len(x), dtype=bool)
        # each shape and disc is tested against the sites near it only (its bounding box
        # grown by the gap it needs; a site outside is farther than that): at 10,000 robots
        # testing every site against 2,300 shapes and 1,000 discs took minutes
        for shape in [o.shape for o in arena.obstacles] + [b.shape for b in arena.blocks]:
            near = _near(x, y, shape.bounds(), edge)
            free[near] &= shape_distance(shape, x[near], y[near]) >= edge
        for shape in keep_out:
            near = _near(x, y, shape.bounds(), 1e-9)
            free[near] &= np.array([not shape.contains(px, py)
                                    for px, py in zip(x[near], y[near])], dtype=bool)
        for ax, ay, ar in avoid:
            gap = ar + edge
            near = _near(x, y, (ax, ay, ax, ay), gap)
            free[near] &= np.hypot(x[near] - ax, y[near] - ay) >= gap
        found = int(free.sum())
        if found >= n:
            pick = rng.choice(np.flatnonzero(free), size=n, replace=False)
            headings = rng.uniform(-math.pi, math.pi, n)
            return [Pose(float(x[k]), float(y[k]), float(t)) for k, t in zip(pick, headings)]
    raise PlacementError(
        f"arena {arena.name!r} ({arena.width:g} m x {arena.height:g} m): room for {found} "
        f"robots of radius {big:.3g} m with {clearance:g} m clearance, not {n} (obstacles, "
        f"blocks{', kept-out regions' if keep_out else ''}"
        f"{' and the discs to avoid' if avoid else ''} take the rest); use a larger arena, "
        f"fewer robots or a smaller clearance")
