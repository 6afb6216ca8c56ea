"""Many controllers stepped as one: the control cycle of a swarm, over arrays of robots.

A :class:`~ethogram.Controller` runs one robot's cycle in plain Python, a few microseconds a
behavior: right for the papers' five robots, and at 10,000 robots more than the world's own
step. :class:`ControllerBatch` takes the robots' controllers as they are — built one at a
time from their specs, each a complete controller — and runs their cycles together:

1. controllers that agree in structure (the same behavior classes under the same names and
   kinds, an arbiter with the same :meth:`~ethogram.Arbiter.batch_key`, no decision points,
   no lifecycle methods) form a *group*; every other controller is stepped alone, through
   its own :meth:`~ethogram.Controller.act`, on its row of the observation arrays;
2. in a group, each behavior class that offers a batched implementation
   (:meth:`~ethogram.Behavior.batched` returns a :class:`BehaviorBatch`) decides
   ``applicable`` and ``command`` for all the group's robots at once, as numpy arrays; a
   behavior without one (a third party's) is asked robot by robot, on each robot's row of
   the arrays, exactly as its controller would ask it;
3. the arbiter decides once per distinct pattern of active behaviors and proposals in the
   group (:meth:`~ethogram.Arbiter.select_masked`; a subsumption decision depends on that
   pattern only), and each robot gets its winner's command: one ``(robots, 2)`` array.

The contract that makes the two paths one: a batched cycle gives every robot the command its
controller's ``act`` would have given on the same observation, drawing the same random
numbers from the same generators (a behavior batch draws from each robot's own behavior
instance's generator, in the order that instance would). Behavior state lives in the
batch's arrays while it runs; :meth:`ControllerBatch.sync` writes it back, with each
controller's cycle count, previous winner and trace entry, so that afterwards every
controller is exactly as if it had run those cycles itself (and may go on alone). Tests step
both paths side by side and compare commands and trajectories.

Rejected: a second, array-only controller class (a robot would behave differently in a swarm
than alone, and every spec would need two builds), and vectorising behaviors by default
through per-robot calls (that is the fallback, and it is what costs the time).
"""

from __future__ import annotations

import abc
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from ethogram.behavior import Behavior, always_applicable, overrides
from ethogram.controller import Controller
from ethogram.types import BehaviorKind, Command, TraceEntry

__all__ = ["BehaviorBatch", "ControllerBatch", "MIN_GROUP", "same_parameters", "row_view",
           "take"]

#: lifecycle methods whose calls a group cannot place: a controller whose behaviors override
#: one is stepped alone
_LIFECYCLE = ("gain_control", "lose_control", "activated", "deactivated")


def same_parameters(behaviors: Sequence[Behavior]) -> bool:
    """Whether the attrs ``behaviors`` all have equal constructor parameters (a batched
    implementation that reads its parameters from the first instance checks this)."""
    first = behaviors[0]
    fields = [f.name for f in attrs.fields(type(first)) if f.init]
    values = [getattr(first, f) for f in fields]
    return all([getattr(b, f) for f in fields] == values for b in behaviors[1:])


def row_view(observations: Mapping[str, np.ndarray], row: int) -> dict[str, Any]:
    """Robot ``row``'s observation from the observation arrays: ``{key: array[row]}``.

    What a behavior without a batched implementation, or a controller stepped alone, is given.
    """
    return {key: value[row] for key, value in observations.items()}


