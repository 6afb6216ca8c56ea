"""The Pioneer's internal "block in front" state variable (Michaud & Mataric 1998, sec. 3).

"Because our Pioneer robots did not have grippers, nor could use vision to see their own front
end, we had to use an internal state variable to maintain the presence or absence of the block
in front of the robot and this too was affected by the imprecision of the vision system."

The variable belongs to the robot, not to the world: :class:`BlockMemory` updates it from the
robot's own camera reading and its own last wheel command only — never from the simulator's
ground truth — so it errs the way P2's did (a missed or noisy sighting, a block that slid off
the nose unnoticed for a moment). The scene keeps one per forager and adds it to the
observation (``block_in_front``, ``since_drop``), which is what lets eight separate behavior
components agree on the task without sharing state.

Rules (the thresholds are ours; P2 gives none):

* **acquired** when, driving forward, the camera sees a block nearer than
  ``acquire_distance`` within ``acquire_bearing`` of its axis;
* **lost** when the block is seen farther than ``lose_distance`` or off-axis beyond
  ``lose_bearing`` (pushed aside, left behind while backing off), or not seen at all for
  ``lose_time`` seconds (the camera misses a block up to 20 % of the time, sec. 3, so one
  missing frame says nothing);
* a loss with home seen nearer than ``drop_distance`` in the last ``drop_memory`` seconds is a
  **drop**: ``since_drop`` restarts from 0 (Searching-block waits 10 s after a drop, sec. 3).
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np

from ethogram.batch import same_parameters

__all__ = ["BlockMemory", "BlockMemories", "SINCE_DROP_MAX", "CHANGES"]

#: ``since_drop`` before any drop, seconds (the observation is finite)
SINCE_DROP_MAX = 1.0e4


@attrs.define(slots=True)
class BlockMemory:
    """One forager's block-in-front state variable."""

    #: the control period, seconds
    period: float = 0.1
    acquire_distance: float = 0.22
    acquire_bearing: float = 0.3
    lose_distance: float = 0.42
    lose_bearing: float = 0.5
    lose_time: float = 1.5
    drop_distance: float = 1.0
    drop_memory: float = 1.5
    #: the state the behaviors see
    block_in_front: bool = attrs.field(init=False, default=False)
    since_drop: float = attrs.field(init=False, default=SINCE_DROP_MAX)
    _unseen: int = attrs.field(init=False, default=0)
    _home_ago: int = attrs.field(init=False, default=1 << 30)
    _lose_cycles: int = attrs.field(init=False, default=1)
    _drop_cycles: int = attrs.field(init=False, default=1)

    #: the distances and bearings rounded to float32: a camera reading (``float32``) is
    #: compared with a Python float in float32 (NumPy 2), so with these the answers are the
    #: same for a reading given as ``float32`` or as its Python float (the swarm path's lists)
    _limits: tuple[float, ...] = attrs.field(init=False, default=(), repr=False)

    def __attrs_post_init__(self) -> None:
        self._limits = tuple(float(np.float32(v)) for v in (
            self.drop_distance, self.acquire_distance, self.acquire_bearing, self.lose_distance,
            self.lose_bearing))
        self._lose_cycles = max(1, round(self.lose_time / self.period))
        self._drop_cycles = max(1, round(self.drop_memory / self.period))

    def reset(self) -> None:
        self.block_in_front = False
        self.since_drop = SINCE_DROP_MAX
        self._unseen = 0
        self._home_ago = 1 << 30

    def update(self, camera, forward: float) -> str:
        """Update from this cycle's camera reading (rows block, home) and the mean wheel speed of
        the robot's last command; returns ``"acquired"``, ``"lost"``, ``"dropped"`` or ``""``."""
        if self.since_drop < SINCE_DROP_MAX:
            self.since_drop = min(SINCE_DROP_MAX, self.since_drop + self.period)
        drop, acquire, acquire_bearing, lose, lose_bearing = self._limits
        home = camera[1]
        if home[0] > 0.5 and home[2] < drop:
            self._home_ago = 0
        else:
            self._home_ago += 1
        block = camera[0]
        seen = block[0] > 0.5
        if not self.block_in_front:
            if (seen and forward > 0.02 and block[2] < acquire
                    and -acquire_bearing < block[1] < acquire_bearing):
                self.block_in_front = True
                self._unseen = 0
                return "acquired"
            return ""
        if seen:
            self._unseen = 0
            if block[2] <= lose and -lose_bearing < block[1] < lose_bearing:
                return ""
        else:
            self._unseen += 1
            if self._unseen < self._lose_cycles:
                return ""
        self.block_in_front = False
        if self._home_ago < self._drop_cycles:
            self.since_drop = 0.0
            return "dropped"
        return "lost"


#: what :meth:`BlockMemories.update` returns per row, by code (0: nothing changed)
CHANGES = ("", "acquired", "lost", "dropped")


class BlockMemories:
    """The block memories of many foragers (of equal parameters) as arrays, updated at once.

    The swarm path's :meth:`BlockMemory.update`: at thousands of foragers a call per forager
    costs more than the rest of the scene's period. The state lives in arrays while the scene
    steps on arrays: :meth:`load` reads it from the instances, :meth:`store` writes it back
    (the scene does when it switches between its two paths). The rules are the instance's,
    row by row in one compiled loop (:mod:`ethogram_foraging._kernels`), with the same
    comparisons: a ``float32`` camera reading against the limits rounded to ``float32`` (see
    :attr:`BlockMemory._limits`), ``since_drop`` in ``float64``.
    """

    def __init__(self, memories: Sequence[BlockMemory]) -> None:
        self.memories = list(memories)
        if not same_parameters(self.memories):
            raise ValueError("BlockMemories: the memories' parameters (period, distances, "
                             "bearings, times) must be equal")
        self._p = self.memories[0]
        self._limits = np.array(self._p._limits, dtype=np.float64)
        self.load()

    def load(self) -> None:
        """Read the instances' state into the arrays."""
        ms = self.memories
        self.block_in_front = np.array([m.block_in_front for m in ms], dtype=bool)
        self.since_drop = np.array([m.since_drop for m in ms], dtype=np.float64)
        self._unseen = np.array([m._unseen for m in ms], dtype=np.int64)
        self._home_ago = np.array([m._home_ago for m in ms], dtype=np.int64)

    def store(self) -> None:
        """Write the arrays back into the instances."""
        for m, carrying, since, unseen, ago in zip(
                self.memories, self.block_in_front.tolist(), self.since_drop.tolist(),
                self._unseen.tolist(), self._home_ago.tolist(), strict=True):
            m.block_in_front, m.since_drop, m._unseen, m._home_ago = carrying, since, unseen, ago

    def update(self, cameras: np.ndarray, forward: np.ndarray) -> np.ndarray:
        """:meth:`BlockMemory.update` of every memory: ``cameras`` ``(k, 2, 4)`` (rows block,
        home), ``forward`` ``(k,)``; returns each row's change as an index into
        :data:`CHANGES` (``int8``; 0: none)."""
        from ethogram_foraging._kernels import update_memories

        p = self._p
        changes = np.empty(len(cameras), dtype=np.int8)
        update_memories(cameras, np.asarray(forward, dtype=np.float64), self.block_in_front,
                        self.since_drop, self._unseen, self._home_ago, self._limits,
                        p.period, SINCE_DROP_MAX, p._lose_cycles, p._drop_cycles, changes)
        return changes
