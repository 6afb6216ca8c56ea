"""The benchmark command: both learning-step figures, and a real attempt timed (shortened)."""

from __future__ import annotations

import re

import pytest

pytest.importorskip("ethogram_navigation")

from ethogram_perceptive_graph import bench, reproduce  # noqa: E402


def test_bench_prints_the_rate_from_scratch_and_after_learning(capsys):
    assert bench.main(["--quick", "--steps", "300", "--warmup", "300"]) == 0
    out = capsys.readouterr().out
    assert "from an empty graph" in out and "after 300 steps of learning" in out
    assert re.search(r"the longest \(1,783,389\) \d+ CPU s", out)


def test_attempt_runs_the_reproductions_a2_stage_to_its_criterion(monkeypatch, capsys):
    monkeypatch.setattr(reproduce, "PAPER_CRITERION", 300)  # P1's is 500,000
    assert bench.main(["--attempt", "0"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"seed 0: success after \d+ trials, [\d,]+ learning steps", out)
    assert "target <= 120 s" in out
