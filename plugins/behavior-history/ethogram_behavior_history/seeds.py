"""Run a reproduction's seeds side by side, then join them into the one run directory the
reports read (``python -m ethogram_behavior_history.reproduce ... --jobs N``).

**Why.** The runner runs the seeds of a run directory one after another in one process, so a
six-seed configuration keeps one core busy for the whole run. Each seed is determined by itself
(the scene is reset with ``SeedSequence(seed, spawn_key=(0, trial))``, each controller with its
own spawn key: the ``seeding`` line of the metadata), so seed ``s`` gives the same trials run
alone as after other seeds. Here every seed runs as its own run directory
(``OUT/<config>-<variant>-seeds/seed-<s>``, resumable on its own), in a pool of worker
processes, and the finished seeds are joined into ``OUT/<config>-<variant>``: the same files,
lines in seed order, as a sequential run of those seeds writes (only ``timing.jsonl``, wall
clock, differs, as it does between any two runs).

**Extending a run.** With ``--resume``, the seeds an existing, finished run directory already
holds are kept and only the missing ones run: going from 4 to 6 seeds costs 2 seeds, not 6.

Rejected: teaching the runner to run one directory's seeds in parallel (its resume point is a
single (seed, trial) position, which is what makes a kill -9 lose nothing), and reading several
directories in every report (each reader would need it).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ethogram.errors import UserError

__all__ = ["seed_dir", "finished_seeds", "join_runs", "run_parallel"]

#: metadata keys that may differ between the parts of a join: what was installed when each
#: part ran, where its spec came from and which seeds it held; every other key (spec, resolved
#: parameters, robots, schedule, seeding, record, trials) must agree, or the parts are not one
#: experiment
_PER_PART = ("plugins", "spec_file", "log", "seeds", "spec")


def seed_dir(out: str | Path, name: str, variant: str, seed: int) -> Path:
    """The run directory of one ``seed`` of configuration ``name``'s ``variant``."""
    return Path(out) / f"{name}-{variant}-seeds" / f"seed-{seed}"


def finished_seeds(run_dir: str | Path) -> list[int]:
    """The seeds ``run_dir`` ran to the end (none for a missing or unfinished directory)."""
    run_dir = Path(run_dir)
    if not (run_dir / "metadata.json").is_file() or not (run_dir / "resume.json").is_file():
        return []
    from ethogram.runner import rundir

    seeds = list(rundir.read_metadata(run_dir).get("seeds") or [])
    point = rundir.read_json(run_dir / rundir.RESUME)
    return seeds[: int(point.get("seed_index", 0))]


def _comparable(meta: dict[str, Any]) -> dict[str, Any]:
    spec = dict(meta.get("spec") or {})
    spec["experiment"] = {k: v for k, v in (spec.get("experiment") or {}).items()
                          if k != "seeds"}
    return {**{k: v for k, v in meta.items() if k not in _PER_PART}, "spec": spec}


def join_runs(parts: Sequence[str | Path], seeds: Sequence[int], out: str | Path) -> Path:
    """Join finished run directories ``parts`` (each holding some of ``seeds``) into ``out``.

    Each seed comes from the first part that finished it; the parts must be runs of one
    experiment (same metadata but for :data:`_PER_PART`). ``out`` may be one of the parts: the
    joined directory is written beside it and replaces it only when complete.
    """
    from ethogram.runner import rundir

    out = Path(out)
    source: dict[int, Path] = {}
    metas: dict[Path, dict[str, Any]] = {}
    for part in map(Path, parts):
        for seed in finished_seeds(part):
            source.setdefault(seed, part)
            metas.setdefault(part, rundir.read_metadata(part))
    missing = [s for s in seeds if s not in source]
    if missing:
        raise UserError(f"{out}: seeds {missing} are not finished in any of "
                        f"{', '.join(str(p) for p in parts)}; run them first (--resume)")
    used = [source[s] for s in seeds]
    first = _comparable(metas[used[-1]])
    for part in dict.fromkeys(used):
        if _comparable(metas[part]) != first:
            keys = sorted(k for k in set(first) | set(_comparable(metas[part]))
                          if first.get(k) != _comparable(metas[part]).get(k))
            raise UserError(f"{part}: not a run of the same experiment as {used[-1]} "
                            f"(metadata differs in {', '.join(keys)}); cannot join them")
    # the newest part's metadata (the current installation), with the joined seeds
    meta = json.loads(json.dumps(metas[used[-1]]))
    meta["seeds"] = list(seeds)
    meta.setdefault("spec", {}).setdefault("experiment", {})["seeds"] = list(seeds)
    tmp = out.with_name(out.name + ".joining")
    if tmp.exists():
        shutil.rmtree(tmp)
    (tmp / "checkpoints").mkdir(parents=True)
    rundir.write_atomic(tmp / rundir.METADATA, rundir.dumps(meta, indent=2) + "\n")
    for name in rundir.APPEND_FILES:
        with open(tmp / name, "w", encoding="utf-8") as f:
            for seed in seeds:
                path = source[seed] / name
                if not path.is_file():
                    continue
                for line in path.read_text(encoding="utf-8").splitlines(keepends=True):
                    if line.strip() and json.loads(line).get("seed") == seed:
                        f.write(line)
    for seed in seeds:
        for path in sorted((source[seed] / "checkpoints").glob(f"seed-{seed}-trial-*.json")):
            shutil.copy2(path, tmp / "checkpoints" / path.name)
        snaps = source[seed] / "snapshots" / f"seed-{seed}"
        if snaps.is_dir():
            shutil.copytree(snaps, tmp / "snapshots" / f"seed-{seed}")
    point = {"seed_index": len(seeds), "next_trial": 0, "robots": {},
             "lengths": rundir.file_lengths(tmp)}
    rundir.write_atomic(tmp / rundir.RESUME, rundir.dumps(point) + "\n")
    if out.exists():
        old = out.with_name(out.name + ".replaced")
        if old.exists():
            shutil.rmtree(old)
        out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old)
    else:
        tmp.rename(out)
    return out


