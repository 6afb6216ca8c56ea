"""A run cut short with ``--trials`` records the trials it has and says what it skips.

A spec that records trials 0 and 5 of a 6-trial run used to be refused by
``ethogram run --trials 2`` ("trials [5] are outside the run"), which made the quick look a
user takes before a long run impossible without editing the spec.
"""

from __future__ import annotations

import pytest

from ethogram.cli import main
from ethogram.errors import SpecError
from ethogram.runner import commands
from ethogram.runner.sweep import PluginFile

from .conftest import TOY_FILE, load_toy

toy = load_toy()

RECORD = "[record]\nsnapshots = [0, 5]\n"
SCHEDULE = "[[schedule]]\ntrial = 4\nscene = { goal = 2.0 }\n"


@pytest.fixture(autouse=True)
def toy_plugin(monkeypatch):
    monkeypatch.setattr(commands, "PM_FACTORY",
                        PluginFile((str(TOY_FILE),), load_entrypoints=False))


def test_run_with_fewer_trials_records_what_exists_and_says_so(tmp_path, capsys):
    spec = toy.write_specs(tmp_path, trials=6, extra=RECORD + SCHEDULE)
    out = tmp_path / "run"
    assert main(["run", str(spec), "--trials", "2", "--seeds", "0", "--out", str(out),
                 "--quiet"]) == 0
    err = capsys.readouterr().err
    assert ("note: toy: [record] snapshots names trials [5], beyond this run's 2 trials; "
            "recording trials [0]") in err
    assert "note: toy: [[schedule]] changes at trials [4] come after this run's 2 trials" in err
    recorded = sorted(p.name for p in (out / "snapshots" / "seed-0").iterdir())
    assert recorded == ["trial-0.jsonl"]


def test_the_full_run_needs_no_note(tmp_path, capsys):
    spec = toy.write_specs(tmp_path, trials=6, extra=RECORD)
    assert main(["run", str(spec), "--seeds", "0", "--out", str(tmp_path / "run"),
                 "--quiet"]) == 0
    assert "note:" not in capsys.readouterr().err
    recorded = sorted(p.name for p in (tmp_path / "run" / "snapshots" / "seed-0").iterdir())
    assert recorded == ["trial-0.jsonl", "trial-5.jsonl"]


def test_a_spec_that_contradicts_itself_is_still_an_error(tmp_path):
    from ethogram.spec import ExperimentSpec
    from ethogram.runner.experiment import Runner

    spec_file = toy.write_specs(tmp_path, trials=6, extra="[record]\nsnapshots = [6]\n")
    pm = commands.plugin_manager()
    with pytest.raises(SpecError, match=r"record\.snapshots: trials \[6\] are outside the run"):
        Runner(ExperimentSpec.from_toml(spec_file, pm), pm, tmp_path / "run", trials=2)
