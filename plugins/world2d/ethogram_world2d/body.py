"""What the world needs to know about a differential-drive body beyond the kernel's ``Body``.

The kernel's :class:`ethogram.Body` gives radius, wheel base, top wheel speed and the mounted
sensors. A physical world also needs a mass, a motor force, a footprint, wheel noise and, for
P2's Pioneer, the sense-act latency and control freezes. :class:`DriveBody` adds these as
attrs fields with defaults, so a body plugin subclasses it and a robot spec may override any
of them; a third-party ``Body`` that does not subclass it still works — the world reads the
same attributes with :func:`drive_params` and falls back to the defaults below.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import attrs

from ethogram import Body, Sensor
from ethogram.params import quantity

__all__ = ["DriveBody", "DriveParams", "drive_params"]

#: m/s^2 the motors give the bare robot when a body declares no motor force: top speed within
#: a few hundredths of a second, and enough force to push a block of a tenth of its mass
DEFAULT_ACCELERATION = 10.0


@attrs.frozen
class DriveParams:
    """The physical parameters the world builds a robot from (see :class:`DriveBody`)."""

    radius: float
    wheel_base: float
    max_wheel_speed: float
    mass: float
    motor_force: float
    motor_torque: float
    footprint: tuple[tuple[float, float], ...]
    low_parts: tuple[tuple[tuple[float, float], ...], ...]
    wheel_noise: float
    latency: float
    freeze_rate: float
    freeze_duration: float
    color: tuple[int, int, int]
    camera_class: str


def drive_params(body: Body) -> DriveParams:
    """Read a body's physical parameters, with defaults for what it does not declare."""
    radius = float(body.radius)
    mass = float(getattr(body, "mass", 1.0))
    return DriveParams(
        radius=radius,
        wheel_base=float(body.wheel_base),
        max_wheel_speed=float(body.max_wheel_speed),
        mass=mass,
        motor_force=float(getattr(body, "motor_force", 0.0) or DEFAULT_ACCELERATION * mass),
        motor_torque=float(getattr(body, "motor_torque", 0.0)
                           or DEFAULT_ACCELERATION * mass * radius),
        footprint=tuple(tuple(map(float, p)) for p in getattr(body, "footprint", ()) or ()),
        low_parts=tuple(tuple(tuple(map(float, p)) for p in part)
                        for part in getattr(body, "low_parts", ()) or ()),
        wheel_noise=float(getattr(body, "wheel_noise", 0.0)),
        latency=float(getattr(body, "latency", 0.0)),
        freeze_rate=float(getattr(body, "freeze_rate", 0.0)),
        freeze_duration=float(getattr(body, "freeze_duration", 1.0)),
        color=tuple(getattr(body, "color", (70, 110, 200))),
        camera_class=str(getattr(body, "camera_class", "robot")),
    )


#: the longest sense-act latency a body may have, seconds: the world queues the commands of
#: every control period of it (a latency of 10**9 s asked for 298 GiB)
MAX_LATENCY = 60.0

