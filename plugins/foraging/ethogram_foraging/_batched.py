"""Batched implementations of the forager behaviors, for swarms (:mod:`ethogram.batch`).

Each class here runs the rules of one behavior of :mod:`ethogram_foraging.behaviors` on the
rows of many robots at once, as numpy arrays, and gives every robot the command the behavior
instance would have given: the same comparisons in the same precision (a camera reading is
compared as ``float32``, as the instance compares a ``float32`` scalar with a Python float
under NumPy 2's promotion rules; sonar readings, which the instance reads with ``tolist()``,
and every computed quantity in ``float64``), the same arithmetic in the same order, and each
random choice drawn from the robot's own instance's generator. The tests step a swarm both
ways and compare commands and trajectories.

The alternative-behaviors (Follow-side, Rest, Turn-randomly) have none: they act only while a
learner activates them, and a controller with a learner is stepped alone anyway.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ethogram.batch import BehaviorBatch, take

from ethogram_foraging import behaviors as fb

__all__ = ["SearchingBatch", "HomingBatch", "DropBatch", "VelocityBatch", "AvoidanceBatch"]

_ROW = fb.BLOCK, fb.HOME


def _clip(x: np.ndarray, limit: float) -> np.ndarray:
    """:func:`ethogram_foraging.behaviors._clip` element-wise (NaN stays NaN, as there)."""
    return np.minimum(np.maximum(x, -limit), limit)


def _drive(v: np.ndarray | float, w: np.ndarray) -> np.ndarray:
    """:func:`ethogram_foraging.behaviors._drive` element-wise: ``(k, 2)`` wheel speeds."""
    half = w * fb.WHEEL_BASE / 2.0
    wheels = np.empty((len(half), 2))
    np.subtract(v, half, out=wheels[:, 0])
    np.add(v, half, out=wheels[:, 1])
    return wheels


def _directions(turns: Mapping[float, tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """``turns[+1.0]`` and ``turns[-1.0]`` as arrays, for :func:`_by_direction`."""
    return np.array(turns[1.0], dtype=np.float64), np.array(turns[-1.0], dtype=np.float64)


def _by_direction(turns: tuple[np.ndarray, np.ndarray], direction: np.ndarray) -> np.ndarray:
    """The command of ``turns[+1.0]`` where ``direction > 0``, else ``turns[-1.0]`` (both
    from :func:`_directions`; ``direction`` may be given as ``(direction > 0)[:, None]``,
    a boolean column, when several commands are chosen by one direction)."""
    if direction.dtype != np.bool_:
        direction = (direction > 0)[:, None]
    return np.where(direction, turns[0], turns[1])


def _carrying(observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
    """``bool(observation["block_in_front"])`` per row (NaN reads true, as ``bool`` says)."""
    return take(observations["block_in_front"], rows) != 0


def _draw(behaviors: list, rows: np.ndarray) -> np.ndarray:
    """``1.0 if rng.random() < 0.5 else -1.0`` from each robot's own generator, in order."""
    return np.array([1.0 if behaviors[r]._rng.random() < 0.5 else -1.0 for r in rows.tolist()])


class _FieldsBatch(BehaviorBatch):
    """A batch whose state is the instances' attributes :attr:`_FIELDS`, one array each (of
    :attr:`_DTYPES`, float64 where not named), read by :meth:`load` and written back by
    :meth:`store`."""

    _FIELDS: tuple[str, ...] = ()
    _DTYPES: Mapping[str, type] = {}

    def load(self) -> None:
        self._p = self.behaviors[0]
        for name in self._FIELDS:
            setattr(self, name, np.array([getattr(b, name) for b in self.behaviors],
                                         dtype=self._DTYPES.get(name, np.float64)))

    def store(self) -> None:
        columns = [getattr(self, name).tolist() for name in self._FIELDS]
        for b, *values in zip(self.behaviors, *columns, strict=True):
            for name, value in zip(self._FIELDS, values, strict=True):
                setattr(b, name, value)


class SearchingBatch(BehaviorBatch):
    """:class:`~ethogram_foraging.behaviors.SearchingBlock` (no state)."""

    def load(self) -> None:
        self._p = self.behaviors[0]

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        since = take(observations["since_drop"], rows)[:, 0].astype(np.float64)
        return ~_carrying(observations, rows) & (since >= self._p.delay)

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        p = self._p
        row = take(observations["camera"], rows)[:, fb.BLOCK]
        has = ~(row[:, 0] < 0.5)
        bearing = row[:, 1].astype(np.float64)
        v = np.where(row[:, 2] > p.near, p.speed, p.approach_speed)
        v = np.where(np.abs(bearing) > 0.4, v * 0.3, v)
        return _drive(v, _clip(p.gain * bearing, p.max_turn)), has


