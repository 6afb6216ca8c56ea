"""The experiment subcommands of ``ethogram``: run, sweep, plot, replay, compare.

Each command is a thin layer over the library functions of :mod:`ethogram.runner`; every
mistake a user can make ends in a :class:`~ethogram.errors.UserError`, which the CLI prints as
one line with exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ethogram.cli import command
from ethogram.errors import Interrupted, UserError

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["PM_FACTORY", "parse_seed_arg", "plugin_manager"]

#: builds the plugin manager the commands use (``None``: the installed plugins); tests and
#: embedding applications set a picklable factory (e.g. :class:`~ethogram.runner.sweep.PluginFile`)
PM_FACTORY: Callable[[], PluginManager] | None = None

#: metrics printed first in summaries, when present
MAIN_METRICS = ("reward", "cycles")
MAX_COLUMNS = 6


def plugin_manager() -> PluginManager:
    if PM_FACTORY is not None:
        return PM_FACTORY()
    from ethogram.plugins import get_plugin_manager

    return get_plugin_manager()


def parse_seed_arg(text: str) -> list[int]:
    """``--seeds``: ``0:10`` (half-open range), ``0,1,2`` or ``7``."""
    text = text.strip()
    match = re.fullmatch(r"(\d+)\s*:\s*(\d+)", text)
    if match:
        from ethogram.spec import MAX_SEEDS

        start, stop = int(match.group(1)), int(match.group(2))
        if stop - start > MAX_SEEDS:
            raise UserError(f"--seeds {text!r}: {stop - start} seeds, more than the "
                            f"{MAX_SEEDS} a run may have; give a smaller range")
        if start < stop:
            return list(range(start, stop))
    elif re.fullmatch(r"\d+(\s*,\s*\d+)*", text):
        seeds = [int(s) for s in text.split(",")]
        if len(set(seeds)) == len(seeds):
            return seeds
    raise UserError(f"--seeds {text!r}: write a range like 0:10 (seeds 0 to 9), a list like "
                    f"0,1,2 or one seed; seeds are distinct non-negative integers")


def _positive(name: str, value: int | None) -> int | None:
    if value is not None and value < 1:
        raise UserError(f"{name}: expected a positive integer, got {value}")
    return value


def _default_out(kind: str, name: str) -> Path:
    return Path("runs") / f"{kind}{name}-{time.strftime('%Y%m%d-%H%M%S')}"


def _load(args: argparse.Namespace, pm: PluginManager):
    """The experiment spec named by ``args.spec`` (a file or a registered experiment name);
    ``args.spec`` becomes its path, which sweep and compare workers load again."""
    from ethogram.errors import SpecError
    from ethogram.spec import ExperimentSpec, is_robot_spec, load_toml, spec_path

    if isinstance(args.seeds, str):
        args.seeds_text = args.seeds
        args.seeds = parse_seed_arg(args.seeds)
    name = getattr(args, "command", None) or "run"
    takes = (f"this is a robot spec; 'ethogram {name}' takes an experiment spec",
             "write one with [experiment], [scene] and [robots.<group>] spec = <this robot> "
             "(see docs/specs.md), or run a registered experiment by name")
    ref = str(args.spec)
    if not Path(ref).is_file() and ref not in pm.experiments and ref in pm.robots:
        raise SpecError(ref, "", *takes)
    path = spec_path(ref, pm, kinds=("experiment",))
    data = load_toml(path)
    if is_robot_spec(data):
        raise SpecError(path, "", *takes)
    args.spec = str(path)
    return ExperimentSpec.from_dict(data, pm, file=path)


def _sets(args: argparse.Namespace) -> list[tuple[str, list[Any]]]:
    from ethogram.runner.overrides import parse_set

    return [parse_set(text) for text in args.set or ()]


def _summary_columns(rows: Sequence[dict[str, Any]], first: Sequence[str]) -> list[str]:
    metrics = {k for r in rows for k in r if not k.endswith(".std") and k not in first
               and k not in ("runs", "robots", "sim_time") and isinstance(r[k], float)}
    ordered = [m for m in MAIN_METRICS if m in metrics]
    ordered += sorted(m for m in metrics if m.startswith("events.") and m not in ordered)
    ordered += sorted(m for m in metrics if m not in ordered and not m.startswith("reward."))
    return [*first, "runs", *ordered[:MAX_COLUMNS]]


def _common(p: argparse.ArgumentParser, *, resume: bool = False) -> None:
    p.add_argument("spec", metavar="SPEC",
                   help="experiment spec: a TOML file, or the name of a registered experiment")
    p.add_argument("--seeds", metavar="SEEDS",
                   help="seeds instead of the spec's: 0:10, 0,1,2 or 7")
    p.add_argument("--trials", type=int, metavar="N", help="trials per seed instead of the spec's")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="output directory (default: runs/<name>-<date-time>)")
    p.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="set a spec key, e.g. learners.pick.explore=0.1 (repeatable)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--list-paths", action="store_true",
                   help="print the paths --set accepts for this spec and exit")


class _Resumable:
    """Turns Ctrl-C inside a command into a message saying how to resume it."""

    def __init__(self, command: str, args: argparse.Namespace, out: Path) -> None:
        self.out = out
        self.line = _resume_line(command, args, out)

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind, exc, tb) -> None:
        if kind is not None and issubclass(kind, KeyboardInterrupt):
            raise Interrupted(f"every finished trial is kept in {self.out}; resume with: "
                              f"{self.line}") from None


def _resume_line(command: str, args: argparse.Namespace, out: Path) -> str:
    """The command line that continues an interrupted ``command``."""
    import shlex

    parts = ["ethogram", command, str(args.spec), "--out", str(out), "--resume"]
    if getattr(args, "seeds_text", None):
        parts += ["--seeds", args.seeds_text]
    if args.trials is not None:
        parts += ["--trials", str(args.trials)]
    for text in args.set or ():
        parts += ["--set", text]
    for flag in ("point", "learners", "metric"):
        value = getattr(args, flag, None)
        if value is not None and not (flag == "metric" and value == "reward"):
            parts += [f"--{flag}", value]
    return shlex.join(parts)


@contextlib.contextmanager
def _lock_sweep(out: Path, resume: bool) -> Iterator[None]:
    """Refuse a sweep ``--resume`` of a non-sweep directory; lock the sweep directory while the
    block runs. A sweep that fails before any of its runs started (the backend cannot be
    reached, a worker cannot build its plugins) removes the directory it created, so that
    nothing half-made is left."""
    import shutil

    from ethogram.runner import rundir
    from ethogram.runner.lock import DirectoryLock
    from ethogram.runner.plot import SWEEP_FILE

    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: is a file, not a directory; choose another --out")
    if resume and not (out / SWEEP_FILE).is_file():
        raise UserError(f"--resume: {out} is not a sweep directory (no {SWEEP_FILE}); give "
                        f"the --out of the interrupted command")
    created = not out.exists()
    with DirectoryLock(out, "sweep directory"):
        try:
            yield
        except Exception:
            if created and not any(out.glob(f"*/*/{rundir.METADATA}")):
                shutil.rmtree(out, ignore_errors=True)
            raise


def _print_notes(name: str, runner: Any) -> None:
    """Say on stderr what the spec asks for that a run cut short by ``--trials`` skips."""
    for note in runner.notes():
        print(f"note: {name}: {note}", file=sys.stderr)


def _list_paths(spec, pm) -> int:
    from ethogram.runner.overrides import valid_paths

    for path in valid_paths(spec, pm):
        print(path)
    return 0


# --- run --------------------------------------------------------------------------------------


def _run_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("--resume", action="store_true",
                   help="continue the interrupted run in --out (no trial lost or run twice)")
    p.add_argument("--log", action="append", metavar="NAME", default=[],
                   help="also send every trial's metrics to this logger, e.g. tensorboard "
                        "(repeatable; 'ethogram plugins' lists the installed ones)")


def _single_sets(args: argparse.Namespace, name: str) -> dict[str, Any]:
    """``--set`` values of a command that runs one spec: one value per path."""
    overrides = {}
    for path, values in _sets(args):
        if len(values) != 1:
            raise UserError(f"--set {path}: '{name}' takes one value per path, got "
                            f"{len(values)}; use 'ethogram sweep' for a grid")
        overrides[path] = values[0]
    return overrides


@command("run", "run an experiment: trials x seeds, into a resumable run directory", _run_args)
def _run(args: argparse.Namespace) -> int:
    from ethogram.runner.experiment import Runner
    from ethogram.runner.overrides import apply_overrides
    from ethogram.runner.progress import Progress
    from ethogram.runner.sweep import format_table, summarise

    pm = plugin_manager()
    spec = _load(args, pm)
    if args.list_paths:
        return _list_paths(spec, pm)
    overrides = _single_sets(args, "run")
    spec = apply_overrides(spec, overrides, pm)
    if args.resume and args.out is None:
        raise UserError("--resume needs --out DIR: the directory of the run to continue")
    out = args.out or _default_out("", spec.name)
    runner = Runner(spec, pm, out, seeds=args.seeds, trials=_positive("--trials", args.trials),
                    overrides=overrides, log=args.log)
    _print_notes(spec.name, runner)
    with _Resumable("run", args, out), \
            Progress(spec.name, enabled=False if args.quiet else None) as progress:
        runner.progress = progress
        result = runner.run(resume=args.resume)
    from ethogram.runner import rundir

    rows = list(rundir.read_jsonl(out / rundir.METRICS))
    seeds = f"{len(result.seeds)} seed{'s' if len(result.seeds) != 1 else ''}"
    print(f"{spec.name}: {result.completed} of {runner.total} trials "
          f"({seeds} x {result.trials}) {result.status} in {out}")
    if rows:
        first = summarise(rows, [], first=True)[0]
        last = summarise(rows, [])[0]
        first["window"], last["window"] = "first trials", "last trials"
        print(format_table([first, last], _summary_columns([last], ["window"])))
    print(f"plots: ethogram plot {out}")
    return 0


# --- sweep ------------------------------------------------------------------------------------


def _pool_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="parallel runs (default: one per CPU)")
    p.add_argument("--backend", default="local", metavar="NAME",
                   help="local (process pool, default) or ray")


def _sweep_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    _pool_args(p)
    _resume_arg(p)


def _resume_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--resume", action="store_true",
                   help="continue the interrupted command in --out (running it again with the "
                        "same --out does the same)")


def _write_sweep_info(out: Path, name: str, spec_file: str, by: list[str], jobs: list) -> None:
    import attrs

    from ethogram.runner import rundir
    from ethogram.runner.plot import SWEEP_FILE

    out.mkdir(parents=True, exist_ok=True)
    rundir.write_atomic(out / SWEEP_FILE, rundir.dumps(
        {"name": name, "spec_file": spec_file, "by": by,
         "jobs": [attrs.asdict(j) for j in jobs]}, indent=2) + "\n")


def _execute(jobs: list, args: argparse.Namespace, pm: PluginManager, name: str) -> None:
    from ethogram.runner.progress import Progress
    from ethogram.runner.sweep import BACKENDS, run_jobs

    if args.backend not in BACKENDS:
        raise UserError(f"--backend: unknown backend {args.backend!r}; choose one of "
                        f"{', '.join(BACKENDS)}")
    workers = _positive("--jobs", args.jobs) or os.cpu_count() or 1
    with Progress(name, enabled=False if args.quiet else None, unit="run") as progress:
        run_jobs(jobs, PM_FACTORY, workers=workers, backend=args.backend, pm=pm,
                 progress=progress)


@command("sweep", "run a grid of --set values x seeds on a process pool or Ray", _sweep_args)
def _sweep(args: argparse.Namespace) -> int:
    from ethogram.runner.experiment import Runner
    from ethogram.runner.overrides import apply_overrides
    from ethogram.runner.sweep import format_table, gather, grid, make_jobs, summarise, write_csv

    pm = plugin_manager()
    spec = _load(args, pm)
    if args.list_paths:
        return _list_paths(spec, pm)
    sets = _sets(args)
    cells = grid(sets)
    seeds = args.seeds or list(spec.seeds)
    out = args.out or _default_out("sweep-", spec.name)
    for i, cell in enumerate(cells):  # every cell is checked before anything runs
        runner = Runner(apply_overrides(spec, cell, pm), pm, out, seeds=seeds, trials=args.trials)
        if i == 0:
            _print_notes(spec.name, runner)
    jobs = make_jobs(args.spec, cells, seeds, out, _positive("--trials", args.trials))
    by = [p for p, _v in sets]
    with _lock_sweep(out, args.resume), _Resumable("sweep", args, out):
        _write_sweep_info(out, spec.name, str(args.spec), by, jobs)
        _execute(jobs, args, pm, spec.name)
        rows = gather(jobs)
        write_csv(out / "results.csv", rows, [*by, "seed", "trial"])
        summary = summarise(rows, by)
        write_csv(out / "summary.csv", summary, [*by, "runs"])
    print(f"{spec.name}: {len(cells)} cells x {len(seeds)} seeds = {len(jobs)} runs in {out}")
    print("mean ± std over seeds of the mean over each run's last trials:")
    print(format_table(summary, _summary_columns(summary, by)))
    print(f"results: {out / 'results.csv'}; plots: ethogram plot {out}")
    return 0


# --- plot -------------------------------------------------------------------------------------


def _plot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR",
                   help="a run, sweep or compare directory")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="where to write (default RUN_DIR/figures)")
    p.add_argument("--window", type=int, metavar="N",
                   help="trials per rolling mean (default a tenth of the trials)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


@command("plot", "draw a run's learning curves and the plugins' figures (PNG)", _plot_args)
def _plot(args: argparse.Namespace) -> int:
    from ethogram.runner.plot import plot_run
    from ethogram.runner.progress import Progress

    if not args.run_dir.is_dir():
        raise UserError(f"{args.run_dir}: no such directory; give a directory written by "
                        f"'ethogram run', 'sweep' or 'compare'")
    with Progress("plot", enabled=False if args.quiet else None, unit="figure") as progress:
        written = plot_run(args.run_dir, args.out, plugin_manager(),
                           window=_positive("--window", args.window), progress=progress)
    for path in written:
        print(path)
    return 0


# --- replay -----------------------------------------------------------------------------------


def _replay_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    p.add_argument("--trial", type=int, required=True, metavar="K", help="the trial to replay")
    p.add_argument("--seed", type=int, metavar="S", help="whose trial (default: the first seed)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE",
                   help="FILE.gif, FILE.mp4, or FILE.png for one frame")
    p.add_argument("--fps", type=float, metavar="F", help="frames per second (default: real time)")
    p.add_argument("--frame", type=int, metavar="I", help="with .png: which frame (default middle)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


@command("replay", "re-render a recorded trial, with the behavior in control on each robot",
         _replay_args)
def _replay(args: argparse.Namespace) -> int:
    from ethogram.runner.progress import Progress
    from ethogram.runner.replay import replay

    with Progress(f"replay trial {args.trial}", enabled=False if args.quiet else None,
                  unit="frame") as progress:
        out = replay(args.run_dir, args.trial, args.out, seed=args.seed, fps=args.fps,
                     frame=args.frame, pm=plugin_manager(), progress=progress)
    print(out)
    return 0


# --- compare ----------------------------------------------------------------------------------


def _compare_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    _pool_args(p)
    _resume_arg(p)
    p.add_argument("--point", metavar="NAME", help="decision point: <learner> or <group>.<learner>")
    p.add_argument("--learners", metavar="A,B", help="compare only these (none = no learning)")
    p.add_argument("--metric", default="reward", metavar="NAME",
                   help="the metric ranked by (default reward; e.g. events.delivered)")
    p.add_argument("--minimize", action="store_true", help="lower --metric is better")
    p.add_argument("--last", type=float, default=None, metavar="FRACTION",
                   help="score each run by the mean over this share of its last trials "
                        "(default 0.1; 1 = every trial)")


@command("compare", "run every installed learner (and no learning) on the same seeds, ranked",
         _compare_args)
def _compare(args: argparse.Namespace) -> int:
    from ethogram.runner.compare import (
        candidates,
        compare_jobs,
        describe_pairs,
        describe_settings,
        find_point,
        pairwise,
        significance,
    )
    from ethogram.runner.overrides import apply_overrides
    from ethogram.runner.plot import plot_sweep
    from ethogram.runner.progress import Progress
    from ethogram.runner.sweep import LAST_FRACTION, format_table, gather, summarise, write_csv

    last = LAST_FRACTION if args.last is None else args.last
    if not 0.0 < last <= 1.0:
        raise UserError(f"--last {args.last}: expected a share of the trials in (0, 1], e.g. "
                        f"0.1 for the last tenth or 1 for every trial")
    pm = plugin_manager()
    spec = _load(args, pm)
    if args.list_paths:
        return _list_paths(spec, pm)
    overrides = _single_sets(args, "compare")
    spec = apply_overrides(spec, overrides, pm)
    group, point = find_point(spec, args.point)
    only = [s.strip() for s in args.learners.split(",")] if args.learners else None
    learners, rejected, used = candidates(spec, pm, group, point, only)
    if not learners:
        raise UserError("no learner can serve decision point "
                        f"{group}.{point}: " + "; ".join(f"{k}: {v}" for k, v in rejected.items()))
    fixed = {"reward", "cycles", "sim_time", "robots", *(f"reward.{g}" for g in spec.robots)}
    if args.metric not in fixed and not args.metric.startswith("events."):
        raise UserError(f"--metric {args.metric}: not a metric of these runs; metrics: "
                        f"{', '.join(sorted(fixed))} and events.<name> for each scene event")
    seeds = args.seeds or list(spec.seeds)
    out = args.out or _default_out("compare-", spec.name)
    from ethogram.runner.experiment import Runner

    _print_notes(spec.name, Runner(spec, pm, out, seeds=seeds,
                                   trials=_positive("--trials", args.trials)))
    jobs = compare_jobs(args.spec, spec, learners, group, point, seeds, out,
                        _positive("--trials", args.trials), overrides, used)
    with _lock_sweep(out, args.resume), _Resumable("compare", args, out):
        _write_sweep_info(out, spec.name, str(args.spec), ["learner"], jobs)
        _execute(jobs, args, pm, spec.name)
    rows = gather(jobs)
    summary = summarise(rows, ["learner"], last)
    if args.metric.startswith("events.") and not any(args.metric in s for s in summary):
        # an event that never happened counts 0 (metrics lines only list those that did)
        print(f"note: no run reported a {args.metric[len('events.'):]!r} event; every "
              f"learner scores 0 on {args.metric}", file=sys.stderr)
        for s in summary:
            s[args.metric], s[f"{args.metric}.std"] = 0.0, 0.0
    if not any(args.metric in s for s in summary):
        names = sorted({k for s in summary for k in s if not k.endswith(".std")} - {"learner",
                                                                                   "runs"})
        raise UserError(f"--metric {args.metric}: not a metric of these runs; metrics: "
                        f"{', '.join(names)}")
    sign = 1.0 if args.minimize else -1.0
    summary.sort(key=lambda s: (sign * s[args.metric], s["learner"]))
    for rank, s in enumerate(summary, 1):
        s["rank"] = rank
    significance(summary, rows, args.metric, last)
    write_csv(out / "results.csv", rows, ["learner", "seed", "trial"])
    write_csv(out / "compare.csv", summary, ["rank", "learner", "runs"])
    columns = _summary_columns(summary, ["rank", "learner"])
    columns.remove(args.metric) if args.metric in columns else None
    for extra in (f"{args.metric} 95% CI", "p vs none"):
        columns.remove(extra) if extra in columns else None
    columns[3:3] = [args.metric, f"{args.metric} 95% CI"] + (
        ["p vs none"] if any("p vs none" in s for s in summary) else [])
    window = "every trial" if last >= 1.0 else f"the last {last:g} of the trials"
    print(f"{spec.name}: decision point {group}.{point}, {len(learners)} learners x "
          f"{len(seeds)} seeds, ranked by {args.metric} "
          f"({'lower' if args.minimize else 'higher'} is better, mean over {window}; 95 % t "
          f"interval over seeds; p: two-sided permutation test against no learning):")
    print(format_table(summary, columns))
    apart = [str(s["learner"]) for s in summary if s.get("p vs none", 1.0) < 0.05]
    print("differ from no learning at p < 0.05: " + (", ".join(apart) or "none"))
    for line in describe_pairs(pairwise(summary, rows, args.metric, last)):
        print(line)
    for line in describe_settings(used):
        print(line)
    for name, why in sorted(rejected.items()):
        print(f"skipped {name}: cannot serve {group}.{point} ({why})")
    try:
        with Progress("plot", enabled=False if args.quiet else None, unit="figure") as bar:
            figures = plot_sweep(out, progress=bar)
    except UserError as exc:
        print(f"no plot: {exc}")
    else:
        chosen = [f for f in figures if f.stem.endswith(re.sub(r"[^\w-]", "_", args.metric))]
        print(f"plot: {(chosen or figures)[0] if figures else 'none'}")
    print(f"results: {out / 'compare.csv'}")
    return 0
