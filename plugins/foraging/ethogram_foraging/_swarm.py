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

from ethogram_foraging._memory import CHANGES, BlockMemories

__all__ = ["SwarmPath", "HOME_CELL"]

#: metres: the side of a cell of the raster that finds the blocks near a home
HOME_CELL = 0.5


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
                                                  list[tuple[str, ...]]]:
        """One step with wheel commands as one array: ``(robots, 2)`` ``(left, right)`` rows in
        ``possible_agents`` order (``action_type = "wheels"``, native observations).

        Returns:
            ``(observations, rewards, terminated, truncated, events)``: the arrays of
            :meth:`observe_arrays`, each robot's reward (``float64`` ``(robots,)``), whether
            the episode ended (every robot at once in this scene) or hit ``max_cycles``, and
            each robot's events of the step (the infos' ``"events"`` tuples).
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
        events: dict[int, list[str]] = {}
        for repeat in range(self.action_repeat):
            self.world.step(array)
            arrays = self._world_arrays()
            cycle, happened, rewards, end = self._period(array, None, arrays)
            total += rewards
            if repeat:
                for i, new in happened.items():
                    events.setdefault(i, []).extend(new)
            else:
                events = happened
            self._arrays = arrays
            truncated = cycle >= self.max_cycles
            if end or truncated:
                self.agents = []
                break
        if self.render_mode == "human":
            self.render()
        # the infos' tuples (a robot without events shares the empty one: a new list for each
        # of 10,000 robots, and the collections they set off, cost 4 ms a period)
        by_robot: list[tuple[str, ...]] = [()] * self._n
        for i, happened in events.items():
            by_robot[i] = tuple(happened)
        return arrays, total, end, truncated and not end, by_robot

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
        rows = self._forager_rows()
        memories = self._memory_arrays()
        block[rows] = memories.block_in_front
        since[rows, 0] = memories.since_drop
        arrays["block_in_front"] = block
        arrays["since_drop"] = since

    def _still_blocks(self, cycle: int) -> list[int]:
        """:meth:`ForagingEnv._rescue`'s first pass over many blocks, in one compiled loop
        (:func:`ethogram_foraging._kernels.still_blocks`): a block in play that moved more
        than ``RESCUE_MOVE`` since its anchor is anchored where it is now; the others still
        for ``rescue_after`` are returned (ascending), to be looked at."""
        from ethogram_foraging._env import RESCUE_MOVE
        from ethogram_foraging._kernels import still_blocks

        due = np.empty(len(self._anchor), dtype=np.intp)
        count = still_blocks(self._pose[self._n:, :2], self._anchor, self._block_state, cycle,
                             RESCUE_MOVE, self._rescue_cycles, due)
        return due[:count].tolist()

    def _update_memories(self, arrays: dict[str, np.ndarray], forward: np.ndarray,
                         events: dict[int, list[str]]) -> None:
        """:meth:`ForagingEnv._period`'s forager step on the arrays: every memory updated at
        once from its robot's camera row (:class:`~ethogram_foraging._memory.BlockMemories`)."""
        from ethogram_foraging._env import _memory_events

        if self._forager_items:
            rows = self._forager_rows()
            changes = self._memory_arrays().update(arrays["camera"].take(rows, axis=0),
                                                   forward[rows])
            changed = np.flatnonzero(changes)
            for i, code in zip(rows[changed].tolist(), changes[changed].tolist(), strict=True):
                _memory_events(events, i, CHANGES[code])
        self._memory_columns(arrays)

    def _forager_rows(self) -> np.ndarray:
        """The foragers' rows."""
        found = getattr(self, "_foragers_found", None)
        if found is None:
            found = self._foragers_found = np.array([i for i, _a, _m in self._forager_items],
                                                    dtype=np.intp)
        return found

    # --- the foragers' block memories: instances or arrays -------------------------------------

    _memories_batch: BlockMemories | None = None
    #: whether the memories' state is in :attr:`_memories_batch` (the swarm path ran last),
    #: else in the instances (``reset``, the dict path)
    _memories_in_arrays = False

    def _memory_arrays(self) -> BlockMemories:
        """The foragers' block memories as arrays, read from the instances if they ran last."""
        batch = self._memories_batch
        if batch is None:
            batch = self._memories_batch = BlockMemories([m for _i, _a, m in
                                                          self._forager_items])
        elif not self._memories_in_arrays:
            batch.load()
        self._memories_in_arrays = True
        return batch

    def _memory_items(self) -> list[tuple[int, str, Any]]:
        """The foragers' ``(row, agent, memory)``, the instances written from the arrays if
        the swarm path ran last."""
        if self._memories_in_arrays:
            self._memories_batch.store()
            self._memories_in_arrays = False
        return self._forager_items

    # --- the bookkeeping of many blocks (ForagingEnv.MANY_BLOCKS) ------------------------------

    def _blocks_touched(self) -> tuple[dict[int, list[int]], dict[int, list[float]]]:
        """The robots that touch a block within reach, each with the blocks it touches
        (ascending), and those blocks' ``[x, y, theta]`` as Python floats:
        :meth:`ForagingEnv._track_pushing`'s robots, from one
        :meth:`~ethogram_world2d.Simulation.block_contacts` call instead of a contact query
        per robot that touches something. (Python floats give the arithmetic of the numpy
        scalars bit for bit, at a fraction of the cost per operation.)"""
        robots, blocks = self.world.block_contacts()
        if not len(robots):
            return {}, {}
        pose, n, reach = self._pose, self._n, self._reach
        touched: dict[int, list[int]] = {}
        places: dict[int, list[float]] = {}
        close = set()
        for i, j, (x, y, _), place in zip(robots.tolist(), blocks.tolist(),
                                          pose.take(robots, axis=0).tolist(),
                                          pose.take(blocks + n, axis=0).tolist(), strict=True):
            touched.setdefault(i, []).append(j)
            places[j] = place
            if (place[0] - x) ** 2 + (place[1] - y) ** 2 < reach[i]:
                close.add(i)
        return {i: mine for i, mine in touched.items() if i in close}, places

    def _blocks_due(self, cycle: int) -> list[int]:
        """The blocks out of play whose respawn cycle has come, ascending."""
        states = self._block_state
        return np.flatnonzero((states != 0) & (states <= cycle)).tolist()

    def _blocks_in_homes(self) -> list[int]:
        """:meth:`ForagingEnv._blocks_home` for many blocks: the blocks in a raster cell that
        some home's bounding box overlaps (one lookup for all blocks), then the bounding-box
        and exact tests of each home on those only. The cell of a point is a monotone function
        of each coordinate (clipped to the raster), so a box's points all fall in the cells
        between its corners' and no block in a box is missed."""
        raster = self._home_raster()
        cells, scale = raster
        blocks = self.world.pose_array[self._n:]
        xs, ys = blocks[:, 0], blocks[:, 1]
        ny, nx = cells.shape
        # np.clip costs several times minimum(maximum()) on a few thousand rows
        cx = np.minimum(np.maximum((xs * scale).astype(np.intp), 0), nx - 1)
        cy = np.minimum(np.maximum((ys * scale).astype(np.intp), 0), ny - 1)
        found = []
        for j in np.flatnonzero(cells[cy, cx]).tolist():
            x, y = xs[j], ys[j]
            if any(x0 <= x <= x1 and y0 <= y <= y1 and home.contains(x, y)
                   for home, (x0, y0, x1, y1) in zip(self._homes, self._home_boxes,
                                                     strict=True)):
                found.append(j)
        return found

    def _home_raster(self) -> tuple[np.ndarray, float]:
        """The cells (about :data:`HOME_CELL` metres, at most 1,024 a side) that the homes'
        bounding boxes overlap, and the cells per metre."""
        raster = getattr(self, "_home_cells", None)
        if raster is None:
            size = max(self.arena.width, self.arena.height)
            scale = 1.0 / max(HOME_CELL, size / 1024)
            nx = int(self.arena.width * scale) + 1
            ny = int(self.arena.height * scale) + 1
            cells = np.zeros((ny, nx), dtype=bool)

            def cell(v: float, top: int) -> int:
                return min(max(int(np.intp(v * scale)), 0), top - 1)

            for x0, y0, x1, y1 in self._home_boxes:
                cells[cell(y0, ny):cell(y1, ny) + 1, cell(x0, nx):cell(x1, nx) + 1] = True
            raster = self._home_cells = (cells, scale)
        return raster
