"""The simulation: an arena's bodies, shapes and time in pymunk, and what touches what.

A :class:`Simulation` holds one arena's pymunk space -- differential-drive robots, pushable
blocks, walls and obstacles -- steps it one control period at a time, and answers what a
sensor or a scene asks of the bodies: poses, contacts and events, floor regions, and the
reference ray queries (one pymunk query per ray). It knows no sensor plan and no renderer:
sensing (:mod:`ethogram_world2d.raycast`, the batched kernels) and drawing
(:mod:`ethogram_world2d.render`, :mod:`ethogram_world2d.drawing`) sit above it and read it,
and :class:`~ethogram_world2d.world.World` -- what scenes use -- is a simulation with its
robots' sensors planned and a renderer. The per-robot sensor *state* that moves with the
robot does live here (each mounted sensor's noise key, drawn from the seed, and the
dead-reckoned pose of an odometry sensor, integrated each period), because a sensor read
through its plain ``read`` -- the reference path, and the probe robot of the conformance
check (:mod:`ethogram_world2d.probe`) -- needs it without any plan. The loop is::

    sim = Simulation(Arena.named("pen-multi"), control_period=0.1, substeps=2)
    sim.add_robot("pioneer_0", PioneerBody(), "pioneer_0")   # a start pose name or a Pose
    sim.reset(seed=0)
    sim.step({"pioneer_0": Command(0.2, 0.2)})                # wheel speeds, m/s
    sim.events("pioneer_0")                                   # ("bump", ...)

**Control period and sub-steps.** ``step`` advances ``control_period`` seconds in ``substeps``
equal physics steps; commands are held over the period (zero-order hold). Each robot's drive
is aimed once per period along the chord of the arc its command describes
(:func:`ethogram_world2d._kernels.control`), so a free robot ends the period where the arc
ends. Contacts are read from pymunk's arbiters after each sub-step (one batched read each)
and folded into the contact state by one compiled call per period, none when there were no
arbiters and nothing is left to clear (:meth:`Simulation._step_period`).

**Differential drive, physically.** Each robot body is dragged by a kinematic *control body*
through a pivot joint and a gear joint whose forces are capped at the motors' force and torque
(pymunk's top-down "tank" technique). The joints only match velocities (``max_bias = 0``), so
a robot driving into a wall is stopped by the contact — its wheels cannot out-push a static
body — while a robot driving into a block pushes it with at most its motor force. Blocks rest
on the floor through the same kind of joints to the static body, capped at Coulomb friction
``mu m g``, so a pushed block slides and stops when no longer pushed. That is the reference
physics profile; the swarm profile applies the same caps as forces, without control bodies or
joints (:mod:`ethogram_world2d.physics`, :meth:`Simulation._step_forces`). The space is
built by :mod:`._assembly`; pymunk's batch API is driven through :mod:`._pymunk`.

**Determinism.** ``reset(seed)`` rebuilds the pymunk space from scratch, so no solver cache
survives from one episode to the next; wheel noise, latency freezes and sensor noise come
only from the seed. The same seed and commands give bit-identical trajectories.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from itertools import chain
from typing import Any

import attrs
import numpy as np
import pymunk
import pymunk.batch

from ethogram import Body, Command, Pose
from ethogram_world2d import _notice, noise
from ethogram_world2d._assembly import (BLOCK, GRAVITY, LOW_PART_CATEGORY, ROBOT, STATIC,
                                       SpaceBuilder)
from ethogram_world2d._pymunk import Batch, Stepper
from ethogram_world2d.arena import Arena
from ethogram_world2d.body import DriveParams, drive_params
from ethogram_world2d.geometry import pack
from ethogram_world2d.physics import Physics
from ethogram_world2d.physics import resolve as resolve_physics

__all__ = ["Simulation", "RobotHandle", "GRAVITY", "ROBOT", "BLOCK", "STATIC",
           "LOW_PART_CATEGORY", "MAX_CONTACTS", "MAX_SUBSTEPS"]

_SENSED = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ LOW_PART_CATEGORY)

#: contact points kept per robot (what touches it now)
MAX_CONTACTS = 8
#: most physics steps per control period: the contact buffers are sized per sub-step, and
#: 1,000 steps of a 0.1 s period is 0.1 ms each, far finer than pymunk needs
MAX_SUBSTEPS = 1000
_STOP = Command(0.0, 0.0)
_SLOTS = np.arange(MAX_CONTACTS)  # a robot's contact slots (Simulation.block_contacts)


@attrs.frozen(eq=False)
class RobotHandle:
    """What a sensor's ``read`` receives: a robot of a simulation (or of a world)."""

    world: Simulation
    index: int
    name: str
    body: Body

    @property
    def pose(self) -> Pose:
        return self.world.pose(self.name)


