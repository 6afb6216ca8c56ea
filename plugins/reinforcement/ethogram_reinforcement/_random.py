"""Uniform draws for the decision path, in batches.

A scalar ``Generator.random()`` costs about a microsecond — as much as the rest of a tabular
decision. :class:`UniformStream` draws 256 at a time and hands them out one by one; its state
(the generator's state plus the unused draws) is plain data, so a restored learner continues
with exactly the same numbers.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["UniformStream"]

BATCH = 256


class UniformStream:
    """``random()`` like a ``numpy.random.Generator``, from batches of its draws."""

    __slots__ = ("generator", "_buffer", "_next")

    def __init__(self, generator: np.random.Generator | None = None) -> None:
        self.generator = np.random.default_rng() if generator is None else generator
        self._buffer: list[float] = []
        self._next = 0

    def random(self) -> float:
        """A uniform draw in [0, 1)."""
        i = self._next
        if i >= len(self._buffer):
            self._buffer = self.generator.random(BATCH).tolist()
            i = 0
        self._next = i + 1
        return self._buffer[i]

    def state(self) -> dict[str, Any]:
        """Plain data: the generator's state and the draws not yet handed out."""
        return {"generator": self.generator.bit_generator.state,
                "buffer": self._buffer[self._next:]}

    def load(self, state: Mapping[str, Any]) -> None:
        """Restore what :meth:`state` returned."""
        self.generator.bit_generator.state = state["generator"]
        self._buffer = [float(v) for v in state["buffer"]]
        self._next = 0
