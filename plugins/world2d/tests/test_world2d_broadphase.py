"""The sensors' broad phase (a uniform grid) gives the readings of the all-shapes path, bit for
bit, and both stay within rounding of the pymunk reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram_world2d import (
    BlobCamera,
    ContactSensor,
    FloorSensor,
    InfraredSensor,
    SonarSensor,
    World,
)
from ethogram_world2d import _broadphase as bp
from ethogram_world2d.geometry import GeometryBuilder
from ethogram_world2d.testing import ProbeBody, box_arena

#: obstacles of every shape, blocks of both kinds, a camera landmark and a dark floor patch
ARENA = dict(
    obstacles=[{"shape": "box", "x": 1.1, "y": 2.1, "w": 0.5, "h": 0.1, "theta": 0.4},
               {"shape": "circle", "x": 2.3, "y": 0.9, "radius": 0.2},
               {"shape": "polygon", "x": 0.6, "y": 0.7,
                "points": [[0, 0], [0.3, 0.05], [0.1, 0.25]]}],
    blocks=[{"name": f"box_{k}", "x": 0.5 + 0.6 * k, "y": 1.5, "w": 0.12, "h": 0.12,
             "theta": 0.3 * k} for k in range(4)]
    + [{"name": f"disc_{k}", "shape": "circle", "x": 0.8 + 0.7 * k, "y": 2.6, "radius": 0.07}
       for k in range(3)],
    landmarks=[{"name": "home", "class": "home", "x": 0.2, "y": 0.2}],
    regions=[{"name": "dark", "kind": "dark", "shape": "circle", "x": 1.5, "y": 1.5,
              "radius": 0.6}],
)


def body(polygon, classes=("block", "home", "robot")):
    """Long IR rings, sonars, a camera (that sees robots), a bumper and a floor sensor."""
    rays = [(0.1 * math.cos(a), 0.1 * math.sin(a), a)
            for a in np.linspace(-math.pi, math.pi, 6, endpoint=False)]
    sensors = {"ir": InfraredSensor(mounts=rays, d_max=0.7),
               "sonar": SonarSensor(mounts=rays[::2], r_max=2.5),
               "cam": BlobCamera(classes=classes, fov=1.5, range=2.0),
               "bump": ContactSensor(arc=math.pi), "floor": FloorSensor(mount=(0.1, 0.0))}
    if polygon:
        return ProbeBody(mounted=sensors, radius=0.13,
                         footprint=((-0.1, -0.08), (0.1, -0.08), (0.12, 0.0), (0.1, 0.08),
                                    (-0.1, 0.08)))
    return ProbeBody(mounted=sensors, radius=0.1)


def assert_same_observations(fast, slow):
    for name in fast:
        for key in fast[name]:
            a = np.asarray(fast[name][key], dtype=np.float64)
            b = np.asarray(slow[name][key], dtype=np.float64)
            assert a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-6), (name, key)


def crowd(seed, n, grid, monkeypatch, walls=True, side=3.0, classes=("block", "home", "robot")):
    """``n`` robots of both footprints at random in ``ARENA``, the grid forced on or off."""
    monkeypatch.setattr(GeometryBuilder, "GRID_MIN", 0 if grid else 10**9)
    rng = np.random.default_rng(seed)
    arena = box_arena(side, side, **ARENA)
    if not walls:
        arena = arena.__class__(**{**{f: getattr(arena, f) for f in (
            "name", "width", "height", "obstacles", "blocks", "regions", "landmarks")},
            "walls": False})
    world = World(arena)
    for i in range(n):
        world.add_robot(f"r{i}", body(i % 2 == 1, classes),
                        (rng.uniform(0.2, side - 0.2), rng.uniform(0.2, side - 0.2),
                         rng.uniform(-3, 3)))
    world.reset(seed)
    assert world._geometry.grid[5] == (1.0 if grid else 0.0)
    return world


def observations_equal_bit_for_bit(a, b):
    assert a.keys() == b.keys()
    for name in a:
        for key in a[name]:
            x, y = np.asarray(a[name][key]), np.asarray(b[name][key])
            assert x.shape == y.shape and np.array_equal(x, y), (name, key, x, y)


@pytest.mark.parametrize("seed", range(3))
def test_grid_readings_equal_the_all_shapes_path_bit_for_bit(seed, monkeypatch):
    # long IR, sonars, a camera seeing blocks, home and robots, floor and contact sensors
    worlds = [crowd(seed, 12, grid, monkeypatch) for grid in (False, True)]
    rng = np.random.default_rng(seed + 10)
    for _ in range(25):
        commands = [Command(*rng.uniform(-0.2, 0.4, 2)) for _ in range(12)]
        for w in worlds:
            w.step(commands)
        observations_equal_bit_for_bit(worlds[0].observe(), worlds[1].observe())
    seen = [obs["cam"][:, 0].any() for obs in worlds[1].observe().values()]
    assert any(seen)  # the cameras did see something through the grid


def step_alike(worlds, n, seed, steps):
    """Step the worlds with the same random commands, their observations equal each step."""
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        commands = [Command(*rng.uniform(-0.2, 0.4, 2)) for _ in range(n)]
        for w in worlds:
            w.step(commands)
        observations_equal_bit_for_bit(worlds[0].observe(), worlds[1].observe())


def test_staged_walks_read_as_whole_walks_in_a_crowd(monkeypatch):
    # 80 robots in 8 m x 8 m: the 2.5 m sonars walk out in several stages (the grid's cell is
    # about 0.4 m) and most stop early; every reading must still be the all-shapes one
    from ethogram_world2d._broadphase import STAGE_CELLS

    worlds = [crowd(4, 80, grid, monkeypatch, side=8.0) for grid in (False, True)]
    assert 2.5 > 2 * STAGE_CELLS * worlds[1]._geometry.grid[2]  # three stages or more
    step_alike(worlds, 80, seed=14, steps=6)


def test_cameras_through_the_grid_skip_the_classes_none_looks_for(monkeypatch):
    # the robots are targets, but no camera looks for them: the grid leaves them unbinned
    worlds = [crowd(5, 40, grid, monkeypatch, side=5.0, classes=("block", "home"))
              for grid in (False, True)]
    step_alike(worlds, 40, seed=15, steps=8)
    assert any(obs["cam"][:, 0].any() for obs in worlds[1].observe().values())


def test_grid_readings_equal_the_pymunk_reference(monkeypatch):
    world = crowd(4, 10, True, monkeypatch)
    rng = np.random.default_rng(3)
    for _ in range(15):
        world.step([Command(*rng.uniform(-0.2, 0.4, 2)) for _ in world.robots])
        assert_same_observations(world.observe(), world.observe(reference=True))


def test_grid_finds_shapes_outside_the_arena(monkeypatch):
    # no walls: robots placed past the edges sit in the clamped border cells
    worlds = [crowd(5, 8, grid, monkeypatch, walls=False) for grid in (False, True)]
    for w in worlds:
        for k, name in enumerate(w.robots[:4]):
            w.set_pose(name, (-0.4 - 0.3 * k, 3.5 + 0.2 * k, 0.5 * k))
    observations_equal_bit_for_bit(worlds[0].observe(), worlds[1].observe())


def test_walk_visits_every_cell_a_segment_crosses():
    grid = np.array([-1.0, 0.5, 0.37, 13.0, 9.0, 1.0])
    cells = np.empty(13 * 9, dtype=np.int64)
    rng = np.random.default_rng(0)
    for _ in range(300):
        ax, bx = rng.uniform(-3, 6, 2)
        ay, by = rng.uniform(-2, 5, 2)
        if rng.random() < 0.2:  # axis-aligned segments and segments on cell lines
            by = ay = 0.5 + 0.37 * int(rng.integers(0, 9))
        n = bp.walk(ax, ay, bx, by, grid, cells)
        found = set(cells[:n].tolist())
        assert len(found) == n  # each cell once
        for t in np.linspace(0.0, 1.0, 400):
            x, y = ax + t * (bx - ax), ay + t * (by - ay)
            ix = min(12, max(0, math.floor((x + 1.0) / 0.37)))
            iy = min(8, max(0, math.floor((y - 0.5) / 0.37)))
            assert iy * 13 + ix in found


def test_build_bins_each_shape_in_every_cell_of_its_box(monkeypatch):
    world = crowd(1, 12, True, monkeypatch)
    g = world._geometry
    start, items = bp.build(g.grid, g.poly_start, g.wverts, len(g.poly_body), g.wcirc,
                            g.circ_local, len(g.circ_body))
    x0, y0, cell, nx, ny = g.grid[0], g.grid[1], g.grid[2], int(g.grid[3]), int(g.grid[4])
    n_poly = len(g.poly_body)
    for it in range(n_poly + len(g.circ_body)):
        if it < n_poly:
            v = g.wverts[g.poly_start[it]:g.poly_start[it + 1]]
            lo, hi = v.min(axis=0), v.max(axis=0)
        else:
            c, r = g.wcirc[it - n_poly], g.circ_local[it - n_poly, 2]
            lo, hi = c - r, c + r
        for x in np.linspace(lo[0], hi[0], 7):
            for y in np.linspace(lo[1], hi[1], 7):
                ix = min(nx - 1, max(0, math.floor((x - x0) / cell)))
                iy = min(ny - 1, max(0, math.floor((y - y0) / cell)))
                cell_items = items[start[iy * nx + ix]:start[iy * nx + ix + 1]]
                assert it in cell_items


def test_grid_is_off_for_few_shapes_and_sized_for_many():
    few = GeometryBuilder()
    few.circle(0, (0.0, 0.0, 0.1))
    assert few.grid(10.0, 10.0)[5] == 0.0
    many = GeometryBuilder()
    for i in range(GeometryBuilder.GRID_MIN):
        many.circle(i, (0.0, 0.0, 0.2))
    x0, y0, cell, nx, ny, on = many.grid(100.0, 50.0)
    assert on == 1.0 and nx * cell >= 100.0 and ny * cell >= 50.0
    assert nx * ny <= GeometryBuilder.GRID_CELLS_PER_SHAPE * GeometryBuilder.GRID_MIN + nx + ny


def test_two_threads_cast_the_same_readings_as_one():
    import numba

    from ethogram_world2d import _broadphase
    from ethogram_world2d.scaling import r1_class_body, swarm_world

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread here (NUMBA_NUM_THREADS)")
    world = swarm_world(r1_class_body, 700)  # 2,100 IR readings: the threaded cast
    assert len(world._plan_data.rd_first) >= _broadphase.THREADS_MIN
    rng = np.random.default_rng(4)
    for _ in range(3):
        world.step(rng.uniform(-0.1, 0.25, (700, 2)))
    saved = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = world.observe_arrays()
        numba.set_num_threads(2)
        two = world.observe_arrays()
    finally:
        numba.set_num_threads(saved)
    assert one.keys() == two.keys()
    for key in one:
        assert np.array_equal(one[key], two[key], equal_nan=True), key
    assert np.isfinite(one["ir"]).all() and (one["ir"] > 0).any()
