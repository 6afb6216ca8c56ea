"""The reproduction commands run end to end and write their tables and figures."""

from __future__ import annotations

import pytest

from ethogram_reinforcement.experiments import __main__ as cli
from ethogram_reinforcement.experiments import aliasing, multigoal, planning, social


@pytest.mark.parametrize("module, kwargs, files", [
    (aliasing, {"seeds": 2, "trials": 10, "eval_every": 10, "learners": ("q", "lion")},
     ["aliasing.md", "aliasing.png"]),
    (social, {"seeds": 2, "sizes": (5, 7), "max_trials": 30}, ["social.md", "social.png"]),
    (planning, {"seeds": 2, "pulls": 200}, ["planning.md", "planning.png"]),
])
def test_experiment_writes_outputs(tmp_path, module, kwargs, files):
    module.run(out=tmp_path, **kwargs)
    for name in files:
        assert (tmp_path / name).stat().st_size > 100
    assert "Command: `python -m ethogram_reinforcement.experiments" in (
        tmp_path / files[0]).read_text()


def test_multigoal_writes_outputs(tmp_path):
    multigoal.run(seeds=2, steps=800, window=400, out=tmp_path, cluster_steps=300)
    assert (tmp_path / "multigoal.md").read_text().count("|") > 40
    assert (tmp_path / "multigoal_learning.png").exists()
    assert (tmp_path / "multigoal_cluster.png").exists()


def test_cli_runs_one_experiment(tmp_path, capsys):
    assert cli.main(["planning", "--seeds", "2", "--pulls", "100", "--out", str(tmp_path)]) == 0
    assert "planning:" in capsys.readouterr().out
