"""Navigation: one robot seeks a goal in a walled arena (Gymnasium id ``ethogram/Navigation-v0``).

## Description

A single differential-drive robot - the Khepera by default (55 mm, 8 infrared proximity
sensors) - moves in a 2-D arena simulated by ``world2d`` (pymunk). The task is Davesne &
Barret's (1999, §3): reach the goal without bumping into anything, knowing the exact bearing
of the goal but seeing obstacles only through noisy short-range sensors. The arenas are
``khepera-goal`` (after the paper's Fig. 7: walls and a cul-de-sac between start and goal)
and ``khepera-free`` (open space with a few obstacles, no goal: where the paper trains its
obstacle-avoidance and wall-following agents). Any arena registered by a plugin works.

The scene also exists so that the same experiment can be driven by a controller
(``ethogram`` robot specs) or by any Gymnasium policy; it never imports a controller.

## Observation Space

A ``Dict``: the body's sensor readings, plus the inputs of P1 (§3.1) as 0-d float64 boxes.

| key | space | meaning |
|---|---|---|
| ``ir`` | ``Box(0, 1023, (8,), float32)`` | the Khepera's s1..s8 (other bodies: their own keys) |
| ``bump`` | ``Discrete(2)`` | 1 while the robot touches something (P1's BUMP) |
| ``goal`` | ``Box((2,), float32)`` | the body's goal-bearing sensor: ``(alpha, distance)`` |
| ``alpha`` | ``Box(-pi, pi, ())`` | angle from the heading to the goal, counter-clockwise (0 without a goal) |
| ``goal_distance`` | ``Box(0, inf, ())`` | metres from the robot's centre to the goal (inf without a goal) |
| ``d_left`` | ``Box(0, 1023, ())`` | ``max(s1, s2)`` |
| ``d_forward`` | ``Box(0, 1023, ())`` | ``max(s3, s4)`` |
| ``d_right`` | ``Box(0, 1023, ())`` | ``max(s5, s6)`` |

Bodies other than the Khepera provide the ``d_*`` inputs when given ``sides`` (which range
readings of ``range_key`` make each side).

## Action Space

``action_type="wheels"`` (default): ``Box(-v, v, (2,), float32)``, the left and right wheel
speeds in m/s (``v`` = the body's top speed, 0.04 m/s for the Khepera); an
``ethogram.Command`` works too. ``action_type="behavior"``: ``Discrete(n)``, the index of one
of ``behaviors`` (default P1's basic behaviors B1..B5, Table 1), whose command is applied.

## Rewards

+1 when the goal is reached, -1 for a bump, 0 otherwise. (P1's learner ignores rewards: it
learns from the binary constraints the events give.)

## Starting State

``start``: a start pose of the arena by name (default: ``"start"`` if the arena has one, else
its first), ``[x, y, theta]``, ``"random"`` (a uniform pose in free space, at least
``clearance`` metres from every wall and obstacle - beyond the IR range by default - so the
robot sees nothing), or ``"wall_left"`` / ``"wall_right"`` (a random place along one of the
arena's outer walls, 5 to 20 mm from it, heading along it with the wall on that side, and
nothing else in sight). Random starts are drawn from the generator seeded by ``reset(seed=)``.

## Episode End

Terminated when the goal is reached (the centre within ``goal_radius`` of the goal: the goal
region's radius by default) or, with ``terminate_on_bump`` (default), at a bump. Truncated
after ``max_steps`` steps (``None``: never). ``info["events"]`` is a tuple of ``"bump"`` and
``"goal"``. ``goal=None``: no goal (``alpha`` 0, ``goal_distance`` infinite), the arena's goal
region is plain floor.

``bump_when="contact"`` (default): ``bump`` is 1 whenever the robot touches something.
``bump_when="moving"``: only when it touches something while its command translates it
(``left + right != 0``), as in O. Michel's Khepera simulator that P1 used, where a bump is a
refused move: a round robot turning on the spot is never refused, even against a wall.

## Arguments

```python
gymnasium.make("ethogram/Navigation-v0", arena="khepera-goal", robot="khepera", start=None,
               goal="goal", goal_radius=None, action_type="wheels", behaviors=None,
               max_steps=10_000, terminate_on_bump=True, bump_when="contact", clearance=0.05,
               control_period=0.1,
               substeps=4, body_params=None, render_mode=None, observation="dict",
               action_scale="native", reward="sparse", shaping_scale=1.0, shaping_gamma=0.99)
```

``robots`` (``{"khepera": 1}``, or a robot group table with body ``params`` and extra
``sensors``, see :mod:`ethogram.scene`) is accepted as well, for the ethogram runner's
convention; any registered body works. With ``action_type="behavior"`` the actions are
``behaviors``, by default the body's repertoire (the Khepera's: B1..B5).

## Options for RL libraries

The spaces above serve ethogram's controllers and stay the default. Three options give what
Stable-Baselines3, SuperSuit, RLlib and CleanRL take as they are (see ``docs/rl.md``):

* ``observation="vector"``: a ``Box(0, 1, (14,), float32)``; each entry of the ``Dict``, in the
  ``Dict``'s (sorted) order, mapped linearly from its bounds to ``[0, 1]`` (``goal`` is left out: it
  repeats ``alpha`` and ``goal_distance``; ``goal_distance`` reads 1 at the arena's diagonal and
  beyond).
* ``action_scale="unit"``: wheel actions in ``Box(-1, 1, (2,), float32)``, times the body's top
  speed (with ``action_type="wheels"``).
* ``reward="shaped"``: the reward above plus ``gamma * phi(s') - phi(s)`` with
  ``phi = -shaping_scale * d``, ``d`` the length in metres of the shortest collision-free way from
  the robot to the goal (computed once on a 1 cm grid around the walls, not the straight
  line, whose descent ends in ``khepera-goal``'s cul-de-sac): potential-based shaping (Ng,
  Harada & Russell 1999), which leaves the optimal policies unchanged for a learner whose
  discount is ``shaping_gamma`` (default 0.99; ``shaping_scale`` default 1 per metre). A terminal
  state keeps its potential, so a crash far from the goal earns nothing. Give
  ``shaping_gamma`` the learner's discount, near 1: the term is
  ``(phi(s') - phi(s)) - (1 - gamma) * phi(s)``, and with 0.99 at ten steps a second its second
  part, paid for every step spent far from the goal (0.013 a step at the start), outweighs the
  first (at most 0.004 a step): PPO then learns to stay away. The examples use 0.999 for
  both (see ``docs/rl.md``). Default ``reward="sparse"``: the rewards above.

The horizon comes with the registration: ``gymnasium.make("ethogram/Navigation-v0")`` truncates
after ``spec.max_episode_steps`` = 4400 steps (440 s; four times the shortest way from
``khepera-goal``'s start, 1.32 m, at P1's forward speed, B1's 1.2 mm a step: the speed of P1's
goal seeker and of the behavior actions, which take 1,500 to 3,500 steps to the goal); the env's
own ``max_steps`` (10,000) applies when it is built directly. Gymnasium 1.x loads no plugins by entry point, so the id exists once
``ethogram_navigation`` is imported, or when ``gymnasium.make`` imports it itself:
``gymnasium.make("ethogram_navigation:ethogram/Navigation-v0")``.

### Vector observation

| index | element | from |
|---|---|---|
| 0 | ``alpha`` | ``(alpha + pi) / (2 pi)`` |
| 1 | ``bump`` | 0 or 1 |
| 2 | ``d_forward`` | ``/ 1023`` |
| 3 | ``d_left`` | ``/ 1023`` |
| 4 | ``d_right`` | ``/ 1023`` |
| 5 | ``goal_distance`` | metres / arena diagonal, at most 1 |
| 6 | ``ir[0]`` | s1 ``/ 1023`` |
| 7 | ``ir[1]`` | s2 ``/ 1023`` |
| 8 | ``ir[2]`` | s3 ``/ 1023`` |
| 9 | ``ir[3]`` | s4 ``/ 1023`` |
| 10 | ``ir[4]`` | s5 ``/ 1023`` |
| 11 | ``ir[5]`` | s6 ``/ 1023`` |
| 12 | ``ir[6]`` | s7 ``/ 1023`` |
| 13 | ``ir[7]`` | s8 ``/ 1023`` |

## Version History

* v0: initial version.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
import gymnasium
import numpy as np
from ethogram import Pose
from ethogram.scene import RobotRequest, make_behavior, normalise_robots, scene_plugins

from ethogram_navigation._rl import SHAPING_GAMMA, SHAPING_SCALE, NavigationRL

__all__ = ["NavigationEnv", "env", "KHEPERA_SIDES", "KHEPERA_BEHAVIORS"]

#: P1 §3.1: d_left = max(s1, s2), d_forward = max(s3, s4), d_right = max(s5, s6)
KHEPERA_SIDES: Mapping[str, tuple[int, ...]] = {
    "d_left": (0, 1), "d_forward": (2, 3), "d_right": (4, 5)}
#: P1 Table 1: B1..B5, by their Khepera plugin names
KHEPERA_BEHAVIORS = ("khepera_move_forward", "khepera_move_right", "khepera_move_left",
                     "khepera_turn_right", "khepera_turn_left")
#: IR readings top out at 1023 (P1 §3.1)
IR_MAX = 1023.0
#: metres between a "wall_left/right" start and the wall, drawn uniformly: inside IR range
WALL_GAP = (0.005, 0.02)
#: metres a "wall_*" start keeps from the arena's corners
CORNER_MARGIN = 0.1
_TRIES = 2000
_NO_EVENTS: tuple[str, ...] = ()
_BUMP = ("bump",)
_GOAL = ("goal",)


class NavigationEnv(gymnasium.Env):
    """The goal-seeking scene (see the module docstring: it is the documentation page)."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"],
                                          "render_fps": 10}

    def __init__(self, arena: str = "khepera-goal", robot: str = "khepera",
                 start: str | Sequence[float] | None = None,
                 goal: str | Sequence[float] | None = "goal",
                 goal_radius: float | None = None, action_type: str = "wheels",
                 behaviors: Sequence[str] | None = None, max_steps: int | None = 10_000,
                 terminate_on_bump: bool = True, bump_when: str = "contact",
                 clearance: float = 0.05,
                 control_period: float = 0.1, substeps: int = 4,
                 body_params: Mapping[str, Any] | None = None,
                 range_key: str = "ir", sides: Mapping[str, Sequence[int]] | None = None,
                 robots: Mapping[str, Any] | None = None, render_mode: str | None = None,
                 observation: str = "dict", action_scale: str = "native",
                 reward: str = "sparse", shaping_scale: float = SHAPING_SCALE,
                 shaping_gamma: float = SHAPING_GAMMA) -> None:
        from ethogram_world2d import Arena, World

        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} is not one of "
                             f"{', '.join(self.metadata['render_modes'])}")
        if bump_when not in ("contact", "moving"):
            raise ValueError(f"bump_when: {bump_when!r}; use 'contact' or 'moving'")
        self.bump_when = bump_when
        if action_type not in ("wheels", "behavior"):
            raise ValueError(f"action_type: {action_type!r}; use 'wheels' or 'behavior'")
        if max_steps is not None and (not isinstance(max_steps, int) or max_steps < 1):
            raise ValueError(f"max_steps: expected a positive integer or None, got {max_steps!r}")
        self.agent = f"{robot}_0"
        request = RobotRequest(robot, 1)
        if robots is not None:
            groups = {p: r for p, r in normalise_robots(robots).items() if r.count}
            if sum(r.count for r in groups.values()) != 1:
                raise ValueError(f"robots: navigation is a single-robot scene, got {robots!r}")
            prefix, request = next(iter(groups.items()))
            self.agent = f"{prefix}_0"
        if body_params:
            request = attrs.evolve(request, params={**body_params, **request.params})
        pm = scene_plugins()
        self.arena = Arena.named(arena, pm) if isinstance(arena, str) else arena
        self.body = request.make_body(pm)
        self.render_mode = render_mode
        self.action_type = action_type
        self.max_steps = max_steps
        self.terminate_on_bump = bool(terminate_on_bump)
        self.clearance = float(clearance)
        self._reach: list[tuple[Any, float]] | None = None  # see _obstacle_reach
        self._start = start
        self._check_start(start)
        self._goal_point, radius = self._resolve_goal(goal)
        self.goal_radius = float(goal_radius if goal_radius is not None else radius)
        self.world = World(self.arena, control_period=control_period, substeps=substeps)
        self.world.add_robot(self.agent, self.body, self._default_pose())
        self.metadata = dict(self.metadata, render_fps=round(1.0 / control_period))
        self._range_key = range_key
        sides = dict(KHEPERA_SIDES if sides is None else sides)
        self._sides = tuple((k, tuple(int(i) for i in v)) for k, v in sides.items())
        #: the sides of two readings (all of P1's), for :meth:`_observation`'s shortcut
        self._pairs = tuple((k, v[0], v[1]) for k, v in self._sides if len(v) == 2)
        if len(self._pairs) != len(self._sides):
            self._pairs = None
        sensors = self.body.observation_space
        if self._sides and range_key not in sensors.spaces:
            raise ValueError(f"range_key: body {robot!r} has no reading {range_key!r} for the "
                             f"d_* inputs (readings: {', '.join(sensors.spaces)})")
        if self._sides:
            n = int(np.prod(sensors[range_key].shape))
            for key, slots in self._sides:
                if not slots or any(not -n <= i < n for i in slots):
                    raise ValueError(f"sides.{key}: readings {list(slots)} of {range_key!r}, but "
                                     f"body {request.body!r} has {n} (0 to {n - 1}); give sides for "
                                     f"this body (the default is the Khepera's eight IR)")
        spaces = dict(sensors.spaces)
        scalar = {"alpha": (-math.pi, math.pi), "goal_distance": (0.0, math.inf)}
        scalar |= {k: (0.0, float(np.max(sensors[range_key].high))) for k, _ in self._sides}
        for key, (low, high) in scalar.items():
            spaces[key] = gymnasium.spaces.Box(low, high, shape=(), dtype=np.float64)
        self.observation_space = gymnasium.spaces.Dict(spaces)
        if action_type == "wheels":
            self.action_space = self.body.action_space
            self._behaviors: tuple[Any, ...] = ()
        else:
            names = tuple(behaviors or request.body_repertoire(self.body))
            if not names:
                raise ValueError(f"action_type: 'behavior' needs behaviors; body "
                                 f"{request.body!r} offers none (Body.repertoire): give "
                                 f"behaviors = [names]")
            self._behaviors = tuple(make_behavior(n, control_period, pm) for n in names)
            self.behavior_names = names
            self.action_space = gymnasium.spaces.Discrete(len(names))
        self._obs: dict[str, Any] = {}
        self._steps = 0
        self._rl = NavigationRL(observation, action_scale, reward, shaping_scale, shaping_gamma)
        self._rl.bind(self)

    # --- set-up -------------------------------------------------------------------------------

    def _check_start(self, start: Any) -> None:
        if start is None or start in ("random", "wall_left", "wall_right"):
            return
        if isinstance(start, str):
            self.arena.start(start)  # raises with the arena's start names
            return
        if len(start) != 3:
            raise ValueError(f"start: expected a name, 'random', 'wall_left', 'wall_right' or "
                             f"[x, y, theta], got {start!r}")

    def _default_pose(self) -> Pose:
        start = self._start
        if start is None:
            names = [s.name for s in self.arena.starts]
            if not names:
                return Pose(self.arena.width / 2, self.arena.height / 2, 0.0)
            start = "start" if "start" in names else names[0]
        if isinstance(start, str) and start not in ("random", "wall_left", "wall_right"):
            s = self.arena.start(start)
            return Pose(s.x, s.y, s.theta)
        if not isinstance(start, str):
            return Pose(*start)
        return Pose(self.arena.width / 2, self.arena.height / 2, 0.0)  # replaced at reset

    def _resolve_goal(self, goal: Any) -> tuple[tuple[float, float] | None, float]:
        if goal is None:  # no goal: an arena's goal region is then just floor
            return None, 0.0
        if not isinstance(goal, str):
            x, y = (float(v) for v in goal)
            return (x, y), 0.05
        for region in self.arena.regions:
            if region.name == goal or (region.kind == "goal" and goal == "goal"):
                shape = region.shape
                radius = shape.radius if shape.kind == "circle" else 0.5 * min(shape.w, shape.h)
                return (shape.x, shape.y), radius or 0.05
        return None, 0.0

    def _free(self, x: float, y: float, clearance: float, skip_walls: bool = False) -> bool:
        r = self.body.radius + clearance
        arena = self.arena
        if not skip_walls and not (r <= x <= arena.width - r and r <= y <= arena.height - r):
            return False
        for obstacle, reach in self._obstacle_reach():
            shape = obstacle.shape
            if math.hypot(x - shape.x, y - shape.y) > r + reach:
                continue  # no point within r of (x, y) can be inside: the tests below all fail
            if shape.contains(x, y):
                return False
            for k in range(24):
                a = k * math.pi / 12
                if shape.contains(x + r * math.cos(a), y + r * math.sin(a)):
                    return False
        return True

    def _obstacle_reach(self) -> list[tuple[Any, float]]:
        """The arena's obstacles with how far each reaches from its centre (plus a margin
        far above rounding), found once."""
        if self._reach is None:
            reach = []
            for obstacle in self.arena.obstacles:
                shape = obstacle.shape
                if shape.kind == "circle":
                    far = shape.radius
                else:
                    far = max((math.hypot(px, py) for px, py in shape.local_vertices()),
                              default=0.0)
                reach.append((obstacle, far + 1e-6))
            self._reach = reach
        return self._reach

    def _random_pose(self, rng: np.random.Generator) -> Pose:
        arena = self.arena
        for _ in range(_TRIES):
            if self._start == "random":
                x, y = rng.uniform(0, arena.width), rng.uniform(0, arena.height)
                if self._free(x, y, self.clearance):
                    return Pose(x, y, rng.uniform(-math.pi, math.pi))
                continue
            side = int(rng.integers(4))  # bottom, right, top, left wall
            length = arena.width if side % 2 == 0 else arena.height
            along = rng.uniform(CORNER_MARGIN, length - CORNER_MARGIN)
            gap = self.body.radius + rng.uniform(*WALL_GAP)
            x, y, inward = ((along, gap, math.pi / 2), (arena.width - gap, along, math.pi),
                            (along, arena.height - gap, -math.pi / 2),
                            (gap, along, 0.0))[side]
            # the wall on the left: the left side (heading + 90 deg) points out of the arena
            heading = inward + math.pi / 2 if self._start == "wall_left" else inward - math.pi / 2
            if self._free(x, y, self.clearance, skip_walls=True):
                return Pose(x, y, (heading + math.pi) % (2 * math.pi) - math.pi)
        raise ValueError(f"start: found no {self._start!r} pose in arena {arena.name!r} in "
                         f"{_TRIES} tries; lower clearance ({self.clearance} m)")

    # --- Gymnasium API ------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
              ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        poses = None
        if self._start in ("random", "wall_left", "wall_right"):
            poses = {self.agent: self._random_pose(self.np_random)}
        world_seed = int(self.np_random.integers(2**31))
        readings = self.world.reset(seed=world_seed, poses=poses)[self.agent]
        self._steps = 0
        obs = self._observation(readings)
        if self._rl.active:
            return self._rl.start(self, obs), {"events": _NO_EVENTS}
        return obs, {"events": _NO_EVENTS}

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        if self.action_type == "behavior":
            command = self._behaviors[int(action)].command(self._obs)
        else:
            command = self._rl.action(action)
        world = self.world
        world.step((command,))
        self._steps += 1
        obs = self._observation(world.observe()[self.agent])
        if obs["bump"] and self.bump_when == "moving" and command[0] + command[1] == 0.0:
            obs["bump"] = 0  # a turn on the spot is never a refused move
        events = _NO_EVENTS
        reward = 0.0
        terminated = False
        if obs["bump"]:
            events = _BUMP
            reward = -1.0
            terminated = self.terminate_on_bump
        if self._goal_point is not None and obs["goal_distance"] < self.goal_radius:
            events = events + _GOAL
            reward += 1.0
            terminated = True
        truncated = self.max_steps is not None and self._steps >= self.max_steps
        if self.render_mode == "human":
            self.render()
        if self._rl.active:
            obs, reward = self._rl.step(self, obs, reward)
        return obs, reward, terminated, truncated and not terminated, {"events": events}

    def _observation(self, readings: dict[str, Any]) -> dict[str, Any]:
        array = np.array  # five 0-d arrays a step: the attribute looked up once
        goal = self._goal_point
        if goal is None:
            alpha, distance = 0.0, math.inf
        else:
            x, y, theta = self.world.pose_array[0].tolist()
            dx, dy = goal[0] - x, goal[1] - y
            alpha = (math.atan2(dy, dx) - theta + math.pi) % (2 * math.pi) - math.pi
            distance = math.hypot(dx, dy)
        obs = readings
        obs["alpha"] = array(alpha)
        obs["goal_distance"] = array(distance)
        pairs = self._pairs
        if pairs:  # max() of two: the second only when strictly greater, as max() does
            values = readings[self._range_key].tolist()
            for key, a, b in pairs:
                first, second = values[a], values[b]
                obs[key] = array(float(second if second > first else first))
        elif self._sides:
            values = readings[self._range_key].tolist()
            for key, slots in self._sides:
                obs[key] = array(float(max([values[i] for i in slots])))
        self._obs = obs
        return obs

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; "
                                  "make the env with render_mode='rgb_array'")
            return None
        return self.world.render(self.render_mode)

    def close(self) -> None:
        self.world.close()

    # --- ethogram scene conventions -----------------------------------------------------------

    @property
    def pose(self) -> Pose:
        """Where the robot is."""
        return self.world.pose(self.agent)

    def set_labels(self, labels: Mapping[str, str]) -> None:
        """Text drawn beside the robot in later frames (the behavior in control)."""
        self.world.set_labels(labels)

    def snapshot(self) -> dict[str, Any]:
        """Plain data for ``ethogram replay``: the world's snapshot."""
        return self.world.snapshot()

    def render_snapshot(self, snapshot: Mapping[str, Any], labels: Mapping[str, str] | None = None
                        ) -> np.ndarray:
        """An RGB frame of a snapshot, without touching the simulation."""
        return self.world.render_snapshot(snapshot, labels)

    def drawing(self) -> dict[str, Any]:
        """The arena and the robot as vector shapes (``ethogram view``)."""
        return self.world.drawing()


def env(**kwargs: Any) -> NavigationEnv:
    """The scene factory registered as ``navigation`` (keyword arguments as the class)."""
    return NavigationEnv(**kwargs)
