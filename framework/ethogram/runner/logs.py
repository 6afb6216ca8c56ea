"""Sending a run's metrics to the tools researchers already watch (TensorBoard, MLflow, W&B).

The kernel writes no log format itself. A **logger plugin** registers a class whose keyword
parameters are its options (``ethogram_register_loggers``) and writes from the public
run-time hooks (``ethogram_run_start`` / ``ethogram_trial_end`` / ``ethogram_run_end``),
for the runs whose metadata names it. The kernel's part is only this module: it reads which
loggers a run asks for — ``--log NAME`` on the command line, or an experiment spec's table

.. code-block:: toml

    [log]
    to = ["tensorboard"]

    [log.tensorboard]      # optional: the logger's options
    flush_secs = 5

— checks every name against the registered loggers and every option against the logger's
parameters (unknown keys are errors, with the nearest name), builds the logger class once with
the options so that its own checks (``flush_secs`` positive...) fail in ``validate`` as they
would in ``run``, and puts the result, defaults filled in, in the run's metadata as ``log``:
``{"tensorboard": {"dir": ..., ...}}``.

Why not have the kernel call the loggers: then a logger could not be written against the
hooks every third-party observer already has, and the hooks would have no showcase. Why a
registration at all: so that ``validate`` catches ``to = ["tensorbord"]`` before a long run,
rather than the run silently logging nowhere.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ethogram.errors import SpecError, suggest
from ethogram.params import check_params, parameters

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["parse_log", "LOG_KEYS"]

#: the keys of ``[log]`` besides one table per logger named in ``to``
LOG_KEYS = ("to",)


def parse_log(table: Mapping[str, Any], pm: PluginManager, *, extra: Sequence[str] = (),
              file: object = None) -> dict[str, dict[str, Any]]:
    """The loggers a run uses and their options (defaults filled in), checked.

    Args:
        table: the spec's ``[log]`` table (``{}`` when it has none).
        pm: the plugin manager whose logger registry names the installed loggers.
        extra: logger names from the command line (``--log NAME``), added to ``to``.
        file: the spec file, for messages.
    """
    table = dict(table)
    to = table.get("to", [])
    if not (isinstance(to, list) and all(isinstance(n, str) for n in to)):
        raise SpecError(file, "log.to", f"expected a list of logger names, got {to!r}",
                        'write to = ["tensorboard"]')
    names = list(dict.fromkeys([*to, *extra]))
    registry = pm.registry("logger")
    installed = list(registry)
    for name in names:
        if name not in installed:
            close = suggest(name, installed)
            where = "--log" if name in extra and name not in to else "log.to"
            raise SpecError(file if where == "log.to" else None, where,
                            f"no logger {name!r} is installed",
                            (f"did you mean {close!r}? " if close else "")
                            + (f"installed loggers: {', '.join(installed)}" if installed else
                               "install one, e.g. pip install ethogram-tensorboard"))
    for key, value in table.items():
        if key in LOG_KEYS:
            continue
        if key not in installed or not isinstance(value, Mapping):
            close = suggest(key, [*LOG_KEYS, *installed])
            raise SpecError(file, f"log.{key}", "unknown key",
                            (f"did you mean {close!r}? " if close else "")
                            + f"[log] takes: to, and a [log.<logger>] table per logger "
                              f"(installed: {', '.join(installed) or 'none'})")
        if key not in names:
            raise SpecError(file, f"log.{key}", f"options of logger {key!r}, which 'to' does "
                            "not name", f'add it: to = [{", ".join(map(repr, [*to, key]))}]')
    out = {}
    for name in names:
        cls = registry.get(name)
        options = dict(table.get(name, {}))
        check_params("logger", name, cls, options, file=file, key=f"log.{name}")
        try:  # the logger's own checks of its options, as the run will make them
            cls(**options)
        except (ValueError, TypeError) as exc:
            raise SpecError(file, f"log.{name}", str(exc),
                            f"fix the option in [log.{name}]") from None
        defaults = {p: v.default for p, v in parameters(cls).items()
                    if p != "**" and not v.required}
        out[name] = {**defaults, **options}
    return out
