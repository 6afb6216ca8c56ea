"""The TensorBoard logger: written through the run-time hooks, read back from the event files."""

from __future__ import annotations

import pytest

from ethogram.errors import SpecError
from ethogram.plugins import get_plugin_manager
from ethogram.runner.logs import parse_log
from ethogram_tensorboard import TensorBoardLogger, _plugin, read_scalars


def _run(tmp_path, log):
    return {"name": "t", "run_dir": str(tmp_path), "seeds": [0, 1], "trials": 3, "log": log}


def test_hooks_write_every_trial_per_seed_and_read_back(tmp_path):
    run = _run(tmp_path, {"tensorboard": {"dir": "tb", "flush_secs": 1.0}})
    _plugin.ethogram_run_start(run=run)
    for seed in (0, 1):
        for trial in range(3):
            _plugin.ethogram_trial_end(run=run, trial=trial, metrics={
                "seed": seed, "trial": trial, "trial_seed": 99, "reward": trial + seed / 10,
                "reward.pioneer": 1.0, "cycles": 100,
                **({"events.delivered": 1} if trial % 2 else {})})  # as the runner omits 0s
    _plugin.ethogram_run_end(run=run, summary={"status": "completed", "completed": 6})
    scalars = read_scalars(tmp_path / "tb")
    assert sorted(scalars) == ["seed-0", "seed-1"]
    assert scalars["seed-1"]["reward"] == [(0, pytest.approx(0.1)), (1, pytest.approx(1.1)),
                                          (2, pytest.approx(2.1))]
    # first seen in trial 1: from then on a trial without a delivery is a 0, not a gap
    assert scalars["seed-0"]["events/delivered"] == [(1, 1.0), (2, 0.0)]
    assert scalars["seed-1"]["events/delivered"] == [(0, 0.0), (1, 1.0), (2, 0.0)]
    assert set(scalars["seed-0"]) == {"reward", "reward/pioneer", "events/delivered", "cycles"}
    assert _plugin._open == {}


def test_a_run_that_does_not_name_the_logger_writes_nothing(tmp_path):
    run = _run(tmp_path, {})
    _plugin.ethogram_run_start(run=run)
    _plugin.ethogram_trial_end(run=run, trial=0, metrics={"seed": 0, "reward": 1.0})
    _plugin.ethogram_run_end(run=run, summary={})
    assert list(tmp_path.iterdir()) == []


def test_log_table_is_validated_against_the_installed_loggers():
    pm = get_plugin_manager(environ={})
    assert parse_log({"to": ["tensorboard"]}, pm) == {
        "tensorboard": {"dir": "tensorboard", "flush_secs": 10.0}}
    assert parse_log({}, pm, extra=["tensorboard"]) == parse_log({"to": ["tensorboard"]}, pm)
    assert parse_log({"to": ["tensorboard"], "tensorboard": {"flush_secs": 2}}, pm)[
        "tensorboard"]["flush_secs"] == 2
    for table, message in [
        ({"to": ["tensorbord"]}, "log.to: no logger 'tensorbord' is installed; did you mean "
                                 "'tensorboard'?"),
        ({"too": ["tensorboard"]}, "log.too: unknown key; did you mean 'to'?"),
        ({"to": ["tensorboard"], "tensorboard": {"flush": 1}},
         "log.tensorboard.flush: unknown parameter of logger 'tensorboard'; did you mean "
         "'flush_secs'?"),
        ({"tensorboard": {"dir": "x"}}, "log.tensorboard: options of logger 'tensorboard', "
                                        "which 'to' does not name"),
        ({"to": "tensorboard"}, "log.to: expected a list of logger names"),
    ]:
        with pytest.raises(SpecError) as err:
            parse_log(table, pm, file="spec.toml")
        assert message in str(err.value)


def test_bad_options_are_refused_when_the_logger_is_built():
    with pytest.raises(ValueError, match="flush_secs"):
        TensorBoardLogger(flush_secs=0)


def test_the_plugin_registers_its_logger_and_its_options(ethogram_pm):
    registered = {}

    class Registry:
        def add(self, component, name=None):
            registered[name] = component

    _plugin.ethogram_register_loggers(registry=Registry())
    assert registered == {"tensorboard": TensorBoardLogger}
    ethogram_pm.add_plugin(_plugin, "tensorboard")
    assert ethogram_pm.registry("logger").get("tensorboard") is TensorBoardLogger
