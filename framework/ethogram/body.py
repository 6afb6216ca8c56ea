"""The Body contract: a robot's geometry, actuators and sensor mounts.

A body is a description, not a simulation: the physics world builds its bodies from it, and a
controller never needs it. Units are metres, seconds and radians.
"""

from __future__ import annotations

import abc
from collections.abc import Mapping
from typing import ClassVar

import gymnasium
import numpy as np

from ethogram.copyable import KeepsState
from ethogram.sensor import Sensor

__all__ = ["Body"]


class Body(KeepsState, abc.ABC):
    """Base class of every robot body (differential drive).

    Class attributes a subclass sets:
        name: the registry name.
    """

    name: ClassVar[str]

    #: radius of the bounding circle of the footprint, metres
    radius: float
    #: distance between the wheels, metres
    wheel_base: float
    #: top wheel speed, metres per second
    max_wheel_speed: float

    @abc.abstractmethod
    def sensors(self) -> Mapping[str, Sensor]:
        """The mounted sensors, by observation key. Same keys on every call."""

    @property
    def action_space(self) -> gymnasium.spaces.Box:
        """Wheel speeds (left, right) in m/s, bounded by :attr:`max_wheel_speed`.

        A new object per call: scenes build their spaces once and hand out the same ones.
        """
        v = float(self.max_wheel_speed)
        return gymnasium.spaces.Box(-v, v, shape=(2,), dtype=np.float32)

    @property
    def observation_space(self) -> gymnasium.spaces.Dict:
        """A Dict of the sensors' spaces, by observation key (a new object per call)."""
        return gymnasium.spaces.Dict({k: s.space for k, s in self.sensors().items()})