@attrs.define(kw_only=True)
class DriveBody(Body):
    """Base class of world2d bodies: a differential-drive robot with its physical parameters.

    Subclasses set ``name``, override the field defaults and implement :meth:`make_sensors`.
    The sensors are built once per body instance, so :meth:`sensors` returns the same objects
    (and the same keys) on every call.
    """

    name: ClassVar[str]

    #: radius of the bounding circle of the footprint, metres
    radius: float = quantity(0.1, "m")
    #: distance between the wheels, metres
    wheel_base: float = quantity(0.15, "m")
    #: top wheel speed, metres per second
    max_wheel_speed: float = quantity(0.3, "m/s")
    #: kilograms
    mass: float = quantity(1.0, "kg")
    #: largest force the wheels exert on the floor, newtons (0: DEFAULT_ACCELERATION times the mass)
    motor_force: float = 0.0
    #: largest torque the wheels exert, N m (0: motor_force times radius)
    motor_torque: float = 0.0
    #: convex polygon of the footprint in the body frame (x forward), metres; empty: a circle
    footprint: tuple[tuple[float, float], ...] = ()
    #: convex polygons in the body frame mounted below the sensors' plane (a bumper, a plough):
    #: they collide with walls, blocks and robots like the footprint, but range sensors and
    #: cameras look over them, so they are not part of any sensor's geometry; massless
    low_parts: tuple[tuple[tuple[float, float], ...], ...] = ()
    #: standard deviation of the multiplicative noise on each wheel speed, per control cycle
    wheel_noise: float = 0.02
    #: seconds between a command and its effect on the wheels (rounded to control periods)
    latency: float = quantity(0.0, "s")
    #: expected control freezes per second (during one the last command keeps running)
    freeze_rate: float = 0.0
    #: seconds a control freeze lasts
    freeze_duration: float = quantity(1.0, "s")
    #: RGB colour for rendering
    color: tuple[int, int, int] = (70, 110, 200)
    #: the class other robots' colour cameras report this robot as
    camera_class: str = "robot"
    _sensors: dict[str, Sensor] | None = attrs.field(default=None, init=False, repr=False)

    def __attrs_post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Raise ``ValueError('<field>: ...')`` for a parameter no robot can have.

        Subclasses that redefine a field keep this check (attrs drops a base field's
        validators when a subclass redefines the field); one with checks of its own calls
        ``super().check()``.
        """
        for field in ("radius", "wheel_base", "max_wheel_speed", "mass"):
            value = getattr(self, field)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{field}: must be a positive number, got {value!r}")
        for field in ("motor_force", "motor_torque", "wheel_noise", "latency", "freeze_rate",
                      "freeze_duration"):
            value = getattr(self, field)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{field}: must be a non-negative number, got {value!r}")
        if self.latency > MAX_LATENCY:
            raise ValueError(f"latency: {self.latency} s is more than the {MAX_LATENCY:g} s a "
                             f"body may lag (the command queue holds every control period of "
                             f"it); the Pioneer body lags 0.2 s")
        color = tuple(self.color)
        if len(color) != 3 or not all(isinstance(c, int) and not isinstance(c, bool)
                                      and 0 <= c <= 255 for c in color):
            raise ValueError(f"color: must be three integers 0..255 (red, green, blue), got "
                             f"{list(color)!r}")
        self.color = color
        reach = max((math.hypot(x, y) for x, y in self.footprint), default=0.0)
        if reach > self.radius + 1e-9:
            raise ValueError(f"radius: {self.radius} m is smaller than the footprint, which "
                             f"reaches {reach:.3f} m from the centre; give radius >= "
                             f"{reach:.3f} or a smaller footprint")

    def make_sensors(self) -> Mapping[str, Sensor]:
        """The mounted sensors, by observation key (called once)."""
        return {}

    def sensors(self) -> Mapping[str, Sensor]:
        if self._sensors is None:
            self._sensors = dict(self.make_sensors())
        return self._sensors

    def attach(self, key: str, sensor: Sensor) -> None:
        """Mount one more sensor under observation key ``key`` (its placement is its own
        ``mount`` / ``mounts`` parameter, in this body's frame)."""
        sensors = self.sensors()
        if key in sensors:
            raise ValueError(f"{key}: body {self.name!r} already has a sensor {key!r} "
                             f"({type(sensors[key]).__name__}); choose another key")
        if not isinstance(sensor, Sensor):
            raise ValueError(f"{key}: {sensor!r} is not a Sensor")
        sensors[key] = sensor

    def describe(self) -> dict[str, Any]:
        """Plain data describing the body (for documentation and run metadata)."""
        return {
            "name": self.name, "radius": self.radius, "wheel_base": self.wheel_base,
            "max_wheel_speed": self.max_wheel_speed, "mass": self.mass,
            "sensors": {k: type(s).__name__ for k, s in self.sensors().items()},
        }
