"""Grids of runs: every combination of ``--set`` values times every seed, on a backend.

A *cell* is one combination of values; each (cell, seed) is one ordinary run directory,
``OUT/<index>-<path=value,...>/seed-<s>``, so everything that works on a run (``plot``,
``replay``, ``--resume``) works on a sweep's runs. Re-running a sweep with the same ``--out``
resumes each unfinished run and skips finished ones (a run resumed with nothing left to do
writes nothing).

Backends:

``local`` (default)
    ``--jobs 1`` runs in this process; more jobs use a process pool (:data:`START_METHOD`).
    Each worker builds its own plugin manager with the factory it is given.
``ray``
    one Ray task per run (``pip install 'ethogram[ray]'``). Connects to ``RAY_ADDRESS`` if set
    (an address where nothing answers within :data:`RAY_CONNECT_TIMEOUT` is an error, not
    minutes of Ray's retries), else starts a local Ray instance. On a cluster ``--out`` must be
    on a filesystem every node sees.

**Interruptions.** A sweep is as interruptible as a run: every cell is a resumable run
directory with its own lock (:mod:`ethogram.runner.lock`), and the sweep directory is locked
too, so a second sweep on one ``--out`` is refused. Pool workers die with the sweep: each
asks the kernel to kill it when its parent dies (``PR_SET_PDEATHSIG`` on Linux) and watches
its parent's pid besides (elsewhere, and for the Ray path on the same host), and ignores
Ctrl-C, which the parent answers by killing the pool. On Ray, a sweep that stops for any
reason disconnects, which ends its Ray job and with it every task of the job, on every node. Killed at any moment, a sweep run again
(``--resume``) gives the same files as one never interrupted.

At the end the runs' per-trial metrics are gathered into one tidy table, ``results.csv`` (one
row per cell, seed and trial; the ``--set`` paths are columns), and ``summary.csv`` holds each
cell's mean and standard deviation over seeds of the mean over its last trials.
"""

from __future__ import annotations

import csv
import importlib.util
import itertools
import math
import os
import re
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.errors import UserError
from ethogram.runner import rundir

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["BACKENDS", "Job", "PluginFile", "grid", "make_jobs", "run_jobs", "gather",
           "summarise", "format_table", "write_csv"]

BACKENDS = ("local", "ray")
#: process start method of the local pool: ``fork`` on Linux (fast, and workers inherit the
#: plugins registered in code); ``spawn`` elsewhere, where forking is unsafe
START_METHOD = "fork" if sys.platform == "linux" else "spawn"
#: share of the last trials a summary averages over (at least one trial)
LAST_FRACTION = 0.1


@attrs.frozen
class PluginFile:
    """A picklable plugin-manager factory: installed plugins plus plugins from Python files.

    For plugins that are not installed (tests, notebooks): each file is imported by path and
    its ``attribute`` registered. Pass one as ``pm_factory`` to :func:`run_jobs`.
    """

    paths: tuple[str, ...]
    attribute: str = "PLUGIN"
    load_entrypoints: bool = True

    def __call__(self) -> PluginManager:
        from ethogram.plugins import get_plugin_manager

        pm = (get_plugin_manager() if self.load_entrypoints
              else get_plugin_manager(load_entrypoints=False, environ={}))
        for path in self.paths:
            name = "ethogram_pluginfile_" + re.sub(r"\W", "_", Path(path).stem)
            module = sys.modules.get(name)
            if module is None:
                spec = importlib.util.spec_from_file_location(name, path)
                if spec is None or spec.loader is None:
                    raise UserError(f"cannot import plugin file {path}")
                module = importlib.util.module_from_spec(spec)
                sys.modules[name] = module
                spec.loader.exec_module(module)
            pm.add_plugin(getattr(module, self.attribute), Path(path).stem)
        return pm


@attrs.frozen
class Job:
    """One run of a sweep (plain data, sent to workers)."""

    spec_file: str
    overrides: Mapping[str, Any]
    seed: int
    run_dir: str
    trials: int | None = None
    #: ``(group, decision point, learner type or None, its parameters)``: swap a learner
    #: (``compare``)
    learner: tuple[str, str, str | None, Mapping[str, Any]] | None = None
    #: labels for the results table (``--set`` values, or the learner compared)
    labels: Mapping[str, Any] = attrs.field(factory=dict)


