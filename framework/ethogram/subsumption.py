"""Subsumption arbitration (Brooks 1986), with the edges spelled out.

Behaviors sit in priority layers, highest first. Two kinds of edge decide who controls:

* **suppression** ``X -> Y``: when X has an output, X's command *replaces* Y's;
* **inhibition** ``X -> Y``: while X is active (with or without output), Y's output is *blocked*.

Without a ``suppress`` table every layer suppresses every layer below it: plain priority. With
one, only the listed edges suppress; among the behaviors left with an output, the highest
layer still wins (recorded as ``"priority"``), so the layer order stays the tie-breaker. P2's
designer bias ("Follow-side may subsume Homing and Searching-block; Turn-randomly may not
subsume task-behaviors", Michaud & Mataric 1998, §3) is the layer order
``... follow_side, searching_block, homing, turn_randomly ...`` — one line of a spec.

A decision depends only on which behaviors are active and which have an output, so decisions
are computed once per such pattern and cached: a control cycle allocates nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import attrs

from ethogram.arbiter import Arbiter
from ethogram.types import Command, Decision, Suppression

__all__ = ["Subsumption"]


@attrs.define
class Subsumption(Arbiter):
    """Priority layers plus explicit suppression and inhibition edges.

    Args:
        layers: behavior names, highest priority first; every bound behavior must appear once.
        suppress: ``{X: [Y, ...]}``; X's output replaces Y's. Default: each layer suppresses
            all lower layers.
        inhibit: ``{X: [Y, ...]}``; while X is active, Y's output is ignored.
    """

    name: ClassVar[str] = "subsumption"

    layers: list[str]
    suppress: dict[str, list[str]] | None = None
    inhibit: dict[str, list[str]] = attrs.field(factory=dict)

    _rank: list[int] = attrs.field(init=False, factory=list)
    _suppressors: list[tuple[int, ...]] = attrs.field(init=False, factory=list)
    _inhibitors: list[tuple[int, ...]] = attrs.field(init=False, factory=list)
    _cache: dict[int, Decision] = attrs.field(init=False, factory=dict)
    _masked_cache: dict[int, Decision] = attrs.field(init=False, factory=dict)

    @classmethod
    def conformance_case(cls):
        """An arbiter, behaviors and observations for :func:`ethogram.testing.check_arbiter`."""
        from ethogram.testing import _dummy_behaviors

        return (cls(layers=["a", "b", "c"], suppress={"a": ["c"]}, inhibit={"c": ["b"]}),
                _dummy_behaviors(), [{}])

    def bind(self, behaviors: Mapping[str, Any]) -> None:
        super().bind(behaviors)
        names = list(self.order)
        index = {n: i for i, n in enumerate(names)}
        seen = set()
        for n in self.layers:
            if n not in index:
                raise ValueError(f"layers: {n!r} is not a behavior of this robot "
                                 f"(behaviors: {', '.join(names)})")
            if n in seen:
                raise ValueError(f"layers: {n!r} appears twice")
            seen.add(n)
        missing = [n for n in names if n not in seen]
        if missing:
            raise ValueError(f"layers: behaviors {', '.join(missing)} are in no layer; "
                             f"add them to the list (highest priority first)")
        rank = {n: r for r, n in enumerate(self.layers)}
        self._rank = [rank[n] for n in names]

        def edges(table: Mapping[str, Sequence[str]] | None, key: str) -> list[tuple[int, ...]]:
            incoming: list[list[int]] = [[] for _ in names]
            for src, dsts in (table or {}).items():
                if src not in index:
                    raise ValueError(f"{key}.{src}: not a behavior of this robot")
                for dst in dsts:
                    if dst not in index:
                        raise ValueError(f"{key}.{src}: {dst!r} is not a behavior of this robot")
                    incoming[index[dst]].append(index[src])
            return [tuple(x) for x in incoming]

        if self.suppress is None:
            self._suppressors = [
                tuple(j for j in range(len(names)) if self._rank[j] < self._rank[i])
                for i in range(len(names))
            ]
        else:
            self._suppressors = edges(self.suppress, "suppress")
        self._inhibitors = edges(self.inhibit, "inhibit")
        self._cache = {}
        self._masked_cache = {}

    def batch_key(self) -> tuple[Any, ...]:
        """A decision depends on the layers, the edges and the masks only (see
        :meth:`Arbiter.batch_key <ethogram.Arbiter.batch_key>`)."""
        def edges(table: Mapping[str, Sequence[str]] | None) -> Any:
            return None if table is None else tuple(sorted((k, tuple(v)) for k, v in table.items()))

        return (tuple(self.layers), edges(self.suppress), edges(self.inhibit))

    def select(
        self,
        observation: Mapping[str, Any],
        active: Sequence[bool],
        proposals: Sequence[Command | None],
    ) -> Decision:
        key = 0
        bit = 1
        for i in range(len(proposals)):
            if active[i]:
                key |= bit
            if proposals[i] is not None:
                key |= bit << 1
            bit <<= 2
        decision = self._cache.get(key)
        if decision is None:
            decision = self._cache[key] = self._decide(active, proposals)
        return decision

    def select_masked(
        self,
        observation: Mapping[str, Any],
        active_mask: int,
        proposal_mask: int,
        lists: Callable[[int, int], tuple[list[bool], list[Command | None]]],
    ) -> Decision:
        """:meth:`select` for a caller that has bit masks of the active behaviors and of those
        with a proposal (bit ``i`` for behavior ``i``) and builds the lists only when asked:
        the controller's allocation-free fast path.
        """
        key = active_mask | (proposal_mask << len(self.order))
        decision = self._masked_cache.get(key)
        if decision is None:
            decision = self._masked_cache[key] = self._decide(*lists(active_mask, proposal_mask))
        return decision

    def _decide(self, active: Sequence[bool], proposals: Sequence[Command | None]) -> Decision:
        names = self.order
        n = len(names)
        lost: list[Suppression] = []
        candidates = []
        for i in range(n):
            if proposals[i] is None:
                continue
            inhibitor = next((j for j in self._inhibitors[i] if active[j]), None)
            if inhibitor is not None:
                lost.append(Suppression(names[i], names[inhibitor], "inhibited"))
            else:
                candidates.append(i)
        free = []
        for i in candidates:
            by = [j for j in self._suppressors[i] if j in candidates]
            if by:
                top = min(by, key=self._rank.__getitem__)
                lost.append(Suppression(names[i], names[top], "suppressed"))
            else:
                free.append(i)
        if not free:
            return Decision(None, tuple(lost))
        free.sort(key=self._rank.__getitem__)
        winner = free[0]
        lost.extend(Suppression(names[i], names[winner], "priority") for i in free[1:])
        return Decision(names[winner], tuple(lost))
