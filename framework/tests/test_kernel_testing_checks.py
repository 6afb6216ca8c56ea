"""``ethogram.testing.check_arbiter`` fails an arbiter that hides who it suppressed."""

from __future__ import annotations

from typing import ClassVar

import pytest

from ethogram import Arbiter, Decision, Suppression, hookimpl
from ethogram.errors import ConformanceError
from ethogram.testing import _dummy_behaviors, check_arbiter, check_registered


class FirstProposer(Arbiter):
    """Gives control to the first behavior (in bound order) that proposes."""

    name: ClassVar[str] = "first_proposer"

    def __init__(self, honest: bool = True) -> None:
        self.honest = honest

    def select(self, observation, active, proposals):
        proposers = [n for n, p in zip(self.order, proposals) if p is not None]
        if not proposers:
            return Decision(None)
        winner, *losers = proposers
        if not self.honest:
            return Decision(winner)
        return Decision(winner, tuple(Suppression(n, winner, "priority") for n in losers))

    @classmethod
    def conformance_case(cls):
        return cls(honest=False), _dummy_behaviors(), [{}]


def test_an_arbiter_that_omits_the_suppressed_fails():
    with pytest.raises(ConformanceError, match=r"first_proposer: winner '\w', yet \[.*\] proposed "
                                               r"and were not recorded in Decision.suppressed"):
        check_arbiter(FirstProposer(honest=False), _dummy_behaviors())


def test_the_honest_arbiter_passes():
    check_arbiter(FirstProposer(), _dummy_behaviors())


@pytest.mark.parametrize("lie, message", [
    (lambda w, names: (Suppression(w, w, "priority"),), "is also recorded as suppressed"),
    (lambda w, names: (Suppression(names[-1], w, "outvoted"),), "is not one of"),
])
def test_wrong_suppression_records_fail(lie, message):
    class Liar(FirstProposer):
        def select(self, observation, active, proposals):
            names = [n for n, p in zip(self.order, proposals) if p is not None]
            if len(names) < 2:
                return super().select(observation, active, proposals)
            return Decision(names[0], lie(names[0], names))

    with pytest.raises(ConformanceError, match=message):
        check_arbiter(Liar(), _dummy_behaviors())


def test_check_registered_uses_the_conformance_case(ethogram_pm):
    class Plugin:
        @staticmethod
        @hookimpl
        def ethogram_register_arbiters(registry):
            registry.add(FirstProposer)

    ethogram_pm.add_plugin(Plugin(), "first")
    with pytest.raises(ConformanceError, match="not recorded in Decision.suppressed"):
        check_registered(ethogram_pm, "arbiter", "first_proposer")