class VelocityBatch(BehaviorBatch):
    """:class:`~ethogram_foraging.behaviors.VelocityControl` (no state)."""

    def load(self) -> None:
        self._p = self.behaviors[0]
        self._carry = np.array(self._p._carry, dtype=np.float64)

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        p = self._p
        s = take(observations["sonar"], rows).astype(np.float64)
        front = np.minimum(np.minimum(s[:, fb.LEFT_FRONT], s[:, fb.FRONT]), s[:, fb.RIGHT_FRONT])
        v = np.where(front >= p.slow_distance, p.cruise,
                     p.slow + (p.cruise - p.slow) * front / p.slow_distance)
        wheels = np.where(_carrying(observations, rows)[:, None], self._carry, v[:, None])
        return wheels, np.ones(len(rows), dtype=bool)


class DropBatch(BehaviorBatch):
    """:class:`~ethogram_foraging.behaviors.DropBlock`: the manoeuvre's cycles left and its
    direction as arrays."""

    def load(self) -> None:
        p = self._p = self.behaviors[0]
        self._left = np.array([b._left for b in self.behaviors], dtype=np.int64)
        self._direction = np.array([b._direction for b in self.behaviors], dtype=np.float64)
        self._turns = _directions(p._turns)
        self._backing, self._pushing = (np.array(c, dtype=np.float64)
                                        for c in (p._back, p._push))

    def store(self) -> None:
        for b, left, direction in zip(self.behaviors, self._left.tolist(),
                                      self._direction.tolist(), strict=True):
            b._left, b._direction = left, direction

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        p, left = self._p, self._left
        running = left[rows] > 0
        left[rows[running]] -= 1
        rest = rows[~running]
        home = take(observations["camera"], rest)[:, fb.HOME]
        start = _carrying(observations, rest) & (home[:, 0] > 0.5) & (home[:, 2] < p.distance)
        starting = rest[start]
        if len(starting):
            self._direction[starting] = _draw(self.behaviors, starting)
            left[starting] = max(p._total - 1, 0)
        on = running.copy()
        on[~running] = start
        return on

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        p = self._p
        left = self._left[rows][:, None]
        wheels = np.where(left < p._turn_cycles, _by_direction(self._turns, self._direction[rows]),
                          np.where(left < p._turn_cycles + p._back_cycles, self._backing,
                                   self._pushing))
        return wheels, np.ones(len(rows), dtype=bool)


class HomingBatch(_FieldsBatch):
    """:class:`~ethogram_foraging.behaviors.Homing`: the side home was last seen on, the
    block's last bearing, the cycles without home in view, the backing-off cycles left and the
    turn's direction as arrays."""

    _FIELDS = ("_side", "_block", "_blind", "_back", "_direction")
    _DTYPES = {"_blind": np.int64, "_back": np.int64}

    def load(self) -> None:
        super().load()
        self._turns = _directions(self._p._turns)
        self._reverse = np.array(self._p._reverse, dtype=np.float64)

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        back = self._back[rows]
        turning = (back > 0) & (back <= self._p._turn_cycles)
        carrying = _carrying(observations, rows)
        dropped = rows[~turning & ~carrying]
        self._blind[dropped] = 0
        self._back[dropped] = 0
        return turning | carrying

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        p = self._p
        k = len(rows)
        wheels = np.empty((k, 2))
        reverse = self._reverse
        backing = self._back[rows] > 0
        # backing off (and the turn after it)
        b_rows = rows[backing]
        self._back[b_rows] -= 1
        turn_now = self._back[b_rows] < p._turn_cycles
        wheels[backing] = np.where(turn_now[:, None],
                                   _by_direction(self._turns, self._direction[b_rows]), reverse)
        # pushing
        pushing = ~backing
        r = rows[pushing]
        camera = take(observations["camera"], r)
        block, home = camera[:, fb.BLOCK], camera[:, fb.HOME]
        seen = block[:, 0] > 0.5
        self._block[r[seen]] = block[seen, 1].astype(np.float64)
        home_seen = home[:, 0] > 0.5
        bearing = home[:, 1].astype(np.float64)
        side = self._side
        seen_rows = r[home_seen]
        self._blind[seen_rows] = 0
        side[seen_rows] = np.where(bearing[home_seen] >= 0, 1.0, -1.0)
        blind_rows = r[~home_seen]
        self._blind[blind_rows] += 1
        give_up = np.zeros(len(r), dtype=bool)
        give_up[~home_seen] = self._blind[blind_rows] >= p._patience
        quitting = r[give_up]
        if len(quitting):
            self._blind[quitting] = 0
            self._back[quitting] = p._back_cycles + p._turn_cycles - 1
            if p._turn_cycles:
                self._direction[quitting] = _draw(self.behaviors, quitting)
        turn = np.where(home_seen, _clip(p.gain * bearing, p.max_turn), side[r] * p.search_turn)
        drive = _drive(p.speed, _clip(turn + p.block_gain * self._block[r], 0.8))
        wheels[pushing] = np.where(give_up[:, None], reverse, drive)
        return wheels, np.ones(k, dtype=bool)


