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


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_arena_or_scene_value(tmp_path, capsys, case):
    edit, scene, count, expected = CASES[case]
    spec = tmp_path / "exp.toml"
    spec.write_text(EXPERIMENT.format(scene=scene, count=count))
    if case != "missing arena file":
        old, new = edit or ("", "")
        assert old in PEN
        (tmp_path / "arena.toml").write_text(PEN.replace(old, new, 1))
    for argv in (["validate", str(spec)], ["run", str(spec), "--out", str(tmp_path / "out"),
                                           "--quiet"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: "), err
        assert expected in err, err
    assert not (tmp_path / "out").exists()