@attrs.define(eq=False)
class _Robot:
    name: str
    body: Body
    start: Pose
    params: DriveParams
    handle: RobotHandle | None = None
    pm_body: Any = None
    control: Any = None
    shape: Any = None
    keys: dict[int, int] = attrs.field(factory=dict)  # id(sensor) -> noise key
    odometry: dict[int, list[float]] = attrs.field(factory=dict)


class Simulation:
    """A pymunk simulation built from an :class:`Arena`.

    Args:
        arena: the layout.
        control_period: seconds per :meth:`step`.
        substeps: physics steps per control period.
        physics: the physics profile, ``"reference"`` or ``"swarm"`` (or a
            :class:`~ethogram_world2d.physics.Physics`); default: the arena's ``physics`` key
            (see :mod:`ethogram_world2d.physics`).
    """

    def __init__(self, arena: Arena, *, control_period: float = 0.1, substeps: int = 2,
                 physics: str | Physics | None = None) -> None:
        if not control_period > 0:
            raise ValueError(f"control_period: must be positive, got {control_period!r}")
        if not (isinstance(substeps, int) and 1 <= substeps <= MAX_SUBSTEPS):
            raise ValueError(f"substeps: must be an integer from 1 to {MAX_SUBSTEPS}, got "
                             f"{substeps!r}")
        self.arena = arena
        #: the physics profile (:mod:`ethogram_world2d.physics`)
        self.physics = resolve_physics(physics, arena.physics)
        self.control_period = float(control_period)
        self.substeps = substeps
        self.dt = self.control_period / substeps
        self._robots: list[_Robot] = []
        self._index: dict[str, int] = {}
        self._space: pymunk.Space | None = None
        self.steps = 0
        self.time = 0.0
        self.seed: int = 0

    # --- copies -------------------------------------------------------------------------------

    def __getstate__(self) -> dict[str, Any]:
        """What ``pickle`` and ``copy.deepcopy`` keep: the simulation as built, before a reset.

        The running simulation lives in pymunk's C structures and in buffers shared with them
        (cffi), which neither pickle nor copy; what vector envs and Ray need is a world to
        ``reset`` in another process. So a copy has the arena, the timing and the robots
        (their bodies and start poses), and must be reset before it steps (as a new one
        must); the same seed then gives it the same episode as the original.
        """
        return {"arena": self.arena, "control_period": self.control_period,
                "substeps": self.substeps, "physics": self.physics,
                "robots": [(r.name, r.body, r.start) for r in self._robots]}

    def __setstate__(self, state: dict[str, Any]) -> None:
        Simulation.__init__(self, state["arena"], control_period=state["control_period"],
                            substeps=state["substeps"], physics=state["physics"])
        for name, body, start in state["robots"]:
            self.add_robot(name, body, start)

    # --- building -----------------------------------------------------------------------------

    def add_robot(self, name: str, body: Body, pose: Pose | str | tuple[float, ...]
                  ) -> RobotHandle:
        """Add a robot; it appears in the simulation at the next :meth:`reset`.

        Args:
            name: the robot's (agent's) name, unique in the simulation.
            body: a kernel :class:`~ethogram.Body`; its sensors are mounted as they are.
            pose: a :class:`~ethogram.Pose`, an ``(x, y, theta)`` tuple or the name of one of
                the arena's start poses.
        """
        if name in self._index:
            raise ValueError(f"robot {name!r} is already in the world")
        pose = self._start_pose(pose)
        if not (0.0 <= pose.x <= self.arena.width and 0.0 <= pose.y <= self.arena.height):
            raise ValueError(f"robot {name!r}: pose ({pose.x:g}, {pose.y:g}) is outside arena "
                             f"{self.arena.name!r} (0..{self.arena.width:g} x "
                             f"0..{self.arena.height:g} m)")
        params = drive_params(body)
        robot = _Robot(name, body, pose, params)
        robot.handle = RobotHandle(self, len(self._robots), name, body)
        self._index[name] = len(self._robots)
        self._robots.append(robot)
        self._space = None
        return robot.handle

    def _start_pose(self, pose: Pose | str | tuple[float, ...]) -> Pose:
        if isinstance(pose, str):
            s = self.arena.start(pose)
            return Pose(s.x, s.y, s.theta)
        return pose if isinstance(pose, Pose) else Pose(*pose)

    @property
    def robots(self) -> list[str]:
        """Robot names, in the order they were added."""
        return [r.name for r in self._robots]

    def handle(self, name: str) -> RobotHandle:
        """The handle of robot ``name``."""
        return self._robots[self._index[name]].handle

    def reset(self, seed: int | None = None, poses: Mapping[str, Pose] | None = None) -> None:
        """Rebuild the simulation from the arena; every randomness below comes from ``seed``.

        Args:
            seed: the episode seed (``None``: 0).
            poses: start poses for this episode (a ``Pose``, ``(x, y, theta)`` or a start
                name per robot), instead of the ones given to :meth:`add_robot`.
        """
        _notice.first_use_started()  # says so on stderr if the kernels compile for long
        self._reset(seed, poses)
        _notice.first_use_paused()  # what the caller does before the first step is not ours

    def _reset(self, seed: int | None, poses: Mapping[str, Pose] | None) -> None:
        """:meth:`reset` without the compile notice (a world adds its sensors after it)."""
        self.seed = 0 if seed is None else int(seed)
        self._rng = np.random.default_rng(self.seed)
        poses = dict(poses or {})
        unknown = [k for k in poses if k not in self._index]
        if unknown:
            raise KeyError(f"poses for unknown robots {sorted(unknown)}; "
                           f"robots: {', '.join(self._index)}")
        self._starts = [self._start_pose(poses.get(r.name, r.start)) for r in self._robots]
        self.steps = 0
        self.time = 0.0
        self._build()
        n = len(self._robots)
        period = self.control_period
        lat = [round(r.params.latency / period) for r in self._robots]
        self._lat = np.array(lat, dtype=np.int64)
        self._queue = np.zeros((n, 2 * (max(lat, default=0) or 1)))  # (left, right) per period
        self._head = np.zeros(n, dtype=np.int64)
        self._freeze_left = np.zeros(n, dtype=np.int64)
        self._freeze_len = np.array([max(1, round(r.params.freeze_duration / period))
                                     for r in self._robots], dtype=np.int64)
        self._freeze_p = np.array([r.params.freeze_rate * period for r in self._robots])
        self._any_freeze = bool(np.any(self._freeze_p > 0))
        self._z = np.zeros((n, 2))
        self._u = np.zeros(n)
        self._applied = np.zeros((n, 2))
        self._cmd = np.zeros((n, 2))
        self._top = np.array([r.params.max_wheel_speed for r in self._robots])
        self._noise = np.array([r.params.wheel_noise for r in self._robots])
        self._base = np.array([r.params.wheel_base for r in self._robots])
        # the command kernel's per-reset arrays in two buffers (the attributes become views)
        self._drive = pack((self,), self._k.CONTROL_PACKED)
        for i, r in enumerate(self._robots):
            r.keys = {id(s): noise.derive_key(self.seed, i, k)
                      for k, s in r.body.sensors().items()}
            for s in r.body.sensors().values():
                s.reset(np.random.default_rng(noise.derive_key(self.seed, i, "reset")))
            start = self._starts[i]
            r.odometry = {id(s): [start.x, start.y, start.theta]
                          for s in r.body.sensors().values()
                          if getattr(s, "dead_reckoning", False)}
        self._odometers = [(i, r) for i, r in enumerate(self._robots) if r.odometry]

    def _build(self) -> None:
        """Build the space (:class:`._assembly.SpaceBuilder`), the contact buffers and the
        batched reads and writes, and read the first poses and contacts."""
        from ethogram_world2d import _kernels

        self._k = _kernels  # imported here, at the first reset: importing numba takes a while
        self._release_space()
        builder = SpaceBuilder(self.arena, self._robots, self._starts, self.physics)
        space = self._space = builder.build()
        self._blocks = builder.blocks
        self._caps = builder.caps
        self._geometry = builder.geometry
        n_robots = len(self._robots)
        self._camera_table = self._cameras_seen()

        # contacts: polled from pymunk's arbiters after every sub-step (one batched call),
        # not through Python collision callbacks, which cost more than the physics; the int
        # arrays are views of one buffer, which the per-period kernel takes whole
        self._contact_ints = np.zeros(n_robots * (3 + MAX_CONTACTS), dtype=np.int64)
        self._touch_n = self._contact_ints[:n_robots]
        self._bump = self._contact_ints[n_robots:2 * n_robots]
        self._block_bump = self._contact_ints[2 * n_robots:3 * n_robots]
        self._touch_other = self._contact_ints[3 * n_robots:].reshape(n_robots, MAX_CONTACTS)
        self._touch_pt = np.zeros((n_robots, MAX_CONTACTS, 2))
        #: whether some robot has a bump or a touch (else a period without arbiters is a
        #: no-op for the contact state: :meth:`step` skips the kernel)
        self._contact_set = True
        self._advance = Stepper(space)
        self._loop: tuple[Any, ...] | None = None

        # pymunk's native body order -> our slots
        buf = pymunk.batch.Buffer()
        pymunk.batch.get_space_bodies(space, pymunk.batch.BodyFields.BODY_ID, buf)
        ids = list(np.frombuffer(buf.int_buf(), dtype=np.int64))
        row = {int(v): k for k, v in enumerate(ids)}
        slots = [r.pm_body for r in self._robots] + self._blocks
        self._slot_row = np.array([row[b.id] for b in slots], dtype=np.int64)
        order = sorted(range(len(slots)), key=lambda k: slots[k].id)
        self._ids = np.array([slots[k].id for k in order], dtype=np.int64)
        self._id_slots = np.array(order, dtype=np.int64)
        self._idmap = np.stack([self._ids, self._id_slots])
        self._robot_row = self._slot_row[:n_robots].copy()
        self._n_rows = len(ids)
        self._batch = Batch(space, self._n_rows, self.substeps)
        if self.physics.drive == "joints":
            self._ctrl_row = np.array([row[r.control.id] for r in self._robots], dtype=np.int64)
            self._set_arr = self._batch.velocities
        else:
            # the command kernel writes each robot's target velocity where the reference
            # drive has its control body's row: here rows past pymunk's, one per body slot
            # (a block's stays zero), which the force kernel reads as its targets
            self._ctrl_row = np.arange(self._n_rows, self._n_rows + n_robots, dtype=np.int64)
            self._set_arr = np.zeros((self._n_rows + len(slots), 3))
            self._targets = self._set_arr[self._n_rows:]
            caps = np.array(self._caps, dtype=np.float64).reshape(len(slots), 4)
            self._inertia = np.ascontiguousarray(caps[:, :2])
            self._force_cap = np.ascontiguousarray(caps[:, 2:])
        self.pose_array = np.zeros((len(slots), 3))
        self._prev_pose = np.zeros((n_robots, 3))
        self._sync()
        self._poll_contacts(True, True)  # the touching state at the start, and
        self._warm_control()  # every kernel of the step loaded now, not in the first step

    def _cameras_seen(self) -> list[tuple[int, float, float, float, str]]:
        """What cameras can see, at the arena's positions: ``(body slot or -1, x, y, radius,
        class)`` of the blocks, the landmarks and the robots, in that order."""
        n_robots = len(self._robots)
        targets: list[tuple[int, float, float, float, str]] = []
        for j, blk in enumerate(self.arena.blocks):
            sd = blk.shape
            r = sd.radius if sd.kind == "circle" else (
                (sd.w + sd.h) / 4 if sd.kind == "box" else math.sqrt(sd.area / math.pi))
            targets.append((n_robots + j, sd.x, sd.y, r, blk.cls))
        for lm in self.arena.landmarks:
            targets.append((-1, lm.x, lm.y, lm.radius, lm.cls))
        for i, rob in enumerate(self._robots):
            targets.append((i, 0.0, 0.0, rob.params.radius, rob.params.camera_class))
        return targets

    def _warm_control(self) -> None:
        """Call the command kernel once on no robots: numba loads (or, in a fresh environment,
        compiles) it here, with the types of the real calls, instead of in the first step."""
        layout = np.zeros((len(self._k.CONTROL_PACKED), 4), dtype=np.int64)
        self._k.control_packed(np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=np.int64),
                               layout, np.zeros((0, 3)), np.zeros(0, dtype=np.int64),
                               self.control_period, np.zeros((0, 3)))

    def _poll_contacts(self, first: bool, final: bool) -> int:
        """Fold the space's arbiters into the contact state; how many there were."""
        ints, floats, rows = self._batch.get_arbiters()
        self._k.contacts(ints, floats, rows, self._ids, self._id_slots, len(self._robots),
                          len(self._id_slots), first, final, self._touch_n, self._touch_pt,
                          self._touch_other, self._bump, self._block_bump)
        self._contact_set = True
        return rows

    def _sync(self) -> None:
        """Read every body's pose from pymunk (one batched call)."""
        self._k.gather(self._batch.get_bodies(), self._slot_row, self.pose_array, self._set_arr)

    # --- stepping -----------------------------------------------------------------------------

    def step(self, commands: Mapping[str, Any] | Sequence[Any]) -> None:
        """Advance one control period.

        Args:
            commands: wheel speeds ``(left, right)`` in m/s per robot — a mapping by robot name
                (robots left out stop), a sequence in :attr:`robots` order, or an array of
                shape ``(robots, 2)`` (``(2,)`` for a single robot). Speeds beyond a body's
                ``max_wheel_speed`` are clipped.
        """
        if self._space is None:
            raise RuntimeError("call reset() before step()")
        if self.steps == 0:
            _notice.first_use_started()  # the clock goes on through the first step

        robots = self._robots
        n = len(robots)
        if (type(commands) is tuple and len(commands) == 1 == n
                and type(c := commands[0]) is Command
                and type(left := c[0]) is float and type(right := c[1]) is float):
            # the common single-robot case, as the general path below converts it
            cmds = commands
            array = self._cmd
            array[0, 0] = left
            array[0, 1] = right
        elif isinstance(commands, np.ndarray):
            if n == 1 and commands.shape == (2,):  # a single robot's action
                commands = commands.reshape(1, 2)
            if commands.shape != (n, 2):
                raise ValueError(f"expected commands of shape ({n}, 2), one (left, right) row "
                                 f"per robot, got shape {commands.shape}")
            cmds = commands
            array = np.ascontiguousarray(commands, dtype=np.float64)
        else:
            if isinstance(commands, Mapping):
                unknown = [k for k in commands if k not in self._index]
                if unknown:
                    raise KeyError(f"commands for unknown robots {sorted(unknown)}; "
                                   f"robots: {', '.join(self._index)}")
                cmds = [commands.get(r.name, _STOP) for r in robots]
            else:
                cmds = list(commands)
                if len(cmds) != n:
                    raise ValueError(f"expected {n} commands (one per robot), got {len(cmds)}")
            for c in cmds:
                if len(c) != 2:
                    raise ValueError(f"commands must be (left, right) pairs, got {c!r}")
            try:
                array = np.fromiter(chain.from_iterable(cmds), np.float64, 2 * n).reshape(n, 2)
            except (TypeError, ValueError):
                raise ValueError(f"commands must be (left, right) pairs of numbers, got "
                                 f"{cmds!r}") from None
        rng = self._rng
        rng.standard_normal(out=self._z)  # the same draws as standard_normal((n, 2))
        if self._any_freeze:  # else u is never read: no robot can freeze
            rng.random(out=self._u)
        if n:
            if self._odometers:
                self._prev_pose[:] = self.pose_array[:n]
            fbuf, ibuf, layout = self._drive
            bad = self._k.control_packed(array, fbuf, ibuf, layout, self.pose_array,
                                          self._touch_n, self.control_period, self._set_arr)
            if bad >= 0:
                raise ValueError(f"robot {robots[bad].name!r}: non-finite command "
                                 f"{cmds[bad]!r}")
        loop = self._loop
        if self.physics.drive == "forces":
            self._step_forces()
        elif loop is not None and self.period_contacts:
            self._step_period(loop, n > 0)
        else:
            if n:
                self._batch.set_velocities()
            advance = self._advance
            dt = self.dt
            last = self.substeps - 1
            for k in range(self.substeps):
                advance(dt)
                self._poll_contacts(k == 0, k == last)
            if advance.fast is not None and self._batch.fast and self._batch.periodic:
                b = self._batch
                self._loop = (advance.fast, b.ptr, dt, b.each_arbiter, b.arb_fn,
                              [(k, d, f, i) for k, (d, f, i) in enumerate(b.arb_structs)],
                              b.arb_counts, b.arb_ints, b.arb_floats, b.each_body, b.set_fn,
                              b.set_data, b.set_f, b.get_fn, b.get_data, b.get_f, b.bodies)
            self._sync()
        self.steps += 1
        self.time = self.steps * self.control_period
        for i, r in self._odometers:
            self._integrate_odometry(i, r)
        if self.steps == 1:  # a whole reset and step done: every kernel is built
            _notice.first_use_finished()

    #: fold a control period's contacts in one kernel call at its end (and none when there are
    #: no arbiters and nothing to clear) instead of one call after each sub-step; the two give
    #: the same state (False: the per-sub-step reference path, which the tests compare)
    period_contacts = True

    def _step_period(self, loop: tuple[Any, ...], drive: bool) -> None:
        """The velocities set (``drive``), the sub-steps of :meth:`step` through Chipmunk
        directly, reading each one's arbiters into its own buffer, the contacts in one call
        (or none), then the poses read: :meth:`._pymunk.Batch.set_velocities`, the sub-steps with
        :meth:`_poll_contacts` and :meth:`_sync` with the calls made straight."""
        (step, ptr, dt, each, fn, structs, counts, arb_ints, arb_floats, each_body, set_fn,
         set_data, set_f, get_fn, get_data, get_f, bodies) = loop
        if drive:
            set_f.num = 0
            each_body(ptr, set_fn, set_data)
        found = False
        for k, data, floats, ints in structs:
            step(ptr, dt)
            each(ptr, fn, data)
            num = ints.num
            if num:  # counts[k] is 0 otherwise: the kernel clears what it has read
                counts[k] = num
                ints.num = 0
                floats.num = 0
                found = True
        if found or self._contact_set:
            self._contact_set = self._k.contacts_period(
                arb_ints, arb_floats, counts, self._idmap, self._contact_ints, self._touch_pt,
                len(self._robots)) != 0
        get_f.num = 0
        each_body(ptr, get_fn, get_data)
        self._k.gather(bodies, self._slot_row, self.pose_array, self._set_arr)

    def _step_forces(self) -> None:
        """A control period under the force drive (:mod:`ethogram_world2d.physics`): before
        each sub-step every body's drive force is set from its velocity then -- read back
        from pymunk after a sub-step that had contacts or forces, else unchanged -- and the
        contacts are polled after each one, as in the reference drive's first period."""
        batch, k = self._batch, self._k
        advance, dt, last = self._advance, self.dt, self.substeps - 1
        args = (self._slot_row, self._targets, self._inertia, self._force_cap, dt, batch.drive)
        fresh = k.drive_forces(self._set_arr, 0, *args)
        batch.set_drive()
        for sub in range(self.substeps):
            if sub and fresh:  # the velocities as they are: only the forces are set
                fresh = k.drive_forces(batch.get_velocities(), 0, *args)
                np.copyto(batch.forces, batch.drive[:, 3:])
                batch.set_forces()
            advance(dt)
            fresh |= self._poll_contacts(sub == 0, sub == last)
        self._sync()

    def _integrate_odometry(self, i: int, r: _Robot) -> None:
        """Dead reckoning: this period's displacement in the body frame, measured with noise,
        composed onto the estimate."""
        x0, y0, t0 = self._prev_pose[i]
        x1, y1, t1 = self.pose_array[i]
        c, s = math.cos(t0), math.sin(t0)
        fx = c * (x1 - x0) + s * (y1 - y0)
        fy = -s * (x1 - x0) + c * (y1 - y0)
        dth = (t1 - t0 + math.pi) % (2 * math.pi) - math.pi
        for sensor in r.body.sensors().values():
            state = r.odometry.get(id(sensor))
            if state is None:
                continue
            key = r.keys[id(sensor)]
            scale = 1.0 + sensor.distance_noise * noise.normal(key, self.steps, 0)
            a = dth * (1.0 + sensor.rotation_noise * noise.normal(key, self.steps, 1))
            ce, se = math.cos(state[2]), math.sin(state[2])
            state[0] += scale * (ce * fx - se * fy)
            state[1] += scale * (se * fx + ce * fy)
            state[2] += a

    def noise_key(self, index: int, sensor: Any) -> int | None:
        """The noise key of ``sensor`` on robot ``index`` (``None``: not mounted there)."""
        if self._space is None or not 0 <= index < len(self._robots):
            return None
        return self._robots[index].keys.get(id(sensor))

    def events(self, name: str) -> tuple[str, ...]:
        """What happened to robot ``name`` during the last step: ``"bump"`` (a contact began)
        and ``"block_contact"`` (a contact with a block began)."""
        return self._events_of(self._index[name])

    def _events_of(self, i: int) -> tuple[str, ...]:
        if self._block_bump[i]:
            return ("block_contact", "bump")
        return ("bump",) if self._bump[i] else ()

    def events_list(self) -> list[list[str]]:
        """:meth:`events` of every robot, in :attr:`robots` order, as new lists (for a scene
        to append its own events to)."""
        return [["block_contact", "bump"] if block else ["bump"] if bump else []
                for bump, block in zip(self._bump.tolist(), self._block_bump.tolist())]

    def events_by_robot(self) -> dict[int, list[str]]:
        """:meth:`events` as new lists by robot index, for the robots that had some only."""
        return {i: ["block_contact", "bump"] if self._block_bump[i] else ["bump"]
                for i in np.flatnonzero(self._bump | self._block_bump).tolist()}

    def all_events(self) -> dict[str, tuple[str, ...]]:
        """:meth:`events` of every robot."""
        return {r.name: self._events_of(i) for i, r in enumerate(self._robots)}

    def touching(self, name: str) -> tuple[tuple[str, int], ...]:
        """What robot ``name`` touches now: ``(kind, index)`` pairs — ``("block", i)`` and
        ``("robot", j)`` with their indices (arena blocks, robots in :attr:`robots` order),
        ``("wall", -1)`` for the enclosing walls and ``("obstacle", -1)`` for static obstacles.
        """
        i = self._index[name]
        n = len(self._robots)
        arena = self.arena
        found = set()
        for k in range(int(self._touch_n[i])):
            other = int(self._touch_other[i, k])
            if other >= n:
                found.add(("block", other - n))
            elif other >= 0:
                found.add(("robot", other))
            else:
                x, y = self._touch_pt[i, k]
                edge = 2 * self._space.collision_slop + 1e-3
                on_wall = arena.walls and (x <= edge or y <= edge or x >= arena.width - edge
                                           or y >= arena.height - edge)
                found.add(("wall" if on_wall else "obstacle", -1))
        return tuple(sorted(found))

    def touched_blocks(self, index: int) -> list[int]:
        """Indices of the blocks robot ``index`` touches now, ascending (the ``("block", i)``
        entries of :meth:`touching`, without building the rest)."""
        count = int(self._touch_n[index])
        if not count:
            return []
        n = len(self._robots)
        return sorted({other - n for other in self._touch_other[index, :count].tolist()
                       if other >= n})

    def block_contacts(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`touched_blocks` of all robots: ``(robots, blocks)`` index arrays, sorted."""
        n, touching = len(self._robots), np.flatnonzero(self._touch_n)
        others = self._touch_other.take(touching, axis=0)
        mine, k = np.nonzero((others >= n) & (_SLOTS < self._touch_n[touching, None]))
        pairs = np.unique(touching[mine] * (nb := max(len(self._blocks), 1)) + others[mine, k] - n)
        return pairs // nb, pairs % nb

    def contact_counts(self) -> list[int]:
        """Contact points of each robot at the end of the last step, in :attr:`robots` order
        (0: it touches nothing; :meth:`touching` says what)."""
        return self._touch_n.tolist()

    def touched(self, index: int, bearing: float = 0.0, arc: float = 2 * math.pi) -> bool:
        """Whether robot ``index`` touches something within ``arc/2`` of ``bearing`` at the
        end of the last step; all round (``arc >= 2 pi``), also whether a contact began during
        it (a bump that did not last the whole period)."""
        n = int(self._touch_n[index])
        if arc >= 2 * math.pi:
            return n > 0 or bool(self._bump[index])
        if n == 0:
            return False
        x, y, th = self.pose_array[index]
        half = arc / 2
        pts = self._touch_pt[index]
        for k in range(n):
            px, py = pts[k]
            rel = (math.atan2(py - y, px - x) - th - bearing + math.pi) % (2 * math.pi) - math.pi
            if -half <= rel <= half:
                return True
        return False

    def odometry(self, index: int, sensor: Any) -> tuple[float, float, float]:
        """The dead-reckoned pose of ``sensor`` on robot ``index``."""
        r = self._robots[index]
        state = r.odometry.get(id(sensor))
        if state is None:  # not mounted on this robot: exact odometry from the start pose
            x, y, th = self.pose_array[index]
            return float(x), float(y), float(th)
        return state[0], state[1], state[2]

    # --- geometry queries ---------------------------------------------------------------------

    def pose(self, name: str) -> Pose:
        """Where robot ``name`` is."""
        x, y, th = self.pose_array[self._index[name]]
        return Pose(x, y, th)

    def pose_tuple(self, index: int) -> tuple[float, float, float]:
        """``(x, y, theta)`` of robot ``index`` as plain floats."""
        x, y, th = self.pose_array[index]
        return float(x), float(y), float(th)

    def set_pose(self, name: str, pose: Pose | tuple[float, ...]) -> None:
        """Teleport robot ``name`` (velocity zeroed)."""
        pose = pose if isinstance(pose, Pose) else Pose(*pose)
        r = self._robots[self._index[name]]
        for b in (r.pm_body, r.control):
            if b is None:  # the force drive has no control body
                continue
            b.position = (pose.x, pose.y)
            b.angle = pose.theta
            b.velocity = (0.0, 0.0)
            b.angular_velocity = 0.0
        self._space.reindex_shapes_for_body(r.pm_body)
        self._sync()

    @property
    def blocks(self) -> list[str]:
        """Block names, in arena order."""
        return [b.name for b in self.arena.blocks]

    def block_pose(self, index: int) -> Pose:
        """Where block ``index`` is."""
        x, y, th = self.pose_array[len(self._robots) + index]
        return Pose(x, y, th)

    def move_block(self, index: int, pose: Pose | tuple[float, ...]) -> None:
        """Teleport block ``index`` (e.g. a delivered block back to its start), at rest."""
        pose = pose if isinstance(pose, Pose) else Pose(*pose)
        b = self._blocks[index]
        b.position = (pose.x, pose.y)
        b.angle = pose.theta
        b.velocity = (0.0, 0.0)
        b.angular_velocity = 0.0
        self._space.reindex_shapes_for_body(b)
        self._sync()

    def regions_at(self, x: float, y: float) -> tuple[str, ...]:
        """Names of the floor regions containing the point."""
        return tuple(r.name for r in self.arena.regions if r.shape.contains(x, y))

    def region_kinds_at(self, x: float, y: float) -> tuple[str, ...]:
        """Kinds (``home``, ``dark``...) of the floor regions containing the point."""
        return tuple(r.kind for r in self.arena.regions if r.shape.contains(x, y))

    def robot_regions(self, name: str) -> tuple[str, ...]:
        """Floor regions under robot ``name``'s centre."""
        x, y, _ = self.pose_array[self._index[name]]
        return self.regions_at(x, y)

    def block_regions(self, index: int) -> tuple[str, ...]:
        """Floor regions under block ``index``'s centre (a block is delivered when ``home`` is
        among them)."""
        x, y, _ = self.pose_array[len(self._robots) + index]
        return self.regions_at(x, y)

    def darkness_at(self, x: float, y: float) -> float:
        """Darkness of the floor at the point: the darkest region there, 0 on bare floor."""
        v = 0.0
        for r in self.arena.regions:
            if r.darkness > v and r.shape.contains(x, y):
                v = r.darkness
        return v

    def goal_point(self, goal: str) -> tuple[float, float] | None:
        """Centre of region ``goal`` (by name, else the first region of kind ``goal``), or
        ``None`` when the arena has neither."""
        for r in self.arena.regions:
            if r.name == goal:
                return r.shape.x, r.shape.y
        for r in self.arena.regions:
            if r.kind == "goal":
                return r.shape.x, r.shape.y
        return None

    def camera_targets(self) -> list[tuple[int, float, float, float, str]]:
        """What cameras can see: ``(body slot or -1, x, y, radius, class)``, kernel order,
        each moving target where it is now."""
        pose = self.pose_array
        return [(b, float(pose[b, 0]), float(pose[b, 1]), r, cls) if b >= 0
                else (b, x, y, r, cls) for b, x, y, r, cls in self._camera_table]

    # --- reference ray casting (pymunk, one query per ray) -------------------------------------

    def reference_ray(self, index: int, x: float, y: float, angle: float, length: float
                      ) -> float | None:
        """Distance from robot ``index``'s mount ``(x, y, angle)`` to the first shape within
        ``length``, through pymunk's ``segment_query_first`` (``None``: nothing)."""
        px, py, th = self.pose_tuple(index)
        c, s = math.cos(th), math.sin(th)
        ox, oy = px + c * x - s * y, py + s * x + c * y
        a = th + angle
        end = (ox + length * math.cos(a), oy + length * math.sin(a))
        hit = self._space.segment_query_first((ox, oy), end, 0.0,
                                              pymunk.ShapeFilter(group=index + 1,
                                                                 mask=_SENSED.mask))
        return None if hit is None else hit.alpha * length

    def reference_sight(self, ax: float, ay: float, bx: float, by: float, skip1: int,
                        skip2: int) -> float | None:
        """Fraction of the segment a->b at its first shape, ignoring body slots ``skip1`` and
        ``skip2`` (pymunk ``segment_query``), or ``None``."""
        bodies = set()
        for slot in (skip1, skip2):
            if 0 <= slot < len(self._robots):
                bodies.add(self._robots[slot].pm_body)
            elif slot >= len(self._robots):
                bodies.add(self._blocks[slot - len(self._robots)])
        best = None
        for info in self._space.segment_query((ax, ay), (bx, by), 0.0, _SENSED):
            if info.shape is None or info.shape.body in bodies:
                continue
            if best is None or info.alpha < best:
                best = info.alpha
        return best

    # --- replay --------------------------------------------------------------------------------

    def snapshot(self) -> dict[str, Any]:
        """Plain data enough to draw this instant (the scene replay convention)."""
        n = len(self._robots)
        return {
            "step": self.steps,
            "time": self.time,
            "robots": {r.name: [float(v) for v in self.pose_array[i]]
                       for i, r in enumerate(self._robots)},
            "blocks": [[float(v) for v in self.pose_array[n + j]]
                       for j in range(len(self._blocks))],
            "touching": {r.name: bool(self._touch_n[i]) for i, r in enumerate(self._robots)},
        }

    def _release_space(self) -> None:
        """Empty the last reset's space before it is dropped.

        A pymunk space and its bodies refer to each other, so a dropped space is freed by the
        garbage collector, in whichever order it picks; pymunk's finaliser of the space removes
        its bodies, which may then be freed already, and the process aborts (seen in a test
        run as ``spacefree`` crashing inside the next reset). Removed while alive, nothing is
        left for the finaliser to touch.
        """
        old = getattr(self, "_space", None)
        if old is not None:
            old.remove(*old.constraints, *old.shapes, *old.bodies)
            self._space = None

    def close(self) -> None:
        """Empty the physics space (a later :meth:`reset` builds a new one)."""
        self._release_space()

    # --- introspection for what reads the simulation (sensor plan, renderer) -----------------

    def _robot_list(self) -> list[_Robot]:
        return self._robots
