"""``ethogram plot``: learning curves from per-trial metrics, plus the plugins' figures.

A raw per-trial line of one seed says little — a 0/1 delivery line least of all — so a curve
here is a **rolling mean** over a stated window of trials: thin for each seed, thick for the
mean over seeds, with a shaded **95 % confidence band** of that mean (Student's t over the
seeds; none for one seed, and the figure says so). A metric that is 0 or 1 in every trial
(a delivery in a scene that ends on delivery, a success flag) is drawn as a **rate**: the
rolling share of trials where it happened. A metric kept per robot group
(``reward.<group>``) gets one figure with a colour per group; the x-axis says what one trial
is (an episode, cut at ``max_cycles``). Schedule changes are dashed vertical lines.

Figures are drawn with matplotlib's object API (``Figure`` + Agg canvas, no ``pyplot``), so
plotting never opens a window, touches global state or needs a display. Learner plugins add
their own figures through the ``ethogram_figures`` hook (e.g. a history tree, a perceptive
graph), from the checkpoints in the run directory.

Rejected: a band of ± one standard deviation of the seeds (it does not shrink with more
seeds, so it does not say how sure the mean is), and an exponential moving average (its
window is not a number of trials a reader can check).
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ethogram.errors import UserError
from ethogram.runner import rundir

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ethogram.plugins import PluginManager

__all__ = [
    "curve_metrics",
    "curve_figure",
    "plot_curves",
    "plot_run",
    "plot_sweep",
    "rolling_mean",
    "mean_band",
    "default_window",
    "is_binary",
    "trial_label",
    "SWEEP_FILE",
]

#: what ``ethogram sweep`` and ``compare`` write so that ``plot`` recognises their directory
SWEEP_FILE = "sweep.json"
_NOT_CURVES = ("seed", "trial", "trial_seed", "robots")
#: the band's confidence level (two-sided)
CONFIDENCE = 0.95
#: Student's t at 0.975 for 1..30 degrees of freedom; above 30 the normal 1.96 is within 4 %
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042)

#: called as figures are drawn: ``progress(done, total)``
Progress = Callable[[int, int], None]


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


def is_binary(rows: Sequence[Mapping[str, Any]], metric: str) -> bool:
    """Whether ``metric`` is 0 or 1 in every trial (a missing event count is 0)."""
    return all(r.get(metric, 0) in (0, 1) for r in rows)


def default_window(trials: int) -> int:
    """A tenth of the trials, but at least 5 (fewer is noise) and at most 50 — and never more
    than the trials there are."""
    return max(1, min(trials, max(5, min(50, round(trials / 10)))))


def rolling_mean(values: Sequence[float], window: int) -> np.ndarray:
    """Trailing mean over the last ``window`` values (fewer at the start); NaNs are skipped."""
    data = np.asarray(values, dtype=float)
    out = np.full(data.shape, np.nan)
    for i in range(len(data)):
        part = data[max(0, i - window + 1): i + 1]
        part = part[~np.isnan(part)]
        if part.size:
            out[i] = part.mean()
    return out


def mean_band(curves: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Mean over seeds (rows) and the half-width of its 95 % t interval (``None``: one seed)."""
    count = np.sum(~np.isnan(curves), axis=0)
    with warnings.catch_warnings():  # all-NaN columns: "mean of empty slice", "ddof"
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(curves, axis=0)
        if curves.shape[0] < 2:
            return mean, None
        sd = np.nanstd(curves, axis=0, ddof=1)
    t = np.array([_T975[min(n - 1, len(_T975)) - 1] if n >= 2 else np.nan for n in count])
    t[count > len(_T975)] = 1.96
    return mean, t * sd / np.sqrt(np.maximum(count, 1))


def _seed_curves(rows: Sequence[Mapping[str, Any]], metric: str
                 ) -> tuple[list[int], np.ndarray]:
    runs: dict[Any, dict[int, float]] = {}
    for r in rows:
        runs.setdefault(r["seed"], {})[int(r["trial"])] = float(r.get(metric, 0.0))
    trials = sorted({t for run in runs.values() for t in run})
    return trials, np.array([[run.get(t, np.nan) for t in trials] for run in runs.values()],
                            dtype=float)


def trial_label(metadata: Mapping[str, Any]) -> str:
    """What one trial of the run is, for the x-axis."""
    scene = (metadata.get("resolved", {}).get("scene", {}) or {}).get("type") \
        or (metadata.get("spec", {}).get("scene", {}) or {}).get("type", "the scene")
    cycles = metadata.get("max_cycles")
    periods = [g.get("control_period") for g in
               metadata.get("resolved", {}).get("robots", {}).values() if g.get("control_period")]
    if cycles:
        seconds = f" = {cycles * min(periods):g} s" if periods else ""
        end = f"until the scene ends it or {cycles} control cycles{seconds}"
    else:
        end = "until the scene ends it"
    return f"trial (one episode of scene {scene!r}: {end})"


