"""The run directory: what a run leaves on disk, written so that a crash loses nothing.

Layout (every file plain data; JSON lines are one object per line)::

    metadata.json        spec, resolved parameters, seeds, plugins and versions (no clock)
    metrics.jsonl        one line per trial, appended and fsync'ed as the trial ends
    events.jsonl         the event log: scene events, learner choices, schedule changes
    timing.jsonl         wall-clock seconds per trial (the only non-deterministic file)
    learners.jsonl       what learners record for figures only (``Learner.records``)
    resume.json          where to continue: next trial, file lengths, learner and RNG state
    checkpoints/         periodic learner-state checkpoints, seed-<s>-trial-<k>.json
    snapshots/           per-cycle scene snapshots of recorded trials, seed-<s>/trial-<k>.jsonl

**Why it survives SIGKILL.** Appends are flushed and ``fsync``'ed before ``resume.json`` is
replaced (temp file + ``os.replace``, atomic on POSIX). ``resume.json`` records the byte length
of every append-only file at the end of the last completed trial (the line count of the
timing file, whose byte length depends on the clock); resuming truncates the files
back to those lengths, so a trial that was half written (or fully written but not yet
checkpointed) disappears and is run again from the same state, giving the same bytes.

Arrays in learner state are stored in JSON as ``{"__ndarray__": [...], "dtype": ..., "shape":
...}``: exact for integer and floating dtypes (Python's float repr round-trips), no pickle.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ethogram.errors import UserError

__all__ = [
    "METADATA",
    "METRICS",
    "EVENTS",
    "TIMING",
    "LEARNERS",
    "RESUME",
    "APPEND_FILES",
    "to_plain",
    "from_plain",
    "dumps",
    "dumps_plain",
    "learner_line",
    "write_atomic",
    "append_lines",
    "read_jsonl",
    "read_metrics",
    "damaged",
    "read_metadata",
    "read_json",
    "read_resume_point",
    "file_lengths",
    "truncate_to",
]

METADATA = "metadata.json"
METRICS = "metrics.jsonl"
EVENTS = "events.jsonl"
TIMING = "timing.jsonl"
LEARNERS = "learners.jsonl"
RESUME = "resume.json"
#: the append-only files whose lengths a resume point records
APPEND_FILES = (METRICS, EVENTS, LEARNERS, TIMING)
#: of which these are kept deterministic: their byte lengths are recorded; the timing file's
#: line count is recorded instead (its byte length depends on the clock)
_BY_LINES = (TIMING,)

_ARRAY = "__ndarray__"


def to_plain(value: Any) -> Any:
    """``value`` as JSON-ready data: numpy arrays tagged, numpy scalars and tuples converted."""
    if isinstance(value, Mapping):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise TypeError(f"cannot store an array of dtype {value.dtype} as plain data")
        return {_ARRAY: value.tolist(), "dtype": value.dtype.str, "shape": list(value.shape)}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


def from_plain(value: Any) -> Any:
    """Undo :func:`to_plain` (tagged arrays become arrays again)."""
    if isinstance(value, dict):
        if _ARRAY in value and set(value) == {_ARRAY, "dtype", "shape"}:
            return np.array(value[_ARRAY], dtype=np.dtype(value["dtype"])).reshape(value["shape"])
        return {k: from_plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [from_plain(v) for v in value]
    return value


#: JSON of data that is plain already (log lines): no conversion pass, same output as dumps
dumps_plain = json.JSONEncoder(sort_keys=True, allow_nan=False, separators=(",", ":")).encode


def dumps(value: Any, *, indent: int | None = None) -> str:
    """Deterministic JSON (sorted keys) of plain data; NaN and infinity are refused."""
    return json.dumps(to_plain(value), sort_keys=True, indent=indent, allow_nan=False,
                      separators=(",", ":") if indent is None else None)


def learner_line(seed: int, trial: int, agent: str, learner: str, record: Any) -> str:
    """One line of ``learners.jsonl``: a record a learner handed out after ``trial``."""
    return dumps({"seed": seed, "trial": trial, "agent": agent, "learner": learner,
                  "record": record})


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that a reader sees the old file or the new, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def append_lines(path: Path, lines: list[str]) -> None:
    """Append lines and make them durable (flush + fsync) before returning."""
    if not lines:
        return
    with open(path, "a", encoding="utf-8") as f:
        f.write("".join(line + "\n" for line in lines))
        f.flush()
        os.fsync(f.fileno())


def read_jsonl(path: Path) -> Iterator[dict[str, Any]]:
    """The objects of a JSON-lines file (a missing file has none)."""
    if not path.is_file():
        return
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            if line.strip():
                try:
                    value = json.loads(line)
                except (json.JSONDecodeError, RecursionError):
                    raise UserError(f"{path}:{number}: not a JSON line (truncated by a crash?); "
                                    f"resume the run with 'ethogram run ... --resume'") from None
                if not isinstance(value, dict):
                    raise UserError(f"{path}:{number}: expected a JSON object, got "
                                    f"{type(value).__name__}; the run directory is damaged")
                yield value


def read_metrics(path: Path) -> list[dict[str, Any]]:
    """The rows of a metrics file, each checked to have integer ``seed`` and ``trial``."""
    rows = []
    seen: set[tuple[int, int]] = set()
    for number, row in enumerate(read_jsonl(path), 1):
        if not (_count(row.get("seed")) and _count(row.get("trial"))):
            raise UserError(f"{path}:{number}: 'seed' and 'trial' must be non-negative "
                            f"integers; the run directory is damaged (or was edited)")
        key = (row["seed"], row["trial"])
        if key in seen:
            raise UserError(f"{path}:{number}: trial {key[1]} of seed {key[0]} is listed twice "
                            f"(two processes wrote this run?); the run directory is damaged, "
                            f"run the experiment again")
        seen.add(key)
        rows.append(row)
    return rows


@contextlib.contextmanager
def damaged(path: Path) -> Iterator[None]:
    """Turn what crafted data makes reading code trip over into a UserError naming ``path``.

    For code that indexes into plain data it read from a run directory (``metadata["seeds"]``):
    a missing key or a value of the wrong type there is a damaged file, not a bug.
    """
    try:
        yield
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        if isinstance(exc, UserError):
            raise
        raise UserError(f"{path}: damaged or not written by this version of ethogram "
                        f"({type(exc).__name__}: {exc}); run the experiment again") from None


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object from ``path``; a damaged or crafted file is a UserError naming it."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else f"not valid JSON ({exc})"
        raise UserError(f"{path}: cannot be read: {why}; the run directory is damaged, "
                        f"start a new run") from None
    if not isinstance(data, dict):
        raise UserError(f"{path}: expected a JSON object, got {type(data).__name__}; the run "
                        f"directory is damaged, start a new run")
    return data


def read_metadata(run_dir: str | Path) -> dict[str, Any]:
    """The metadata of a run directory, or a UserError saying it is not one."""
    run_dir = Path(run_dir)
    path = run_dir / METADATA
    if not path.is_file():
        raise UserError(f"{run_dir}: not a run directory (no {METADATA}); "
                        f"give a directory written by 'ethogram run'")
    return read_json(path)


def _count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def read_resume_point(run_dir: Path, seeds: int, trials: int) -> dict[str, Any]:
    """The resume point of ``run_dir``, checked against a run of ``seeds`` x ``trials``.

    A point beyond the run's end (a crafted ``"next_trial": 99`` of 30), lengths that are not
    byte counts, or robots that are not tables are refused with the file named.
    """
    path = run_dir / RESUME
    point = read_json(path)

    def bad(what: str) -> UserError:
        return UserError(f"{path}: {what}; the run directory is damaged (or was edited), "
                         f"start a new run")

    seed_index, next_trial = point.get("seed_index"), point.get("next_trial")
    if not (_count(seed_index) and _count(next_trial)):
        raise bad("'seed_index' and 'next_trial' must be non-negative integers")
    if seed_index > seeds or next_trial >= trials or (seed_index == seeds and next_trial):
        raise bad(f"it claims {seed_index * trials + next_trial} of {seeds * trials} trials "
                  f"done (seed {seed_index}, trial {next_trial}), beyond the run's "
                  f"{seeds} seeds x {trials} trials")
    lengths = point.get("lengths")
    if not isinstance(lengths, dict) or not all(_count(v) for v in lengths.values()):
        raise bad("'lengths' must be a table of non-negative file lengths")
    robots = point.get("robots")
    if not isinstance(robots, dict) or not all(
            isinstance(r, dict) and {"group", "built_at", "state", "rng"} <= set(r)
            for r in robots.values()):
        raise bad("'robots' must be a table of {group, built_at, state, rng} per robot")
    if next_trial and not robots:
        raise bad(f"it resumes at trial {next_trial} but holds no robot state")
    return point


def file_lengths(run_dir: Path) -> dict[str, int]:
    """Current length of each append-only file: bytes, or lines for the timing file."""
    lengths = {}
    for name in APPEND_FILES:
        path = run_dir / name
        if not path.exists():
            lengths[name] = 0
        elif name in _BY_LINES:
            lengths[name] = path.read_bytes().count(b"\n")
        else:
            lengths[name] = path.stat().st_size
    return lengths


def truncate_to(run_dir: Path, lengths: Mapping[str, int]) -> None:
    """Cut each append-only file back to the length a resume point recorded."""
    for name in APPEND_FILES:
        path = run_dir / name
        length = int(lengths.get(name, 0))
        if not path.exists():
            if length:
                raise UserError(f"{path}: missing, but the resume point expects {length} bytes; "
                                f"the run directory is damaged, start a new run")
            path.touch()
            continue
        if name in _BY_LINES:
            data = path.read_bytes()
            cut = 0
            for _ in range(length):
                cut = data.index(b"\n", cut) + 1 if data.count(b"\n", cut) else len(data) + 1
            if cut > len(data):
                raise UserError(f"{path}: fewer lines than the resume point expects; the run "
                                f"directory is damaged, start a new run")
            length = cut
        elif path.stat().st_size < length:
            raise UserError(f"{path}: shorter than the resume point expects; the run directory "
                            f"is damaged, start a new run")
        with open(path, "r+b") as f:
            f.truncate(length)
            f.flush()
            os.fsync(f.fileno())
