"""The Pioneer's block-in-front state variable (P2 sec. 3) errs the way vision does."""

from __future__ import annotations

import numpy as np

from ethogram_foraging import SINCE_DROP_MAX, BlockMemory
from ethogram_foraging._memory import CHANGES, BlockMemories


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


def test_a_reading_as_float32_or_as_its_python_float_gives_the_same_answers():
    """The swarm path hands the memory lists of Python floats (the float32 readings'
    values): every threshold must answer as for the float32 reading, also on its edge."""
    import numpy as np

    from ethogram_foraging._memory import BlockMemory

    rng = np.random.default_rng(0)
    edges = np.float32([0.22, 0.3, -0.3, 0.42, 0.5, -0.5, 1.0])
    as_float32, as_list = BlockMemory(), BlockMemory()
    for _ in range(3000):
        camera = np.zeros((2, 4), np.float32)
        camera[:, 0] = rng.random(2) < 0.8
        camera[:, 1] = rng.choice(edges) if rng.random() < 0.5 else rng.uniform(-0.6, 0.6)
        camera[:, 2] = rng.choice(edges) if rng.random() < 0.5 else rng.uniform(0.1, 1.2)
        forward = float(rng.uniform(-0.1, 0.3))
        assert as_float32.update(camera, forward) == as_list.update(camera.tolist(), forward)
        assert (as_float32.block_in_front, as_float32.since_drop) == (as_list.block_in_front,
                                                                      as_list.since_drop)


def test_the_memories_as_arrays_change_as_each_memory_does():
    """BlockMemories (the swarm path) against a BlockMemory per row: the same change and the
    same state after every update, through acquisitions, misses, losses and drops, with
    readings on the limits (float32) and state written back and read again midway."""
    rng = np.random.default_rng(3)
    k = 64
    alone = [BlockMemory() for _ in range(k)]
    together = BlockMemories([BlockMemory() for _ in range(k)])
    limits = np.array(alone[0]._limits, np.float32)
    seen = set()
    for step in range(400):
        cameras = np.zeros((k, 2, 4), np.float32)
        for row in (0, 1):
            shown = rng.random(k) < (0.7 if row == 0 else 0.05)
            cameras[shown, row, 0] = 1.0
            cameras[:, row, 1] = rng.choice(np.r_[limits[[2, 4]], -limits[[2, 4]],
                                                  rng.uniform(-0.8, 0.8, 6)], k)
            cameras[:, row, 2] = rng.choice(np.r_[limits, rng.uniform(0.1, 1.5, 6)], k)
        forward = rng.choice([-0.1, 0.0, 0.02, 0.2], k)
        changes = together.update(cameras, forward)
        assert changes.dtype == np.int8
        want = [m.update(cameras[r], float(forward[r])) for r, m in enumerate(alone)]
        assert [CHANGES[c] for c in changes.tolist()] == want, step
        seen.update(want)
        if step % 50 == 49:  # the instances get the state and give it back
            together.store()
            for a, b in zip(alone, together.memories, strict=True):
                assert repr(a) == repr(b)
            together.load()
    assert seen == set(CHANGES)


def test_memories_as_arrays_need_equal_parameters():
    import pytest

    with pytest.raises(ValueError, match="parameters"):
        BlockMemories([BlockMemory(), BlockMemory(lose_time=1.0)])
