"""The ``foraging_v0`` ParallelEnv: a world2d pen, robots, blocks that come back, deliveries.

The documentation page is the docstring of :mod:`ethogram_foraging.foraging_v0`; this module is
the machinery. What the scene adds to :class:`ethogram_world2d.World`:

* robots built from the body registry by name (any registered body: the scene knows none by
  name, see :mod:`ethogram.scene`), placed at the arena's start poses — first the pose named
  after the agent (``mine_0``), then the body's (``<body>_<k>``, counted per arena across
  groups, so that no two robots ever share one) — or, past those, at random free places;
* each *forager* (a robot whose body or group has the role ``"forager"`` — the Pioneer; it
  needs a ``camera`` with ``block`` and ``home`` rows) keeps P2's internal block-in-front
  variable (:class:`~ethogram_foraging._memory.BlockMemory`), added to its observation;
* the task: a block whose centre enters the home region is *delivered* — credited to the robot
  that pushed it last (within ``CREDIT_TIME``) — and put back after ``respawn_delay`` seconds,
  at its start place or at a random free place, "like the experimenters did";
* ``action_type="behavior"``: the action is an index into the robot's repertoire, and the scene
  runs that behavior for one control period.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv

from ethogram import Behavior, Command, Pose
from ethogram.scene import RobotRequest, make_behavior, normalise_robots

from ethogram_foraging._rl import SHAPING_GAMMA, SHAPING_SCALE, ForagingRL
from ethogram_foraging._starts import allocate_starts
from ethogram_foraging._swarm import SwarmPath

__all__ = ["ForagingEnv", "DEFAULT_ROBOTS", "CREDIT_TIME"]

#: the default team: P2's multi-robot configuration (e) with two Pioneers and three R1s
#: (Michaud & Mataric 1998, sec. 4.2, Fig. 13)
DEFAULT_ROBOTS: dict[str, tuple[str, int]] = {"pioneer": ("pioneer", 2), "r1": ("r1", 3)}
#: seconds after its last push during which a robot is credited with a block's delivery
CREDIT_TIME = 3.0
#: metres a block must move to count as moved (for ``rescue_after``)
RESCUE_MOVE = 0.3
#: a block whose centre is this near a wall or an obstacle lies against it (for
#: ``rescue_after``: only wedged blocks are rescued; one left in the open stays there)
WEDGE_GAP = 0.2
#: a block touching a robot within this angle of the robot's heading is being pushed
PUSH_ARC = math.radians(70.0)
ACTION_TYPES = ("wheels", "behavior")
RESPAWN = ("start", "random")
_STOP = Command(0.0, 0.0)
_BLOCK_FREE = 0.45  # metres: no robot centre within this of a respawn place


def _forager_camera(body: Any, agent: str) -> None:
    """A forager needs a ``camera`` whose first rows are ``block`` and ``home`` (P2 sec. 3:
    the Pioneer's Fast Track vision system sees both); say so if the body has none."""
    camera = body.sensors().get("camera")
    classes = tuple(getattr(camera, "classes", ())[:2])
    if classes != ("block", "home"):
        raise ValueError(
            f"robots: {agent} has the role 'forager', which needs a 'camera' sensor whose "
            f"first classes are ('block', 'home') (a BlobCamera), but its body "
            f"{getattr(body, 'name', type(body).__name__)!r} has "
            f"{type(camera).__name__ if camera is not None else 'no camera'}"
            f"{f' with classes {classes}' if camera is not None else ''}; attach one "
            f"([sensors.camera] type = \"blob_camera\", classes = [\"block\", \"home\"]) "
            f"or drop the role")


class ForagingEnv(ParallelEnv, SwarmPath):
    """P2's foraging pen as a PettingZoo ParallelEnv (see :mod:`ethogram_foraging.foraging_v0`)."""

    metadata = {"name": "foraging_v0", "render_modes": ["human", "rgb_array"],
                "render_fps": 10, "is_parallelizable": True}
    #: robot roles this scene gives meaning to (a robot spec's ``[robot] roles``)
    known_roles = ("forager",)

    def __init__(
        self,
        arena: str = "pen-multi",
        robots: Mapping[str, Any] | None = None,
        max_cycles: int = 3000,
        render_mode: str | None = None,
        control_period: float = 0.1,
        substeps: int = 2,
        action_type: str = "wheels",
        reward_delivery: float = 1.0,
        respawn: str = "start",
        respawn_delay: float = 5.0,
        rescue_after: float = 30.0,
        end_on_delivery: str = "",
        repertoires: Mapping[str, Sequence[str]] | None = None,
        render_width: int = 480,
        block_places: Sequence[Sequence[float]] | None = None,
        observation: str = "dict",
        action_scale: str = "native",
        reward: str = "sparse",
        shaping_scale: float = SHAPING_SCALE,
        shaping_gamma: float = SHAPING_GAMMA,
        action_repeat: int = 1,
    ) -> None:
        from ethogram_foraging._memory import BlockMemory
        from ethogram_world2d import Arena, World

        if not (isinstance(max_cycles, int) and max_cycles >= 1):
            raise ValueError(f"max_cycles: expected a positive integer, got {max_cycles!r}")
        if not control_period > 0:
            raise ValueError(f"control_period: must be positive seconds, got {control_period!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} is not one of "
                             f"{self.metadata['render_modes']} (or None)")
        if action_type not in ACTION_TYPES:
            raise ValueError(f"action_type: {action_type!r} is not one of {ACTION_TYPES}")
        if respawn not in RESPAWN:
            raise ValueError(f"respawn: {respawn!r} is not one of {RESPAWN}")
        if respawn_delay < 0:
            raise ValueError(f"respawn_delay: must not be negative, got {respawn_delay!r}")
        if not (isinstance(action_repeat, int) and action_repeat >= 1):
            raise ValueError(f"action_repeat: expected a positive integer (control periods "
                             f"per action), got {action_repeat!r}")
        if rescue_after < 0:
            raise ValueError(f"rescue_after: must not be negative (0: never), got "
                             f"{rescue_after!r}")
        self.arena = arena if isinstance(arena, Arena) else Arena.named(str(arena))
        homes = self.arena.regions_of("home")
        if not homes:
            raise ValueError(f"arena: {self.arena.name!r} has no region of kind 'home'; "
                             f"add a [[regions]] table with kind = \"home\"")
        #: every home region's shape: a block in any of them is delivered (the swarm arenas
        #: have several)
        self._homes = tuple(h.shape for h in homes)
        self._home_boxes = tuple(h.bounds() for h in self._homes)
        self._block_starts = [Pose(b.shape.x, b.shape.y, b.shape.theta)
                              for b in self.arena.blocks]
        if block_places is not None:
            if len(block_places) != len(self.arena.blocks):
                raise ValueError(f"block_places: arena {self.arena.name!r} has "
                                 f"{len(self.arena.blocks)} blocks, got {len(block_places)} "
                                 f"places; give one [x, y] per block")
            self._block_starts = [Pose(*p) for p in block_places]
        self._moved_starts = block_places is not None
        self.max_cycles = max_cycles
        self.render_mode = render_mode
        self.control_period = float(control_period)
        self.action_type = action_type
        #: control periods each action lasts (a behavior runs that long)
        self.action_repeat = action_repeat
        self.reward_delivery = float(reward_delivery)
        self.respawn = respawn
        self._respawn_cycles = round(respawn_delay / self.control_period)
        #: whether the bookkeeping works on arrays of blocks (a swarm arena)
        self._many_blocks = len(self.arena.blocks) >= self.MANY_BLOCKS
        self._credit_cycles = round(CREDIT_TIME / self.control_period)
        self._rescue_cycles = round(rescue_after / self.control_period)
        self.metadata = {**type(self).metadata,
                         "render_fps": max(1, round(1.0 / self.control_period))}
        groups = normalise_robots(DEFAULT_ROBOTS if robots is None else robots)
        self.world = World(self.arena, control_period=self.control_period, substeps=substeps,
                           render_width=render_width)
        self._add_robots(groups)
        if end_on_delivery not in ("", "any") and end_on_delivery not in self.possible_agents:
            raise ValueError(f"end_on_delivery: {end_on_delivery!r} is not an agent (agents: "
                             f"{', '.join(self.possible_agents)}); use an agent name, 'any' "
                             f"or '' (never)")
        self.end_on_delivery = end_on_delivery
        self._end_index = (self.possible_agents.index(end_on_delivery)
                           if end_on_delivery not in ("", "any") else -1)
        n = len(self.possible_agents)
        block_r = max((math.hypot(*_half_extent(b.shape)) for b in self.arena.blocks),
                      default=0.0)
        self._reach = [(_extent(b) + block_r + 0.05) ** 2 for b in self._bodies]
        # no robot part may overlap a block put back in play
        self._free = [max(_BLOCK_FREE, _extent(b) + block_r + 0.02) for b in self._bodies]
        self._free_array = np.array(self._free)
        self._pose: list[list[float]] = []
        self._memories = [BlockMemory(period=self.control_period) if f else None
                          for f in self._forager]
        self._forager_items = [(i, self.possible_agents[i], m)
                               for i, m in enumerate(self._memories) if m is not None]
        self._build_spaces(action_type, repertoires or {})
        self._behaviors: list[list[Behavior]] = []
        if action_type == "behavior":
            self._behaviors = [[make_behavior(name, self.control_period) for name in names]
                               for names in self._repertoires]
        self._n = n
        self._agent_set = frozenset(self.possible_agents)
        #: every robot's and block's ``(x, y, theta)``, robots first (see :meth:`state`)
        self.state_space = gymnasium.spaces.Box(-np.inf, np.inf, (n + len(self.arena.blocks), 3),
                                                np.float32)
        self.agents: list[str] = []
        self._seed_rng: np.random.Generator | None = None
        self._obs: dict[str, dict[str, Any]] = {}
        self._cycles = 0
        self.deliveries: list[int] = [0] * n
        self._rl = ForagingRL(observation, action_scale, reward, shaping_scale, shaping_gamma)
        self._rl.bind(self)

    # --- set-up -------------------------------------------------------------------------------

    def _add_robots(self, groups: Mapping[str, RobotRequest]) -> None:
        """Bodies from the body registry, their roles and repertoires, their start poses."""
        self.possible_agents: list[str] = []
        self._bodies: list[Any] = []
        self._requests: list[RobotRequest] = []
        self._group_of: list[str] = []
        for prefix, request in groups.items():
            for i in range(request.count):
                agent = f"{prefix}_{i}"
                self.possible_agents.append(agent)
                self._bodies.append(request.make_body())
                self._requests.append(request)
                self._group_of.append(prefix)
        if not self.possible_agents:
            raise ValueError("robots: no robots; give e.g. {'pioneer': ('pioneer', 1)}")
        self._forager = []
        for agent, body, request in zip(self.possible_agents, self._bodies, self._requests,
                                        strict=True):
            forager = "forager" in request.body_roles(body)
            if forager:
                _forager_camera(body, agent)
            self._forager.append(forager)
        fixed = allocate_starts(self.arena, self.possible_agents,
                                [r.body for r in self._requests], self._bodies)
        self._random_start = [i for i, a in enumerate(self.possible_agents) if a not in fixed]
        centre = Pose(self.arena.width / 2, self.arena.height / 2, 0.0)
        self._starts: dict[str, Pose] = {}
        for agent, body in zip(self.possible_agents, self._bodies, strict=True):
            pose = fixed.get(agent, centre)  # a random start is drawn at every reset
            self._starts[agent] = pose
            self.world.add_robot(agent, body, pose)

    def _build_spaces(self, action_type: str, repertoires: Mapping[str, Sequence[str]]) -> None:
        """Observation and action spaces, built once (the same objects on every call)."""
        self._observation_spaces: dict[str, gymnasium.spaces.Dict] = {}
        self._action_spaces: dict[str, gymnasium.spaces.Space] = {}
        self._repertoires: list[tuple[str, ...]] = []
        for i, agent in enumerate(self.possible_agents):
            body, request, group = self._bodies[i], self._requests[i], self._group_of[i]
            spaces = dict(body.observation_space.spaces)
            if self._forager[i]:
                spaces["block_in_front"] = gymnasium.spaces.Discrete(2)
                spaces["since_drop"] = gymnasium.spaces.Box(0.0, np.inf, (1,), np.float32)
            self._observation_spaces[agent] = gymnasium.spaces.Dict(spaces)
            names = repertoires.get(group, repertoires.get(request.body))
            names = tuple(names) if names is not None else request.body_repertoire(body)
            self._repertoires.append(names)
            if action_type == "behavior":
                if not names:
                    raise ValueError(
                        f"action_type: 'behavior' needs a repertoire for {agent} (body "
                        f"{request.body!r} offers none); give repertoires = "
                        f"{{{group!r}: [behavior names]}} or the robot group's repertoire")
                self._action_spaces[agent] = gymnasium.spaces.Discrete(len(names))
            else:
                self._action_spaces[agent] = body.action_space

    # --- PettingZoo API -----------------------------------------------------------------------

    def observation_space(self, agent: str) -> gymnasium.spaces.Dict:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Space:
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: Mapping[str, Any] | None = None
              ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        if seed is None:
            if self._seed_rng is None:
                self._seed_rng = np.random.default_rng()
            seed = int(self._seed_rng.integers(0, 2**31 - 1))
        else:
            self._seed_rng = np.random.default_rng(seed)
        self.seed_used = int(seed)
        ss = np.random.SeedSequence(int(seed))
        scene_ss, behaviors_ss = ss.spawn(2)
        self._rng = np.random.default_rng(scene_ss)
        poses: dict[str, Pose] = {}
        if self._random_start:
            drawn = {self.possible_agents[i] for i in self._random_start}
            fixed = {a: p for a, p in self._starts.items() if a not in drawn}
            # all at once, never overlapping, as many as fit (ethogram_world2d.placement)
            moved = self._block_starts if self._moved_starts else []  # else arena.blocks
            avoid = [(p.x, p.y, _BLOCK_FREE) for p in [*fixed.values(), *moved]]
            found = self.arena.free_poses([_extent(self._bodies[i]) for i in self._random_start],
                                          rng=self._rng, clearance=0.1, avoid=avoid,
                                          avoid_regions=("home",))
            poses.update(zip([self.possible_agents[i] for i in self._random_start], found))
        given = (options or {}).get("poses", {})
        unknown = set(given) - set(self.possible_agents)
        if unknown:
            raise ValueError(f"options['poses']: {sorted(unknown)} are not agents "
                             f"({', '.join(self.possible_agents)})")
        poses.update({a: p if isinstance(p, Pose) else Pose(*p) for a, p in given.items()})
        if not poses:
            poses = {a: self._starts[a] for a in self.possible_agents}
        world = self.world
        obs = world.reset(seed=int(seed), poses=poses)
        self.agents = list(self.possible_agents)
        self._cycles = 0
        self._memories_in_arrays = False  # the instances hold the state (see _swarm)
        for m in self._memories:
            if m is not None:
                m.reset()
        if self._behaviors:
            rngs = np.random.default_rng(behaviors_ss).spawn(self._n)
            for behaviors, rng in zip(self._behaviors, rngs, strict=True):
                for b, child in zip(behaviors, rng.spawn(len(behaviors)), strict=True):
                    b.reset(child)
            self._behavior_time = [[0] * len(b) for b in self._behaviors]
        nb = len(self.arena.blocks)
        many = self._many_blocks  # then as arrays (see _swarm)
        # 0 in play, > 0: cycle at which it comes back
        self._block_state = np.zeros(nb, dtype=np.int64) if many else [0] * nb
        self._any_due = False  # whether a block is out of play (waiting to come back)
        self._last_push = [(-1, -(1 << 30))] * nb
        if self._moved_starts:
            for j, place in enumerate(self._block_starts):
                world.move_block(j, place)
            obs = world.observe()
        self._anchor = [(p.x, p.y, 0) for p in self._block_starts]
        if self._many_blocks:  # the same rows as one array (see _still_blocks)
            self._anchor = np.array(self._anchor, dtype=np.float64).reshape(nb, 3)
        self.rescues = 0
        # block index each robot pushes (ground truth), cycles since it last touched it
        self._pushing = np.full(self._n, -1, dtype=np.int64) if many else [-1] * self._n
        self._push_gap = np.zeros(self._n, dtype=np.int64) if many else [0] * self._n
        self.deliveries = [0] * self._n
        for _i, agent, m in self._forager_items:
            o = obs[agent]
            o["block_in_front"] = 0
            o["since_drop"] = np.array([m.since_drop], np.float32)
        self._obs = obs
        self._arrays = None
        infos = {a: {"events": ()} for a in self.agents}
        if self._rl.active:
            return self._rl.start(self, obs), infos
        return obs, infos

    def step(self, actions: Mapping[str, Any]):
        if not self.agents:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        if not actions.keys() <= self._agent_set:
            unknown = sorted(set(actions) - self._agent_set)
            raise KeyError(f"actions for unknown agents {unknown}; agents: "
                           f"{', '.join(self.possible_agents)}")
        if self._rl.native:
            actions = self._rl.actions(actions)
        obs, rewards, terminations, truncations, infos = self._advance(actions)
        for _ in range(self.action_repeat - 1):
            if not self.agents:
                break
            obs, more, terminations, truncations, later = self._advance(actions)
            for agent, r in more.items():
                rewards[agent] += r
            for agent, info in later.items():
                info["events"] = infos[agent]["events"] + info["events"]
            infos = later
        if self._rl.active:
            obs, rewards = self._rl.step(self, obs, rewards)
        return obs, rewards, terminations, truncations, infos

    def _advance(self, actions: Mapping[str, Any]):
        """One control period: ``actions`` applied (a behavior's command computed afresh from
        the latest observation), the world stepped, deliveries and respawns done."""
        world = self.world
        names = self.possible_agents
        behavior_mode = self.action_type == "behavior"
        get = actions.get
        if behavior_mode:
            commands = [_STOP if (action := get(agent)) is None
                        else self._run_behavior(i, int(action))
                        for i, agent in enumerate(names)]
        else:
            commands = [_STOP if (action := get(agent)) is None else action for agent in names]
        try:  # one conversion for all robots; the world explains a malformed command
            array = np.array(commands, dtype=np.float64)
        except (TypeError, ValueError):
            array = None
        if array is None or array.shape != (self._n, 2):
            world.step(commands)
            array = np.array(commands, dtype=np.float64)
        else:
            world.step(array)
        obs = world.observe()
        cycle, events, rewarded, end = self._period(array, obs, None)
        rewards = dict(zip(self.agents, rewarded, strict=True))
        self._obs = obs
        self._arrays = None  # observe_arrays() reads the world afresh
        truncated = cycle >= self.max_cycles
        terminations = dict.fromkeys(self.agents, end)
        truncations = dict.fromkeys(self.agents, truncated and not end)
        memories = self._memories
        happened = [tuple(events.get(i, ())) for i in range(self._n)]
        if behavior_mode:
            chosen = self._chosen or [""] * self._n
            infos = {}
            for i, agent in enumerate(names):
                info: dict[str, Any] = {"events": happened[i]}
                if memories[i] is not None:
                    info["task"] = "home" if memories[i].block_in_front else "search"
                info["behavior"] = chosen[i]
                infos[agent] = info
        else:
            infos = {agent: {"events": happened[i]} if memories[i] is None else
                     {"events": happened[i],
                      "task": "home" if memories[i].block_in_front else "search"}
                     for i, agent in enumerate(names)}
        if truncated and not end:
            # Stable-Baselines3 reads this to value the last state as non-terminal; SuperSuit
            # 3.11's SB3 vector env reports a truncation only as a plain ``done``
            for info in infos.values():
                info["TimeLimit.truncated"] = True
        if end or truncated:
            if behavior_mode:
                for i, agent in enumerate(names):
                    infos[agent]["behavior_time"] = {
                        n: t * self.control_period
                        for n, t in zip(self._repertoires[i], self._behavior_time[i],
                                        strict=True)}
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminations, truncations, infos

    def _period(self, array: np.ndarray, obs: dict[str, dict[str, Any]] | None,
                arrays: dict[str, np.ndarray] | None
                ) -> tuple[int, dict[int, list[str]], Any, bool]:
        """The scene's share of a control period the world has just stepped with ``array``:
        the foragers' block memories (into ``obs``, the dict per robot, or ``arrays``, the
        observation arrays), pushing, deliveries, respawns and rescues. Returns the cycle,
        the events of the robots that had some (by row), each robot's reward (a list with
        ``obs``, an array with ``arrays``) and whether the episode ends."""
        world = self.world
        forward = (array[:, 0] + array[:, 1]) * 0.5  # each robot's mean wheel speed
        self._cycles += 1
        cycle = self._cycles
        events = world.events_by_robot()
        if obs is not None:
            forward = forward.tolist()
            for i, agent, memory in self._memory_items():
                o = obs[agent]
                what = memory.update(o["camera"], forward[i])
                if what:
                    _memory_events(events, i, what)
                o["block_in_front"] = int(memory.block_in_front)
                o["since_drop"] = np.array([memory.since_drop], np.float32)
        else:
            self._update_memories(arrays, forward, events)
        # a snapshot (respawns and rescues move blocks): rows as lists for a few blocks, as
        # one array for many (a list per row would cost more than the bookkeeping)
        self._pose = world.pose_array.copy() if self._many_blocks else world.pose_array.tolist()
        self._track_pushing(events, cycle)
        rewards: Any = [0.0] * self._n if obs is not None else np.zeros(self._n)
        end = self._deliver(events, rewards, cycle)
        if self._any_due:
            self._respawn_due(cycle)
        if self._rescue_cycles:
            self._rescue(cycle)
        return cycle, events, rewards, end

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; give "
                                  "render_mode='rgb_array' or 'human' to the env")
            return None
        return self.world.render(self.render_mode)

    def close(self) -> None:
        self.world.close()

    def state(self) -> np.ndarray:
        """Every robot's and block's pose, ``(x, y, theta)`` rows (robots first)."""
        return self.world.pose_array.astype(np.float32)

    # --- ethogram scene conventions -----------------------------------------------------------

    def set_labels(self, labels: Mapping[str, str]) -> None:
        """Text drawn beside each robot in later frames (e.g. the behavior in control)."""
        self.world.set_labels(labels)

    def snapshot(self) -> dict[str, Any]:
        """Plain data to draw this instant (``ethogram replay``)."""
        snap = self.world.snapshot()
        snap["block_in_front"] = {a: bool(m.block_in_front) for _i, a, m in self._memory_items()}
        snap["deliveries"] = {a: self.deliveries[i] for i, a in enumerate(self.possible_agents)}
        return snap

    def render_snapshot(self, snapshot: Mapping[str, Any],
                        labels: Mapping[str, str] | None = None) -> np.ndarray:
        """An RGB frame of ``snapshot`` without touching the simulation."""
        return self.world.render_snapshot(snapshot, labels)

    def drawing(self) -> dict[str, Any]:
        """The arena, robots and blocks as vector shapes (``ethogram view``)."""
        return self.world.drawing()

    # --- the task -----------------------------------------------------------------------------

    def _run_behavior(self, i: int, choice: int) -> Command:
        behaviors = self._behaviors[i]
        if not 0 <= choice < len(behaviors):
            raise ValueError(f"{self.possible_agents[i]}: behavior index {choice} is outside "
                             f"0..{len(behaviors) - 1} ({', '.join(self._repertoires[i])})")
        if not self._chosen:
            self._chosen = [""] * self._n
        obs = self._obs[self.possible_agents[i]]
        command = None
        for k, b in enumerate(behaviors):
            on = b.applicable(obs)  # every cycle: manoeuvre timers advance in applicable()
            if k == choice and on:
                command = b.command(obs)
        self._chosen[i] = self._repertoires[i][choice]
        if command is None:
            return _STOP
        self._behavior_time[i][choice] += 1
        return command

    _chosen: list[str] = []

    def _track_pushing(self, events: dict[int, list[str]], cycle: int) -> None:
        """Ground truth: which robot pushes which block (for events and delivery credit).

        With many blocks (:attr:`MANY_BLOCKS`) only the robots that push a block or touch one
        within reach are visited (:meth:`_blocks_touched`); with few, every robot that
        touches something or pushes, and a robot counts as near a block when any block is
        within reach (a loop over the blocks that saves the contact query). Both say the same
        for any contact a robot can have."""
        world = self.world
        pose = self._pose
        n = self._n
        reach = self._reach
        pushing = self._pushing
        near: dict[int, list[int]] | None = None
        robots: Any = range(n)
        if self._many_blocks:  # the visited robots' and blocks' poses as Python floats
            near, places = self._blocks_touched()
            robots = sorted(near.keys() | set(np.flatnonzero(pushing >= 0).tolist()))
            at = dict(zip(robots, pose.take(robots, axis=0).tolist(), strict=True))
        else:
            counts = world.contact_counts()
        for i in robots:
            if near is not None:
                x, y, th = at[i]
                touched = near.get(i, ())
            else:
                x, y, th = pose[i]
                count = counts[i]
                if not count and pushing[i] < 0:
                    continue  # touches nothing, pushes nothing
                # only a robot with a block within reach can touch one: skip the query
                touched = []
                if count:
                    for bx, by, _ in pose[n:]:
                        if (bx - x) ** 2 + (by - y) ** 2 < reach[i]:
                            touched = world.touched_blocks(i)
                            break
            block = -1
            for j in touched:
                if self._block_state[j]:
                    continue
                bx, by, _ = pose[n + j] if near is None else places[j]
                rel = (math.atan2(by - y, bx - x) - th + math.pi) % (2 * math.pi) - math.pi
                if -PUSH_ARC <= rel <= PUSH_ARC:
                    block = j
                    break
            if block >= 0:
                self._last_push[block] = (i, cycle)
                if pushing[i] < 0:
                    events.setdefault(i, []).append("block_acquired")
                pushing[i] = block
                self._push_gap[i] = 0
            elif pushing[i] >= 0:
                self._push_gap[i] += 1
                if self._push_gap[i] > self._credit_cycles // 3:
                    j = pushing[i]
                    pushing[i] = -1
                    if not self._block_state[j]:
                        events.setdefault(i, []).append("block_lost")

    #: blocks from which :meth:`_blocks_home` prefilters with numpy (fewer: a plain loop, as
    #: a few numpy calls cost more than testing the papers' one to three blocks)
    MANY_BLOCKS = 32

    def _blocks_home(self) -> list[int]:
        """Indices (ascending) of the blocks whose centre lies in some home region. With many
        blocks (a swarm arena has thousands, and several homes), only the blocks in a cell of
        the homes' raster are tested (:meth:`_blocks_in_homes`)."""
        if self._many_blocks:
            return self._blocks_in_homes()
        n = self._n
        homes = self._homes
        return [j for j, (x, y, _) in enumerate(self._pose[n:])
                if any(home.contains(x, y) for home in homes)]

    def _deliver(self, events: list[list[str]], rewards: list[float], cycle: int) -> bool:
        """Blocks whose centre is in a home region (any of them) are delivered; returns
        whether the episode ends."""
        end = False
        for j in self._blocks_home():
            if self._block_state[j]:
                continue
            self._block_state[j] = cycle + max(1, self._respawn_cycles)
            self._any_due = True
            pusher, when = self._last_push[j]
            if pusher < 0 or cycle - when > self._credit_cycles:
                continue
            self.deliveries[pusher] += 1
            events.setdefault(pusher, []).append("delivered")
            rewards[pusher] += self.reward_delivery
            if self._pushing[pusher] == j:
                self._pushing[pusher] = -1
            if self.end_on_delivery == "any" or pusher == self._end_index:
                end = True
        return end

    def _respawn_due(self, cycle: int) -> None:
        """Blocks out of play whose time has come are put back (if their place is free)."""
        states = self._block_state
        due = (self._blocks_due(cycle) if self._many_blocks else
               [j for j, state in enumerate(states) if state and cycle >= state])
        for j in due:
            if self.respawn == "start":
                pose = self._block_starts[j]
                if not self._place_free(pose.x, pose.y, skip_block=j):
                    continue  # a robot stands there: try again next cycle
            else:
                pose = self._free_pose(block=j)
            self.world.move_block(j, pose)
            self._block_state[j] = 0
            self._last_push[j] = (-1, -(1 << 30))
        self._any_due = bool(np.any(states)) if self._many_blocks else any(states)

    def _rescue(self, cycle: int) -> None:
        """A block wedged against a wall or an obstacle, away from its place, that has not
        moved :data:`RESCUE_MOVE` in ``rescue_after`` seconds is put back, as an experimenter
        would (P2's experimenters put the blocks back; how they handled a wedged block is not
        said)."""
        pose = self._pose
        n = self._n
        due = self._still_blocks(cycle) if self._many_blocks else []
        if not self._many_blocks:
            limit = self._rescue_cycles
            for j, state in enumerate(self._block_state):
                if state:
                    continue
                x, y, _ = pose[n + j]
                ax, ay, since = self._anchor[j]
                if abs(x - ax) > RESCUE_MOVE or abs(y - ay) > RESCUE_MOVE:
                    self._anchor[j] = (x, y, cycle)
                elif cycle - since >= limit:
                    due.append(j)
        for j in due:
            x, y, _ = pose[n + j]
            start = self._block_starts[j]
            if math.hypot(x - start.x, y - start.y) < 0.2 or not self._wedged(x, y):
                self._anchor[j] = (x, y, cycle)
                continue
            if self.respawn == "start":
                if not self._place_free(start.x, start.y, skip_block=j):
                    continue
                place = start
            else:
                place = self._free_pose(block=j)
            self.world.move_block(j, place)
            self._anchor[j] = (place.x, place.y, cycle)
            self._last_push[j] = (-1, -(1 << 30))
            self.rescues += 1

    def _wedged(self, x: float, y: float) -> bool:
        """Whether a block centred at ``(x, y)`` lies against a wall or an obstacle."""
        arena = self.arena
        gap = WEDGE_GAP
        if arena.walls and (x < gap or y < gap or x > arena.width - gap
                            or y > arena.height - gap):
            return True
        return any(_near_shape(o.shape, x, y, gap) for o in arena.obstacles)

    # --- free places --------------------------------------------------------------------------

    def _place_free(self, x: float, y: float, placed: Mapping[str, Pose] | None = None,
                    skip_block: int = -1, live: bool = True) -> bool:
        world = self.world
        n = self._n
        if live and self._many_blocks:  # the same tests, as arrays
            pose = world.pose_array
            near = np.hypot(pose[:, 0] - x, pose[:, 1] - y)
            blocks = near[n:] < 0.3
            if skip_block >= 0:
                blocks[skip_block] = False
            if (near[:n] < self._free_array).any() or blocks.any():
                return False
        elif live:  # robots and other blocks of the running episode
            pose = world.pose_array
            free = self._free
            for i in range(n):
                if math.hypot(pose[i][0] - x, pose[i][1] - y) < free[i]:
                    return False
            for j in range(len(self.arena.blocks)):
                if j != skip_block and math.hypot(pose[n + j][0] - x,
                                                  pose[n + j][1] - y) < 0.3:
                    return False
        for p in (placed or {}).values():
            if math.hypot(p.x - x, p.y - y) < 2 * _BLOCK_FREE:
                return False
        return True

    def _free_pose(self, placed: Mapping[str, Pose] | None = None, block: int = -1,
                   live: bool = True) -> Pose:
        """A random place away from walls, obstacles, home, robots and blocks."""
        arena = self.arena
        margin = 0.35
        for _ in range(200):
            x = float(self._rng.uniform(margin, arena.width - margin))
            y = float(self._rng.uniform(margin, arena.height - margin))
            if any(home.contains(x, y) for home in self._homes):
                continue
            if any(_near_shape(o.shape, x, y, margin) for o in arena.obstacles):
                continue
            if block < 0 and any(math.hypot(p.x - x, p.y - y) < 2 * margin
                                 for p in self._block_starts):
                continue
            if not self._place_free(x, y, placed, skip_block=block, live=live):
                continue
            return Pose(x, y, float(self._rng.uniform(-math.pi, math.pi)))
        if block >= 0:
            return self._block_starts[block]
        raise ValueError(f"arena {arena.name!r}: no free place found for another robot; "
                         f"add start poses or use fewer robots")


def _memory_events(events: dict[int, list[str]], i: int, what: str) -> None:
    """Forager ``i``'s events when its block memory changed (``what``: acquired, lost,
    dropped), added to ``events`` (the period's, by row)."""
    happened = events.setdefault(i, [])
    if what == "dropped":
        happened.append("dropped")
    happened.append("task_home" if what == "acquired" else "task_search")


def _extent(body: Any) -> float:
    """Farthest point of a body (its ``radius``, its low parts) from its centre, metres."""
    points = [p for part in getattr(body, "low_parts", ()) or () for p in part]
    return max([float(body.radius)] + [math.hypot(x, y) for x, y in points])


def _near_shape(shape: Any, x: float, y: float, margin: float) -> bool:
    x0, y0, x1, y1 = shape.bounds()
    return x0 - margin <= x <= x1 + margin and y0 - margin <= y <= y1 + margin


def _half_extent(shape: Any) -> tuple[float, float]:
    """Half width and half height of a shape's bounding box."""
    x0, y0, x1, y1 = shape.bounds()
    return (x1 - x0) / 2, (y1 - y0) / 2
