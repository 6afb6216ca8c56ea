"""The configuration each learner ships per scene (``scenes.toml``, Learner.settings_for)."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram_reinforcement import MonolithicQ, QLearner, StatisticalPlanner
from ethogram_reinforcement._settings import _table, scene_settings
from ethogram_reinforcement.social import ExternalCriticQ, WatchingQ

FORAGER = {"block_in_front": 0, "camera": np.zeros((2, 4), np.float32),
           "sonar": np.full(7, 2.0, np.float32), "bump": 0}


def test_every_learner_named_in_the_file_is_one_of_the_plugin():
    from ethogram_reinforcement import _plugin

    class Collect(list):
        def add(self, cls, name=None):
            self.append(name or cls.name)

    names = Collect()
    _plugin.ethogram_register_learners(names)
    for scene, table in _table().items():
        for learner in table:
            if learner != "observes":
                assert learner in names, f"{scene}.{learner}"


def test_the_q_family_gets_a_discretiser_that_tells_situations_apart():
    q = QLearner.settings_for("foraging", FORAGER)
    mono = MonolithicQ.settings_for("foraging", FORAGER)
    assert q["state"] and mono["goals"] == ["block_in_front"]
    learner = QLearner(**q)
    learner.bind(("observe", "rest"))
    learner.reset(np.random.default_rng(0))
    near = {**FORAGER, "sonar": np.full(7, 0.3, np.float32)}
    seen = {**FORAGER, "camera": np.array([[1, 0, 1, 0.1], [0, 0, 0, 0]], np.float32)}
    states = {learner._disc(o) for o in (FORAGER, near, seen)}
    assert len(states) == 3      # the default (no discretiser) sees one state
    assert StatisticalPlanner.settings_for("foraging", FORAGER)["state"]


def test_no_settings_for_another_scene_or_observation_layout():
    assert QLearner.settings_for("navigation", FORAGER) is None
    assert QLearner.settings_for("foraging", {"x": 0.0}) is None      # not the forager's keys
    assert scene_settings("nobody", "foraging", FORAGER) is None


def test_a_learner_that_cannot_learn_in_the_scene_says_why():
    with pytest.raises(ValueError, match="no external critic"):
        ExternalCriticQ.settings_for("foraging", FORAGER)
    with pytest.raises(ValueError, match="no watched transitions"):
        WatchingQ.settings_for("foraging", FORAGER)


@pytest.mark.parametrize(("text", "message"), [
    ("[foraging\n", "ethogram-reinforcement's scenes.toml is not valid TOML"),
    ("foraging = 5\n", r"scenes.toml: \[foraging\] must be a table whose 'observes' is a list"),
    ("[foraging]\nobserves = \"camera\"\n", r"\[foraging\] must be a table whose 'observes'"),
    ("[foraging]\nq_learning = 5\n", r"\[foraging.q_learning\] must be a table of the learner"),
])
def test_a_damaged_scenes_file_is_a_reason_naming_it(monkeypatch, tmp_path, text, message):
    """What ``compare`` lists as the reason the learner is skipped (a ValueError from
    settings_for), not a traceback."""
    from ethogram_reinforcement import _settings

    (tmp_path / "scenes.toml").write_text(text)
    monkeypatch.setattr(_settings, "files", lambda package: tmp_path)
    _table.cache_clear()
    try:
        with pytest.raises(ValueError, match=message):
            QLearner.settings_for("foraging", FORAGER)
    finally:
        _table.cache_clear()
