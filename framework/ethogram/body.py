"""The Body contract: a robot's geometry, actuators and sensor mounts.

A body is a description, not a simulation: the physics world builds its bodies from it, and a
controller never needs it. Units are metres, seconds and radians.

A body also says what scenes may ask of it, so that a scene never special-cases a body by
name: the behaviors it offers as discrete actions (:attr:`Body.repertoire`, for a scene made
with ``action_type="behavior"``) and what it is for (:attr:`Body.roles`, e.g. ``"forager"``
in the foraging scene). A robot spec may override both (``[robot] repertoire``, ``roles``).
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
        repertoire: behavior registry names a scene offers as this body's discrete actions
            with ``action_type="behavior"`` (in this order); empty: none.
        roles: what the body is for, in scenes that ask; the foraging scene gives a
            ``"forager"`` its block-in-front memory (it needs a ``camera`` with ``block`` and
            ``home`` rows).
    """

    name: ClassVar[str]
    repertoire: ClassVar[tuple[str, ...]] = ()
    roles: ClassVar[frozenset[str]] = frozenset()

    #: radius of the bounding circle of the footprint, metres
    radius: float
    #: distance between the wheels, metres
    wheel_base: float
    #: top wheel speed, metres per second
    max_wheel_speed: float

    @abc.abstractmethod
    def sensors(self) -> Mapping[str, Sensor]:
        """The mounted sensors, by observation key, attached ones included. Same keys on
        every call."""

    def attach(self, key: str, sensor: Sensor) -> None:
        """Mount one more sensor, read under observation key ``key`` (a robot spec's
        ``[sensors.<key>]``). Where it sits on the body is the sensor's own parameter
        (``mount`` / ``mounts`` for the 2-D world's sensors).

        Raises:
            ValueError: ``key`` is taken, or this body takes no extra sensors (the default;
                a body that keeps its sensors in a dict supports it in two lines).
        """
        raise ValueError(f"{key}: body {type(self).__name__} takes no extra sensors")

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
