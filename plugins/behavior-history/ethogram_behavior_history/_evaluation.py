"""Self-evaluation of a trial from the time of behavior use (Michaud & Mataric 1998, §2.2).

Relation 1, in %::

    eval(t) = max(0, (t_tb - t_mb + t_c) / t_tb) - max(0, (t - TT) / TT)

bounded to [0, 100]. ``t_tb`` and ``t_mb`` count the cycles of task- and maintenance-behavior
use since the trial of the task began, ``t`` every cycle of it (alternative behaviors and
cycles where nobody had control count only in ``t``), ``TT`` is the mean duration of the last
10 trials of the task. ``t_c`` is the correction: whenever the first term's numerator would go
below 0 it is raised just enough to hold it at 0, so that eval(t) rises again as soon as a
task-behavior is used instead of having to pay back every cycle of maintenance first.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["TaskClock", "TaskDurations", "DURATION_MEMORY"]

#: TT averages the last 10 trials of the task (Michaud & Mataric 1998, §2.2).
DURATION_MEMORY = 10


class TaskClock:
    """The counters of Relation 1 for the trial of a task in progress."""

    __slots__ = ("t", "t_tb", "t_mb", "t_c")

    def __init__(self) -> None:
        self.t = 0
        self.t_tb = 0
        self.t_mb = 0
        self.t_c = 0

    def tick(self, task: bool, maintenance: bool) -> None:
        """Count one control cycle; ``task``/``maintenance``: the kind of behavior in use."""
        self.t += 1
        if task:
            self.t_tb += 1
        elif maintenance:
            self.t_mb += 1
            if self.t_tb - self.t_mb + self.t_c < 0:
                self.t_c = self.t_mb - self.t_tb

    def eval(self, tt: float) -> float:
        """Relation 1 at the current cycle, in % (``tt <= 0``: no duration penalty yet)."""
        t_tb = self.t_tb
        control = max(0.0, (t_tb - self.t_mb + self.t_c) / t_tb) if t_tb > 0 else 0.0
        penalty = max(0.0, (self.t - tt) / tt) if tt > 0 else 0.0
        value = 100.0 * (control - penalty)
        return 0.0 if value < 0.0 else (100.0 if value > 100.0 else value)

    def to_data(self) -> list[int]:
        return [self.t, self.t_tb, self.t_mb, self.t_c]

    @classmethod
    def from_data(cls, data: Sequence[Any]) -> TaskClock:
        clock = cls()
        clock.t, clock.t_tb, clock.t_mb, clock.t_c = (int(v) for v in data)
        return clock


class TaskDurations:
    """TT: the mean number of cycles the last ``memory`` trials of a task took (§2.2)."""

    __slots__ = ("memory", "recent")

    def __init__(self, memory: int = DURATION_MEMORY, recent: Iterable[int] = ()) -> None:
        self.memory = memory
        self.recent = list(recent)[-memory:]

    def add(self, cycles: int) -> None:
        self.recent.append(int(cycles))
        if len(self.recent) > self.memory:
            del self.recent[0]

    @property
    def mean(self) -> float:
        """TT, or 0 before the first trial of the task ended."""
        return sum(self.recent) / len(self.recent) if self.recent else 0.0
