"""check_scene: the Gymnasium checker plus ethogram's scene conventions, each rule able to fail."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from ethogram.errors import ConformanceError
from ethogram.testing import check_scene


class Line(gymnasium.Env):
    """A point on a line; options break one convention each."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, render_mode=None, events=("moved",), unseeded=False, wrong_frame=False):
        self.render_mode = render_mode
        self.observation_space = gymnasium.spaces.Box(-10.0, 10.0, (1,), np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.events, self.unseeded, self.wrong_frame = events, unseeded, wrong_frame
        self.x = 0.0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        rng = np.random.default_rng() if self.unseeded else self.np_random
        self.x = float(rng.uniform(-1, 1))
        return np.array([self.x], np.float32), {}

    def step(self, action):
        self.x = float(np.clip(self.x + float(action[0]), -10, 10))
        return np.array([self.x], np.float32), 0.0, False, False, {"events": self.events}

    def snapshot(self):
        return {"x": self.x}

    def _draw(self, x):
        frame = np.zeros((4, 21, 3), np.uint8)
        frame[:, int(round(x)) + 10] = 255
        return frame

    def render_snapshot(self, snapshot, labels=None):
        frame = self._draw(snapshot["x"])
        if self.wrong_frame:
            frame[0, 0] = 1
        return frame

    def render(self):
        return self._draw(self.x)


def test_a_conforming_scene_passes():
    check_scene(Line, "line")


@pytest.mark.parametrize("kwargs, rule", [
    ({"events": ["moved"]}, "must be a tuple of event names"),
    ({"unseeded": True}, "(Deterministic|gave different observations)"),
    ({"wrong_frame": True}, r"differs from render\(\)"),
])
def test_each_convention_can_fail(kwargs, rule):
    with pytest.raises(ConformanceError, match=rule):
        check_scene(Line, "line", kwargs=kwargs)


def test_a_factory_that_fails_is_reported_by_name():
    def broken(**kw):
        raise ValueError("needs an arena")

    with pytest.raises(ConformanceError, match="scene broken: the factory failed"):
        check_scene(broken, "broken")
