"""Shortest-path distances to a target around an arena's walls and obstacles.

Why: a shaped reward that pays progress toward a goal (Ng, Harada & Russell 1999,
potential-based shaping) needs a potential whose descent leads *to* the goal. The straight-line
distance does not, in an arena with a wall between start and goal (``khepera-goal``, after
Davesne & Barret 1999 Fig. 7): its descent ends in the cul-de-sac. The distance along the
shortest collision-free path does. It is computed once per arena and target, on a grid
(Dijkstra over 8-connected cells whose centre a disc of the robot's radius can occupy), and
read by bilinear interpolation, so that the potential changes smoothly as the robot moves.

Rejected: a visibility graph (exact, but a polygon-clipping library and per-step graph
queries for a reward that only has to decrease along good paths).
"""

from __future__ import annotations

import heapq
import math
from typing import Any

import numpy as np

__all__ = ["DistanceField"]

#: the 8 neighbours of a grid cell and the step length in cells
_NEIGHBOURS = tuple((di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1)
                    if di or dj)


class DistanceField:
    """Metres from any point of ``arena`` to ``target`` along the shortest free path.

    Args:
        arena: an :class:`~ethogram_world2d.Arena`.
        target: ``(x, y)`` of the target, metres.
        clearance: radius of the disc that must fit along the path (the robot's), metres.
        cell: grid cell side, metres.

    Points a disc cannot occupy (inside an obstacle, against a wall), and free cells no path
    reaches, read the distance of the nearest reached cell plus the way to it.
    """

    def __init__(self, arena: Any, target: tuple[float, float], clearance: float,
                 cell: float = 0.01) -> None:
        self.cell = float(cell)
        nx = max(2, math.ceil(arena.width / cell))
        ny = max(2, math.ceil(arena.height / cell))
        xs = (np.arange(nx) + 0.5) * cell
        ys = (np.arange(ny) + 0.5) * cell
        blocked = np.zeros((nx, ny), bool)
        for obstacle in arena.obstacles:
            x0, y0, x1, y1 = obstacle.shape.bounds()
            for i in np.nonzero((xs >= x0 - cell) & (xs <= x1 + cell))[0]:
                for j in np.nonzero((ys >= y0 - cell) & (ys <= y1 + cell))[0]:
                    if obstacle.shape.contains(float(xs[i]), float(ys[j])):
                        blocked[i, j] = True
        blocked = _dilate(blocked, clearance / cell)
        if getattr(arena, "walls", True):
            margin = int(math.ceil(clearance / cell - 0.5))
            if margin > 0:
                blocked[:margin, :] = blocked[-margin:, :] = True
                blocked[:, :margin] = blocked[:, -margin:] = True
        self._target = (float(target[0]), float(target[1]))
        ti = min(nx - 1, max(0, int(target[0] / cell)))
        tj = min(ny - 1, max(0, int(target[1] / cell)))
        self.distance = self._dijkstra(blocked, ti, tj, xs, ys)
        self.blocked = blocked

    def _dijkstra(self, blocked: np.ndarray, ti: int, tj: int, xs: np.ndarray,
                  ys: np.ndarray) -> np.ndarray:
        nx, ny = blocked.shape
        tx, ty = self._target
        dist = np.full((nx, ny), np.inf)
        start = math.hypot(xs[ti] - tx, ys[tj] - ty)
        dist[ti, tj] = start
        free = ~blocked
        free[ti, tj] = True
        grid = dist.tolist()
        _relax([(start, ti, tj)], grid, free.tolist(), self.cell)
        # cells no free path reaches (blocked ones) take the nearest reached cell's distance
        # plus the way to it: the same relaxation, seeded with every reached cell
        reached = [[v < math.inf for v in row] for row in grid]
        if not any(any(row) for row in reached):
            return np.hypot(xs[:, None] - tx, ys[None, :] - ty)
        heap = [(grid[i][j], i, j) for i in range(nx) for j in range(ny) if reached[i][j]]
        heapq.heapify(heap)
        _relax(heap, grid, [[not r for r in row] for row in reached], self.cell)
        return np.array(grid)

    def __call__(self, x: float, y: float) -> float:
        """Metres from ``(x, y)`` to the target (bilinear between cell centres)."""
        d = self.distance
        nx, ny = d.shape
        u = min(max(x / self.cell - 0.5, 0.0), nx - 1.000001)
        v = min(max(y / self.cell - 0.5, 0.0), ny - 1.000001)
        i, j = int(u), int(v)
        fu, fv = u - i, v - j
        return float((d[i, j] * (1 - fu) + d[i + 1, j] * fu) * (1 - fv)
                     + (d[i, j + 1] * (1 - fu) + d[i + 1, j + 1] * fu) * fv)


def _relax(heap: list[tuple[float, int, int]], grid: list[list[float]],
           allowed: list[list[bool]], cell: float) -> None:
    """Dijkstra from the cells on ``heap``: shorter distances into ``allowed`` cells, in place."""
    nx, ny = len(grid), len(grid[0])
    while heap:
        d, i, j = heapq.heappop(heap)
        if d > grid[i][j]:
            continue
        for di, dj, step in _NEIGHBOURS:
            a, b = i + di, j + dj
            if 0 <= a < nx and 0 <= b < ny and allowed[a][b]:
                nd = d + step * cell
                if nd < grid[a][b]:
                    grid[a][b] = nd
                    heapq.heappush(heap, (nd, a, b))


def _dilate(mask: np.ndarray, radius: float) -> np.ndarray:
    """``mask`` grown by a disc of ``radius`` cells."""
    out = mask.copy()
    r = int(math.ceil(radius))
    nx, ny = mask.shape
    for di in range(-r, r + 1):
        for dj in range(-r, r + 1):
            if (di or dj) and math.hypot(di, dj) <= radius:
                out[max(0, di):nx + min(0, di), max(0, dj):ny + min(0, dj)] |= \
                    mask[max(0, -di):nx - max(0, di), max(0, -dj):ny - max(0, dj)]
    return out
