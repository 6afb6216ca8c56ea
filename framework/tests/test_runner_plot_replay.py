"""``ethogram plot`` and ``ethogram replay``: PNG curves, plugin figures, GIF/PNG re-renders."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.errors import UserError
from ethogram.runner import commands, run_experiment
from ethogram.runner.plot import plot_run
from ethogram.runner.replay import render_frames, replay
from ethogram.runner.sweep import PluginFile
from ethogram.spec import ExperimentSpec

pytest.importorskip("matplotlib")
iio = pytest.importorskip("imageio.v3")

from .conftest import TOY_FILE, load_toy

toy = load_toy()
RECORDED = """
[record]
snapshots = [1]

[[schedule]]
trial = 1
scene = { goal = 2.0 }
"""


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(toy.PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return ethogram_pm


@pytest.fixture
def run(tmp_path, pm):
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path, trials=3, extra=RECORDED), pm)
    run_experiment(spec, pm, tmp_path / "run")
    return tmp_path / "run"


def is_png(path: Path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_draws_learning_curves_and_asks_plugins_for_theirs(run, pm, tmp_path):
    seen = {}

    class Figures:
        @hookimpl
        def ethogram_figures(self, run_dir, out_dir, metadata):
            seen["args"] = (run_dir, out_dir, metadata["name"])
            checkpoint = json.loads((run_dir / "checkpoints" / "seed-0-trial-2.json").read_text())
            path = out_dir / "choices.png"
            counts = checkpoint["learners"]["walker_0"]["pick"]["counts"]
            image = np.zeros((4, 4 * max(1, len(counts)), 3), dtype=np.uint8)
            iio.imwrite(path, image)
            return [path]

    class Silent:
        @hookimpl
        def ethogram_figures(self, run_dir, out_dir, metadata):
            return None  # a plugin that recognises nothing in this run

    pm.add_plugin(Figures(), "figures")
    pm.add_plugin(Silent(), "silent")
    written = plot_run(run, pm=pm)
    names = sorted(p.name for p in written)
    assert "learning-events_delivered.png" in names and "learning-reward.png" in names
    assert "learning-cycles.png" not in names  # constant: no curve
    assert "choices.png" in names
    assert seen["args"] == (run, run / "figures", "toy")
    assert all(is_png(p) for p in written)


def test_plot_of_an_empty_or_missing_run_is_a_clear_error(tmp_path, pm):
    with pytest.raises(UserError, match="not a run directory"):
        plot_run(tmp_path, pm=pm)


def test_replay_renders_every_recorded_cycle_with_the_behavior_in_control(run, pm, tmp_path):
    frames, seconds = render_frames(run, 1, pm=pm)
    assert len(frames) == 61 and seconds == pytest.approx(0.1)  # reset + 60 cycles
    lines = (run / "snapshots" / "seed-0" / "trial-1.jsonl").read_text().splitlines()
    header, first, later = (json.loads(x) for x in (lines[0], lines[1], lines[20]))
    assert header["kwargs"]["goal"] == 2.0  # the schedule's conditions of that trial
    assert first["labels"] == {} and set(later["labels"]) == {"walker_0", "walker_1"}
    assert set(later["labels"].values()) <= {"forward", "back", "dash", "wait"}
    # the toy scene colours each robot by its label: frames show the behavior in control
    scene = toy.ToyLine(robots={"walker": ("walker", 2)}, goal=2.0)
    expected = scene.render_snapshot(later["snapshot"], labels=later["labels"])
    assert np.array_equal(frames[19], expected)
    out = replay(run, 1, tmp_path / "t.gif", pm=pm)
    gif = iio.imread(out)
    # Pillow merges identical consecutive frames (adding up their durations)
    assert 1 < gif.shape[0] <= 61 and gif.shape[1:3] == frames[0].shape[:2]
    assert np.array_equal(gif[0][..., :3], frames[0])
    png = replay(run, 1, tmp_path / "t.png", frame=5, pm=pm)
    assert np.array_equal(iio.imread(png)[..., :3], frames[5])


@pytest.mark.parametrize(("argv", "message"), [
    (["--trial", "2", "--out", "x.gif"], "no snapshots of trial 2 .*recorded trials of seed 0: "
                                         r"\[1\]\); add \[record\] snapshots = \[2\]"),
    (["--trial", "1", "--out", "x.avi"],
     "cannot write .avi; give a file ending in .gif, .mp4, .png"),
    (["--trial", "1", "--seed", "9", "--out", "x.gif"], r"--seed 9: the run has seeds \[0, 1\]"),
    (["--trial", "1", "--out", "x.png", "--frame", "500"], "--frame 500: the trial has 61 frames"),
])
def test_replay_bad_input_is_one_line_exit_2(run, tmp_path, monkeypatch, capsys, argv, message):
    import re

    monkeypatch.setattr(commands, "PM_FACTORY",
                        PluginFile((str(TOY_FILE),), load_entrypoints=False))
    argv = [a if not a.startswith("x.") else str(tmp_path / a) for a in argv]
    assert main(["replay", str(run), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and re.search(message, err), err


def test_mp4_without_an_ffmpeg_plugin_says_what_to_install(run, pm, tmp_path, monkeypatch):
    from ethogram.runner import replay as replay_module

    monkeypatch.setattr(replay_module, "_has", lambda module: False)
    with pytest.raises(UserError, match="needs an ffmpeg plugin.*pip install imageio-ffmpeg"):
        replay(run, 1, tmp_path / "t.mp4", pm=pm)
    assert not (tmp_path / "t.mp4").exists()


def test_replay_writes_an_mp4_with_every_frame(run, pm, tmp_path):
    pytest.importorskip("imageio_ffmpeg", reason="the [mp4] extra (in the dev group) is needed")
    import imageio.v2 as iio2

    frames, _ = render_frames(run, 1, pm=pm)
    out = replay(run, 1, tmp_path / "t.mp4", fps=20, pm=pm)
    reader = iio2.get_reader(out)
    try:
        video = [np.asarray(f) for f in reader]
        assert reader.get_meta_data()["fps"] == pytest.approx(20)
    finally:
        reader.close()
    height, width = frames[0].shape[0] // 2 * 2, frames[0].shape[1] // 2 * 2
    assert len(video) == len(frames) and video[0].shape[:2] == (height, width)
    # lossy, but the picture is the same: mean absolute error of a few levels out of 255
    assert np.abs(video[0].astype(float) - frames[0][:height, :width, :3]).mean() < 8


def test_recording_needs_a_scene_that_can_snapshot(tmp_path, pm):
    import gymnasium

    class Blind(gymnasium.Env):
        """The corridor without snapshot() / render_snapshot()."""

        def __init__(self, robots=None):
            self._inner = toy.ToyCorridor()
            self.observation_space = self._inner.observation_space
            self.action_space = self._inner.action_space

        def reset(self, *, seed=None, options=None):
            return self._inner.reset(seed=seed)

        def step(self, action):
            return self._inner.step(action)

    class Plugin:
        @hookimpl
        def ethogram_register_scenes(self, registry):
            registry.add(Blind, name="blind")

    pm.add_plugin(Plugin(), "blind")
    toy.write_specs(tmp_path)
    path = tmp_path / "corridor.toml"
    path.write_text(path.read_text().replace('"toy_corridor"', '"blind"')
                    + "[record]\nsnapshots = \"all\"\n")
    from ethogram.errors import SpecError

    with pytest.raises(SpecError, match="record.snapshots: scene 'blind' cannot record trials"):
        run_experiment(ExperimentSpec.from_toml(path, pm), pm, tmp_path / "r")


def test_plot_and_replay_commands_print_what_they_wrote(run, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(commands, "PM_FACTORY",
                        PluginFile((str(TOY_FILE),), load_entrypoints=False))
    assert main(["plot", str(run), "--out", str(tmp_path / "figs")]) == 0
    printed = capsys.readouterr().out.split()
    assert str(tmp_path / "figs" / "learning-reward.png") in printed
    assert main(["replay", str(run), "--trial", "1", "--out", str(tmp_path / "a.gif")]) == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "a.gif")
    assert main(["plot", str(tmp_path / "nope")]) == 2
