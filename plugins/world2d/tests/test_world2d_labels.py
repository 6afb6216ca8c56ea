"""Labels inside the frame, in a box readable on any floor, naming the robot; groups apart."""

from __future__ import annotations

import numpy as np

from ethogram_world2d import World
from ethogram_world2d.render import _LABEL_BOX, PALETTE, group_colours
from ethogram_world2d.testing import ProbeBody, box_arena


def corner_world(names=("scout_0", "scout_1", "other_0")):
    arena = box_arena(2.0, 1.0, regions=[
        {"name": "dark", "kind": "dark", "shape": "box", "x": 1.5, "y": 0.5, "w": 1.0,
         "h": 1.0}], starts=[{"name": "tr", "x": 1.8, "y": 0.8},
                             {"name": "bl", "x": 0.25, "y": 0.25},
                             {"name": "mid", "x": 1.0, "y": 0.5}])
    world = World(arena, render_width=240)
    for name, start in zip(names, ("tr", "bl", "mid")):
        world.add_robot(name, ProbeBody(), start)
    world.reset(0)
    return world


def test_labels_stay_inside_the_frame_in_a_light_box_and_name_the_robot():
    world = corner_world()
    text = "a-long-behavior-name"
    frame = world.render(labels={n: text for n in world.robots})
    boxes = world._renderer.label_boxes
    assert set(boxes) == set(world.robots)
    height, width = frame.shape[:2]
    for name, box in boxes.items():
        assert 0 <= box.left and box.right <= width and 0 <= box.top and box.bottom <= height
        inside = frame[box.top + 1:box.bottom - 1, box.left + 1:box.right - 1]
        light = np.all(inside == _LABEL_BOX, axis=-1).mean()
        assert light > 0.5, f"{name}: label box is not a light box ({light:.0%} light)"
        dark_text = np.all(inside < 120, axis=-1).any()
        assert dark_text, f"{name}: no dark text in its box"
    # the robot in the top-right corner: its label was pushed left, not clipped
    corner = boxes["scout_0"]
    assert corner.right == width or corner.top == 0
    assert corner.width > 60  # the robot's name and the behavior, not a clipped stub


def test_groups_of_the_same_body_get_different_colours():
    colours = group_colours({"a_0": (1, 2, 3), "a_1": (1, 2, 3), "b_0": (1, 2, 3),
                             "c_0": (9, 9, 9)})
    assert colours["a_0"] == colours["a_1"] == (1, 2, 3)
    assert colours["b_0"] == PALETTE[0] and colours["c_0"] == (9, 9, 9)
    world = corner_world()
    world.render()
    drawn = world._renderer.colours()
    assert drawn["scout_0"] == drawn["scout_1"] != drawn["other_0"]