def _ylabel(metric: str, binary: bool) -> str:
    if binary:
        what = metric.removeprefix("events.")
        return f"rate of trials with {what}"
    return metric


def curve_figure(lines: Mapping[str, tuple[Sequence[Mapping[str, Any]], str]], *,
                 window: int, ylabel: str, title: str = "", xlabel: str = "trial",
                 changes: Sequence[int] = ()) -> Figure:
    """One figure: for each label, the rolling mean of its ``(rows, metric)`` per seed (thin),
    their mean (thick) and its 95 % confidence band (shaded, two or more seeds)."""
    Figure, Canvas = _figure_class()
    fig = Figure(figsize=(7.0, 4.4), dpi=100)
    Canvas(fig)
    ax = fig.add_subplot()
    seeds = set()
    for index, (label, (rows, metric)) in enumerate(lines.items()):
        colour = f"C{index % 10}"
        trials, raw = _seed_curves(rows, metric)
        curves = np.array([rolling_mean(c, window) for c in raw]).reshape(raw.shape)
        seeds.add(len(curves))
        if len(curves) > 1:
            for curve in curves:
                ax.plot(trials, curve, color=colour, alpha=0.3, linewidth=0.7)
        mean, half = mean_band(curves)
        name = label or "mean"
        ax.plot(trials, mean, color=colour, linewidth=2.0,
                label=f"{name} ({len(curves)} seed{'s' if len(curves) != 1 else ''})")
        if half is not None:
            # a mean of values in [lo, hi] lies in [lo, hi]: the band is clipped to the data's
            # range (a rate's band to 0..1, a count's to >= 0)
            lo, hi = np.nanmin(raw), np.nanmax(raw)
            ax.fill_between(trials, np.clip(mean - half, lo, hi), np.clip(mean + half, lo, hi),
                            color=colour, alpha=0.2,
                            linewidth=0, label=f"{name}: {CONFIDENCE:.0%} CI of the mean")
    for trial in changes:
        ax.axvline(trial, color="0.4", linestyle="--", linewidth=1.0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{title or ylabel}\nrolling mean over {window} trial{'s' if window > 1 else ''}",
                 fontsize="medium")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    note = ("thin: each seed; thick: mean over seeds; band: 95 % t interval of that mean"
            if max(seeds, default=0) > 1 else "one seed: no band (run more seeds, e.g. --seeds 0:5)")
    fig.text(0.01, 0.01, note, fontsize="x-small", color="0.35")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def plot_curves(groups: Mapping[str, Sequence[Mapping[str, Any]]], metric: str, path: Path,
                *, title: str = "", changes: Sequence[int] = (), window: int | None = None,
                xlabel: str = "trial") -> Path:
    """One PNG of ``metric``: one colour per group of rows (e.g. a sweep's cells)."""
    rows = [r for g in groups.values() for r in g]
    if window is None:
        window = default_window(len({r["trial"] for r in rows}))
    fig = curve_figure({label: (g, metric) for label, g in groups.items()}, window=window,
                       ylabel=_ylabel(metric, is_binary(rows, metric)), title=title,
                       xlabel=xlabel, changes=changes)
    return _save(fig, path)


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def _file_name(metric: str) -> str:
    return "learning-" + "".join(c if c.isalnum() or c in "-_" else "_" for c in metric) + ".png"


def _group_metrics(rows: Sequence[Mapping[str, Any]], metrics: Sequence[str],
                   groups: Sequence[str]) -> dict[str, list[str]]:
    """``{"reward": ["reward.pioneer", "reward.r1"]}``: the metrics kept per robot group, for
    those where some group's value varies (a constant group is drawn too, for comparison)."""
    out: dict[str, list[str]] = {}
    for key in sorted({k for r in rows for k in r}):
        base, _, group = key.rpartition(".")
        if base and group in groups:
            out.setdefault(base, []).append(key)
    return {b: m for b, m in out.items() if any(k in metrics for k in m)}


