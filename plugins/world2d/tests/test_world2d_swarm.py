"""Swarm-scale paths: placement of many robots, readings as arrays, arbiters past the fixed
buffers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ethogram import Command
from ethogram_world2d import ContactSensor, GoalBearingSensor, InfraredSensor, World
from ethogram_world2d.placement import PlacementError, free_poses, shape_distance
from ethogram_world2d.testing import ProbeBody, box_arena
from ethogram_world2d._pymunk import Batch

OBSTACLES = [{"shape": "box", "x": 4.0, "y": 4.0, "w": 2.0, "h": 0.5, "theta": 0.6},
             {"shape": "circle", "x": 1.5, "y": 6.0, "radius": 0.7},
             {"shape": "polygon", "x": 6.5, "y": 1.5, "points": [[0, 0], [1, 0.2], [0.3, 1]]}]


def test_free_poses_overlap_nothing_and_are_reproducible():
    arena = box_arena(8.0, 8.0, obstacles=OBSTACLES,
                      blocks=[{"name": "b", "x": 2.0, "y": 2.0}],
                      regions=[{"name": "home", "kind": "home", "shape": "circle", "x": 6.5,
                                "y": 6.5, "radius": 1.0}])
    radii = [0.1, 0.25] * 60  # the small ones fill the gaps between the large ones
    poses = free_poses(arena, radii, seed=3, clearance=0.05, avoid=[(1.0, 1.0, 0.5)],
                       avoid_regions=("home",))
    assert poses == arena.free_poses(radii, seed=3, clearance=0.05, avoid=[(1.0, 1.0, 0.5)],
                                     avoid_regions=("home",))
    assert poses != free_poses(arena, radii, seed=4)
    xy = np.array([(p.x, p.y) for p in poses])
    for i, (p, r) in enumerate(zip(poses, radii, strict=True)):
        assert r + 0.05 <= p.x <= 8.0 - r - 0.05 and r + 0.05 <= p.y <= 8.0 - r - 0.05
        gaps = np.hypot(*(xy - xy[i]).T) - np.array(radii) - r
        gaps[i] = np.inf
        assert (gaps >= 0.05 - 1e-9).all()
        for shape in [o.shape for o in arena.obstacles] + [b.shape for b in arena.blocks]:
            assert shape_distance(shape, np.array(p.x), np.array(p.y)) >= r + 0.05 - 1e-9
        assert math.hypot(p.x - 1.0, p.y - 1.0) >= 0.5 + r + 0.05 - 1e-9
        assert not arena.region("home").shape.contains(p.x, p.y)
        assert -math.pi <= p.theta <= math.pi


def test_free_poses_fill_a_dense_arena_and_say_how_many_fit():
    arena = box_arena(11.0, 11.0)
    assert len(free_poses(arena, [0.3] * 250)) == 250  # rejection sampling gave up at 100
    with pytest.raises(PlacementError, match=r"room for \d+ robots of radius 0.3 m .* not 1000"):
        free_poses(arena, [0.3] * 1000)
    with pytest.raises(ValueError, match="radii"):
        free_poses(arena, [0.0])


def test_shape_distance_is_zero_inside_and_euclidean_outside():
    (box, circle, tri) = [o.shape for o in box_arena(8.0, 8.0, obstacles=OBSTACLES).obstacles]
    assert shape_distance(box, np.array(4.0), np.array(4.0)) == 0.0
    assert shape_distance(circle, np.array(1.5), np.array(8.0)) == pytest.approx(1.3)
    assert shape_distance(tri, np.array(6.0), np.array(1.5)) == pytest.approx(0.5)


def _world(n=12, **kw):
    body = ProbeBody(mounted={"ir": InfraredSensor(mounts=((0.1, 0.0, 0.0), (0.0, 0.1, 1.5))),
                              "bump": ContactSensor()})
    goal = ProbeBody(mounted={"ir": InfraredSensor(), "goal": GoalBearingSensor()})
    arena = box_arena(3.0, 3.0, regions=[{"name": "goal", "kind": "goal", "shape": "circle",
                                          "x": 2.5, "y": 2.5, "radius": 0.2}])
    world = World(arena, **kw)
    for i, pose in enumerate(arena.free_poses([0.1] * n, seed=1)):
        world.add_robot(f"r{i}", goal if i == 0 else body, pose)
    world.reset(2)
    return world


def test_observe_arrays_are_observe_s_readings_in_rows():
    world = _world()
    rng = np.random.default_rng(0)
    for _ in range(5):
        world.step(rng.uniform(-0.2, 0.3, (12, 2)))
        arrays, obs = world.observe_arrays(), world.observe()
        assert list(arrays) == ["ir", "goal", "bump"]
        assert arrays["ir"].shape == (12, 2) and arrays["bump"].shape == (12, 1)
        for i, name in enumerate(world.robots):
            for key, value in obs[name].items():
                flat = np.asarray(value, dtype=np.float32).ravel()
                assert np.array_equal(arrays[key][i, :len(flat)], flat), (name, key)
        assert np.isnan(arrays["ir"][0, 1]) and np.isnan(arrays["bump"][0]).all()
        assert np.isnan(arrays["goal"][1:]).all() and not np.isnan(arrays["goal"][0]).any()


@pytest.mark.parametrize("substeps", [1, 3])
def test_arbiters_past_the_fixed_buffers_give_the_same_run(substeps, monkeypatch):
    def run(max_pairs):
        monkeypatch.setattr(Batch, "MAX_PAIRS", max_pairs)
        world = _world(20, substeps=substeps)
        assert world._batch.periodic == (max_pairs > 10**6)
        rng = np.random.default_rng(5)
        trace = []
        for _ in range(40):  # everyone drives hard: bumps and lasting contacts
            world.step([Command(*rng.uniform(-0.1, 0.4, 2)) for _ in world.robots])
            trace.append((world.pose_array.copy(), world.contact_counts(),
                          world.all_events(), world.observe_arrays()["bump"].copy()))
        return trace

    growable, fixed = run(0), run(10**9)
    assert any(sum(counts) for _, counts, _, _ in fixed)
    for (pa, ca, ea, ba), (pb, cb, eb, bb) in zip(growable, fixed, strict=True):
        assert np.array_equal(pa, pb) and ca == cb and ea == eb and np.array_equal(ba, bb, equal_nan=True)
