"""Every hook a plugin can implement, in one module.

Two families:

* **registration hooks** (``ethogram_register_*``) hand the plugin a typed
  :class:`~ethogram.registry.Registry` to add components to. They are called once per plugin
  manager, lazily, the first time a registry of that kind is needed. A plugin that raises in
  one is reported as broken and the components it added are withdrawn.
* **run-time hooks** let observer plugins (recorders, metrics) see runs and trials start and
  end. Their return values are ignored; an exception in one aborts the run (it is a bug).

A plugin implements a hook by decorating a function of the same name with
:data:`ethogram.hookimpl`; it may implement any subset.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pluggy

if TYPE_CHECKING:
    from ethogram.registry import Registry

__all__ = ["hookspec", "hookimpl", "PROJECT"]

#: pluggy project name; also the prefix of every hook
PROJECT = "ethogram"

hookspec = pluggy.HookspecMarker(PROJECT)
#: The marker plugins decorate their hook implementations with.
hookimpl = pluggy.HookimplMarker(PROJECT)


# --- registration -----------------------------------------------------------------------------


@hookspec
def ethogram_register_behaviors(registry: Registry) -> None:
    """Add :class:`~ethogram.behavior.Behavior` subclasses.

    Args:
        registry: call ``registry.add(cls)``; the name is ``cls.name`` unless ``name=`` is given.
    """


@hookspec
def ethogram_register_sensors(registry: Registry) -> None:
    """Add :class:`~ethogram.sensor.Sensor` subclasses (``registry.add(cls)``)."""


@hookspec
def ethogram_register_arbiters(registry: Registry) -> None:
    """Add :class:`~ethogram.arbiter.Arbiter` subclasses (``registry.add(cls)``)."""


@hookspec
def ethogram_register_learners(registry: Registry) -> None:
    """Add :class:`~ethogram.learner.Learner` subclasses (``registry.add(cls)``)."""


@hookspec
def ethogram_register_bodies(registry: Registry) -> None:
    """Add :class:`~ethogram.body.Body` subclasses (``registry.add(cls)``)."""


@hookspec
def ethogram_register_scenes(registry: Registry) -> None:
    """Add scene factories: callables taking keyword parameters and returning a Gymnasium
    ``Env`` or a PettingZoo ``ParallelEnv`` (``registry.add(factory, name="foraging")``).
    """


@hookspec
def ethogram_register_arenas(registry: Registry) -> None:
    """Add arena layouts: paths of arena TOML files (``registry.add(path, name="pen-multi")``)."""


@hookspec
def ethogram_register_robots(registry: Registry) -> None:
    """Add robot specs: paths of robot TOML files (``registry.add(path, name="r1-wanderer")``)."""


@hookspec
def ethogram_register_experiments(registry: Registry) -> None:
    """Add experiment specs: paths of experiment TOML files, which ``ethogram run NAME`` and
    ``ethogram validate NAME`` accept by name (``registry.add(path, name="forage")``).

    A robot spec or arena an experiment names is looked up in the registries, or, given as a
    path, relative to the experiment file.
    """


@hookspec
def ethogram_register_loggers(registry: Registry) -> None:
    """Add loggers: classes whose keyword parameters are the options of ``[log.<name>]``
    (``registry.add(TensorBoardLogger, name="tensorboard")``).

    Registering only declares the name and options, so that ``validate`` checks a spec's
    ``[log]`` table — it also builds the class once with the options, so a logger checks them
    in its constructor (raising ``ValueError``) and opens nothing there; the plugin writes
    through the run-time hooks below, for runs whose ``run["log"]`` names it (see
    :mod:`ethogram.runner.logs`).
    """


# --- run time ---------------------------------------------------------------------------------


@hookspec
def ethogram_run_start(run: Mapping[str, Any]) -> None:
    """A run starts.

    Args:
        run: the run's metadata (spec, resolved parameters, seeds, plugins, output directory).
    """


@hookspec
def ethogram_trial_start(run: Mapping[str, Any], trial: int, seed: int) -> None:
    """Trial ``trial`` (counting from 0) of the run starts with ``seed``."""


@hookspec
def ethogram_trial_end(run: Mapping[str, Any], trial: int, metrics: Mapping[str, Any]) -> None:
    """Trial ``trial`` ended with ``metrics`` (already flushed to the run directory)."""


@hookspec
def ethogram_figures(run_dir: Path, out_dir: Path, metadata: Mapping[str, Any]) -> list[Path] | None:
    """Draw this plugin's figures for a finished (or interrupted) run.

    Called by ``ethogram plot RUN_DIR`` for every plugin; a plugin draws only what it
    recognises in the run (e.g. its learner's checkpoints) and returns ``None`` otherwise.

    Args:
        run_dir: the run directory (metadata, per-trial metrics, checkpoints, event log).
        out_dir: where to write PNG files.
        metadata: the run's metadata as stored in the run directory.

    Returns:
        The paths of the files written, or ``None``.
    """


@hookspec
def ethogram_view_panels(run_dir: Path, metadata: Mapping[str, Any]
                         ) -> list[dict[str, Any]] | None:
    """Contribute panels to the page of ``ethogram view RUN_DIR``: what a learner learned.

    Called once per page (and again whenever a page served with ``--serve`` sees new trials)
    for every plugin; a plugin returns panels only for what it recognises in the run (e.g. its
    learner's states in the checkpoints) and ``None`` otherwise. A panel is plain data that the
    page renders; no plugin code runs in the browser. Every panel is a dict with ``"title"``
    (str), an optional ``"note"`` (str, shown under the title) and a ``"kind"``:

    * ``"tree"``: ``"versions": [{"label": str, "roots": [node, ...]}, ...]`` — one version per
      checkpoint (the page offers a slider over them); a node is ``{"label": str, "detail":
      str (optional), "children": [node, ...]}``, drawn as a collapsible tree;
    * ``"series"``: ``"x": str, "y": str`` (axis names) and ``"lines": [{"label": str, "x":
      [number, ...], "y": [number or None, ...]}, ...]``, drawn as an interactive line chart;
    * ``"table"``: ``"columns": [str, ...]`` and ``"rows": [[str or number, ...], ...]``;
    * ``"text"``: ``"text": str``, shown as preformatted text.

    Args:
        run_dir: the run directory (metadata, per-trial metrics, checkpoints, event log).
        metadata: the run's metadata as stored in the run directory.

    Returns:
        A list of panels, or ``None``. A malformed panel stops the command with an error that
        names the plugin.
    """


@hookspec
def ethogram_run_end(run: Mapping[str, Any], summary: Mapping[str, Any]) -> None:
    """The run ended (completed or interrupted) with ``summary``."""
