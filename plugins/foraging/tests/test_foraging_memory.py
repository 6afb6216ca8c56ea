"""The Pioneer's block-in-front state variable (P2 sec. 3) errs the way vision does."""

from __future__ import annotations

import numpy as np

from ethogram_foraging import SINCE_DROP_MAX, BlockMemory


def camera(block=None, home=None):
    cam = np.zeros((2, 4), np.float32)
    for row, seen in ((0, block), (1, home)):
        if seen is not None:
            cam[row] = (1.0, seen[0], seen[1], 0.3)
    return cam


def test_acquired_only_when_driving_onto_a_centred_block():
    m = BlockMemory()
    assert m.update(camera(block=(0.0, 0.18)), forward=0.0) == ""
    assert m.update(camera(block=(0.5, 0.18)), forward=0.2) == "", "off-axis"
    assert m.update(camera(block=(0.0, 0.5)), forward=0.2) == "", "too far"
    assert m.update(camera(block=(0.05, 0.18)), forward=0.2) == "acquired"
    assert m.block_in_front


def test_a_missed_frame_is_no_loss_but_a_receding_block_is():
    m = BlockMemory()
    m.update(camera(block=(0.0, 0.18)), forward=0.2)
    for _ in range(10):  # one second unseen: the camera misses blocks up to 20 % of the time
        assert m.update(camera(), forward=0.2) == ""
    assert m.block_in_front
    assert m.update(camera(block=(0.0, 0.6)), forward=-0.2) == "lost"
    assert not m.block_in_front and m.since_drop == SINCE_DROP_MAX


def test_unseen_for_long_is_lost():
    m = BlockMemory(lose_time=1.0)
    m.update(camera(block=(0.0, 0.18)), forward=0.2)
    results = [m.update(camera(), forward=0.2) for _ in range(10)]
    assert results[-1] == "lost" and results.count("lost") == 1


def test_a_loss_near_home_is_a_drop_and_starts_the_clock():
    m = BlockMemory()
    m.update(camera(block=(0.0, 0.18), home=(0.0, 0.6)), forward=0.2)
    assert m.update(camera(block=(0.0, 0.6)), forward=-0.2) == "dropped"
    assert m.since_drop == 0.0
    for _ in range(20):
        m.update(camera(), forward=0.3)
    assert abs(m.since_drop - 2.0) < 1e-9
    m.reset()
    assert not m.block_in_front and m.since_drop == SINCE_DROP_MAX
