"""Sensor models of the 2-D world, as kernel :class:`ethogram.Sensor` components.

Every sensor reads a :class:`~ethogram_world2d.world.RobotHandle`. ``read(handle)`` is the
*reference* path: plain Python, one pymunk ``segment_query_first`` per ray. A world never calls
it for ray, camera, floor and contact sensors in its step loop: it gathers every ray of every
robot and casts them in one compiled call (:mod:`ethogram_world2d._kernels`) that also computes
the cameras, the floor darkness under each floor sensor and each contact sensor's arc test,
then applies the same response models (:mod:`ethogram_world2d.models`) with the same
counter-based noise (:mod:`ethogram_world2d.noise`) — so the two paths give the same readings,
which the tests check. The other sensors (goal bearing, odometry, a subclass that overrides
``read``) are read through ``read`` in both paths.

Units: metres, radians; angles in the body frame are counter-clockwise from the heading.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

import attrs
import gymnasium
import numpy as np

from ethogram import Sensor
from ethogram.params import quantity
from ethogram_world2d import models, noise

if TYPE_CHECKING:
    from ethogram_world2d.simulation import RobotHandle

__all__ = [
    "WorldSensor",
    "RangeSensor",
    "InfraredSensor",
    "SonarSensor",
    "BlobCamera",
    "ContactSensor",
    "FloorSensor",
    "GoalBearingSensor",
    "OdometrySensor",
    "IR_MODEL",
    "SONAR_MODEL",
    "RAW_MODEL",
]

#: response model codes the compiled kernel knows (``RangeSensor.model``)
IR_MODEL = 0
SONAR_MODEL = 1
#: a range sensor of a third party: the kernel returns distances, ``respond`` runs in Python
RAW_MODEL = -1


def _space_cache(sensor: Any, build) -> gymnasium.spaces.Space:
    space = sensor.__dict__.get("_space_obj") if hasattr(sensor, "__dict__") else None
    if space is None:
        space = build()
        object.__setattr__(sensor, "_space_obj", space)
    return space


#: rays one range sensor may cast per cycle (a 360-ray lidar is 360; 100,000 mounts made the
#: world's build run for minutes)
MAX_RAYS = 4096

@attrs.define(kw_only=True, slots=False)
class WorldSensor(Sensor):
    """Base class of world2d sensors: a noise key, a cached space, a conformance robot."""

    name: ClassVar[str]
    #: ``"rays"`` or ``"camera"`` when the world computes it in the batched kernel
    batch: ClassVar[str | None] = None
    #: whether the world integrates a dead-reckoned pose for it (:class:`OdometrySensor`)
    dead_reckoning: ClassVar[bool] = False

    def reset(self, rng: np.random.Generator) -> None:
        """Draw the noise key used when this sensor is read outside a world that mounts it."""
        self._key = int(rng.integers(0, 2**63 - 1))

    def noise_key(self, robot: RobotHandle) -> int:
        """The key of this sensor's noise on ``robot`` (the world's when mounted there)."""
        key = robot.world.noise_key(robot.index, self)
        return key if key is not None else getattr(self, "_key", 0)

    @classmethod
    def conformance_robot(cls) -> RobotHandle:
        """A robot in a small arena that mounts a default instance of this sensor."""
        from ethogram_world2d.probe import probe_robot

        return probe_robot(cls)


# --- range sensors ----------------------------------------------------------------------------


@attrs.define(kw_only=True, slots=False)
class RangeSensor(WorldSensor):
    """A ring of ray-cast range sensors; each reading is the nearest echo in its beam.

    A beam of ``beam_width`` radians is sampled by ``beam_rays`` rays spread evenly across it
    (one ray on the axis when ``beam_rays = 1``).
    """

    batch: ClassVar[str | None] = "rays"
    model: ClassVar[int] = RAW_MODEL

    #: sensor positions and axes in the body frame: ``(x, y, angle)``, metres and radians
    mounts: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),)
    #: full opening angle of each beam, radians
    beam_width: float = quantity(0.0, "rad")
    #: rays sampling each beam
    beam_rays: int = 1

    def __attrs_post_init__(self) -> None:
        self.mounts = tuple(tuple(float(v) for v in m) for m in self.mounts)
        if not self.mounts or any(len(m) != 3 for m in self.mounts):
            raise ValueError("mounts: expected a list of (x, y, angle) triples")
        if self.beam_rays < 1:
            raise ValueError(f"beam_rays: must be at least 1, got {self.beam_rays}")
        if len(self.mounts) * self.beam_rays > MAX_RAYS:
            raise ValueError(f"mounts: {len(self.mounts)} mounts x {self.beam_rays} beam_rays "
                             f"is more than the {MAX_RAYS} rays one sensor may cast; give "
                             f"fewer mounts or beam_rays")
        if self.beam_width < 0:
            raise ValueError(f"beam_width: must not be negative, got {self.beam_width}")

    @property
    def max_range(self) -> float:
        """How far the rays are cast, metres."""
        raise NotImplementedError

    def params(self) -> tuple[float, float, float, float, float, float]:
        """The six model parameters the compiled kernel receives."""
        return (0.0,) * 6

    def rays(self) -> list[tuple[float, float, float, float, int]]:
        """``(x, y, angle, length, reading index)`` of every ray, in the body frame."""
        out = []
        n = self.beam_rays
        for i, (x, y, a) in enumerate(self.mounts):
            for k in range(n):
                offset = 0.0 if n == 1 else self.beam_width * (k / (n - 1) - 0.5)
                out.append((x, y, a + offset, self.max_range, i))
        return out

    def respond(self, distances: list[float | None], key: int, step: int) -> np.ndarray:
        """Readings from the nearest distance per reading (``None``: no echo)."""
        return np.array([np.inf if d is None else d for d in distances], dtype=np.float32)

    def read(self, robot: RobotHandle) -> np.ndarray:
        """Reference path: one pymunk query per ray."""
        nearest: list[float | None] = [None] * len(self.mounts)
        for x, y, a, length, i in self.rays():
            d = robot.world.reference_ray(robot.index, x, y, a, length)
            if d is not None and (nearest[i] is None or d < nearest[i]):
                nearest[i] = d
        return self.respond(nearest, self.noise_key(robot), robot.world.steps)


@attrs.define(kw_only=True, slots=False)
class InfraredSensor(RangeSensor):
    """Active infrared proximity sensors: 0 (nothing) .. ``v_max`` (very near).

    Defaults are the Khepera's (Davesne & Barret 1999, sec. 3.1): 0 .. 1023 over about
    1 cm .. 5 cm; see :func:`ethogram_world2d.models.ir_response` for the curve and noise.
    """

    name: ClassVar[str] = "infrared"
    model: ClassVar[int] = IR_MODEL

    #: closer than this the sensor saturates, metres
    d_min: float = quantity(0.01, "m")
    #: beyond this it reads 0, metres
    d_max: float = quantity(0.05, "m")
    #: saturated reading (10-bit converter)
    v_max: float = 1023.0
    #: standard deviation of the noise relative to the reading
    noise_rel: float = 0.1
    #: standard deviation of the noise added to every reading, counts
    noise_abs: float = 2.0

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if not 0 < self.d_min < self.d_max:
            raise ValueError(f"d_min, d_max: need 0 < d_min < d_max, got {self.d_min}, "
                             f"{self.d_max}")

    @property
    def max_range(self) -> float:
        return self.d_max

    @property
    def space(self) -> gymnasium.spaces.Box:
        return _space_cache(self, lambda: gymnasium.spaces.Box(
            0.0, self.v_max, shape=(len(self.mounts),), dtype=np.float32))

    def params(self) -> tuple[float, float, float, float, float, float]:
        return (self.d_min, self.d_max, self.v_max, self.noise_rel, self.noise_abs, 0.0)

    def respond(self, distances: list[float | None], key: int, step: int) -> np.ndarray:
        out = np.empty(len(distances), dtype=np.float32)
        for i, d in enumerate(distances):
            out[i] = models.ir_response(1e300 if d is None else d, self.d_min, self.d_max,
                                        self.v_max, self.noise_rel, self.noise_abs,
                                        noise.normal(key, step, i))
        return out


@attrs.define(kw_only=True, slots=False)
class SonarSensor(RangeSensor):
    """Ultrasonic range finders: metres to the nearest echo in a cone; missed echoes.

    Defaults: Polaroid 6500 ranging modules as on the Pioneer I — a beam of about 30 degrees,
    readings from 0.15 m (blanking) to 5 m (timeout, beyond the 5 m diagonal of P2's pen);
    a reading misses its echo with ``miss_prob`` (specular reflection, cross-talk: Michaud &
    Mataric 1998, sec. 4.2) and then reads ``r_max``.
    """

    name: ClassVar[str] = "sonar"
    model: ClassVar[int] = SONAR_MODEL

    mounts: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),)
    beam_width: float = quantity(math.radians(30.0), "rad")
    beam_rays: int = 3
    #: blanking distance, metres
    r_min: float = quantity(0.15, "m")
    #: timeout range, metres
    r_max: float = quantity(5.0, "m")
    #: standard deviation of the range noise, metres
    noise_sd: float = quantity(0.01, "m")
    #: probability that a reading misses its echo
    miss_prob: float = 0.02

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if not 0 <= self.r_min < self.r_max:
            raise ValueError(f"r_min, r_max: need 0 <= r_min < r_max, got {self.r_min}, "
                             f"{self.r_max}")
        if not 0 <= self.miss_prob <= 1:
            raise ValueError(f"miss_prob: must be in 0..1, got {self.miss_prob}")

    @property
    def max_range(self) -> float:
        return self.r_max

    @property
    def space(self) -> gymnasium.spaces.Box:
        return _space_cache(self, lambda: gymnasium.spaces.Box(
            self.r_min, self.r_max, shape=(len(self.mounts),), dtype=np.float32))

    def params(self) -> tuple[float, float, float, float, float, float]:
        return (self.r_min, self.r_max, self.noise_sd, self.miss_prob, 0.0, 0.0)

    def respond(self, distances: list[float | None], key: int, step: int) -> np.ndarray:
        out = np.empty(len(distances), dtype=np.float32)
        for i, d in enumerate(distances):
            out[i] = models.sonar_response(0.0 if d is None else d, d is not None, self.r_min,
                                           self.r_max, self.noise_sd, self.miss_prob,
                                           noise.normal(key, step, i),
                                           noise.uniform(key, step, i))
        return out


# --- camera -----------------------------------------------------------------------------------


@attrs.define(kw_only=True, slots=False)
class BlobCamera(WorldSensor):
    """A colour-blob tracker (P2's Fast Track vision system): per class, the nearest blob.

    Reading: an array of shape ``(len(classes), 4)``, one row per class in ``classes`` order:
    ``(seen, bearing, distance, width)`` — 1.0 when a blob of that class is seen, its bearing
    from the optical axis (radians, counter-clockwise positive), its distance (metres) and its
    angular width (radians); a row of zeros when nothing of that class is seen.

    A target is seen when its centre is within ``fov`` and ``range``, the line of sight to it
    is not blocked (walls, obstacles, robots and other blocks occlude), and the per-class miss
    draw spares it: P2 reports blocks missed up to 20 % of the time and home less than 10 %
    (Michaud & Mataric 1998, sec. 3).
    """

    name: ClassVar[str] = "blob_camera"
    batch: ClassVar[str | None] = "camera"

    #: camera position and optical axis in the body frame
    mount: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: horizontal field of view, radians
    fov: float = math.radians(60.0)
    #: farthest blob reported, metres
    range: float = quantity(5.0, "m")
    #: classes reported, one row each
    classes: tuple[str, ...] = ("block", "home")
    #: probability of missing a visible target, per class (absent classes: 0)
    miss: dict[str, float] = attrs.field(factory=lambda: {"block": 0.2, "home": 0.1})
    #: standard deviation of the bearing noise, radians
    bearing_noise: float = quantity(0.02, "rad")
    #: standard deviation of the distance noise, relative to the distance
    distance_noise: float = quantity(0.05, "m")

    def __attrs_post_init__(self) -> None:
        self.mount = tuple(float(v) for v in self.mount)
        self.classes = tuple(self.classes)
        if len(self.mount) != 3:
            raise ValueError("mount: expected (x, y, angle)")
        if not self.classes or len(set(self.classes)) != len(self.classes):
            raise ValueError(f"classes: expected distinct class names, got {self.classes}")
        unknown = set(self.miss) - set(self.classes)
        if unknown:
            raise ValueError(f"miss: classes {sorted(unknown)} are not in classes "
                             f"{list(self.classes)}")
        if any(not 0 <= p <= 1 for p in self.miss.values()):
            raise ValueError(f"miss: probabilities must be in 0..1, got {self.miss}")
        if not 0 < self.fov <= 2 * math.pi:
            raise ValueError(f"fov: must be in (0, 2 pi], got {self.fov}")

    @property
    def space(self) -> gymnasium.spaces.Box:
        def build():
            n = len(self.classes)
            low = np.tile(np.array([0.0, -math.pi, 0.0, 0.0], np.float32), (n, 1))
            high = np.tile(np.array([1.0, math.pi, np.inf, math.pi], np.float32), (n, 1))
            return gymnasium.spaces.Box(low, high, dtype=np.float32)

        return _space_cache(self, build)

    def row(self, reading: np.ndarray, cls: str) -> tuple[bool, float, float, float]:
        """``(seen, bearing, distance, width)`` of class ``cls`` in a reading."""
        r = reading[self.classes.index(cls)]
        return bool(r[0]), float(r[1]), float(r[2]), float(r[3])

    def read(self, robot: RobotHandle) -> np.ndarray:
        """Reference path: plain Python, one pymunk query per line of sight."""
        world = robot.world
        key = self.noise_key(robot)
        step = world.steps
        x, y, th = world.pose_tuple(robot.index)
        mx, my, ma = self.mount
        c, s = math.cos(th), math.sin(th)
        cx, cy, ch = x + c * mx - s * my, y + s * mx + c * my, th + ma
        out = np.zeros((len(self.classes), 4), dtype=np.float64)
        for j, (body, tx, ty, radius, cls) in enumerate(world.camera_targets()):
            if body == robot.index or cls not in self.classes:
                continue
            row = self.classes.index(cls)
            dx, dy = tx - cx, ty - cy
            dist = math.sqrt(dx * dx + dy * dy)
            if dist > self.range or dist <= radius:
                continue
            bearing = models.wrap_angle(math.atan2(dy, dx) - ch)
            if bearing < -self.fov / 2 or bearing > self.fov / 2:
                continue
            blocked = world.reference_sight(cx, cy, tx, ty, robot.index, body)
            if blocked is not None and blocked * dist < dist - radius - 1e-9:
                continue
            if noise.uniform(key, step, j) < self.miss.get(cls, 0.0):
                continue
            if out[row, 0] == 0.0 or dist < out[row, 2]:
                out[row] = (1.0, bearing, dist, 2.0 * math.asin(min(1.0, radius / dist)))
        for row in range(len(self.classes)):
            if out[row, 0]:
                out[row, 1] = models.wrap_angle(
                    out[row, 1] + self.bearing_noise * noise.normal(key, step, row))
                out[row, 2] *= 1.0 + self.distance_noise * noise.normal(
                    key, step, CAM_DIST_BASE + row)
        return out.astype(np.float32)


#: normal-noise slots of the camera's distance noise (bearing noise uses the row number)
CAM_DIST_BASE = 1 << 18


# --- cheap sensors ----------------------------------------------------------------------------


@attrs.define(kw_only=True, slots=False)
class ContactSensor(WorldSensor):
    """Contact / bump switches: 1 when the body touches something within ``arc`` of a bearing.

    Reads 1 when, at the end of the last control period, a contact point lies within
    ``arc / 2`` of ``bearing`` (body frame). ``arc = 2 pi`` is a bumper all round (P1's BUMP
    signal, Davesne & Barret 1999, sec. 3.2), which also reads 1 when a contact began during
    the period and ended before its end; the R1's switches are at the front.
    """

    name: ClassVar[str] = "contact"

    #: centre of the sensitive arc, radians from the heading
    bearing: float = quantity(0.0, "rad")
    #: width of the sensitive arc, radians
    arc: float = quantity(2 * math.pi, "rad")

    @property
    def space(self) -> gymnasium.spaces.Discrete:
        return _space_cache(self, lambda: gymnasium.spaces.Discrete(2))

    def read(self, robot: RobotHandle) -> int:
        return int(robot.world.touched(robot.index, self.bearing, self.arc))


@attrs.define(kw_only=True, slots=False)
class FloorSensor(WorldSensor):
    """A downward reflectance sensor: darkness of the floor under ``mount``, 0 .. 1.

    P2's R1 robots detect the forbidden dark tiles this way; "sensor noise enabled them to
    occasionally enter those areas nonetheless" (Michaud & Mataric 1998, sec. 4.3), hence
    Gaussian noise of ``noise_sd``.
    """

    name: ClassVar[str] = "floor_darkness"

    #: sensor position in the body frame, metres
    mount: tuple[float, float] = (0.0, 0.0)
    noise_sd: float = quantity(0.05, "m")

    @property
    def space(self) -> gymnasium.spaces.Box:
        return _space_cache(self, lambda: gymnasium.spaces.Box(0.0, 1.0, (1,), np.float32))

    def read(self, robot: RobotHandle) -> np.ndarray:
        world = robot.world
        x, y, th = world.pose_tuple(robot.index)
        mx, my = self.mount
        c, s = math.cos(th), math.sin(th)
        v = world.darkness_at(x + c * mx - s * my, y + s * mx + c * my)
        v += self.noise_sd * noise.normal(self.noise_key(robot), world.steps, 0)
        return np.array([min(1.0, max(0.0, v))], dtype=np.float32)


@attrs.define(kw_only=True, slots=False)
class GoalBearingSensor(WorldSensor):
    """Bearing and distance to a goal: ``(alpha, distance)``.

    ``alpha`` is the angle between the heading and the direction of the goal, counter-clockwise
    positive, known exactly as in Davesne & Barret (1999, sec. 3.1: "the absolute coordinates
    of both the goal and the robot are supposed to be precisely known at each time"). The goal
    is the centre of the floor region ``goal`` (a region name, or the first region of kind
    ``"goal"`` when no region has that name); in an arena with neither the reading is
    ``(0, inf)``: no direction, infinitely far.
    """

    name: ClassVar[str] = "goal_bearing"

    goal: str = "goal"

    @property
    def space(self) -> gymnasium.spaces.Box:
        return _space_cache(self, lambda: gymnasium.spaces.Box(
            np.array([-math.pi, 0.0], np.float32), np.array([math.pi, np.inf], np.float32),
            dtype=np.float32))

    def read(self, robot: RobotHandle) -> np.ndarray:
        world = robot.world
        goal = world.goal_point(self.goal)
        if goal is None:
            return np.array([0.0, np.inf], dtype=np.float32)
        gx, gy = goal
        x, y, th = world.pose_tuple(robot.index)
        alpha = models.wrap_angle(math.atan2(gy - y, gx - x) - th)
        return np.array([alpha, math.hypot(gx - x, gy - y)], dtype=np.float32)


@attrs.define(kw_only=True, slots=False)
class OdometrySensor(WorldSensor):
    """Dead reckoning: the pose ``(x, y, theta)`` integrated from noisy wheel travel.

    Each control period the true travel and rotation of the body are measured with relative
    Gaussian errors of ``distance_noise`` and ``rotation_noise`` and integrated from the start
    pose, so the estimate drifts as real odometry does. ``theta`` is wrapped to [-pi, pi).
    """

    name: ClassVar[str] = "odometry"
    #: the world integrates this sensor's estimate every period (``World`` tests this flag
    #: rather than the class, so that the world imports no sensor module)
    dead_reckoning: ClassVar[bool] = True

    distance_noise: float = quantity(0.02, "m")
    rotation_noise: float = 0.02

    @property
    def space(self) -> gymnasium.spaces.Box:
        return _space_cache(self, lambda: gymnasium.spaces.Box(
            np.array([-np.inf, -np.inf, -math.pi], np.float32),
            np.array([np.inf, np.inf, math.pi], np.float32), dtype=np.float32))

    def read(self, robot: RobotHandle) -> np.ndarray:
        x, y, th = robot.world.odometry(robot.index, self)
        return np.array([x, y, models.wrap_angle(th)], dtype=np.float32)
