"""The Sensor contract: a named reading with a Gymnasium space.

The kernel does not know worlds: ``read`` receives whatever handle the scene passes for the
robot that carries the sensor. Scenes with many robots are free to compute all readings of a
sensor type in one batched call (see ``world2d``) as long as the values equal what ``read``
returns — the per-sensor path is the reference the fast path is tested against.
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar

import gymnasium
import numpy as np

from ethogram.copyable import KeepsState

__all__ = ["Sensor"]


class Sensor(KeepsState, abc.ABC):
    """Base class of every sensor model.

    Class attributes a subclass sets:
        name: the registry name.
    """

    name: ClassVar[str]

    @property
    @abc.abstractmethod
    def space(self) -> gymnasium.spaces.Space:
        """The space of the readings. Must return the same object on every call."""

    def reset(self, rng: np.random.Generator) -> None:  # noqa: B027 - optional hook
        """Re-seed the noise model at the start of a trial."""

    @abc.abstractmethod
    def read(self, robot: Any) -> Any:
        """The current reading for ``robot`` (a scene-specific handle); an element of ``space``."""
