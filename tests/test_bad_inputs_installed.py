"""Bad arenas and scene values of the installed foraging scene: one line, exit 2, and what
``validate`` refuses is what ``run`` refuses (the kernel-level cases, on toy plugins, are in
``framework/tests/test_bad_inputs.py``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ethogram.cli import main

ROOT = Path(__file__).resolve().parents[1]
PEN = (ROOT / "arenas" / "ethogram_arenas" / "data" / "pen-multi.toml").read_text()

EXPERIMENT = """
[experiment]
name = "probe"
trials = 1
max_cycles = 5

[scene]
type = "foraging"
arena = "arena.toml"
{scene}
[robots.r1]
spec = "r1-wanderer"
count = {count}
"""

R1_0 = "x = 2.6000\ny = 2.2000"

CASES = {
    "nan arena size": (("width = 3.6576", "width = nan"), "", 1,
                       "arena.width: expected a number, got nan"),
    "start pose outside the walls": ((R1_0, "x = 30.0\ny = 2.2000"), "", 1,
                                     "starts[2].x: the object reaches x = 29.830 m, outside"),
    "start pose on the block": ((R1_0, "x = 1.8288\ny = 1.6764"), "", 1,
                                "overlaps block 'block_0'"),
    "start pose inside an obstacle": (("[[starts]]", '[[obstacles]]\nname = "pillar"\n'
                                       'shape = "box"\nx = 2.6\ny = 2.2\nw = 0.3\nh = 0.3\n\n'
                                       '[[starts]]'), "", 1,
                                      "start pose 'r1_0' at (2.6, 2.2)) overlaps obstacle"),
    "deeply nested arena TOML": (("[arena]", "deep = " + "[" * 40 + "1" + "]" * 40 +
                                  "\n[arena]"), "", 1, "nested more than 32"),
    "robots that do not fit": (None, "", 30, "use a larger arena, fewer robots"),
    "huge substeps": (None, "substeps = 100000", 1, "substeps: must be an integer from 1 to"),
    "zero control period": (None, "control_period = 0", 1,
                            "scene.control_period: a span of time must be positive"),
    "inf reward": (None, "reward_delivery = inf", 1,
                   "scene.reward_delivery: inf is not a finite number"),
    "missing arena file": (None, "", 1, "arena.toml' not found (a name ending in .toml"),
}


def _refused(capsys, tmp_path, expected: str, *files) -> None:
    """``validate`` of each file and ``run`` of the last (the experiment) end with one line
    containing ``expected``, exit 2, and no run directory."""
    runs = [["run", str(files[-1]), "--out", str(tmp_path / "out"), "--quiet"]]
    for argv in [["validate", str(f)] for f in files] + runs:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: "), err
        assert expected in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_arena_or_scene_value(tmp_path, capsys, case):
    edit, scene, count, expected = CASES[case]
    spec = tmp_path / "exp.toml"
    spec.write_text(EXPERIMENT.format(scene=scene, count=count))
    if case != "missing arena file":
        old, new = edit or ("", "")
        assert old in PEN
        (tmp_path / "arena.toml").write_text(PEN.replace(old, new, 1))
    _refused(capsys, tmp_path, expected, spec)


LOG_CASES = {
    "zero flush_secs": ('to = ["tensorboard"]\n[log.tensorboard]\nflush_secs = 0.0\n',
                        "log.tensorboard: flush_secs: expected a positive number, got 0.0"),
    "negative flush_secs": ('to = ["tensorboard"]\n[log.tensorboard]\nflush_secs = -1.0\n',
                            "log.tensorboard: flush_secs: expected a positive number"),
    "empty dir": ('to = ["tensorboard"]\n[log.tensorboard]\ndir = ""\n',
                  "log.tensorboard: dir: expected a folder name, got ''"),
    "unknown logger": ('to = ["tensorbord"]\n', "did you mean 'tensorboard'?"),
    "unknown option": ('to = ["tensorboard"]\n[log.tensorboard]\nflush = 5.0\n',
                       "log.tensorboard.flush"),
}


@pytest.mark.parametrize("case", sorted(LOG_CASES))
def test_bad_log_table(tmp_path, capsys, case):
    """The logger's own checks of its options fail in ``validate`` as in ``run``."""
    pytest.importorskip("ethogram_tensorboard")
    table, expected = LOG_CASES[case]
    spec = tmp_path / "exp.toml"
    spec.write_text(EXPERIMENT.format(scene="", count=1).replace(
        'arena = "arena.toml"', 'arena = "pen-multi"') + "\n[log]\n" + table)
    _refused(capsys, tmp_path, expected, spec)


R1 = (ROOT / "plugins" / "r1" / "ethogram_r1" / "robots" / "r1-wanderer.toml").read_text()
SONARS = '\n[sensors.rear]\ntype = "sonar"\nmounts = [{mounts}]\n'
ROBOT_CASES = {
    "repertoire naming no behavior": (('control_period = 0.1',
                                       'control_period = 0.1\nrepertoire = ["homng"]'),
                                      "robot.repertoire: unknown behavior 'homng'; did you mean "
                                      "'homing'?"),
    "repertoire naming one twice": (('control_period = 0.1', 'control_period = 0.1\n'
                                     'repertoire = ["homing", "homing"]'),
                                    "robot.repertoire: names 'homing' twice"),
    "an empty repertoire": (('control_period = 0.1', 'control_period = 0.1\nrepertoire = []'),
                            "robot.repertoire: is empty"),
    "huge latency": (('type = "r1"', 'type = "r1"\nlatency = 1e9'),
                     "latency: 1000000000.0 s is more than the 60 s a body may lag"),
    "a sensor of 100,000 mounts": (('[behaviors.r1_escape]', SONARS.format(
        mounts=", ".join(["[0.0, 0.0, 0.0]"] * 100_000)) + '\n[behaviors.r1_escape]'),
                                   "mounts: 100000 mounts x 3 beam_rays is more than the 4096"),
}


@pytest.mark.parametrize("case", sorted(ROBOT_CASES))
def test_bad_robot_of_an_experiment(tmp_path, capsys, case):
    """What ``validate ROBOT`` refuses, ``validate EXPERIMENT`` and ``run`` refuse too (the
    robot's body, sensors and repertoire are built, not only its controller)."""
    (old, new), expected = ROBOT_CASES[case]
    assert old in R1
    (tmp_path / "robot.toml").write_text(R1.replace(old, new, 1))
    spec = tmp_path / "exp.toml"
    spec.write_text(EXPERIMENT.format(scene="", count=1).replace(
        'arena = "arena.toml"', 'arena = "pen-multi"').replace('spec = "r1-wanderer"',
                                                               'spec = "robot.toml"'))
    _refused(capsys, tmp_path, expected, tmp_path / "robot.toml", spec)
