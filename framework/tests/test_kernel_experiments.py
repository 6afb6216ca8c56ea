"""Experiment specs shipped by plugins run by name, like robot specs compose by name."""

from __future__ import annotations

import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.errors import UserError
from ethogram.runner import commands, rundir
from ethogram.spec import spec_path

from .conftest import load_toy

toy = load_toy()


@pytest.fixture
def pm(ethogram_pm, tmp_path, monkeypatch):
    line = toy.write_specs(tmp_path, trials=3)

    class Shipped:
        @staticmethod
        @hookimpl
        def ethogram_register_experiments(registry):
            registry.add(line, name="toy-line")

    ethogram_pm.add_plugin(toy.PLUGIN, "toy")
    ethogram_pm.add_plugin(Shipped(), "shipped")
    monkeypatch.setattr(commands, "PM_FACTORY", lambda: ethogram_pm)
    monkeypatch.setattr("ethogram.plugins.get_plugin_manager", lambda **kw: ethogram_pm)
    return ethogram_pm


def test_a_registered_experiment_runs_and_validates_by_name(pm, tmp_path, capsys):
    assert pm.experiments.names() == ["toy-line"]
    assert main(["validate", "toy-line"]) == 0
    assert "toy-line: ok (experiment 'toy'" in capsys.readouterr().out
    assert main(["run", "toy-line", "--out", str(tmp_path / "run"), "--quiet"]) == 0
    rows = list(rundir.read_jsonl(tmp_path / "run" / rundir.METRICS))
    assert len(rows) == 3 * 2  # trials x the spec's two seeds


def test_a_file_wins_over_a_registered_name(pm, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "toy-line").write_text("")
    assert spec_path("toy-line", pm) == tmp_path.joinpath("toy-line").relative_to(tmp_path)


def test_an_unknown_name_suggests_the_registered_one(pm, capsys):
    with pytest.raises(UserError, match="did you mean 'toy-line'"):
        spec_path("toy-lin", pm, kinds=("experiment",))
    assert main(["run", "toy-lin"]) == 2
    assert capsys.readouterr().err.startswith("error: toy-lin: neither a file nor a registered "
                                              "experiment spec; did you mean 'toy-line'?")
