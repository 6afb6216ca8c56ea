"""The TensorBoard logger: one event-file run per seed, one scalar per metric, step = trial.

Layout: ``<run dir>/<dir>/seed-<s>/events.out.tfevents.*``, so TensorBoard lists each seed as
a run and overlays them (its own smoothing slider is the rolling mean). Tags group by the
metric's first part: ``reward``, ``reward/pioneer``, ``events/delivered``, ``cycles``. The
run's name, spec file, seeds and resolved parameters go in a text summary at the start, and
the run's outcome at the end. Writing uses ``tensorboardX.SummaryWriter`` (see the
pyproject for why that library); :func:`read_scalars` reads the files back with the same
library's protobuf, without TensorBoard, for tests and for drawing the logged curves.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

__all__ = ["TensorBoardLogger", "read_scalars", "tag_of"]

#: per-trial keys that identify a trial rather than measure it
_NOT_SCALARS = ("seed", "trial", "trial_seed")


def tag_of(metric: str) -> str:
    """``events.delivered`` -> ``events/delivered`` (TensorBoard groups tags by ``/``)."""
    return metric.replace(".", "/")


@attrs.define
class TensorBoardLogger:
    """Writes a run's per-trial metrics to TensorBoard event files.

    Args:
        dir: where, relative to the run directory (or absolute).
        flush_secs: the longest a written trial waits in memory before it is on disk.
    """

    dir: str = "tensorboard"
    flush_secs: float = 10.0
    #: the folder the seeds' event files go in (set by :meth:`start`)
    root: Path | None = attrs.field(default=None, init=False)
    _writers: dict[int, Any] = attrs.field(factory=dict, init=False)
    #: every ``events.<name>`` seen so far in the run (a trial's metrics omit events that did
    #: not happen; those are written as 0 once the name is known)
    _events: set[str] = attrs.field(factory=set, init=False)

    def __attrs_post_init__(self) -> None:
        if not isinstance(self.dir, str) or not self.dir:
            raise ValueError(f"dir: expected a folder name, got {self.dir!r}")
        if isinstance(self.flush_secs, bool) or not self.flush_secs > 0:
            raise ValueError(f"flush_secs: expected a positive number, got {self.flush_secs!r}")

    def start(self, run: Mapping[str, Any]) -> None:
        """A run starts: remember where to write and describe the run once."""
        self.root = Path(run["run_dir"]) / self.dir
        self.root.mkdir(parents=True, exist_ok=True)
        text = json.dumps({k: run.get(k) for k in ("name", "spec_file", "seeds", "trials",
                                                    "max_cycles", "overrides", "resolved")},
                          indent=2, default=str)
        for seed in run.get("seeds", []):
            self._writer(int(seed)).add_text("run", f"```\n{text}\n```", 0)

    def trial(self, trial: int, metrics: Mapping[str, Any]) -> None:
        """One scalar per numeric metric of the trial, at step ``trial``; an event seen
        earlier in the run but not in this trial is written as 0."""
        writer = self._writer(int(metrics["seed"]))
        self._events.update(k for k in metrics if k.startswith("events."))
        metrics = {**dict.fromkeys(sorted(self._events), 0), **metrics}
        for key, value in metrics.items():
            if key in _NOT_SCALARS or isinstance(value, bool) \
                    or not isinstance(value, int | float):
                continue
            writer.add_scalar(tag_of(key), float(value), int(trial))

    def end(self, summary: Mapping[str, Any]) -> None:
        """The run ended: note how, flush and close every file."""
        text = ", ".join(f"{k}: {summary.get(k)}" for k in ("status", "completed", "wall_time",
                                                             "sim_time"))
        for seed, writer in self._writers.items():
            writer.add_text("outcome", text, 0)
            writer.close()
        self._writers.clear()

    def _writer(self, seed: int) -> Any:
        if seed not in self._writers:
            from tensorboardX import SummaryWriter

            if self.root is None:
                raise RuntimeError("TensorBoardLogger.start(run) was not called")
            self._writers[seed] = SummaryWriter(str(self.root / f"seed-{seed}"),
                                                flush_secs=self.flush_secs)
        return self._writers[seed]


def read_scalars(root: str | Path) -> dict[str, dict[str, list[tuple[int, float]]]]:
    """Every scalar in the event files under ``root``: ``{run folder: {tag: [(step, value)]}}``.

    Event files are TFRecord files (length, CRC, an ``Event`` protobuf, CRC); the CRCs are
    not checked, as TensorBoard does not check them either by default.
    """
    from tensorboardX.proto import event_pb2

    out: dict[str, dict[str, list[tuple[int, float]]]] = {}
    root = Path(root)
    for path in sorted(root.rglob("events.out.tfevents.*")):
        run = str(path.parent.relative_to(root))
        tags = out.setdefault(run, {})
        data = path.read_bytes()
        at = 0
        while at + 12 <= len(data):
            (length,) = struct.unpack("<Q", data[at:at + 8])
            record = data[at + 12: at + 12 + length]
            at += 12 + length + 4
            event = event_pb2.Event.FromString(record)
            for value in event.summary.value:
                if value.HasField("simple_value"):
                    tags.setdefault(value.tag, []).append((int(event.step), value.simple_value))
    return out