class AvoidanceBatch(_FieldsBatch):
    """:class:`~ethogram_foraging.behaviors.Avoidance`: the turning direction and the home and
    block sightings' memories as arrays."""

    _FIELDS = ("_direction", "_home_left", "_block_left")
    _DTYPES = {"_home_left": np.int64, "_block_left": np.int64}

    def load(self) -> None:
        super().load()
        p = self._p
        # (front, diagonal, side, masked diagonal) of the instance's two clearances
        # rows: not clearing, clearing
        self._thresholds = np.array([_thresholds(p._clearance), _thresholds(p._clearing)])
        self._turns = {name: _directions(getattr(p, name)) for name in
                       ("_carries", "_turns", "_veers")}

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        p = self._p
        camera = take(observations["camera"], rows)
        home, block = camera[:, fb.HOME], camera[:, fb.BLOCK]
        near = (home[:, 0] > 0.5) & (home[:, 2] < p.home_distance)
        ahead = ((block[:, 0] > 0.5) & (block[:, 2] < p.block_distance)
                 & (-p.block_bearing < block[:, 1]) & (block[:, 1] < p.block_bearing))
        for memory, seen in ((self._home_left, near), (self._block_left, ahead)):
            mine = memory[rows]
            memory[rows] = np.where(seen, p._memory, mine - (mine > 0))
        return ~(_carrying(observations, rows) & (self._home_left[rows] > 0))

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        p = self._p
        s = take(observations["sonar"], rows).astype(np.float64)
        carrying = _carrying(observations, rows)
        mask = carrying | (self._block_left[rows] > 0)
        direction = self._direction[rows]
        front, left, right = _sides(s, mask, direction != 0.0, self._thresholds)
        has = front | left | right
        direction[~has] = 0.0
        new = has & (direction == 0.0)
        direction[new & left & ~right] = -1.0
        direction[new & right & ~left] = 1.0
        undecided = new & (left == right)
        if undecided.any():
            lo, ro = _open_sides(s[undecided], mask[undecided])
            away = np.where(lo >= ro, 1.0, -1.0)
            tied = np.flatnonzero(np.abs(lo - ro) < p.tie)
            if len(tied):
                away[tied] = _draw(self.behaviors, rows[undecided][tied])
            direction[undecided] = away
        self._direction[rows] = direction
        turns = self._turns
        positive = (direction > 0)[:, None]
        wheels = np.where(carrying[:, None], _by_direction(turns["_carries"], positive),
                          np.where((front | (left & right))[:, None],
                                   _by_direction(turns["_turns"], positive),
                                   _by_direction(turns["_veers"], positive)))
        return wheels, has


def _thresholds(clearance: fb._Clearance) -> tuple[float, float, float, float]:
    return clearance.front, clearance.diagonal, clearance.side, clearance.masked_diagonal


#: the sonar columns as pairs (left, right) and the three front ones: slices, so views
_SIDES = slice(fb.LEFT, fb.RIGHT + 1, fb.RIGHT - fb.LEFT)
_DIAGONALS = slice(fb.LEFT_DIAG, fb.RIGHT_DIAG + 1, fb.RIGHT_DIAG - fb.LEFT_DIAG)
_FRONT_PAIR = slice(fb.LEFT_FRONT, fb.RIGHT_FRONT + 1, fb.RIGHT_FRONT - fb.LEFT_FRONT)
_FRONTS = slice(fb.LEFT_FRONT, fb.RIGHT_FRONT + 1)


def _sides(s: np.ndarray, mask: np.ndarray, clearing: np.ndarray, thresholds: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_Clearance.sides`` per row: the hysteresis thresholds (``thresholds`` row 1) where
    ``clearing``, else the others (row 0); left and right side by side as column pairs."""
    t = thresholds.take(clearing.view(np.int8), axis=0)  # front, diagonal, side, masked diag.
    sides, diagonals = s[:, _SIDES], s[:, _DIAGONALS]
    near_side = sides < t[:, 2:3]
    masked = near_side | ((fb.NOSE_ECHO < diagonals) & (diagonals < t[:, 3:4]))
    plain = near_side | (diagonals < t[:, 1:2])
    left_right = np.where(mask[:, None], masked, plain)
    front = (s[:, _FRONTS] < t[:, 0:1]).any(axis=1)
    return front & ~mask, left_right[:, 0], left_right[:, 1]


def _open_sides(s: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``_away``'s nearest echo on the left and on the right, per row."""
    nearest = np.minimum(s[:, _SIDES], s[:, _DIAGONALS])
    nearest = np.where(mask[:, None], nearest, np.minimum(nearest, s[:, _FRONT_PAIR]))
    return nearest[:, 0], nearest[:, 1]
