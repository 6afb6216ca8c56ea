"""foraging_v0's options for RL libraries: flat observations, unit actions, a shaped reward.

The native spaces (a ``Dict`` per agent, different for a Pioneer and an R1, infinite camera
distances, wheel speeds in m/s) serve ethogram's controllers and stay the default. What
Stable-Baselines3 through SuperSuit, and RLlib, take as they are:

* ``observation="vector"``: every agent's observation as one ``Box(0, 1, (n,), float32)``,
  the entries of its ``Dict`` in order, each mapped linearly from its bounds to ``[0, 1]``
  (:class:`ethogram.vector.VectorLayout`), padded with zeros to the longest agent's length so
  that **every agent of the scene has the same shape** (SuperSuit's
  ``pettingzoo_env_to_vec_env_v1`` requires it). Caps: camera distances at the arena's
  diagonal, ``since_drop`` at :data:`SINCE_DROP_CAP` seconds.
* ``action_scale="unit"``: wheel actions in ``Box(-1, 1, (2,))``, times each body's top speed
  (a Pioneer's and an R1's actions then share one space too).
* ``reward="shaped"``: P2's delivery reward plus potential-based shaping (Ng, Harada & Russell
  1999: ``F = gamma * phi(s') - phi(s)`` keeps the optimal policies) for each forager, with
  ``phi = -scale * min_j (ROBOT_WEIGHT * |robot - block_j| + HOME_WEIGHT * d(block_j, home))``
  over the blocks in play: going to a block, then pushing it home, both lower the potential.
  The potential uses the scene's ground truth (the reward is the experimenter's, not the
  robot's percept). While no block is in play the potential is held.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np
from ethogram.vector import RLOptions, VectorLayout, from_unit, unit_box

__all__ = ["ForagingRL", "SHAPING_SCALE",
           "SHAPING_GAMMA", "ROBOT_WEIGHT", "HOME_WEIGHT", "SINCE_DROP_CAP"]

#: reward per metre of progress (a Pioneer at top speed, 0.06 m a step, earns at most ~0.1)
SHAPING_SCALE = 1.0
#: the discount of the shaping term; the learner's discount for exact policy invariance
SHAPING_GAMMA = 0.99
#: weight of the robot's distance to a block in the potential
ROBOT_WEIGHT = 0.5
#: weight of that block's distance to home: pushing a block home is worth more than
#: approaching one, so the descent of the potential does not stop at a block
HOME_WEIGHT = 1.0
#: seconds at which ``since_drop`` reads 1 in the vector (P2's drop context lasts seconds)
SINCE_DROP_CAP = 60.0


@attrs.define(eq=False)
class ForagingRL(RLOptions):
    """What the options change in one :class:`~ethogram_foraging.ForagingEnv`."""

    layouts: dict[str, VectorLayout] = attrs.field(factory=dict)
    native: dict[str, Any] = attrs.field(factory=dict)
    #: potential of each forager's last state (agent index -> phi)
    potential: dict[int, float] = attrs.field(factory=dict)

    def bind(self, env: Any) -> None:
        """Replace ``env``'s per-agent spaces as the options say."""
        agents = env.possible_agents
        if self.observation == "vector":
            diagonal = math.hypot(env.arena.width, env.arena.height)
            layouts = {a: VectorLayout(env._observation_spaces[a],
                                       caps=_caps(env._observation_spaces[a], diagonal))
                       for a in agents}
            size = max(layout.size for layout in layouts.values())
            self.layouts = {a: VectorLayout(env._observation_spaces[a],
                                            caps=_caps(env._observation_spaces[a], diagonal),
                                            size=size) for a in agents}
            space = next(iter(self.layouts.values())).space
            for a in agents:  # one space object for all: the same shape for every agent
                env._observation_spaces[a] = space
        if self.action_scale == "unit" and env.action_type == "wheels":
            for a in agents:
                self.native[a] = env._action_spaces[a]
            unit = unit_box(env._action_spaces[agents[0]])
            for a in agents:
                env._action_spaces[a] = unit

    def actions(self, actions: Any) -> Any:
        """Unit actions mapped back to wheel speeds (other actions unchanged)."""
        if not self.native:
            return actions
        native = self.native
        return {a: None if act is None else from_unit(act, native[a])
                for a, act in actions.items()}

    def start(self, env: Any, obs: dict[str, Any]) -> dict[str, Any]:
        """The observations ``reset`` returns; records each forager's potential."""
        if self.reward == "shaped":
            self.potential = {i: self._phi(env, i, -math.inf)
                              for i, _a, _m in env._forager_items}
        return self._encode(obs)

    def step(self, env: Any, obs: dict[str, Any], rewards: dict[str, float]
             ) -> tuple[dict[str, Any], dict[str, float]]:
        """The observations and rewards ``step`` returns."""
        if self.reward == "shaped":
            for i, agent, _m in env._forager_items:
                old = self.potential[i]
                phi = self._phi(env, i, old)
                self.potential[i] = phi
                if agent in rewards:
                    rewards[agent] += self.shaping(old, phi)
        return self._encode(obs), rewards

    def _encode(self, obs: dict[str, Any]) -> dict[str, Any]:
        if not self.layouts:
            return obs
        layouts = self.layouts
        return {a: layouts[a].encode(o) for a, o in obs.items()}

    def _phi(self, env: Any, i: int, held: float) -> float:
        """The potential of robot ``i`` (``held`` when no block is in play)."""
        pose = env.world.pose_array
        x, y = float(pose[i][0]), float(pose[i][1])
        n = env._n
        x0, y0, x1, y1 = env._home.bounds()
        best = math.inf
        for j, state in enumerate(env._block_state):
            if state:
                continue
            bx, by = float(pose[n + j][0]), float(pose[n + j][1])
            home = math.hypot(max(x0 - bx, 0.0, bx - x1), max(y0 - by, 0.0, by - y1))
            best = min(best, ROBOT_WEIGHT * math.hypot(bx - x, by - y) + HOME_WEIGHT * home)
        if best == math.inf:
            return 0.0 if held == -math.inf else held
        return -self.shaping_scale * best


def _caps(space: Any, diagonal: float) -> dict[str, tuple[Any, Any]]:
    caps: dict[str, tuple[Any, Any]] = {}
    for key, sub in space.spaces.items():
        high = getattr(sub, "high", None)
        if high is None or np.all(np.isfinite(high)):
            continue
        if key == "since_drop":
            caps[key] = (0.0, SINCE_DROP_CAP)
        else:  # camera rows (seen, bearing, distance, width): distances at the diagonal
            caps[key] = (sub.low, np.where(np.isfinite(high), high, diagonal))
    return caps
