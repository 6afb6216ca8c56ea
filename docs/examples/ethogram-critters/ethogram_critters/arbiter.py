"""``first_active``: fixed priority by a list of behavior names.

The first behavior in ``priority`` with a command wins; every other behavior that proposed one is
recorded as suppressed by the winner (``Decision.suppressed``), which is what learners and the
trace read. Decisions are cached per pattern of proposals, so a control cycle allocates
nothing.
"""

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
from ethogram import Arbiter, Decision, Suppression


@attrs.define
class FirstActive(Arbiter):
    """The first behavior of ``priority`` (highest priority first) with a command wins."""

    name: ClassVar[str] = "first_active"

    #: behavior names, highest priority first; empty: the robot spec's behavior order
    priority: list[str] = attrs.field(factory=list)
    _names: tuple[str, ...] = attrs.field(init=False, default=())
    _ranked: tuple[int, ...] = attrs.field(init=False, default=())
    _cache: dict[tuple[bool, ...], Decision] = attrs.field(init=False, factory=dict)

    def bind(self, behaviors: Mapping[str, Any]) -> None:
        super().bind(behaviors)
        self._names = tuple(behaviors)
        order = list(self.priority) or list(self._names)
        for name in order:
            if name not in behaviors:
                raise ValueError(f"priority: {name!r} is not a behavior of this robot "
                                 f"({', '.join(self._names)})")
        if sorted(order) != sorted(self._names):
            raise ValueError(f"priority: list every behavior once ({', '.join(self._names)})")
        self._ranked = tuple(self._names.index(n) for n in order)
        self._cache = {}

    def select(self, observation: Mapping[str, Any], active: Sequence[bool],
               proposals: Sequence[Any]) -> Decision:
        key = tuple(p is not None for p in proposals)
        decision = self._cache.get(key)
        if decision is None:
            decision = self._cache[key] = self._decide(key)
        return decision

    def _decide(self, proposing: tuple[bool, ...]) -> Decision:
        first = next((i for i in self._ranked if proposing[i]), None)
        if first is None:
            return Decision(None)
        winner = self._names[first]
        suppressed = tuple(Suppression(self._names[i], winner, "priority")
                           for i in self._ranked if proposing[i] and i != first)
        return Decision(winner, suppressed)
