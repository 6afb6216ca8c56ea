"""The kernel's own learners: baselines every comparison needs.

``random_choice`` picks uniformly among its options at every decision point. It is the
"choosing alternative behaviors at random" baseline of the behavior-history comparison, and a
minimal, complete example of the learner protocol.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram.learner import Learner

__all__ = ["RandomChoice"]


@attrs.define
class RandomChoice(Learner):
    """Chooses uniformly at random among its options; learns nothing but counts its choices."""

    name: ClassVar[str] = "random_choice"

    _rng: np.random.Generator = attrs.field(init=False, factory=np.random.default_rng)
    #: how often each option was chosen over the run
    counts: dict[str, int] = attrs.field(init=False, factory=dict)

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self.counts = {}

    def choose(self, observation: Mapping[str, Any]) -> str:
        option = self.options[int(self._rng.integers(len(self.options)))]
        self.counts[option] = self.counts.get(option, 0) + 1
        self.last_criterion = "random"
        return option

    def state_dict(self) -> dict[str, Any]:
        return {"counts": dict(self.counts), "rng": self._rng.bit_generator.state}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.counts = {str(k): int(v) for k, v in state["counts"].items()}
        self._rng.bit_generator.state = state["rng"]

    def describe(self) -> str:
        total = sum(self.counts.values())
        parts = [f"{o}: {self.counts.get(o, 0)}" for o in getattr(self, "options", ())]
        return f"random choice, {total} decisions ({', '.join(parts)})"
