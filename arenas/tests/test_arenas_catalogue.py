"""The arena catalogue: registered, valid, and what the papers describe."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ethogram.testing import check_registered
from ethogram_arenas import ARENAS, path

NAMES = ["khepera-free", "khepera-goal", "pen-center", "pen-corners", "pen-divided",
         "pen-multi", "swarm-10", "swarm-100", "swarm-32"]
FOOT = 0.3048
Arena = pytest.importorskip("ethogram_world2d").Arena


def test_every_arena_is_registered(ethogram_installed_pm):
    assert ethogram_installed_pm.arenas.by_plugin("arenas") == NAMES
    assert sorted(ARENAS) == NAMES
    for name in NAMES:
        check_registered(ethogram_installed_pm, "arena", name)
        assert ethogram_installed_pm.arenas.get(name) == path(name)


@pytest.mark.parametrize("name", NAMES)
def test_arenas_load_and_starts_are_clear(name):
    arena = Arena.from_toml(path(name))
    assert arena.name == name and arena.source
    for start in arena.starts:
        for thing in [o.shape for o in arena.obstacles] + [b.shape for b in arena.blocks]:
            xmin, ymin, xmax, ymax = thing.bounds()
            nearest = (min(max(start.x, xmin), xmax), min(max(start.y, ymin), ymax))
            assert math.dist(nearest, (start.x, start.y)) >= min(start.radius, 0.03), (
                name, start.name)
        for region in arena.regions_of("dark"):
            assert not region.shape.contains(start.x, start.y), (name, start.name)


@pytest.mark.parametrize("name", [n for n in NAMES if n.startswith("pen")])
def test_the_pen_is_twelve_by_eleven_feet(name):
    arena = Arena.from_toml(path(name))
    assert arena.width == pytest.approx(12 * FOOT) and arena.height == pytest.approx(11 * FOOT)
    assert [r.name for r in arena.regions_of("home")] == ["home"]
    assert [lm.cls for lm in arena.landmarks] == ["home"]  # the green cylinder
    assert {"pioneer_0", "pioneer_1", "r1_0", "r1_1", "r1_2"} <= {s.name for s in arena.starts}


def test_pen_configurations():
    corners = Arena.from_toml(path("pen-corners"))
    assert len(corners.blocks) == 3
    home = corners.region("home").shape
    for b in corners.blocks:  # three corners, none of them home's
        assert min(b.shape.x, corners.width - b.shape.x) < 0.5
        assert min(b.shape.y, corners.height - b.shape.y) < 0.5
        assert not home.contains(b.shape.x, b.shape.y)
    centre = Arena.from_toml(path("pen-center"))
    (block,) = centre.blocks
    assert (block.shape.x, block.shape.y) == pytest.approx((centre.width / 2, centre.height / 2))
    divided = Arena.from_toml(path("pen-divided"))
    assert divided.obstacles and all(abs(o.shape.x - divided.width / 2) < 1e-6
                                     for o in divided.obstacles)
    (block,) = divided.blocks
    assert block.shape.x > divided.width / 2  # opposite home, across the boxes
    # a passage at the top, and the block seen from the corner above home past the boxes'
    # end (P2 sec. 4.1: the robot sees it from its 3rd corner until it hits the boxes)
    top = max(o.shape.bounds()[3] for o in divided.obstacles)
    assert 1.0 < divided.height - top < 1.5
    corner = (0.4, divided.height - 0.4)
    sight = [(corner[0] + (block.shape.x - corner[0]) * k / 200,
              corner[1] + (block.shape.y - corner[1]) * k / 200) for k in range(201)]
    assert not any(o.shape.contains(x, y) for o in divided.obstacles for x, y in sight)
    assert any(abs(x - divided.width / 2) < 0.15 and y - top < 0.1 for x, y in sight)
    multi = Arena.from_toml(path("pen-multi"))
    (block,) = multi.blocks
    dark = multi.regions_of("dark")
    assert len(dark) == 3
    assert any(r.shape.contains(block.shape.x, block.shape.y) for r in dark)  # around the block
    assert any(r.shape.contains(0.3, 0.3) for r in dark)  # around home
    assert any(r.shape.contains(multi.width - 0.1, multi.height - 0.1) for r in dark)  # corner


def test_khepera_arenas():
    free = Arena.from_toml(path("khepera-free"))
    assert free.width == free.height == 1.0 and free.obstacles
    assert {"free", "near_wall"} <= {s.name for s in free.starts}
    goal = Arena.from_toml(path("khepera-goal"))
    start, target = goal.start("start"), goal.region("goal").shape
    assert start.x < 0.3 and start.y < 0.3 and target.x > 0.7 and target.y > 0.7
    # something blocks the straight line from start to goal (Fig. 7)
    blocked = False
    for k in range(101):
        x = start.x + (target.x - start.x) * k / 100
        y = start.y + (target.y - start.y) * k / 100
        blocked |= any(o.shape.contains(x, y) for o in goal.obstacles)
    assert blocked


def test_each_arena_has_a_picture_in_the_docs():
    images = Path(__file__).resolve().parents[2] / "docs" / "images" / "arenas"
    if not images.is_dir():
        pytest.skip("not in a source checkout")
    assert sorted(p.stem for p in images.glob("*.png")) == NAMES


@pytest.mark.parametrize("name", [n for n in NAMES if n.startswith("swarm")])
def test_swarm_members_are_the_generator_s_output_and_hold_a_robot_per_square_metre(name):
    swarm = pytest.importorskip("ethogram_world2d.swarm")
    assert path(name).read_text() == swarm.member_toml(name)
    arena = Arena.from_toml(path(name))
    params = swarm.MEMBERS[name]
    assert arena.width == arena.height == params["side"]
    assert len(arena.regions_of("home")) == params["homes"] == len(arena.landmarks)
    assert len(arena.blocks) == params["blocks"]
    covered = sum(o.shape.area for o in arena.obstacles)
    assert covered >= params["obstacle_density"] * params["side"] ** 2
    poses = arena.free_poses([0.18] * int(params["side"] ** 2), seed=1)
    assert len(poses) == int(params["side"] ** 2)
