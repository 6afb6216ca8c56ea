"""A logger is one small plugin: a registered options class plus the run-time hooks."""

from __future__ import annotations

import attrs
import pytest

from ethogram import hookimpl
from ethogram.errors import ConformanceError, SpecError
from ethogram.runner import run_experiment
from ethogram.spec import ExperimentSpec
from ethogram.testing import check_logger

from .conftest import load_toy

toy = load_toy()


@attrs.define
class MemoryLogger:
    """What an MLflow or W&B logger looks like, writing to a list instead."""

    every: int = 1


class MemoryPlugin:
    def __init__(self):
        self.seen = []

    @hookimpl
    def ethogram_register_loggers(self, registry):
        registry.add(MemoryLogger, name="memory")

    @hookimpl
    def ethogram_run_start(self, run):
        if "memory" in run["log"]:
            self.seen.append(("start", run["log"]["memory"]))

    @hookimpl
    def ethogram_trial_end(self, run, trial, metrics):
        options = run["log"].get("memory")
        if options is not None and trial % options["every"] == 0:
            self.seen.append((metrics["seed"], trial, metrics["reward"]))


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(toy.PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return ethogram_pm


def test_a_logger_named_on_the_command_line_sees_every_trial(pm, tmp_path):
    plugin = MemoryPlugin()
    pm.add_plugin(plugin, "memory")
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path, trials=3), pm)
    run_experiment(spec, pm, tmp_path / "run", log=["memory"])
    assert plugin.seen[0] == ("start", {"every": 1})
    assert [s[:2] for s in plugin.seen[1:]] == [(seed, t) for seed in spec.seeds
                                                 for t in range(3)]


def test_a_log_table_names_a_logger_and_sets_its_options(pm, tmp_path):
    plugin = MemoryPlugin()
    pm.add_plugin(plugin, "memory")
    path = toy.write_specs(tmp_path, trials=3, extra="[log]\nto = [\"memory\"]\n"
                                                     "[log.memory]\nevery = 2\n")
    spec = ExperimentSpec.from_toml(path, pm)
    run_experiment(spec, pm, tmp_path / "run")
    assert plugin.seen[0] == ("start", {"every": 2})
    assert {s[1] for s in plugin.seen[1:]} == {0, 2}


def test_an_unknown_logger_is_an_error_before_anything_runs(pm, tmp_path):
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path, trials=3), pm)
    with pytest.raises(SpecError, match="--log: no logger 'memory' is installed"):
        run_experiment(spec, pm, tmp_path / "run", log=["memory"])
    assert not (tmp_path / "run").exists()


def test_a_logger_without_defaults_fails_its_conformance_check():
    @attrs.define
    class Needy:
        uri: str

    with pytest.raises(ConformanceError, match="option 'uri' needs a default"):
        check_logger(Needy, "needy")
    check_logger(MemoryLogger, "memory")
