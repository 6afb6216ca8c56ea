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


def test_the_logger_sees_every_trial_of_a_run_with_jobs(tmp_path, capsys):
    """With --jobs the hooks run in the parent, in order: the same scalars as one process."""
    spec = small_demo(tmp_path)
    for jobs in ("1", "2"):
        assert main(["run", str(spec), "--out", str(tmp_path / jobs), "--quiet",
                     "--log", "tensorboard", "--jobs", jobs]) == 0
    one, two = (read_scalars(tmp_path / j / "tensorboard") for j in ("1", "2"))
    assert one == two and sorted(one) == ["seed-0", "seed-1"]


def _screenshot_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "tensorboard_screenshot", ROOT / "docs" / "examples" / "tensorboard_screenshot.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_docs_screenshot_script_says_what_is_missing(tmp_path):
    script = _screenshot_script()
    with pytest.raises(SystemExit, match="no such directory; run with --log tensorboard"):
        script.main([str(tmp_path / "nothing"), str(tmp_path / "tb.png")])


def test_the_docs_screenshot_script_shoots_tensorboard(tmp_path, capsys):
    """docs/experiments.md's screenshot, made the way it says (needs TensorBoard, Chromium)."""
    import shutil

    if shutil.which("tensorboard") is None:
        pytest.skip("tensorboard is not installed (pip install 'ethogram-tensorboard[view]')")
    if shutil.which("chromedriver") is None:
        pytest.skip("no chromedriver (apt-get install chromium chromium-driver)")
    spec = small_demo(tmp_path)
    assert main(["run", str(spec), "--out", str(tmp_path / "run"), "--quiet",
                 "--log", "tensorboard"]) == 0
    out = tmp_path / "tb.png"
    assert _screenshot_script().main([str(tmp_path / "run" / "tensorboard"), str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
