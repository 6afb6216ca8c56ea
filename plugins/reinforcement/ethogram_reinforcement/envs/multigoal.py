"""A grid with several time-varying goals — ``ethogram/MultiGoalGrid-v0``.

Description:
    After P3 §4 and Fig. 3: the robot moves between adjacent cells of a grid holding goal
    objects (food and water by default). Each goal i has satisfying cells G^i and a reward
    c^i, and a binary activation g^i (eq. 12): an active goal stays active until the robot
    enters one of its cells, which pays c^i and deactivates it (eq. 14); an inactive goal turns
    active with probability ``activation_prob`` each step, a Bernoulli process (eq. 15). The
    reward is R(x, g) = sum_i R^i(x) g^i (eq. 13). The task is continuing: no trial structure
    is needed (§4), so episodes only end by truncation — unless ``terminate_when_done`` is set,
    which ends the episode once no goal is active (with ``activation_prob = 0`` and every goal
    initially active: the conjunctive-goal task on which merging strategies are compared).

Observation:
    ``Dict(position=Discrete(width * height), active=MultiBinary(n_goals))``; the position of
    cell (x, y) is ``y * width + x``, y = 0 the bottom row.

Action:
    ``Discrete(4)``: 0 north, 1 east, 2 south, 3 west; moving into a wall or off the grid
    leaves the robot where it is.

Rewards:
    Sum of c^i over the active goals whose cell the robot enters. ``info["goal_rewards"]``
    gives each goal's share (P3 footnote 7: rewards are routed to the goal that generated
    them); ``info["goal_signals"]`` gives R^i(x) of eq. 11 — c^i if the robot is in a cell of
    goal i, active or not — what a goal module learns from.

Episode end:
    Truncated after ``max_steps``; terminated when no goal is active if
    ``terminate_when_done``.

Arguments:
    ``layout``: ``"food_water"`` (Fig. 3: food and water in the top corners, the robot at the
    bottom) or ``"cluster"`` (one goal worth 1 on the left, a cluster of three goals worth 0.7
    each on the right, slightly farther: where nearest neighbour and greatest mass disagree,
    §4.4; on a 12 x 7 grid with gamma = 0.9 the cluster first is optimal); ``goals``:
    explicit ``[[name, [[x, y], ...], reward], ...]`` instead of a layout;
    ``extra_goals``: more goals (worth 1, at cells fixed by ``layout_seed``); ``width``,
    ``height``, ``walls`` (cells), ``start`` (a cell, or ``None`` for a random free cell),
    ``activation_prob`` (0.05), ``initial_active`` (``"all"``, ``"random"``, ``"none"``),
    ``terminate_when_done``, ``max_steps`` (1000).

Version history:
    v0: first version.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from ethogram_reinforcement.envs._frame import grid_frame

__all__ = ["MultiGoalGridEnv", "MOVES", "LAYOUTS"]

#: (dx, dy) of actions north, east, south, west
MOVES = ((0, 1), (1, 0), (0, -1), (-1, 0))

LAYOUTS = ("food_water", "cluster")


def _layout(name: str, width: int, height: int) -> tuple[list[Any], tuple[int, int]]:
    if name == "food_water":
        return ([["food", [[1, height - 2]], 1.0], ["water", [[width - 2, height - 2]], 1.0]],
                (width // 2, 0))
    if name == "cluster":
        mid = height // 2
        return ([["big", [[1, mid]], 1.0],
                 ["small_a", [[width - 2, mid]], 0.7],
                 ["small_b", [[width - 2, mid + 1]], 0.7],
                 ["small_c", [[width - 1, mid]], 0.7]],
                ((width - 1) // 2, mid))
    raise ValueError(f"layout must be one of {', '.join(LAYOUTS)}, got {name!r}")


class MultiGoalGridEnv(gymnasium.Env):
    """See the module docstring."""

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 8}

    def __init__(self, layout: str = "food_water", goals: Sequence[Any] | None = None,
                 extra_goals: int = 0, width: int = 8, height: int = 8,
                 walls: Sequence[Sequence[int]] = (), start: Sequence[int] | None = (),
                 activation_prob: float = 0.05, initial_active: str = "all",
                 terminate_when_done: bool = False, max_steps: int = 1000,
                 layout_seed: int = 0, render_mode: str | None = None) -> None:
        if width < 1 or height < 1 or width * height < 2:
            raise ValueError(f"the grid needs at least 2 cells, got {width} x {height}")
        if not 0.0 <= activation_prob <= 1.0:
            raise ValueError(f"activation_prob must be in [0, 1], got {activation_prob}")
        if initial_active not in ("all", "random", "none"):
            raise ValueError(f"initial_active must be 'all', 'random' or 'none', got "
                             f"{initial_active!r}")
        if render_mode not in (None, "ansi", "rgb_array"):
            raise ValueError(f"render_mode must be None, 'ansi' or 'rgb_array', got "
                             f"{render_mode!r}")
        self.width, self.height = int(width), int(height)
        self.walls = frozenset(self._cell(c, "walls") for c in walls)
        preset, default_start = _layout(layout, width, height)
        spec = list(goals) if goals is not None else preset
        free = [(x, y) for y in range(height) for x in range(width) if (x, y) not in self.walls]
        taken = {tuple(c) for g in spec for c in g[1]}
        extra_rng = np.random.default_rng(layout_seed)
        candidates = [c for c in free if c not in taken]
        for k in range(extra_goals):
            if not candidates:
                raise ValueError(f"extra_goals: no free cell left for goal {k}")
            cell = candidates.pop(int(extra_rng.integers(len(candidates))))
            spec.append([f"goal_{k}", [list(cell)], 1.0])
        if not spec:
            raise ValueError("the grid needs at least one goal")
        self.goal_names = tuple(str(g[0]) for g in spec)
        self.goal_cells = tuple(frozenset(self._pos(self._cell(c, f"goals.{g[0]}")) for c in g[1])
                                for g in spec)
        self.goal_rewards = tuple(float(g[2]) for g in spec)
        if start == ():
            start = default_start
        self.start = None if start is None else self._pos(self._cell(start, "start"))
        self._free = [self._pos(c) for c in free]
        self.activation_prob = float(activation_prob)
        self.initial_active = initial_active
        self.terminate_when_done = bool(terminate_when_done)
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.n_goals = len(spec)
        self.observation_space = spaces.Dict({
            "position": spaces.Discrete(self.width * self.height),
            "active": spaces.MultiBinary(self.n_goals),
        })
        self._n_actions = 4
        self.action_space = spaces.Discrete(4)
        self._next = [[self._move(p, a) for a in range(4)] for p in range(width * height)]
        self._pos_now = 0
        self._active = [0] * self.n_goals
        self._steps = 0

    def _cell(self, cell: Sequence[int], where: str) -> tuple[int, int]:
        x, y = (int(v) for v in cell)
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise ValueError(f"{where}: cell {list(cell)} is off the {self.width} x "
                             f"{self.height} grid")
        return x, y

    def _pos(self, cell: tuple[int, int]) -> int:
        return cell[1] * self.width + cell[0]

    def _move(self, pos: int, action: int) -> int:
        x, y = pos % self.width, pos // self.width
        dx, dy = MOVES[action]
        nx, ny = x + dx, y + dy
        if 0 <= nx < self.width and 0 <= ny < self.height and (nx, ny) not in self.walls:
            return ny * self.width + nx
        return pos

    def model(self, position: int, action: int) -> int:
        """The (deterministic) predictive model: the position after ``action``."""
        return self._next[position][action]

    def conjunctive_values(self, gamma: float, sweeps: int = 500) -> dict[tuple[int, tuple], float]:
        """Optimal values V*(position, active) when no goal becomes active any more.

        Value iteration over every position x subset of active goals; the benchmark the
        merging strategies are measured against on the conjunctive-goal task (P3 §4.5: the
        return of the optimal global policy, eq. 23, without new activations).
        """
        n = self.n_goals
        subsets = [tuple((m >> i) & 1 for i in range(n)) for m in range(1 << n)]
        values = {(p, g): 0.0 for p in range(self.width * self.height) for g in subsets}
        for _ in range(sweeps):
            delta = 0.0
            for (p, g), old in values.items():
                if not any(g):
                    continue
                best = -1.0
                for a in range(4):
                    q = self._next[p][a]
                    r = 0.0
                    ng = list(g)
                    for i in range(n):
                        if g[i] and q in self.goal_cells[i]:
                            r += self.goal_rewards[i]
                            ng[i] = 0
                    v = r + gamma * values[(q, tuple(ng))]
                    best = v if v > best else best
                values[(p, g)] = best
                delta = max(delta, abs(best - old))
            if delta < 1e-12:
                break
        return values

    # --- gymnasium ----------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        if self.start is None:
            self._pos_now = self._free[int(rng.integers(len(self._free)))]
        else:
            self._pos_now = self.start
        if self.initial_active == "all":
            self._active = [1] * self.n_goals
        elif self.initial_active == "none":
            self._active = [0] * self.n_goals
        else:
            self._active = [int(v) for v in rng.random(self.n_goals) < 0.5]
        self._steps = 0
        return self._obs(), {"goal_rewards": [0.0] * self.n_goals,
                             "goal_signals": self._signals(self._pos_now)}

    def _signals(self, pos: int) -> list[float]:
        return [r if pos in cells else 0.0 for cells, r in zip(self.goal_cells, self.goal_rewards)]

    def step(self, action):
        action = int(action)
        if not 0 <= action < self._n_actions:  # Discrete.contains costs ~10x this
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        self._steps += 1
        pos = self._pos_now = self._next[self._pos_now][action]
        shares = [0.0] * self.n_goals
        was_active = list(self._active)
        for i in range(self.n_goals):
            if was_active[i] and pos in self.goal_cells[i]:
                shares[i] = self.goal_rewards[i]
                self._active[i] = 0
        if self.activation_prob > 0.0:
            draws = self.np_random.random(self.n_goals)
            for i in range(self.n_goals):
                if not was_active[i] and draws[i] < self.activation_prob:
                    self._active[i] = 1
        terminated = self.terminate_when_done and not any(self._active)
        truncated = not terminated and self._steps >= self.max_steps
        return self._obs(), float(sum(shares)), terminated, truncated, {
            "goal_rewards": shares, "goal_signals": self._signals(pos)}

    def _obs(self) -> dict[str, Any]:
        return {"position": self._pos_now, "active": np.array(self._active, dtype=np.int8)}

    def render(self):
        """The grid as text (``"ansi"``) or as an RGB frame (``"rgb_array"``)."""
        if self.render_mode is None:
            return None
        return self._text() if self.render_mode == "ansi" else grid_frame(self._text())

    def _text(self) -> str:
        rows = []
        for y in reversed(range(self.height)):
            row = ""
            for x in range(self.width):
                p = y * self.width + x
                ch = "#" if (x, y) in self.walls else "."
                for i, cells in enumerate(self.goal_cells):
                    if p in cells:
                        ch = self.goal_names[i][0].upper() if self._active[i] else \
                            self.goal_names[i][0]
                if p == self._pos_now:
                    ch = "@"
                row += ch
            rows.append(row)
        return "\n".join(rows)