def grid(sets: Sequence[tuple[str, list[Any]]]) -> list[dict[str, Any]]:
    """Every combination of the values, in order (the last path varies fastest)."""
    paths = [p for p, _v in sets]
    if len(set(paths)) != len(paths):
        raise UserError("--set: the same path is given twice; give all its values in one --set")
    return [dict(zip(paths, combo, strict=True))
            for combo in itertools.product(*(values for _p, values in sets))]


def _slug(cell: Mapping[str, Any]) -> str:
    text = ",".join(f"{p}={rundir.dumps(v) if not isinstance(v, str) else v}"
                    for p, v in cell.items()) or "base"
    return re.sub(r"[^A-Za-z0-9._=,+-]+", "_", text)[:120]


def make_jobs(spec_file: str | Path, cells: list[dict[str, Any]], seeds: Sequence[int],
              out: Path, trials: int | None = None) -> list[Job]:
    """One job per cell and seed, in ``out/<index>-<cell>/seed-<s>``."""
    jobs = []
    for index, cell in enumerate(cells):
        cell_dir = out / f"{index:03d}-{_slug(cell)}"
        for seed in seeds:
            jobs.append(Job(str(spec_file), dict(cell), int(seed),
                            str(cell_dir / f"seed-{seed}"), trials, None, dict(cell)))
    return jobs


def run_job(job: Job, pm: PluginManager, progress: Callable | None = None) -> dict[str, Any]:
    """Run (or resume, or skip when finished) one job in this process."""
    from ethogram.runner.experiment import run_experiment
    from ethogram.runner.overrides import apply_overrides
    from ethogram.spec import ExperimentSpec

    spec = ExperimentSpec.from_toml(job.spec_file, pm)
    spec = apply_overrides(spec, job.overrides, pm)
    if job.learner is not None:
        from ethogram.runner.compare import swap_learner

        spec = swap_learner(spec, pm, *job.learner)
    run_dir = Path(job.run_dir)
    resume = (run_dir / rundir.METADATA).is_file()
    result = run_experiment(spec, pm, run_dir, resume=resume, seeds=[job.seed], trials=job.trials,
                            overrides=job.overrides, progress=progress)
    return {"run_dir": str(run_dir), "status": result.status, "completed": result.completed,
            "wall_time": result.wall_time, "sim_time": result.sim_time}


#: seconds between a worker's checks that the process which started it is still alive
WATCH_PARENT_EVERY = 0.25


def _die_with(parent: int, *, child: bool) -> None:
    """Make this worker process end when process ``parent`` does (however it ends).

    Args:
        parent: the sweep's process id.
        child: this process was forked or spawned by ``parent`` (a local pool worker); else
            it is a Ray worker on the same host, started by Ray's own daemons.
    """
    import signal
    import threading
    import time

    if child:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to answer
        if sys.platform == "linux":
            try:
                import ctypes

                ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
            except (OSError, AttributeError):
                pass

    def alive() -> bool:
        if child:
            return os.getppid() == parent  # an orphan is adopted by another process
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            pass
        return True

    def watch() -> None:
        while alive():
            time.sleep(WATCH_PARENT_EVERY)
        os._exit(1)

    if not alive():
        os._exit(1)
    threading.Thread(target=watch, name="ethogram-watch-parent", daemon=True).start()


def _pool_init(parent: int) -> None:
    _die_with(parent, child=True)


#: drivers this (Ray worker) process already watches
_WATCHED: set[tuple[str, int]] = set()


def _worker(job: Job, pm_factory: Callable[[], PluginManager],
            driver: tuple[str, int] | None = None) -> dict[str, Any]:
    if driver is not None and driver not in _WATCHED:  # a Ray task
        import socket

        _WATCHED.add(driver)
        if driver[0] == socket.gethostname():
            _die_with(driver[1], child=False)
    try:
        return run_job(job, pm_factory())
    except UserError as exc:  # subclasses with several arguments do not unpickle
        raise UserError(str(exc)) from None