def _run_one(job: tuple[Any, str, int, Path, dict[str, Any]]) -> tuple[Any, str, int, str]:
    from ethogram_behavior_history.reproduce import run_configuration

    name, variant, seed, directory, options = job
    options = dict(options)
    resume = options.pop("resume") and (directory / "metadata.json").is_file()
    result = run_configuration(name, directory, seeds=[seed], variant=variant, quiet=True,
                               resume=resume, **options)
    return name, variant, seed, result.status


def run_parallel(runs: Sequence[tuple[Any, str]], seeds: Sequence[int], out: str | Path, *,
                 jobs: int, resume: bool = False, trials: int | None = None,
                 max_cycles: int | None = None,
                 report: Callable[[str], None] | None = print,
                 **spec_options: Any) -> dict[tuple[str, str], Path]:
    """Run every ``(configuration, variant)`` of ``runs`` on ``seeds`` with ``jobs`` worker
    processes, one run directory per seed, and join each into ``OUT/<config>-<variant>``.

    With ``resume``, finished seeds of an existing ``OUT/<config>-<variant>`` are kept and
    unfinished per-seed directories continue; without it an existing directory is refused as
    the runner refuses it. ``spec_options`` go to
    :func:`~ethogram_behavior_history.reproduce.run_configuration`; one holding a plugin
    manager (``pm``, as tests pass) runs the seeds in this process, in turn, since a worker
    process builds its own. Returns the joined directory of each run.
    """
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from ethogram_behavior_history.reproduce import configuration

    out = Path(out)
    pending = []
    for config, variant in runs:
        name = configuration(config).name
        whole = out / f"{name}-{variant}"
        if not resume and whole.exists() and any(whole.iterdir()):
            raise UserError(f"--out: {whole} exists and is not empty; continue it with "
                            f"--resume or choose another --out")
        have = set(finished_seeds(whole)) if resume else set()
        for seed in seeds:
            if seed not in have:
                options = {"resume": resume, "trials": trials, "max_cycles": max_cycles,
                           **spec_options}
                pending.append((config, variant, seed, seed_dir(out, name, variant, seed),
                                options))
    done = []
    if pending and (jobs == 1 or "pm" in spec_options):
        done = map(_run_one, pending)
    elif pending:
        pool = ProcessPoolExecutor(min(jobs, len(pending)))
        done = (f.result() for f in as_completed([pool.submit(_run_one, j) for j in pending]))
    try:
        for config, variant, seed, status in done:
            if report is not None:
                report(f"({configuration(config).name}) {variant}: seed {seed} {status}")
    finally:
        if pending and not (jobs == 1 or "pm" in spec_options):
            pool.shutdown(cancel_futures=True)
    joined = {}
    for config, variant in runs:
        name = configuration(config).name
        whole = out / f"{name}-{variant}"
        parts = [whole, *(seed_dir(out, name, variant, s) for s in seeds)]
        if finished_seeds(whole) != list(seeds):
            join_runs(parts, seeds, whole)
        joined[(name, variant)] = whole
    return joined