def take(array: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``array[rows]`` for a batch's ``rows`` (ascending, each once), fast: ``array`` itself
    when ``rows`` are all its rows, else :meth:`numpy.ndarray.take` along the first axis.

    For reading observations (do not write into the result): a batch is mostly asked about
    all its robots, and copying an observation array costs more than the rule that reads it
    (indexing the rows of a ``(900, 3)`` array with an index array took 27 us, ``take`` 4-9,
    the array itself nothing).
    """
    if len(rows) == len(array):
        return array
    return array.take(rows, axis=0)


class BehaviorBatch(abc.ABC):
    """The instances of one behavior class in a group of controllers, stepped as arrays.

    Made by :meth:`Behavior.batched <ethogram.Behavior.batched>` from the instances, robot
    order. Observations come as a mapping of arrays, one row per robot of the group (row
    ``r`` of each array is what robot ``r``'s behavior would find under that key); ``rows``
    is an ascending ``intp`` array of the robots concerned.

    The state the instances keep between cycles (manoeuvre timers, a chosen direction) is
    held in arrays while the batch runs: :meth:`load` reads it from the instances, :meth:`store`
    writes it back. Random draws are made from each instance's own generator, in the order the
    instance would make them, so that both paths draw the same numbers.
    """

    def __init__(self, behaviors: Sequence[Behavior]) -> None:
        self.behaviors = list(behaviors)
        self.load()

    def load(self) -> None:  # noqa: B027 - a stateless behavior has nothing to read
        """Read the instances' state into the batch's arrays."""

    def store(self) -> None:  # noqa: B027 - a stateless behavior has nothing to write
        """Write the batch's arrays back into the instances."""

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        """:meth:`Behavior.applicable <ethogram.Behavior.applicable>` for each robot of
        ``rows``: a boolean array aligned with ``rows``. Only asked of behaviors that override
        ``applicable``."""
        return np.ones(len(rows), dtype=bool)

    @abc.abstractmethod
    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`Behavior.command <ethogram.Behavior.command>` for each robot of ``rows``:
        ``(wheels, has_output)`` — a ``float64`` array ``(len(rows), 2)`` and a boolean array
        (``False`` where the behavior has no output; its row of ``wheels`` is then ignored)."""


class _OneByOne(BehaviorBatch):
    """A behavior without a batched implementation: each instance asked on its robot's row."""

    def __init__(self, behaviors: Sequence[Behavior], views: _Views) -> None:
        self._views = views
        super().__init__(behaviors)

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        view, behaviors = self._views.get, self.behaviors
        return np.array([behaviors[r].applicable(view(r)) for r in rows.tolist()], dtype=bool)

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        view, behaviors = self._views.get, self.behaviors
        wheels = np.zeros((len(rows), 2))
        has = np.zeros(len(rows), dtype=bool)
        for k, r in enumerate(rows.tolist()):
            command = behaviors[r].command(view(r))
            if command is not None:
                wheels[k] = command
                has[k] = True
        return wheels, has


class _Views:
    """Each robot's row view of this cycle's observations, built when first asked for."""

    def __init__(self) -> None:
        self.observations: Mapping[str, np.ndarray] = {}
        self._made: dict[int, dict[str, Any]] = {}

    def start(self, observations: Mapping[str, np.ndarray]) -> None:
        self.observations = observations
        self._made = {}

    def get(self, row: int) -> dict[str, Any]:
        view = self._made.get(row)
        if view is None:
            view = self._made[row] = row_view(self.observations, row)
        return view


def _structure(controller: Controller) -> tuple[Any, ...] | None:
    """What controllers of one group share, or ``None`` for a controller stepped alone."""
    arbiter = controller.arbiter
    key = arbiter.batch_key()
    if (key is None or controller.decision_points or arbiter.learners()
            or not arbiter.uses_proposals or getattr(arbiter, "select_masked", None) is None):
        return None
    if any(overrides(b, m) for b in controller.behaviors.values() for m in _LIFECYCLE):
        return None
    return (type(arbiter), key, controller.control_period,
            tuple((n, type(b), b.kind, always_applicable(b), b.duration)
                  for n, b in controller.behaviors.items()))


#: pattern keys up to this many bits are looked up in a table (``2 ** bits`` entries), more
#: in a dict through :func:`numpy.unique`
TABLE_BITS = 20


class _Group:
    """Controllers of one structure, stepped together (see the module docstring).

    Each cycle the group's behaviors are asked in layer order on the robots concerned; every
    robot's pattern (active behaviors and proposals, two bit masks in one key) is looked up in
    a table of winners filled by the arbiter one new pattern at a time; the commands are then
    gathered in one ``take`` from the proposals, with a last slot of zeros for robots without a
    winner. The robots' rows are a slice wherever all of them are concerned (indexing with an
    index array copies, and costs more than the rule it feeds).
    """

    def __init__(self, controllers: Sequence[Controller], rows: np.ndarray) -> None:
        self.controllers = list(controllers)
        self.rows = rows
        first = controllers[0]
        self.names = tuple(first.behaviors)
        self.arbiter = first.arbiter
        self._views = _Views()
        self.batches: list[BehaviorBatch] = []
        for name in self.names:
            instances = [c.behaviors[name] for c in controllers]
            batch = type(instances[0]).batched(instances)
            self.batches.append(batch if batch is not None else _OneByOne(instances, self._views))
        behaviors = [first.behaviors[n] for n in self.names]
        self.checked = [not always_applicable(b) for b in behaviors]
        self.alternative = [b.kind is BehaviorKind.ALTERNATIVE for b in behaviors]
        self._any_alternative = any(self.alternative)
        self.kinds = [b.kind for b in behaviors]
        n, nb = len(controllers), len(self.names)
        #: pattern key -> (winner index or -1, decision)
        self._decisions: dict[int, tuple[int, Any]] = {}
        #: pattern key -> winner's slot in the proposals (``nb``: none), ``_UNKNOWN`` until
        #: the arbiter decided it (``None``: too many behaviors for a table)
        self._table = (np.full(1 << (2 * nb), _UNKNOWN, dtype=np.intp)
                       if 2 * nb <= TABLE_BITS else None)
        self._all = np.arange(n, dtype=np.intp)
        self._bits = [np.int64(1 << i) for i in range(2 * nb)]
        self.load()

    def load(self) -> None:
        """Read the controllers' and behaviors' state."""
        cs = self.controllers
        self.timers = np.array([c._timers for c in cs], dtype=np.int64).reshape(
            len(cs), len(self.names))
        index = {n: i for i, n in enumerate(self.names)}
        self.winners = np.array([-1 if c._previous is None else index[c._previous] for c in cs],
                                dtype=np.intp)
        self.cycles = 0
        self.keys = np.zeros(len(cs), dtype=np.int64)
        for batch in self.batches:
            batch.load()

    def act(self, observations: Mapping[str, np.ndarray], out: np.ndarray) -> None:
        """One cycle of every controller of the group; commands into ``out`` (its rows)."""
        n = len(self.controllers)
        nb = len(self.names)
        self._views.start(observations)
        keys = np.zeros(n, dtype=np.int64)
        # the proposals, one slot per behavior and a last one of zeros (no winner)
        wheels = np.zeros((nb + 1, n, 2))
        timers = self.timers
        running: Any = None
        if self._any_alternative:
            running = timers > 0
            alive = running.any(axis=0).tolist()
        everyone = self._all
        for i, batch in enumerate(self.batches):
            if not self.alternative[i]:
                rows = everyone
            elif alive[i]:
                rows = np.flatnonzero(running[:, i])
            else:
                continue
            if self.checked[i]:
                rows = rows[batch.applicable(observations, rows)]
                if not len(rows):
                    continue
            proposed, has = batch.command(observations, rows)
            # bit i: active; bit nb + i: proposed (has is bool: True * bit is bit)
            key = (has * self._bits[nb + i]) | self._bits[i]
            if len(rows) == n:  # all of them: slices, not index arrays
                keys |= key
                wheels[i] = proposed
            else:
                keys[rows] |= key
                wheels[i, rows] = proposed
        slots = self._winners_of(keys, nb)
        out[self.rows] = wheels.reshape(-1, 2).take(slots * n + everyone, axis=0)
        if running is not None and any(alive):
            timers -= running
        self.winners = np.where(slots == nb, -1, slots)
        self.keys = keys
        self.cycles += 1

    def _winners_of(self, keys: np.ndarray, nb: int) -> np.ndarray:
        """Each robot's winner slot (``nb``: none) for its pattern key; the arbiter decides
        each pattern not seen before, once."""
        table = self._table
        if table is None:
            unique, inverse = np.unique(keys, return_inverse=True)
            slots = np.array([self._slot(key, nb) for key in unique.tolist()], dtype=np.intp)
            return slots[inverse]
        slots = table[keys]
        if slots.max() == _UNKNOWN:
            for key in np.unique(keys[slots == _UNKNOWN]).tolist():
                table[key] = self._slot(key, nb)
            slots = table[keys]
        return slots

    def _slot(self, key: int, nb: int) -> int:
        found = self._decisions.get(key)
        if found is None:
            found = self._decisions[key] = self._decide(key, nb)
        return nb if found[0] < 0 else found[0]

    def _decide(self, key: int, nb: int) -> tuple[int, Any]:
        """The winner's index (-1: none) and the decision for a pattern ``key``."""
        active_mask, proposal_mask = key & ((1 << nb) - 1), key >> nb

        def lists(m: int, p: int) -> tuple[list[bool], list[Command | None]]:
            return ([bool(m >> i & 1) for i in range(nb)],
                    [_PROPOSED if p >> i & 1 else None for i in range(nb)])

        decision = self.arbiter.select_masked({}, active_mask, proposal_mask, lists)
        winner = -1 if decision.winner is None else self.names.index(decision.winner)
        return winner, decision

    def sync(self) -> None:
        """Write the state back into every controller (see :meth:`ControllerBatch.sync`)."""
        for batch in self.batches:
            batch.store()
        if not self.cycles:
            return
        names = self.names
        nb = len(names)
        active_names: dict[int, tuple[str, ...]] = {}
        decisions = self._decisions
        timers = self.timers.tolist()
        for r, (c, w, key) in enumerate(zip(self.controllers, self.winners.tolist(),
                                            self.keys.tolist(), strict=True)):
            c._timers = timers[r]
            c.cycle += self.cycles
            winner = None if w < 0 else names[w]
            c._previous = winner
            trace = TraceEntry()
            trace.cycle = c.cycle - 1
            trace.behavior = winner
            trace.decision = decisions[key][1]
            if winner is None:
                trace.symbol, trace.kind = "", None
            else:
                behavior = c.behaviors[winner]
                trace.kind = self.kinds[w]
                trace.symbol = (behavior.symbol if type(behavior).trace_symbol is
                                Behavior.trace_symbol
                                else behavior.trace_symbol(self._views.get(r)))
            m = key & ((1 << nb) - 1)
            got = active_names.get(m)
            if got is None:
                got = active_names[m] = tuple(n for i, n in enumerate(names) if m >> i & 1)
            trace.active = got
            c.trace = trace
        self.cycles = 0


#: a table entry not decided yet
_UNKNOWN = np.iinfo(np.intp).max
#: a stand-in proposal: a subsumption decision asks only whether a behavior proposed
_PROPOSED = Command(0.0, 0.0)
#: :class:`ControllerBatch`'s default ``min_group``
MIN_GROUP = 32


class ControllerBatch:
    """Robots' controllers stepped together: one call a cycle, commands as one array.

    Args:
        controllers: one controller per robot, in the order of the observation arrays' rows
            (a scene's robot order). They keep working alone: after :meth:`sync` each is as if
            it had run every cycle itself.
        min_group: the fewest robots stepped as a group; a smaller group's controllers are
            stepped alone (a numpy call costs a few microseconds, so arrays pay only from some
            tens of robots: at five robots the batched path took five times as long).
    """

    def __init__(self, controllers: Sequence[Controller], min_group: int = MIN_GROUP) -> None:
        self.controllers = list(controllers)
        by_structure: dict[tuple[Any, ...], list[int]] = {}
        alone = []
        for r, c in enumerate(self.controllers):
            key = _structure(c)
            if key is None:
                alone.append(r)
            else:
                by_structure.setdefault(key, []).append(r)
        for key, rows in list(by_structure.items()):
            if len(rows) < min_group:
                alone += by_structure.pop(key)
        alone.sort()
        self.groups = [_Group([self.controllers[r] for r in rows], _rows(rows))
                       for rows in by_structure.values()]
        #: controllers stepped one by one (decision points, lifecycle methods, an arbiter
        #: without a batched decision), by row
        self.alone = [(r, self.controllers[r]) for r in alone]
        self._out = np.zeros((len(self.controllers), 2))

    def act(self, observations: Mapping[str, np.ndarray]) -> np.ndarray:
        """One control cycle of every robot.

        Args:
            observations: per observation key, an array with one row per robot (row ``r`` is
                what robot ``r``'s controller reads under that key; a scene's
                ``observe_arrays``).

        Returns:
            the wheel commands, ``float64`` ``(robots, 2)``, one ``(left, right)`` row per
            robot (a new array each call).
        """
        out = self._out
        for group in self.groups:
            rows = group.rows
            group.act({k: v[rows] for k, v in observations.items()}, out)
        for r, controller in self.alone:
            out[r] = controller.act(row_view(observations, r))
        return out.copy()

    def winners(self) -> list[str | None]:
        """The behavior in control of each robot in the last cycle (``None``: nobody)."""
        found: list[str | None] = [None] * len(self.controllers)
        for group in self.groups:
            names = group.names
            for r, w in zip(_indices(group.rows, len(group.controllers)),
                            group.winners.tolist(), strict=True):
                found[r] = None if w < 0 else names[w]
        for r, controller in self.alone:
            found[r] = controller.trace.behavior
        return found

    def sync(self) -> None:
        """Write the batch's state back into the controllers: behavior state, activation
        timers, cycle counts, the previous winner and the last cycle's trace entry. Call it
        before using a controller alone (``act``, ``begin_trial``, ``state_dict``)."""
        for group in self.groups:
            group.sync()

    def load(self) -> None:
        """Read the controllers' state afresh (after they were used alone, or reset)."""
        for group in self.groups:
            group.load()

    def begin_trial(self, trial: int) -> None:
        """:meth:`Controller.begin_trial <ethogram.Controller.begin_trial>` of every robot."""
        self.sync()
        for c in self.controllers:
            c.begin_trial(trial)
        self.load()


def _rows(rows: list[int]) -> slice | np.ndarray:
    """A slice when ``rows`` are consecutive (a view instead of a copy), else an index array."""
    if rows == list(range(rows[0], rows[0] + len(rows))):
        return slice(rows[0], rows[0] + len(rows))
    return np.array(rows, dtype=np.intp)


def _indices(rows: slice | np.ndarray, n: int) -> list[int]:
    if isinstance(rows, slice):
        return list(range(rows.start, rows.start + n))
    return rows.tolist()
