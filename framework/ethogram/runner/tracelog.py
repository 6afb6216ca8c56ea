"""The per-cycle trace of a recorded trial: who had control, who was active, who was
suppressed, and what the learners chose, for every robot and every cycle.

``ethogram view`` draws an ethogram from it (one ribbon per robot, coloured by the behavior in
control) and shows, for any cycle, the active and suppressed behaviors and the learner
choices. The trace is kept only for recorded trials (``[record] snapshots``), beside the
snapshots, in the same file (``snapshots/seed-<s>/trial-<k>.jsonl``):

* every snapshot line gets ``"trace": {agent: [entry, ...]}``, one entry per control cycle
  since the previous line (one entry when ``snapshot_every = 1``); an entry is ``[d, a]`` or,
  in a cycle where learners chose, ``[d, a, [[learner, option, criterion, {value: number}],
  ...]]``;
* the header line (the first) gets the two tables the indices point into: ``"decisions"``,
  each ``{"winner", "symbol", "kind", "suppressed": [[behavior, by, how], ...], "path"}``, and
  ``"actives"``, each a list of the names of the behaviors active together.

**Why two indices and tables.** Arbiters return the same :class:`~ethogram.types.Decision`
object for the same situation and a controller the same tuple of active names for the same
activation pattern, so a trial of thousands of cycles has a few dozen distinct ones. Each is
written once; a cycle costs two small integers per robot (about 7 bytes, against about 120
for the names spelt out every cycle). Rejected: a binary (npz) side file, which nobody can
read with ``grep`` or ``jq`` and which the JSON-lines run directory otherwise avoids.
"""

from __future__ import annotations

import math
from typing import Any

from ethogram.types import TraceEntry

__all__ = ["TraceLog"]


def _number(value: float) -> float | None:
    """JSON has no NaN or infinity: those are recorded as ``null``."""
    value = float(value)
    return value if math.isfinite(value) else None


class TraceLog:
    """Collects the trace entries of one recorded trial.

    Call :meth:`add` after every robot's ``act`` in a cycle, :meth:`take` when a snapshot line
    is written, :meth:`tables` once at the end for the header.
    """

    def __init__(self) -> None:
        self._decisions: list[dict[str, Any]] = []
        #: ``(id(decision), symbol)`` -> index; the objects are kept alive in ``_pinned`` so
        #: that an id is never reused for another decision during the trial
        self._by_id: dict[tuple[int, str], int] = {}
        #: ``(decision, symbol)`` -> index, for arbiters that build equal decisions anew
        self._by_value: dict[tuple[Any, str], int] = {}
        self._actives: list[list[str]] = []
        self._active_by_id: dict[int, int] = {}
        self._active_by_value: dict[tuple[str, ...], int] = {}
        self._pinned: list[Any] = []
        self._pending: dict[str, list[list[Any]]] = {}

    def add(self, agent: str, trace: TraceEntry) -> None:
        """Record ``agent``'s trace entry of the cycle that just ran."""
        decision = trace.decision
        key = (id(decision), trace.symbol)
        d = self._by_id.get(key)
        if d is None:
            d = self._intern_decision(trace)
            self._by_id[key] = d
            self._pinned.append(decision)
        active = trace.active
        a = self._active_by_id.get(id(active))
        if a is None:
            a = self._active_by_value.get(active)
            if a is None:
                a = self._active_by_value[active] = len(self._actives)
                self._actives.append(list(active))
            self._active_by_id[id(active)] = a
            self._pinned.append(active)
        entry: list[Any] = [d, a]
        if trace.choices:
            entry.append([[c.learner, c.option, c.criterion,
                           {k: _number(v) for k, v in c.values}] for c in trace.choices])
        pending = self._pending.get(agent)
        if pending is None:
            self._pending[agent] = [entry]
        else:
            pending.append(entry)

    def _intern_decision(self, trace: TraceEntry) -> int:
        decision = trace.decision
        try:
            value_key = (decision, trace.symbol)
            hash(value_key)
        except TypeError:  # an arbiter's own Decision subclass with unhashable parts
            value_key = (repr(decision), trace.symbol)
        index = self._by_value.get(value_key)
        if index is not None:
            return index
        index = self._by_value[value_key] = len(self._decisions)
        self._decisions.append({
            "winner": None if decision is None else decision.winner,
            "symbol": trace.symbol,
            "kind": None if trace.kind is None else str(trace.kind),
            "suppressed": [] if decision is None else
            [[s.behavior, s.by, s.how] for s in decision.suppressed],
            "path": [] if decision is None else list(decision.path),
        })
        return index

    @property
    def pending(self) -> tuple[str, ...]:
        """The agents with entries added since the last :meth:`take` (empty: none)."""
        return tuple(self._pending)

    def take(self) -> dict[str, list[list[Any]]]:
        """The entries since the last call, per agent (for the snapshot line being written)."""
        out, self._pending = self._pending, {}
        return out

    def tables(self) -> dict[str, Any]:
        """The ``decisions`` and ``actives`` tables the entries' indices point into."""
        return {"decisions": self._decisions, "actives": self._actives}
