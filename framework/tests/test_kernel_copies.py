"""Copies of components keep their state (KeepsState), and ethogram.testing catches when not."""

from __future__ import annotations

import copy
import pickle
import types
from typing import ClassVar

import attrs
import numpy as np
import pytest

from ethogram import Behavior, BehaviorKind, Command
from ethogram.errors import ConformanceError
from ethogram.learners import RandomChoice
from ethogram.testing import check_copyable, check_learner_copyable


@attrs.define
class _SetUp(Behavior):
    """Precomputes its command in __attrs_post_init__, outside its fields (the old bug)."""

    name: ClassVar[str] = "set_up"
    symbol: ClassVar[str] = "U"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    speed: float = 0.1

    def __attrs_post_init__(self) -> None:
        self._go = Command(self.speed, self.speed)

    def command(self, observation):
        return self._go


class _Plain:
    """A base without slots, as the kernel's bases were: instances get a __dict__."""


@attrs.define
class _Lossy(_Plain):
    speed: float = 0.1

    def __attrs_post_init__(self) -> None:
        self._go = (self.speed, self.speed)


@pytest.mark.parametrize("how", [lambda o: pickle.loads(pickle.dumps(o)), copy.deepcopy],
                         ids=["pickle", "deepcopy"])
def test_set_up_state_of_a_slotted_component_survives(how):
    behavior = _SetUp(speed=0.3)
    other = how(behavior)
    assert other.command({}) == Command(0.3, 0.3)
    assert other.speed == 0.3


def test_base_class_state_survives_a_copy():
    learner = RandomChoice()
    learner.bind(("observe", "a"))
    learner.reset(np.random.default_rng(0))
    learner.choose({})
    other = pickle.loads(pickle.dumps(learner))
    assert other.options == ("observe", "a")
    assert other.last_criterion == learner.last_criterion


def test_check_copyable_names_the_lost_attributes():
    with pytest.raises(ConformanceError, match=r"attributes \['_go'\] of _Lossy are lost"):
        check_copyable(_Lossy())


@attrs.define
class _HoldsModule:
    module: object = attrs.field(factory=lambda: types)


def test_check_copyable_reports_what_does_not_pickle():
    with pytest.raises(ConformanceError, match="pickle fails: TypeError: cannot pickle 'module'"):
        check_copyable(_HoldsModule(), "holder")


class _Forgetful:
    calls = 0

    def __reduce__(self):  # a copy that forgets its count
        return (_Forgetful, ())


def test_check_copyable_compares_the_runs_of_the_copies():
    counter = _Forgetful()
    counter.calls = 3

    def run(c):
        c.calls += 1
        return c.calls

    with pytest.raises(ConformanceError, match="calls"):
        check_copyable(counter, "counter", run)


def test_check_learner_copyable_passes_a_conforming_learner():
    check_learner_copyable(RandomChoice)
