"""Block stacking through an active perception system — ``ethogram/BlockStacking-v0``.

Description:
    After P3 §3.3 and Fig. 2: coloured blocks stand in stacks on a table; the agent sees the
    world only through an attention marker. *Perceptual* actions ``look_<colour>`` move the
    marker onto a block and change nothing in the world; *overt* actions change the world and
    leave the marker where it is. What the agent perceives (its internal state) is what the
    marker shows: the attended block's colour, the number of blocks stacked above it ("the
    height of the stack above the object it is attending to", §3.3), the colour of what it
    stands on (a block, the table, or the hand), the colour of the held block, and how many
    stacks stand on the table (a coarse peripheral feature). Many world
    states share one internal state: attending a clear blue block looks the same whether green
    is clear or buried (Fig. 2) — perceptual aliasing.

    The goal is to have block ``goal[0]`` directly on block ``goal[1]`` (default: blue on
    green, the goal of Fig. 2).

Observation:
    ``Discrete(n_views)``: the internal state, encoded by :meth:`BlockStackingEnv.encode_view`
    (decode with :meth:`BlockStackingEnv.decode_view`). The world state is in
    ``info["world"]`` for analysis only.

Action:
    ``Discrete(3 n + 1)`` for ``n`` blocks, named in ``env.action_names``: ``look_<c>`` for each
    colour (perceptual), then the overt ``pick_<c>`` (if the hand is empty and ``c`` is clear),
    ``place_on_<c>`` (the held block onto clear ``c``) and ``drop`` (the held block onto the
    table). Overt actions name blocks by colour, so executing a decision never depends on where
    the marker is; what the agent knows when it decides does. An impossible overt action is a
    wasted step.

Rewards:
    ``1`` when the goal is reached, ``0`` otherwise.

Episode end:
    Terminated when the goal holds; truncated after ``max_steps`` actions (perceptual and
    overt).

Arguments:
    ``n_blocks`` (2..6, default 3), ``goal`` (pair of colour names), ``max_steps`` (500).

Version history:
    v0: first version.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

__all__ = ["BlockStackingEnv", "COLOURS", "World", "all_worlds", "canonical"]

COLOURS = ("red", "green", "blue", "yellow", "white", "black")

#: a world: (stacks as a sorted tuple of bottom-to-top tuples of colour indices, held or -1)
World = tuple[tuple[tuple[int, ...], ...], int]


class BlockStackingEnv(gymnasium.Env):
    """See the module docstring."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, n_blocks: int = 3, goal: tuple[str, str] = ("blue", "green"),
                 max_steps: int = 500, render_mode: str | None = None) -> None:
        if not 2 <= n_blocks <= len(COLOURS):
            raise ValueError(f"n_blocks must be in 2..{len(COLOURS)}, got {n_blocks}")
        colours = COLOURS[:n_blocks]
        for c in goal:
            if c not in colours:
                raise ValueError(f"goal colour {c!r} is not one of the {n_blocks} blocks "
                                 f"{colours}")
        if goal[0] == goal[1]:
            raise ValueError(f"goal must name two different blocks, got {goal!r}")
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.n = n_blocks
        self.colours = colours
        self.goal = (colours.index(goal[0]), colours.index(goal[1]))
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        n = n_blocks
        self.action_names = ([f"look_{c}" for c in colours] + [f"pick_{c}" for c in colours]
                             + [f"place_on_{c}" for c in colours] + ["drop"])
        self.perceptual_actions = tuple(self.action_names[:n])
        self.overt_actions = tuple(self.action_names[n:])
        # view = (attended colour, blocks above 0..n-1, under: colour | n table | n+1 hand,
        #         held: colour | n none, stacks on the table 0..n)
        self._shape = (n, n, n + 2, n + 1, n + 1)
        self.observation_space = spaces.Discrete(int(np.prod(self._shape)))
        self._n_actions = len(self.action_names)
        self.action_space = spaces.Discrete(len(self.action_names))
        self.starts = [w for w in all_worlds(n) if w[1] < 0 and not self.achieved(w)]
        self._world: World = ((), -1)
        self._attention = 0
        self._steps = 0

    # --- the world ----------------------------------------------------------------------------

    def achieved(self, world: World) -> bool:
        """Whether block ``goal[0]`` stands directly on ``goal[1]``."""
        top, bottom = self.goal
        return any(bottom in s and s.index(bottom) + 1 < len(s) and s[s.index(bottom) + 1] == top
                   for s in world[0])

    def overt(self, world: World, action: int) -> World:
        """The world after overt action ``action`` (index into ``overt_actions``)."""
        n = self.n
        stacks, held = world
        if action < n:  # pick
            if held >= 0:
                return world
            for i, s in enumerate(stacks):
                if s[-1] == action:
                    rest = stacks[:i] + ((s[:-1],) if len(s) > 1 else ()) + stacks[i + 1:]
                    return tuple(sorted(rest)), action
            return world
        if action < 2 * n:  # place on
            target = action - n
            if held < 0:
                return world
            for i, s in enumerate(stacks):
                if s[-1] == target:
                    rest = stacks[:i] + (s + (held,),) + stacks[i + 1:]
                    return tuple(sorted(rest)), -1
            return world
        if held < 0:  # drop
            return world
        return tuple(sorted(stacks + ((held,),))), -1

    def view(self, world: World, attention: int) -> tuple[int, int, int, int, int]:
        """The internal state: what the marker on block ``attention`` shows."""
        n = self.n
        stacks, held = world
        if attention == held:
            return attention, 0, n + 1, held, len(stacks)
        for s in stacks:
            if attention in s:
                i = s.index(attention)
                return (attention, len(s) - 1 - i, s[i - 1] if i else n,
                        held if held >= 0 else n, len(stacks))
        raise AssertionError(f"block {attention} is nowhere in {world}")

    def encode_view(self, view: tuple[int, ...]) -> int:
        """The observation integer of a view."""
        return int(np.ravel_multi_index(view, self._shape))

    def decode_view(self, obs: int) -> tuple[int, ...]:
        """Inverse of :meth:`encode_view`."""
        return tuple(int(v) for v in np.unravel_index(int(obs), self._shape))

    def optimal_overt_steps(self, world: World) -> int:
        """Fewest overt actions from ``world`` to the goal (breadth-first search)."""
        return _distances(self)[canonical(world)]

    def aliasing(self, gamma: float = 0.9) -> dict[str, Any]:
        """How the views alias world states, and whether the Lion algorithm's assumption holds.

        A decision (view, overt action) is *consistent* when its optimal action value is the
        same in every world state it aliases (P3 §3.6). The Lion algorithm "depends on the
        existence of one consistent internal state for each world state" (§3.4, assumption 1):
        ``without_consistent`` lists the non-goal world states that have no consistent decision
        achieving their optimal value.
        """
        dist = _distances(self)
        worlds = [w for w in all_worlds(self.n) if not self.achieved(w)]
        k = len(self.overt_actions)
        values: dict[tuple[tuple[int, ...], int], set[float]] = {}
        for w in worlds:
            for c in range(self.n):
                v = self.view(w, c)
                for a in range(k):
                    values.setdefault((v, a), set()).add(round(gamma ** dist[self.overt(w, a)], 12))
        missing = [w for w in worlds if not any(
            len(values[(self.view(w, c), a)]) == 1 and dist[self.overt(w, a)] == dist[w] - 1
            for c in range(self.n) for a in range(k))]
        views = {v for v, _a in values}
        return {"worlds": len(worlds), "views": len(views),
                "aliased_decisions": sum(len(s) > 1 for s in values.values()),
                "decisions": len(values), "without_consistent": missing}

    # --- gymnasium ----------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        if options and "world" in options:
            self._world = canonical(options["world"])
        else:
            self._world = self.starts[int(rng.integers(len(self.starts)))]
        self._attention = int(rng.integers(self.n))
        self._steps = 0
        return self._obs(), self._info(False)

    def step(self, action):
        action = int(action)
        if not 0 <= action < self._n_actions:  # Discrete.contains costs ~10x this
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        self._steps += 1
        perceptual = action < self.n
        if perceptual:
            self._attention = action
        else:
            self._world = self.overt(self._world, action - self.n)
        done = self.achieved(self._world)
        reward = 1.0 if done else 0.0
        truncated = not done and self._steps >= self.max_steps
        return self._obs(), reward, done, truncated, self._info(perceptual)

    def _obs(self) -> int:
        return self.encode_view(self.view(self._world, self._attention))

    def _info(self, perceptual: bool) -> dict[str, Any]:
        stacks, held = self._world
        return {"perceptual": perceptual, "world": ([list(s) for s in stacks], held),
                "attention": self._attention}

    def render(self):
        if self.render_mode != "ansi":
            return None
        stacks, held = self._world
        lines = [" ".join(self.colours[b][0].upper() for b in s) for s in stacks]
        hand = self.colours[held] if held >= 0 else "nothing"
        return "\n".join(lines) + f"\nholding {hand}; looking at {self.colours[self._attention]}"


