"""A grid world of adjustable size with a mentor — ``ethogram/GridWorld-v0``.

Description:
    The domain of P3 §5: a robot on a ``size`` x ``size`` grid must reach a goal cell. The
    size of the state space and the length of the optimal solution can be varied separately
    (``start`` and ``goal`` fix the path; ``size`` adds cells around it), which is what the
    claim "the learning rate is more closely related to the number of steps in the optimal
    solution than to the size of the state space" needs. The env also plays the *mentor* of
    Learning with an External Critic: ``info["critic"]`` judges the action just taken (+1 if
    it shortened the distance to the goal, -1 otherwise), wrong with probability
    ``critic_noise``; and it can say what an expert would do (:meth:`expert_action`), for
    Learning By Watching an expert.

Observation:
    ``Discrete(size * size)``: the cell ``y * size + x``.

Action:
    ``Discrete(4)``: 0 north, 1 east, 2 south, 3 west (bumping into the border: no move).

Rewards:
    ``1`` on reaching the goal, ``0`` otherwise.

Episode end:
    Terminated at the goal; truncated after ``max_steps`` (default ``20 * size * size``).

Arguments:
    ``size`` (default 10), ``start`` (default ``[1, 1]``), ``goal`` (default ``[4, 4]``),
    ``walls`` (cells), ``critic_noise`` (0.0), ``max_steps``.

Version history:
    v0: first version.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any

import gymnasium
from gymnasium import spaces

from ethogram_reinforcement.envs._frame import grid_frame
from ethogram_reinforcement.envs.multigoal import MOVES

__all__ = ["GridWorldEnv"]


class GridWorldEnv(gymnasium.Env):
    """See the module docstring."""

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 8}

    def __init__(self, size: int = 10, start: Sequence[int] = (1, 1),
                 goal: Sequence[int] = (4, 4), walls: Sequence[Sequence[int]] = (),
                 critic_noise: float = 0.0, max_steps: int | None = None,
                 render_mode: str | None = None) -> None:
        if size < 2:
            raise ValueError(f"size must be at least 2, got {size}")
        if not 0.0 <= critic_noise <= 1.0:
            raise ValueError(f"critic_noise must be in [0, 1], got {critic_noise}")
        if render_mode not in (None, "ansi", "rgb_array"):
            raise ValueError(f"render_mode must be None, 'ansi' or 'rgb_array', got "
                             f"{render_mode!r}")
        self.size = int(size)
        self.walls = frozenset(self._pos(w, "walls") for w in walls)
        self.start = self._pos(start, "start")
        self.goal = self._pos(goal, "goal")
        if self.start in self.walls or self.goal in self.walls:
            raise ValueError("start and goal must not be walls")
        self.critic_noise = float(critic_noise)
        self.max_steps = int(max_steps) if max_steps is not None else 20 * size * size
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(size * size)
        self._n_actions = 4
        self.action_space = spaces.Discrete(4)
        self._next = [[self._move(p, a) for a in range(4)] for p in range(size * size)]
        self.distance = self._distances()
        if self.distance[self.start] is None:
            raise ValueError("the goal cannot be reached from the start")
        self._pos_now = self.start
        self._steps = 0

    def _pos(self, cell: Sequence[int], where: str) -> int:
        x, y = (int(v) for v in cell)
        if not (0 <= x < self.size and 0 <= y < self.size):
            raise ValueError(f"{where}: cell {list(cell)} is off the {self.size} x {self.size} "
                             f"grid")
        return y * self.size + x

    def _move(self, pos: int, action: int) -> int:
        x, y = pos % self.size, pos // self.size
        dx, dy = MOVES[action]
        nx, ny = x + dx, y + dy
        if 0 <= nx < self.size and 0 <= ny < self.size:
            q = ny * self.size + nx
            if q not in self.walls:
                return q
        return pos

    def _distances(self) -> list[int | None]:
        dist: list[int | None] = [None] * (self.size * self.size)
        dist[self.goal] = 0
        queue = deque([self.goal])
        while queue:
            q = queue.popleft()
            x, y = q % self.size, q // self.size
            for dx, dy in MOVES:
                nx, ny = x - dx, y - dy
                if 0 <= nx < self.size and 0 <= ny < self.size:
                    p = ny * self.size + nx
                    if p not in self.walls and dist[p] is None and q in self._next[p]:
                        dist[p] = dist[q] + 1
                        queue.append(p)
        return dist

    @property
    def optimal_length(self) -> int:
        """Steps of the optimal path from the start."""
        return int(self.distance[self.start])

    def model(self, position: int, action: int) -> int:
        """The deterministic transition function."""
        return self._next[position][action]

    def optimal_actions(self, position: int) -> list[int]:
        """The actions that shorten the distance to the goal from ``position``."""
        d = self.distance[position]
        return [a for a in range(4) if d and self.distance[self._next[position][a]] == d - 1]

    def expert_action(self, position: int) -> int:
        """An expert's action: the first optimal one (a fixed, deterministic demonstrator)."""
        return self.optimal_actions(position)[0]

    # --- gymnasium ----------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._pos_now = self.start
        self._steps = 0
        return self._pos_now, {"critic": 0.0}

    def step(self, action):
        action = int(action)
        if not 0 <= action < self._n_actions:  # Discrete.contains costs ~10x this
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        before = self._pos_now
        self._pos_now = self._next[before][action]
        self._steps += 1
        good = self.distance[self._pos_now] is not None and self.distance[before] is not None \
            and self.distance[self._pos_now] < self.distance[before]
        if self.critic_noise and self.np_random.random() < self.critic_noise:
            good = not good
        terminated = self._pos_now == self.goal
        truncated = not terminated and self._steps >= self.max_steps
        return (self._pos_now, 1.0 if terminated else 0.0, terminated, truncated,
                {"critic": 1.0 if good else -1.0})

    def render(self):
        """The grid as text (``"ansi"``) or as an RGB frame (``"rgb_array"``)."""
        if self.render_mode is None:
            return None
        return self._text() if self.render_mode == "ansi" else grid_frame(self._text())

    def _text(self) -> str:
        rows = []
        for y in reversed(range(self.size)):
            row = ""
            for x in range(self.size):
                p = y * self.size + x
                row += ("@" if p == self._pos_now else "G" if p == self.goal else
                        "#" if p in self.walls else ".")
            rows.append(row)
        return "\n".join(rows)
