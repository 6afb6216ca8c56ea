"""The grid domains render RGB frames, so that Gymnasium's RecordVideo records them."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import ethogram_reinforcement  # noqa: F401 - registers the ids
from ethogram_reinforcement.envs._frame import CELL, PALETTE

GRIDS = ["ethogram/GridWorld-v0", "ethogram/MultiGoalGrid-v0"]


@pytest.mark.parametrize("env_id", GRIDS)
def test_rgb_frames_match_the_text(env_id):
    text_env = gymnasium.make(env_id, render_mode="ansi")
    rgb_env = gymnasium.make(env_id, render_mode="rgb_array")
    text_env.reset(seed=0)
    rgb_env.reset(seed=0)
    rows = text_env.render().splitlines()
    frame = rgb_env.render()
    assert frame.shape == (len(rows) * CELL, len(rows[0]) * CELL, 3) and frame.dtype == np.uint8
    i, j = next((i, r.index("@")) for i, r in enumerate(rows) if "@" in r)
    assert tuple(frame[i * CELL + CELL // 2, j * CELL + CELL // 2]) == PALETTE["@"]


def test_record_video_writes_a_video(tmp_path):
    pytest.importorskip("moviepy", reason="RecordVideo needs moviepy (the rl dependency group)")
    env = gymnasium.wrappers.RecordVideo(
        gymnasium.make("ethogram/GridWorld-v0", render_mode="rgb_array"), str(tmp_path),
        episode_trigger=lambda k: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(20):
        _o, _r, terminated, truncated, _i = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 0
