"""``ethogram plot``: learning curves from per-trial metrics, plus the plugins' figures.

Figures are drawn with matplotlib's object API (``Figure`` + Agg canvas, no ``pyplot``), so
plotting never opens a window, touches global state or needs a display. A curve shows each
seed's run thinly and the mean over seeds thickly; schedule changes are dashed vertical lines.
Learner plugins add their own figures through the ``ethogram_figures`` hook (e.g. a history
tree, a perceptive graph), from the checkpoints in the run directory.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ethogram.errors import UserError
from ethogram.runner import rundir

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["curve_metrics", "plot_curves", "plot_run", "plot_sweep", "SWEEP_FILE"]

#: what ``ethogram sweep`` and ``compare`` write so that ``plot`` recognises their directory
SWEEP_FILE = "sweep.json"
_NOT_CURVES = ("seed", "trial", "trial_seed", "robots")


def _figure_class():
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise UserError("plotting needs matplotlib, which is not installed; "
                        "pip install 'ethogram[plot]'") from None
    return Figure, FigureCanvasAgg


def curve_metrics(rows: Sequence[Mapping[str, Any]], skip: Sequence[str] = ()) -> list[str]:
    """The numeric metrics worth a curve: not identifiers, not constant over every row."""
    names = []
    for key in sorted({k for r in rows for k in r}):
        if key in _NOT_CURVES or key in skip:
            continue
        values = [r.get(key, 0) for r in rows]
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values) \
                and len(set(values)) > 1:
            names.append(key)
    return names


def _seed_curves(rows: Sequence[Mapping[str, Any]], metric: str
                 ) -> tuple[list[int], list[list[float]]]:
    runs: dict[Any, dict[int, float]] = {}
    for r in rows:
        runs.setdefault(r["seed"], {})[int(r["trial"])] = float(r.get(metric, 0.0))
    trials = sorted({t for run in runs.values() for t in run})
    return trials, [[run.get(t, float("nan")) for t in trials] for run in runs.values()]


def plot_curves(groups: Mapping[str, Sequence[Mapping[str, Any]]], metric: str, path: Path,
                *, title: str = "", changes: Sequence[int] = ()) -> Path:
    """One PNG: ``metric`` against trial, one colour per group (mean bold, seeds thin)."""
    import numpy as np

    Figure, Canvas = _figure_class()
    fig = Figure(figsize=(6.4, 4.0), dpi=100)
    Canvas(fig)
    ax = fig.add_subplot()
    for index, (label, rows) in enumerate(groups.items()):
        colour = f"C{index % 10}"
        trials, curves = _seed_curves(rows, metric)
        data = np.array(curves, dtype=float)
        if len(curves) > 1:
            for curve in data:
                ax.plot(trials, curve, color=colour, alpha=0.25, linewidth=0.8)
        ax.plot(trials, np.nanmean(data, axis=0), color=colour, linewidth=2.0,
                label=f"{label} (n={len(curves)})" if label else f"mean of {len(curves)} seeds")
    for trial in changes:
        ax.axvline(trial, color="0.4", linestyle="--", linewidth=1.0)
    ax.set_xlabel("trial")
    ax.set_ylabel(metric)
    ax.set_title(title or metric)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def _file_name(metric: str) -> str:
    return "learning-" + "".join(c if c.isalnum() or c in "-_" else "_" for c in metric) + ".png"


def plot_run(run_dir: str | Path, out_dir: str | Path | None = None,
             pm: PluginManager | None = None) -> list[Path]:
    """Every figure of a run directory (or of a sweep's / comparison's directory)."""
    run_dir = Path(run_dir)
    if (run_dir / SWEEP_FILE).is_file() and not (run_dir / rundir.METADATA).is_file():
        return plot_sweep(run_dir, out_dir)
    metadata = rundir.read_metadata(run_dir)
    out = Path(out_dir) if out_dir is not None else run_dir / "figures"
    rows = rundir.read_metrics(run_dir / rundir.METRICS)
    if not rows:
        raise UserError(f"{run_dir}: no trial has finished yet (empty {rundir.METRICS}); "
                        f"plot again when the run has made progress")
    changes = [c["trial"] for c in metadata.get("schedule", [])]
    written = [plot_curves({"": rows}, m, out / _file_name(m),
                           title=f"{metadata.get('name', '')}: {m}", changes=changes)
               for m in curve_metrics(rows, skip=["sim_time"])]
    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = get_plugin_manager()
    for result in pm.hook.ethogram_figures(run_dir=run_dir, out_dir=out, metadata=metadata):
        if result:
            written.extend(Path(p) for p in result)
    return written


def plot_sweep(sweep_dir: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Curves of a sweep or comparison: one colour per cell."""
    from ethogram.runner.sweep import Job, gather

    sweep_dir = Path(sweep_dir)
    info = rundir.read_json(sweep_dir / SWEEP_FILE)
    with rundir.damaged(sweep_dir / SWEEP_FILE):
        jobs = [Job(**job) for job in info["jobs"]]
        by = list(info["by"])
    rows = gather(jobs)
    if not rows:
        raise UserError(f"{sweep_dir}: no trial has finished yet")
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for row in rows:
        label = ", ".join(f"{b}={row.get(b)}" for b in by) if by else ""
        groups.setdefault(label, []).append(row)
    out = Path(out_dir) if out_dir is not None else sweep_dir / "figures"
    return [plot_curves(groups, m, out / _file_name(m), title=f"{info.get('name', '')}: {m}")
            for m in curve_metrics(rows, skip=[*by, "sim_time"])]
