"""The swarm path of ``foraging_v0``: observations as arrays for all robots, commands as one.

PettingZoo's API moves a dict per robot each way, every period: at 10,000 robots building
those dicts (and the per-robot infos, rewards, terminations) costs more than a controller's
cycle. :meth:`SwarmPath.step_arrays` runs the same control period — the same world step, the
same block memories, pushing, deliveries, respawns and rescues, in the same order — and
returns what a swarm controller (:class:`ethogram.batch.ControllerBatch`) reads: per
observation key one array with a row per robot (:meth:`SwarmPath.observe_arrays`).

Row ``i`` of ``arrays[key]`` holds what ``obs[agent_i][key]`` holds, with the same dtype and
shape as far as all robots with that key agree (a camera row is ``(2, 4)``, a 0/1 reading a
scalar); a robot without the key reads NaN there. The two paths are one: mixing
:meth:`~pettingzoo.ParallelEnv.step` and :meth:`SwarmPath.step_arrays` in one episode is
allowed, and both give the same trajectory for the same commands (tested).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

__all__ = ["SwarmPath"]


class SwarmPath:
    """:class:`~ethogram_foraging._env.ForagingEnv`'s array methods (a mixin)."""

    _arrays: dict[str, np.ndarray] | None = None

    def observe_arrays(self) -> dict[str, np.ndarray]:
        """The current observations, per key an array with a row per robot in
        ``possible_agents`` order (see :mod:`ethogram_foraging._swarm`).

        Read-only: the arrays are the scene's (they are replaced, not changed, by the next
        step); copy a row to keep it.
        """
        if not self.agents and self._arrays is None:
            raise RuntimeError("observe_arrays() called before reset()")
        if self._arrays is None:
            self._arrays = self._world_arrays()
            self._memory_columns(self._arrays)
        return self._arrays

    @property
    def arrays_ready(self) -> bool:
        """Whether :meth:`step_arrays` can step the scene now: wheel commands and the native
        observation, action scale and reward (``action_type = "wheels"``, no RL option).
        ``ethogram run`` steps such a swarm through it (:mod:`ethogram.runner.arrays`)."""
        return self.action_type == "wheels" and not self._rl.active

    def step_arrays(self, commands: Any) -> tuple[dict[str, np.ndarray], np.ndarray, bool, bool,
                                                  list[list[str]]]:
        """One step with wheel commands as one array: ``(robots, 2)`` ``(left, right)`` rows in
        ``possible_agents`` order (``action_type = "wheels"``, native observations).

        Returns:
            ``(observations, rewards, terminated, truncated, events)``: the arrays of
            :meth:`observe_arrays`, each robot's reward (``float64`` ``(robots,)``), whether
            the episode ended (every robot at once in this scene) or hit ``max_cycles``, and
            each robot's events of the step (the infos' ``"events"``, as lists).
        """
        if not self.agents:
            raise RuntimeError("step_arrays() called on a finished episode; call reset() first")
        if not self.arrays_ready:
            raise ValueError("step_arrays: needs action_type = 'wheels' and the native "
                             "observation, action scale and reward; use step() otherwise")
        array = np.asarray(commands, dtype=np.float64)
        if array.shape != (self._n, 2):
            raise ValueError(f"step_arrays: expected commands of shape ({self._n}, 2), one "
                             f"(left, right) row per robot, got shape {array.shape}")
        total = np.zeros(self._n)
        events: list[list[str]] = []
        for repeat in range(self.action_repeat):
            self.world.step(array)
            arrays = self._world_arrays()
            cycle, happened, rewards, end = self._period(array, None, arrays)
            total += rewards
            if repeat:
                for mine, new in zip(events, happened, strict=True):
                    mine += new
            else:
                events = happened
            self._arrays = arrays
            truncated = cycle >= self.max_cycles
            if end or truncated:
                self.agents = []
                break
        if self.render_mode == "human":
            self.render()
        return arrays, total, end, truncated and not end, events

    # --- the arrays ---------------------------------------------------------------------------

    def _world_arrays(self) -> dict[str, np.ndarray]:
        """The world's observation arrays, each reshaped to its robots' common shape."""
        arrays = self.world.observe_arrays()
        shapes = self._array_shapes()
        for key, shape in shapes.items():
            if shape is not None and key in arrays:
                arrays[key] = arrays[key].reshape((self._n, *shape))
        return arrays

    def _array_shapes(self) -> dict[str, tuple[int, ...] | None]:
        """Per world key, the shape every robot's reading has (``None``: they differ)."""
        shapes = getattr(self, "_shapes", None)
        if shapes is None:
            shapes = {}
            for body in self._bodies:
                for key, space in body.observation_space.spaces.items():
                    shape = () if isinstance(space, gymnasium.spaces.Discrete) else space.shape
                    if key in shapes and shapes[key] != shape:
                        shapes[key] = None
                    else:
                        shapes.setdefault(key, shape)
            self._shapes = shapes
        return shapes

    def _memory_columns(self, arrays: dict[str, np.ndarray]) -> None:
        """The foragers' ``block_in_front`` and ``since_drop`` columns (NaN for the others)."""
        if not self._forager_items:
            return
        block = np.full(self._n, np.nan, dtype=np.float32)
        since = np.full((self._n, 1), np.nan, dtype=np.float32)
        rows, memories = self._forager_rows()
        block[rows] = [m.block_in_front for m in memories]
        since[rows, 0] = [m.since_drop for m in memories]
        arrays["block_in_front"] = block
        arrays["since_drop"] = since

    def _still_blocks(self, cycle: int) -> list[int]:
        """:meth:`ForagingEnv._rescue`'s first pass over many blocks, as arrays: a block in
        play that moved more than ``RESCUE_MOVE`` since its anchor is anchored where it is now;
        the others still for ``rescue_after`` are returned (ascending), to be looked at."""
        from ethogram_foraging._env import RESCUE_MOVE

        xy = self._pose[self._n:, :2]
        anchor = self._anchor
        live = np.asarray(self._block_state) == 0
        moved = live & ((np.abs(xy[:, 0] - anchor[:, 0]) > RESCUE_MOVE)
                        | (np.abs(xy[:, 1] - anchor[:, 1]) > RESCUE_MOVE))
        anchor[moved, :2] = xy[moved]
        anchor[moved, 2] = cycle
        due = live & ~moved & (cycle - anchor[:, 2] >= self._rescue_cycles)
        return np.flatnonzero(due).tolist()

    def _update_memories(self, arrays: dict[str, np.ndarray], forward: list[float],
                         events: list[list[str]]) -> None:
        """:meth:`ForagingEnv._period`'s forager step on the arrays: each memory updated from
        its robot's camera row (the same ``float32`` values as its observation dict's)."""
        from ethogram_foraging._env import _memory_events

        if self._forager_items:
            rows, memories = self._forager_rows()
            # Python floats of the float32 readings: BlockMemory compares them as it compares
            # float32, and reads lists three times faster than numpy rows
            cameras = arrays["camera"][rows].tolist()
            for i, memory, camera in zip(rows.tolist(), memories, cameras, strict=True):
                what = memory.update(camera, forward[i])
                if what:
                    _memory_events(events[i], what)
        self._memory_columns(arrays)

    def _forager_rows(self) -> tuple[np.ndarray, list[Any]]:
        """The foragers' rows and their block memories."""
        found = getattr(self, "_foragers_found", None)
        if found is None:
            found = self._foragers_found = (
                np.array([i for i, _a, _m in self._forager_items], dtype=np.intp),
                [m for _i, _a, m in self._forager_items])
        return found
