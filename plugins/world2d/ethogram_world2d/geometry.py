"""A world's shapes as flat arrays for the compiled kernels, and the packing of such arrays.

:class:`GeometryBuilder` collects the polygons and circles of the walls, obstacles, robots and
blocks as the simulation builds its pymunk space, and :meth:`GeometryBuilder.build` turns them
into the arrays :mod:`._kernels` reads (:class:`Geometry`, with the broad phase's grid).
:func:`pack` lays per-reset arrays end to end in two buffers, so that a kernel takes a whole
layout in two arguments. Both sit below the simulation and the sensors, which use them: the
simulation for its shapes and command arrays, the sensor plan (:mod:`.raycast`) for its rays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

__all__ = ["counter_clockwise", "Geometry", "GeometryBuilder", "pack"]


def counter_clockwise(points: Sequence[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    """The polygon's vertices, counter-clockwise (the kernel's outward normals need it)."""
    pts = [(float(x), float(y)) for x, y in points]
    signed = sum(pts[i - 1][0] * pts[i][1] - pts[i][0] * pts[i - 1][1] for i in range(len(pts)))
    return tuple(reversed(pts)) if signed < 0 else tuple(pts)


@attrs.define
class Geometry:
    """The world's shapes as kernel arrays (see :mod:`._kernels` for the layout)."""

    poly_body: np.ndarray
    poly_start: np.ndarray
    poly_local: np.ndarray
    wverts: np.ndarray
    edges: np.ndarray
    pbound: np.ndarray
    circ_body: np.ndarray
    circ_local: np.ndarray
    wcirc: np.ndarray
    trig: np.ndarray
    box: np.ndarray
    #: the broad phase's grid ``(x0, y0, cell, nx, ny, on)`` (:mod:`._broadphase`)
    grid: np.ndarray


@attrs.define
class GeometryBuilder:
    """Collects polygons and circles, then :meth:`build` makes the arrays."""

    polys: list[tuple[int, tuple[tuple[float, float], ...]]] = attrs.field(factory=list)
    circles: list[tuple[int, tuple[float, float, float]]] = attrs.field(factory=list)

    def polygon(self, owner: int, vertices: Sequence[Sequence[float]]) -> None:
        """A convex polygon of body slot ``owner`` (body frame) or static (-1, arena frame)."""
        self.polys.append((owner, counter_clockwise(vertices)))

    def circle(self, owner: int, xyr: tuple[float, float, float]) -> None:
        """A circle ``(x, y, r)`` of body slot ``owner`` (offset in the body frame) or static."""
        self.circles.append((owner, xyr))

    def build(self, n_bodies: int, box: tuple[float, float, bool] = (0.0, 0.0, False)
              ) -> Geometry:
        """The arrays; ``box = (width, height, walls)`` describes the enclosure (owner -3)."""
        starts = [0]
        local: list[tuple[float, float]] = []
        for _owner, verts in self.polys:
            local.extend(verts)
            starts.append(len(local))
        return Geometry(
            poly_body=np.array([o for o, _ in self.polys], dtype=np.int64),
            poly_start=np.array(starts, dtype=np.int64),
            poly_local=np.array(local, dtype=np.float64).reshape(-1, 2),
            wverts=np.zeros((len(local), 2)),
            edges=np.zeros((len(local), 5)),
            pbound=np.zeros((len(self.polys), 3)),
            circ_body=np.array([o for o, _ in self.circles], dtype=np.int64),
            circ_local=np.array([c for _, c in self.circles], dtype=np.float64).reshape(-1, 3),
            wcirc=np.zeros((len(self.circles), 2)),
            trig=np.zeros((n_bodies, 2)),
            box=np.array([box[0], box[1], 1.0 if box[2] else 0.0]),
            grid=np.array(self.grid(box[0], box[1])),
        )

    def grid(self, width: float, height: float) -> tuple[float, ...]:
        """The broad phase's grid over ``0..width x 0..height`` (:mod:`._broadphase`), off
        below :attr:`GRID_MIN` shapes.

        The cell is :attr:`GRID_CELL` times the median bounding radius of the moving shapes
        (robots and blocks), so that a cell holds a shape or two at contact density, and is
        widened when the grid would have more than :attr:`GRID_CELLS_PER_SHAPE` cells per
        shape (a large, sparse arena).
        """
        n = len(self.polys) + len(self.circles)
        if n < self.GRID_MIN or not (width > 0 and height > 0):
            return (0.0, 0.0, 1.0, 1.0, 1.0, 0.0)
        radii = [max(math.hypot(x, y) for x, y in verts) for owner, verts in self.polys
                 if owner >= 0 and verts]
        radii += [math.hypot(x, y) + r for owner, (x, y, r) in self.circles if owner >= 0]
        radius = float(np.median(radii)) if radii else 0.1
        cell = max(self.GRID_CELL * radius, 1e-3)
        most = self.GRID_CELLS_PER_SHAPE * n
        if width * height / (cell * cell) > most:
            cell = math.sqrt(width * height / most)
        nx = max(1, math.ceil(width / cell))
        ny = max(1, math.ceil(height / cell))
        return (0.0, 0.0, cell, float(nx), float(ny), 1.0)

    #: shapes from which the sensors use the broad phase (below it, testing every shape is
    #: cheaper than binning them: measured with ``python -m ethogram_world2d.bench --scale``)
    GRID_MIN = 48
    #: grid cell, in median bounding radii of the moving shapes
    GRID_CELL = 3.0
    #: the most cells per shape
    GRID_CELLS_PER_SHAPE = 4


def pack(holders: Sequence[Any], names: Sequence[str]) -> tuple[np.ndarray, np.ndarray,
                                                                  np.ndarray]:
    """Lay the arrays ``names`` (attributes of the first of ``holders`` that has each) end to
    end in one float64 and one int64 buffer, and rebind each attribute to its view there, so
    that every path keeps reading and writing the same memory.

    Returns ``(floats, ints, layout)`` with ``layout[k] = (start, stop, rows, columns)`` of
    array ``names[k]`` in its buffer (:func:`._observe.observe_packed` unpacks them).
    """
    f64, i64 = np.dtype(np.float64), np.dtype(np.int64)
    found = []
    size = {f64: 0, i64: 0}
    rows = []
    for name in names:
        for holder in holders:
            arr = getattr(holder, name, None)
            if arr is not None:
                break
        else:
            raise AttributeError(f"{name}: none of the holders has it")
        dtype = arr.dtype
        if (dtype != f64 and dtype != i64) or arr.ndim not in (1, 2):
            raise TypeError(f"{name}: cannot pack a {dtype} array of {arr.ndim} dimensions")
        start = size[dtype]
        size[dtype] = start + arr.size
        shape = arr.shape
        rows.append((start, start + arr.size, shape[0], shape[1] if arr.ndim == 2 else 0))
        found.append((holder, name, arr))
    layout = np.array(rows, dtype=np.int64).reshape(len(rows), 4)
    floats = np.zeros(size[f64])
    ints = np.zeros(size[i64], dtype=np.int64)
    for (holder, name, arr), (a, b, _rows, _cols) in zip(found, rows):
        view = (floats if arr.dtype == f64 else ints)[a:b].reshape(arr.shape)
        view[...] = arr
        setattr(holder, name, view)
    return floats, ints, layout
