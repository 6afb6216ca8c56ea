"""Touch whiskers, as a range sensor of the 2-D world.

Subclassing :class:`ethogram_world2d.RangeSensor` gets the sensor into the world's batched
ray kernel: the world casts its rays with every other robot's and hands :meth:`respond` the
nearest echo per whisker. ``read`` (the reference path) comes with the base class.
"""

from typing import ClassVar

import attrs
import gymnasium
import numpy as np
from ethogram_world2d import RangeSensor


@attrs.define(kw_only=True, slots=False)
class Whisker(RangeSensor):
    """Whiskers: each reads 1.0 while something is within ``length`` metres along it, else 0.

    Placement is the ``mounts`` parameter: ``[x, y, angle]`` per whisker in the body frame
    (metres, radians, x forward).
    """

    name: ClassVar[str] = "whisker"

    mounts: tuple[tuple[float, float, float], ...] = ((0.1, 0.05, 0.5), (0.1, -0.05, -0.5))
    #: whisker length, metres
    length: float = 0.1

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if not self.length > 0:
            raise ValueError(f"length: must be a positive number of metres, got {self.length}")
        self._space = gymnasium.spaces.Box(0.0, 1.0, shape=(len(self.mounts),),
                                           dtype=np.float32)

    @property
    def max_range(self) -> float:
        return self.length

    @property
    def space(self) -> gymnasium.spaces.Box:
        return self._space

    def respond(self, distances, key, step):
        return np.array([0.0 if d is None else 1.0 for d in distances], dtype=np.float32)
