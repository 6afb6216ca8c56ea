"""A real run sends every trial to TensorBoard, by --log or by the spec's [log] table."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ethogram.cli import main

pytest.importorskip("ethogram_tensorboard")
from ethogram_tensorboard import read_scalars  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def small_demo(tmp_path, log=""):
    text = (ROOT / "docs" / "examples" / "demo.toml").read_text()
    text = re.sub(r"^trials = \d+$", "trials = 2", text, flags=re.M)
    text = re.sub(r"^max_cycles = \d+$", "max_cycles = 40", text, flags=re.M)
    text = re.sub(r"^snapshots = .*$", 'snapshots = "none"', text, flags=re.M)
    text = re.sub(r"seeds = \[[^\]]*\]", "seeds = [0, 1]", text)
    path = tmp_path / "demo.toml"
    path.write_text(text + log)
    return path


def test_run_with_log_tensorboard_writes_each_seed_and_trial(tmp_path, capsys):
    spec = small_demo(tmp_path)
    assert main(["run", str(spec), "--out", str(tmp_path / "run"), "--quiet",
                 "--log", "tensorboard"]) == 0
    scalars = read_scalars(tmp_path / "run" / "tensorboard")
    assert sorted(scalars) == ["seed-0", "seed-1"]
    assert [step for step, _v in scalars["seed-1"]["cycles"]] == [0, 1]
    assert "reward/pioneer" in scalars["seed-0"]


def test_log_table_in_the_spec_and_its_mistakes(tmp_path, capsys):
    spec = small_demo(tmp_path, '\n[log]\nto = ["tensorboard"]\n\n[log.tensorboard]\ndir = "tb"\n')
    assert main(["validate", str(spec)]) == 0
    assert main(["run", str(spec), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    assert sorted(read_scalars(tmp_path / "run" / "tb")) == ["seed-0", "seed-1"]
    bad = small_demo(tmp_path, '\n[log]\nto = ["tensorboard"]\nflush = 3\n')
    capsys.readouterr()
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {bad}: log.flush: unknown key") and err.count("\n") == 1