def run_jobs(jobs: Sequence[Job], pm_factory: Callable[[], PluginManager] | None = None, *,
             workers: int = 1, backend: str = "local", pm: PluginManager | None = None,
             progress: Callable[[int, int, float, float], None] | None = None
             ) -> list[dict[str, Any]]:
    """Run every job; results in job order.

    Args:
        jobs: from :func:`make_jobs`.
        pm_factory: builds a plugin manager in each worker (default: the installed plugins);
            must be picklable for ``workers > 1`` and for Ray.
        workers: parallel runs (local backend).
        backend: ``"local"`` or ``"ray"``.
        pm: the plugin manager for in-process runs (``workers == 1``); default
            ``pm_factory()``.
        progress: called as runs finish, with ``(runs done, runs, sim seconds, wall seconds)``.
    """
    if backend not in BACKENDS:
        raise UserError(f"--backend: unknown backend {backend!r}; choose one of "
                        f"{', '.join(BACKENDS)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise UserError(f"--jobs: expected a positive integer, got {workers!r}")
    if pm_factory is None:
        from ethogram.plugins import get_plugin_manager

        pm_factory = get_plugin_manager
    import time

    started = time.perf_counter()
    results: list[dict[str, Any] | None] = [None] * len(jobs)
    sim = 0.0

    def finished(i: int, result: dict[str, Any]) -> None:
        nonlocal sim
        results[i] = result
        sim += result["sim_time"]
        if progress is not None:
            progress(sum(r is not None for r in results), len(jobs), sim,
                     time.perf_counter() - started)

    if backend == "ray":
        _run_ray(jobs, pm_factory, finished)
    elif workers == 1 or len(jobs) <= 1:
        pm = pm if pm is not None else pm_factory()
        for i, job in enumerate(jobs):
            finished(i, run_job(job, pm))
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        context = multiprocessing.get_context(START_METHOD)
        pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context,
                                   initializer=_pool_init, initargs=(os.getpid(),))
        try:
            futures = {pool.submit(_worker, job, pm_factory): i for i, job in enumerate(jobs)}
            for future in as_completed(futures):
                finished(futures[future], future.result())
        except BaseException:
            _kill_pool(pool)
            raise
        pool.shutdown()
    return [r for r in results if r is not None]


def _kill_pool(pool: Any) -> None:
    """Stop a process pool now: queued jobs dropped, running workers killed.

    Each run directory stays consistent (writes are atomic, appends cut back on resume), so
    killing is safe; waiting for running jobs would make Ctrl-C take a whole run.
    """
    processes = list(getattr(pool, "_processes", {}).values())  # no public API for this
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(timeout=5)
    # the pool's manager thread notices the dead workers and ends; let it end before the
    # interpreter does, or it may print a stray OSError (a closed wake-up pipe) after the
    # command's own last line
    manager = getattr(pool, "_executor_manager_thread", None)  # no public API for this either
    if manager is not None:
        manager.join(timeout=5)


#: seconds to wait for the Ray cluster at ``RAY_ADDRESS`` to answer before giving up (Ray
#: itself retries an address where nothing listens for minutes, printing warnings)
RAY_CONNECT_TIMEOUT = 10.0


def _probe_ray(address: str) -> None:
    """Refuse a ``RAY_ADDRESS`` of the form ``host:port`` where nothing answers."""
    import socket

    host, _sep, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise UserError(f"--backend ray: RAY_ADDRESS={address!r} is not host:port (e.g. "
                        f"10.0.0.5:6379), 'auto' or ray://host:port; fix it, or unset it to "
                        f"start a local Ray node")
    try:
        socket.create_connection((host, int(port)), timeout=RAY_CONNECT_TIMEOUT).close()
    except OSError as exc:
        raise UserError(f"--backend ray: nothing answers at RAY_ADDRESS={address} "
                        f"({exc.strerror or exc}); start the cluster's head there ('ray start "
                        f"--head'), or unset RAY_ADDRESS to start a local Ray node") from None


def _connect_ray(ray: Any) -> bool:
    """Connect to ``RAY_ADDRESS``, or start a local Ray node; whether this call did (then the
    sweep disconnects at the end, which ends its Ray job and every task of it)."""
    if ray.is_initialized():
        return False
    address = os.environ.get("RAY_ADDRESS") or None
    if address and address != "auto" and not address.startswith("ray://"):
        _probe_ray(address)
    try:
        ray.init(address=address, include_dashboard=False, log_to_driver=False,
                 configure_logging=False)
    except Exception as exc:  # Ray raises ConnectionError, RuntimeError, ValueError...
        where = f"the Ray cluster at RAY_ADDRESS={address}" if address else "a local Ray node"
        why = (str(exc).strip().splitlines() or [""])[0]
        raise UserError(f"--backend ray: could not start or reach {where} "
                        f"({type(exc).__name__}: {why}); check the cluster with 'ray status', "
                        f"or use --backend local") from None
    return True


