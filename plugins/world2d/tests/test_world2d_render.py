"""Frames without a display, snapshots that replay, labels, rays."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from ethogram import Command
from ethogram_world2d import SonarSensor, World
from ethogram_world2d.testing import ProbeBody, box_arena


def small_world():
    arena = box_arena(2.0, 1.0, blocks=[{"name": "b", "x": 1.5, "y": 0.5}], regions=[
        {"name": "home", "kind": "home", "shape": "box", "x": 0.2, "y": 0.2, "w": 0.4,
         "h": 0.4}], starts=[{"name": "s", "x": 0.5, "y": 0.5}])
    world = World(arena, render_width=200)
    world.add_robot("r", ProbeBody(mounted={"sonar": SonarSensor(mounts=[(0.1, 0.0, 0.0)])}),
                    "s")
    world.reset(0)
    return world


def test_rgb_array_frames_have_the_arena_aspect():
    world = small_world()
    frame = world.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[1] == 200 and abs(frame.shape[0] - 200 * 1.2 / 2.2) <= 1


def test_render_snapshot_replays_a_recorded_state():
    world = small_world()
    first = world.snapshot()
    json.dumps(first)  # plain data
    frame_then = world.render()
    for _ in range(10):
        world.step([Command(0.3, 0.3)])
    assert not np.array_equal(world.render(), frame_then)
    assert np.array_equal(world.render_snapshot(first), frame_then)
    assert world.snapshot()["robots"]["r"][0] > first["robots"]["r"][0]


def test_labels_and_rays_are_drawn():
    world = small_world()
    plain = world.render()
    assert not np.array_equal(world.render(labels={"r": "avoid"}), plain)
    assert not np.array_equal(world.render(rays=True), plain)
    world.set_labels({"r": "search"})
    assert not np.array_equal(world.render(), plain)
    assert not np.array_equal(world.render_snapshot(world.snapshot(), starts=True),
                              world.render_snapshot(world.snapshot()))


def test_rendering_needs_no_display(tmp_path):
    code = ("from ethogram_world2d.testing import ProbeBody, box_arena;"
            "from ethogram_world2d import SonarSensor, World;"
            "w = World(box_arena()); w.add_robot('r', ProbeBody(mounted={'s': SonarSensor()}),"
            " (1.0, 1.0, 0.0)); w.reset(0); f = w.render();"
            "import pygame; print(f.shape, pygame.display.get_init())")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "SDL_VIDEODRIVER",
                                                            "WAYLAND_DISPLAY")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True, timeout=120)
    assert "False" in out.stdout  # no display was initialised


def test_drawing_is_the_world_as_plain_vector_data():
    world = small_world()
    drawing = world.drawing()
    assert json.loads(json.dumps(drawing)) == drawing  # plain data
    x0, y0, x1, y1 = drawing["bounds"]
    assert x0 < 0 < 2.0 < x1 and y0 < 0 < 1.0 < y1
    walls = [s for s in drawing["shapes"] if s["solid"]]
    assert len(walls) == 4  # four boxes outside the floor: rays stop at their inner faces
    for wall in walls:
        xs = [p[0] for p in wall["polygon"]]
        ys = [p[1] for p in wall["polygon"]]
        assert max(xs) <= 0 or min(xs) >= 2.0 or max(ys) <= 0 or min(ys) >= 1.0
    home = next(s for s in drawing["shapes"] if s.get("name") == "home")
    assert not home["solid"] and sorted(map(tuple, home["polygon"])) == [
        (0.0, 0.0), (0.0, 0.4), (0.4, 0.0), (0.4, 0.4)]
    robot = drawing["robots"]["r"]
    assert robot["radius"] > 0 and robot["color"].startswith("#")
    # the sonar's beam is a fan of rays from its mount: every ray of the sensor plan
    assert len(robot["rays"]) == len(world._plan_data.ray_robot) > 1
    assert {tuple(r[:2]) for r in robot["rays"]} == {(0.1, 0.0)}
    assert 0.0 in [r[2] for r in robot["rays"]] and all(r[3] > 0 for r in robot["rays"])
    assert len(drawing["blocks"]) == 1 and drawing["blocks"][0]["color"].startswith("#")