def canonical(world: Any) -> World:
    """A world with its stacks in the canonical (sorted) order, as the env keeps them."""
    stacks, held = world
    return tuple(sorted(tuple(int(b) for b in s) for s in stacks)), int(held)


def all_worlds(n: int) -> list[World]:
    """Every world of ``n`` blocks: ordered stacks on the table, at most one block in hand."""
    found: set[World] = set()

    def place(blocks: list[int], stacks: list[tuple[int, ...]]):
        if not blocks:
            yield tuple(sorted(stacks))
            return
        b, rest = blocks[0], blocks[1:]
        yield from place(rest, stacks + [(b,)])
        for i, s in enumerate(stacks):
            for j in range(len(s) + 1):
                yield from place(rest, stacks[:i] + [s[:j] + (b,) + s[j:]] + stacks[i + 1:])

    for held in range(-1, n):
        blocks = [b for b in range(n) if b != held]
        for stacks in place(blocks, []):
            found.add((stacks, held))
    return sorted(found)


_DIST: dict[tuple[int, tuple[int, int]], dict[World, int]] = {}


def _distances(env: BlockStackingEnv) -> dict[World, int]:
    key = (env.n, env.goal)
    if key not in _DIST:
        worlds = all_worlds(env.n)
        back: dict[World, list[World]] = {w: [] for w in worlds}
        for w in worlds:
            for a in range(len(env.overt_actions)):
                back[env.overt(w, a)].append(w)
        dist = {w: 0 for w in worlds if env.achieved(w)}
        queue = deque(dist)
        while queue:
            w = queue.popleft()
            for prev in back[w]:
                if prev not in dist:
                    dist[prev] = dist[w] + 1
                    queue.append(prev)
        _DIST[key] = dist
    return _DIST[key]
