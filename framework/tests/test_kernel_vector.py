"""ethogram.vector: Dict spaces as flat [0, 1] vectors; unit action boxes."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from ethogram.vector import VectorLayout, check_rl_options, from_unit, unit_box

SPACE = gymnasium.spaces.Dict({
    "range": gymnasium.spaces.Box(0.0, 2.0, (3,), np.float32),
    "bump": gymnasium.spaces.Discrete(2),
    "far": gymnasium.spaces.Box(0.0, np.inf, (1,), np.float32),
    "angle": gymnasium.spaces.Box(-np.pi, np.pi, (), np.float64),
})


def test_layout_names_scales_and_pads():
    layout = VectorLayout(SPACE, caps={"far": (0.0, 10.0)}, size=9)
    # gymnasium sorts Dict keys: the layout follows the space's own order
    assert layout.names() == ("angle", "bump", "far", "range[0]", "range[1]", "range[2]",
                              "pad[0]", "pad[1]", "pad[2]")
    assert layout.space == gymnasium.spaces.Box(0.0, 1.0, (9,), np.float32)
    assert layout.length == 6
    v = layout.encode({"range": np.array([0.0, 1.0, 2.0]), "bump": 1,
                       "far": np.array([25.0]), "angle": np.array(0.0)})
    np.testing.assert_allclose(v, [0.5, 1.0, 1.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0])
    assert v.dtype == np.float32 and layout.space.contains(v)


def test_infinite_bounds_need_a_cap():
    with pytest.raises(ValueError, match=r"observation key 'far': infinite bounds; give a cap"):
        VectorLayout(SPACE)


def test_padding_shorter_than_the_entries_is_an_error():
    with pytest.raises(ValueError, match="size: 3 is shorter than the 6 entries"):
        VectorLayout(SPACE, caps={"far": (0, 1)}, size=3)


def test_unit_actions_map_back_to_the_native_box():
    native = gymnasium.spaces.Box(-0.5, 0.5, (2,), np.float32)
    assert unit_box(native) == gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32)
    np.testing.assert_allclose(from_unit([-1.0, 0.5], native), [-0.5, 0.25])
    np.testing.assert_allclose(from_unit([3.0, -3.0], native), [0.5, -0.5])  # clipped


def test_options_are_checked():
    assert check_rl_options("dict", "native", "sparse") is False
    assert check_rl_options("vector", "native", "sparse") is True
    with pytest.raises(ValueError, match="reward: 'dense'; use one of 'sparse', 'shaped'"):
        check_rl_options("dict", "native", "dense")