def _run_ray(jobs: Sequence[Job], pm_factory: Callable[[], PluginManager],
             finished: Callable[[int, dict[str, Any]], None]) -> None:
    try:
        import ray
    except ImportError:
        raise UserError("--backend ray needs Ray, which is not installed; "
                        "pip install 'ethogram[ray]' (or use --backend local)") from None
    started_here = _connect_ray(ray)
    try:
        remote = ray.remote(num_cpus=1)(_worker)
        import socket

        driver = (socket.gethostname(), os.getpid())
        refs = {remote.remote(job, pm_factory, driver): i for i, job in enumerate(jobs)}
        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    finished(refs[ref], ray.get(ref))
        except BaseException:
            # Tasks of an interrupted sweep must not keep writing. Connected here, the
            # disconnection below ends the sweep's Ray job, and Ray kills its tasks; ray.cancel
            # is left to a caller's own connection, since cancelling a task that is finishing
            # at that moment can abort the driver (a race inside Ray: "Tried to complete task
            # that was not pending", Ray 2.61).
            if not started_here:
                for ref in pending:
                    ray.cancel(ref, force=True)
            raise
    finally:
        if started_here:
            ray.shutdown()


# --- the tidy table ---------------------------------------------------------------------------


def gather(jobs: Sequence[Job]) -> list[dict[str, Any]]:
    """Every trial of every job's run as one row: the job's labels, then the metrics."""
    rows = []
    for job in jobs:
        for metrics in rundir.read_metrics(Path(job.run_dir) / rundir.METRICS):
            rows.append({**{k: _cell(v) for k, v in job.labels.items()}, **metrics})
    return rows


def _cell(value: Any) -> Any:
    return value if isinstance(value, str | int | float | bool) else rundir.dumps(value)


def write_csv(path: Path, rows: Sequence[Mapping[str, Any]], first: Sequence[str] = ()) -> None:
    """Write rows with the union of their columns (``first`` ones first, the rest sorted)."""
    columns = list(first)
    for row in rows:
        for key in row:
            if key not in columns and key not in first:
                columns.append(key)
    rest = sorted(c for c in columns if c not in first)
    columns = [c for c in first if any(c in r for r in rows)] + rest
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="", lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in columns})


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    n = len(values)
    mean = sum(values) / n
    var = sum((v - mean) ** 2 for v in values) / (n - 1) if n > 1 else 0.0
    return mean, math.sqrt(var)


SKIP = ("seed", "trial", "trial_seed")


def summarise(rows: Sequence[Mapping[str, Any]], by: Sequence[str],
              last_fraction: float = LAST_FRACTION, *, first: bool = False
              ) -> list[dict[str, Any]]:
    """Per group of ``by`` values: mean and std over seeds of each metric's last-trials mean.

    A run's score for a metric is its mean over the last ``ceil(last_fraction x trials)``
    trials (the first ones with ``first=True``); the summary gives, per metric, ``<metric>``
    (mean over seeds), ``<metric>.std`` and ``runs`` (the number of seeds).
    """
    groups: dict[tuple, dict[int, list[Mapping[str, Any]]]] = {}
    for row in rows:
        key = tuple(row.get(b) for b in by)
        groups.setdefault(key, {}).setdefault(row["seed"], []).append(row)
    # a metric missing from a row is 0 there (an event that never happened is not counted)
    metrics = sorted({m for r in rows for m, v in r.items()
                      if m not in SKIP and m not in by and isinstance(v, int | float)
                      and not isinstance(v, bool)})
    out = []
    for key, seeds in groups.items():
        summary: dict[str, Any] = dict(zip(by, key, strict=True))
        summary["runs"] = len(seeds)
        for metric in metrics:
            scores = []
            for runs in seeds.values():
                runs = sorted(runs, key=lambda r: r["trial"])
                window = max(1, math.ceil(last_fraction * len(runs)))
                tail = runs[:window] if first else runs[-window:]
                scores.append(sum(float(r.get(metric, 0.0)) for r in tail) / len(tail))
            mean, std = _mean_std(scores)
            summary[metric] = mean
            summary[f"{metric}.std"] = std
        out.append(summary)
    return out


def format_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A plain-text table; numbers as 4 significant digits, ``x ± s`` where a std exists."""

    def fmt(row: Mapping[str, Any], column: str) -> str:
        value = row.get(column, "")
        if isinstance(value, float):
            text = f"{value:.4g}"
            std = row.get(f"{column}.std")
            return f"{text} ± {std:.2g}" if isinstance(std, float) else text
        return str(value)

    table = [list(columns)] + [[fmt(r, c) for c in columns] for r in rows]
    widths = [max(len(line[i]) for line in table) for i in range(len(columns))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip()
             for line in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
