"""Navigation-v0's options for RL libraries: a flat observation, unit actions, a shaped reward.

The scene's native spaces serve ethogram's controllers (a ``Dict`` with P1's 0-d inputs,
wheel speeds in m/s) and stay the default. What Stable-Baselines3, SuperSuit and RLlib take
as they are is a ``Box(0, 1, (n,), float32)`` observation and a ``Box(-1, 1, (2,))`` action;
``observation="vector"`` and ``action_scale="unit"`` give them (the layout: :data:`LAYOUT_DOC`
and the scene's documentation page).

``reward="shaped"`` adds potential-based shaping (Ng, Harada & Russell 1999, Theorem 1:
``F(s, s') = gamma * phi(s') - phi(s)`` leaves the optimal policies unchanged) with
``phi(s) = -scale * d(s)``, ``d`` the length of the shortest collision-free path from the
robot to the goal (:class:`ethogram_world2d.geodesic.DistanceField`), not the straight line,
whose descent ends in ``khepera-goal``'s cul-de-sac. A terminal state keeps its potential
(it is not set to 0): with episodes that end at a bump, a zero terminal potential would pay a
crash far from the goal.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np
from ethogram.vector import RLOptions, VectorLayout, from_unit, unit_box

__all__ = ["NavigationRL", "SHAPING_SCALE", "SHAPING_GAMMA"]

#: reward per metre of shortest-path progress toward the goal: the Khepera's top speed
#: (0.04 m/s, 4 mm a step) then earns at most 0.004 a step, and the whole way from
#: khepera-goal's start (1.32 m) about as much as the goal's +1
SHAPING_SCALE = 1.0
#: the discount of the shaping term; the learner's discount for exact policy invariance
SHAPING_GAMMA = 0.99
#: grid cell of the distance field, metres (a quarter of the Khepera's radius)
FIELD_CELL = 0.01


@attrs.define(eq=False)
class NavigationRL(RLOptions):
    """What the options change in one :class:`~ethogram_navigation.NavigationEnv`."""

    layout: VectorLayout | None = None
    native_action_space: Any = None
    field: Any = None
    #: the potential of the last observed state
    potential: float = 0.0

    def bind(self, env: Any) -> None:
        """Replace ``env``'s spaces as the options say; build the distance field."""
        diagonal = math.hypot(env.arena.width, env.arena.height)
        if self.observation == "vector":
            high = float(np.max(env.body.observation_space[env._range_key].high)) \
                if env._sides else 1.0
            self.layout = VectorLayout(env.observation_space, skip=("goal",),
                                       caps={"goal_distance": (0.0, diagonal)}
                                       | {k: (0.0, high) for k, _ in env._sides})
            env.observation_space = self.layout.space
        if self.action_scale == "unit" and env.action_type == "wheels":
            self.native_action_space = env.action_space
            env.action_space = unit_box(env.action_space)
        if self.reward == "shaped":
            if env._goal_point is None:
                raise ValueError("reward: 'shaped' needs a goal (the potential is the way "
                                 "to it); give goal= or use reward='sparse'")
            from ethogram_world2d.geodesic import DistanceField

            self.field = DistanceField(env.arena, env._goal_point, env.body.radius,
                                       FIELD_CELL)

    def action(self, action: Any) -> Any:
        """A unit action mapped back to wheel speeds (other actions unchanged)."""
        if self.native_action_space is None:
            return action
        return from_unit(action, self.native_action_space)

    def start(self, env: Any, obs: dict[str, Any]) -> Any:
        """The observation returned by ``reset``; records the start's potential."""
        if self.field is not None:
            self.potential = self._phi(env)
        return self.layout.encode(obs) if self.layout is not None else obs

    def step(self, env: Any, obs: dict[str, Any], reward: float) -> tuple[Any, float]:
        """The observation and reward returned by ``step``."""
        if self.field is not None:
            phi = self._phi(env)
            reward += self.shaping(self.potential, phi)
            self.potential = phi
        return (self.layout.encode(obs) if self.layout is not None else obs), reward

    def _phi(self, env: Any) -> float:
        x, y, _ = env.world.pose_array[0].tolist()
        return -self.shaping_scale * self.field(x, y)


#: the share of the body's top speed at which the horizon is counted: P1's forward behavior B1
#: (Table 1) drives both wheels at 3 of the Khepera's 10 speed units, and P1's goal seeker and
#: the scene's behavior actions (B1..B5) go no faster
FORWARD_SHARE = 0.3


def horizon(env: Any) -> int:
    """Four times the steps the shortest way from the default start to the goal takes going
    straight on at P1's forward speed (:data:`FORWARD_SHARE` of the body's top speed; the
    straight line when there is no goal), at least 100."""
    from ethogram_world2d.geodesic import DistanceField

    pose = env._default_pose()
    goal = env._goal_point
    if goal is None:
        way = math.hypot(env.arena.width, env.arena.height)
    else:
        way = DistanceField(env.arena, goal, env.body.radius, FIELD_CELL)(pose.x, pose.y)
    per_step = FORWARD_SHARE * env.body.max_wheel_speed * env.world.control_period
    return max(100, int(math.ceil(4 * way / per_step)))