def plot_run(run_dir: str | Path, out_dir: str | Path | None = None,
             pm: PluginManager | None = None, *, window: int | None = None,
             progress: Progress | None = None) -> list[Path]:
    """Every figure of a run directory (or of a sweep's / comparison's directory).

    Args:
        run_dir: what ``ethogram run`` (or ``sweep`` / ``compare``) wrote.
        out_dir: where to write (default ``run_dir/figures``).
        pm: the plugin manager whose ``ethogram_figures`` hooks add figures.
        window: trials per rolling mean (default a tenth of the trials).
        progress: called with ``(figures done, figures)`` as they are drawn.
    """
    run_dir = Path(run_dir)
    if (run_dir / SWEEP_FILE).is_file() and not (run_dir / rundir.METADATA).is_file():
        return plot_sweep(run_dir, out_dir, window=window, progress=progress)
    metadata = rundir.read_metadata(run_dir)
    out = Path(out_dir) if out_dir is not None else run_dir / "figures"
    rows = rundir.read_metrics(run_dir / rundir.METRICS)
    if not rows:
        raise UserError(f"{run_dir}: no trial has finished yet (empty {rundir.METRICS}); "
                        f"plot again when the run has made progress")
    window = _window(window, rows)
    rundir.make_dir(out)  # before any drawing: a --out that cannot be written is one line
    changes = [c["trial"] for c in metadata.get("schedule", [])]
    name = metadata.get("name", "")
    xlabel = trial_label(metadata)
    metrics = curve_metrics(rows, skip=["sim_time"])
    per_group = _group_metrics(rows, metrics, list(metadata.get("robots", {})))
    total = len(metrics) + len(per_group) + 1
    written = []
    for metric in metrics:
        fig = curve_figure({"": (rows, metric)}, window=window, xlabel=xlabel, changes=changes,
                           ylabel=_ylabel(metric, is_binary(rows, metric)),
                           title=f"{name}: {metric}")
        written.append(_save(fig, out / _file_name(metric)))
        _tick(progress, len(written), total)
    for base, members in per_group.items():
        lines = {m.rpartition(".")[2]: (rows, m) for m in members}
        binary = all(is_binary(rows, m) for m in members)
        fig = curve_figure(lines, window=window, xlabel=xlabel, changes=changes,
                           ylabel=_ylabel(base, binary) + " (per robot group)",
                           title=f"{name}: {base} per robot group")
        written.append(_save(fig, out / _file_name(f"{base}-per-group")))
        _tick(progress, len(written), total)
    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = get_plugin_manager()
    given = {"run_dir": run_dir, "out_dir": out, "metadata": metadata}
    for impl in reversed(pm.hook.ethogram_figures.get_hookimpls()):  # the order pluggy calls
        with rundir.reading_hook(impl.plugin_name, "ethogram_figures", run_dir):
            result = impl.function(**{a: given[a] for a in impl.argnames})
        if result:
            written.extend(Path(p) for p in result)
    _tick(progress, total, total)
    return written


def _window(window: int | None, rows: Sequence[Mapping[str, Any]]) -> int:
    if window is None:
        return default_window(len({r["trial"] for r in rows}))
    if isinstance(window, bool) or not isinstance(window, int) or window < 1:
        raise UserError(f"--window: expected a positive number of trials, got {window!r}")
    return window


def _tick(progress: Progress | None, done: int, total: int) -> None:
    if progress is not None:
        progress(done, total)


def plot_sweep(sweep_dir: str | Path, out_dir: str | Path | None = None, *,
               window: int | None = None, progress: Progress | None = None) -> list[Path]:
    """Curves of a sweep or comparison: one colour per cell, each with its band over seeds."""
    from ethogram.runner.sweep import Job, gather

    sweep_dir = Path(sweep_dir)
    info = rundir.read_json(sweep_dir / SWEEP_FILE)
    with rundir.damaged(sweep_dir / SWEEP_FILE):
        jobs = [Job(**job) for job in info["jobs"]]
        by = list(info["by"])
    rows = gather(jobs)
    if not rows:
        raise UserError(f"{sweep_dir}: no trial has finished yet")
    window = _window(window, rows)
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for row in rows:
        label = ", ".join(f"{b}={row.get(b)}" for b in by) if by else ""
        groups.setdefault(label, []).append(row)
    out = Path(out_dir) if out_dir is not None else sweep_dir / "figures"
    rundir.make_dir(out)
    xlabel = "trial"
    if jobs and (Path(jobs[0].run_dir) / rundir.METADATA).is_file():
        xlabel = trial_label(rundir.read_metadata(Path(jobs[0].run_dir)))
    metrics = curve_metrics(rows, skip=[*by, "sim_time"])
    written = []
    for metric in metrics:
        written.append(plot_curves(groups, metric, out / _file_name(metric), window=window,
                                   title=f"{info.get('name', '')}: {metric}", xlabel=xlabel))
        _tick(progress, len(written), len(metrics))
    return written
