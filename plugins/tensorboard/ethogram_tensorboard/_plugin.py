"""Registers the ``tensorboard`` logger and writes through the public run-time hooks only.

This module is the whole of what a logger plugin does, and the shape to copy for MLflow or
W&B: declare the logger (name and options) so ``validate`` checks ``[log]``, then, for the
runs whose ``run["log"]`` names it, open on ``ethogram_run_start``, write on
``ethogram_trial_end`` and close on ``ethogram_run_end``. Runs are told apart by their
directory, so one process may run several at once (a sweep's local workers each run one).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ethogram import hookimpl

NAME = "tensorboard"
_open: dict[str, Any] = {}  #: run directory -> its TensorBoardLogger while the run goes


@hookimpl
def ethogram_register_loggers(registry):
    from ethogram_tensorboard.logger import TensorBoardLogger

    registry.add(TensorBoardLogger, name=NAME)


@hookimpl
def ethogram_run_start(run: Mapping[str, Any]) -> None:
    options = (run.get("log") or {}).get(NAME)
    if options is None:
        return
    from ethogram_tensorboard.logger import TensorBoardLogger

    logger = TensorBoardLogger(**options)
    logger.start(run)
    _open[run["run_dir"]] = logger


@hookimpl
def ethogram_trial_end(run: Mapping[str, Any], trial: int, metrics: Mapping[str, Any]) -> None:
    logger = _open.get(run.get("run_dir"))
    if logger is not None:
        logger.trial(trial, metrics)


@hookimpl
def ethogram_run_end(run: Mapping[str, Any], summary: Mapping[str, Any]) -> None:
    logger = _open.pop(run.get("run_dir"), None)
    if logger is not None:
        logger.end(summary)
