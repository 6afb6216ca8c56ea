"""ControllerBatch: many controllers in one call give what each controller gives alone."""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np
import pytest

from ethogram import (OBSERVE, Behavior, BehaviorKind, Command, Controller, DecisionPoint,
                      Subsumption)
from ethogram.batch import BehaviorBatch, ControllerBatch, row_view, same_parameters, take
from ethogram.errors import ConformanceError
from ethogram.learners import RandomChoice
from ethogram.testing import check_behavior_batch

from .conftest import Forward, Rest, Seek


@attrs.define
class Dodge(Behavior):
    """A manoeuvre with state and a random side, batched below."""

    name: ClassVar[str] = "dodge"
    symbol: ClassVar[str] = "A"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE
    threshold: float = 0.4
    _left: int = attrs.field(init=False, default=0)
    _side: float = attrs.field(init=False, default=1.0)
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))

    def reset(self, rng):
        self._rng, self._left, self._side = rng, 0, 1.0

    def applicable(self, observation):
        if self._left > 0:
            self._left -= 1
            return True
        if float(observation["near"]) < self.threshold:
            self._side = 1.0 if self._rng.random() < 0.5 else -1.0
            self._left = 3
            return True
        return False

    def command(self, observation):
        return Command(-0.1 * self._side, 0.1 * self._side)

    @classmethod
    def batched(cls, behaviors):
        return DodgeBatch(behaviors) if same_parameters(behaviors) else None

    @classmethod
    def example_observations(cls, rng):
        return [{"near": np.float32(x)} for x in rng.uniform(0, 1, 40)]


class DodgeBatch(BehaviorBatch):
    def load(self):
        self.left = np.array([b._left for b in self.behaviors])
        self.side = np.array([b._side for b in self.behaviors])

    def store(self):
        for b, left, side in zip(self.behaviors, self.left.tolist(), self.side.tolist(),
                                 strict=True):
            b._left, b._side = left, side

    def applicable(self, observations, rows):
        running = self.left[rows] > 0
        self.left[rows[running]] -= 1
        rest = rows[~running]
        start = rest[observations["near"][rest].astype(np.float64)
                     < self.behaviors[0].threshold]
        for r in start.tolist():
            self.side[r] = 1.0 if self.behaviors[r]._rng.random() < 0.5 else -1.0
        self.left[start] = 3
        return running | np.isin(rows, start)

    def command(self, observations, rows):
        side = self.side[rows]
        return np.stack((-0.1 * side, 0.1 * side), axis=1), np.ones(len(rows), dtype=bool)


def robot(seed, *, learner=False, threshold=0.4):
    behaviors = {"dodge": Dodge(threshold=threshold), "rest": Rest(), "seek": Seek(),
                 "forward": Forward()}
    points = [DecisionPoint("pick", RandomChoice(), (OBSERVE, "rest"))] if learner else []
    c = Controller(behaviors, Subsumption(layers=list(behaviors)), points)
    c.reset(seed)
    return c


def observations(rng, n, cycles):
    """Per cycle, per robot: near (float32) and seen (0/1), as arrays and as dicts."""
    for _ in range(cycles):
        near = rng.uniform(0, 1, n).astype(np.float32)
        seen = (rng.random(n) < 0.3).astype(np.int64)
        yield {"near": near, "seen": seen}


@pytest.mark.parametrize(("mixed", "table"), [(False, True), (True, True), (False, False)])
def test_a_batch_commands_what_each_controller_commands_alone(mixed, table, monkeypatch):
    """(table: a group's winners looked up in a table by pattern; else, for many behaviors,
    in a dict through numpy.unique)"""
    import ethogram.batch

    if not table:
        monkeypatch.setattr(ethogram.batch, "TABLE_BITS", 0)
    n = 12
    def make(s):
        return robot(s, learner=mixed and s % 4 == 0,
                     threshold=0.3 if mixed and s % 5 == 0 else 0.4)

    alone = [make(s) for s in range(n)]
    batched = [make(s) for s in range(n)]
    alone[3].activate("rest")  # a running activation is carried into the batch
    batched[3].activate("rest")
    batch = ControllerBatch(batched, min_group=2)
    assert all((g._table is not None) is table for g in batch.groups)
    # mixed: learners at 0, 4, 8 (stepped alone), thresholds that differ (dodge one by one)
    assert sum(len(g.controllers) for g in batch.groups) + len(batch.alone) == n
    assert len(batch.alone) == (3 if mixed else 0)
    kinds = {type(b).__name__ for g in batch.groups for b in g.batches}
    assert ("DodgeBatch" in kinds) is not mixed and ("_OneByOne" in kinds)
    rng = np.random.default_rng(7)
    for obs in observations(rng, n, 60):
        expected = np.array([c.act(row_view(obs, r)) for r, c in enumerate(alone)])
        got = batch.act(obs)
        assert np.array_equal(got, expected)
        assert batch.winners() == [c.trace.behavior for c in alone]
    batch.sync()
    for a, b in zip(alone, batched, strict=True):
        assert (b.cycle, b._previous, b._timers) == (a.cycle, a._previous, a._timers)
        assert (b.trace.cycle, b.trace.behavior, b.trace.symbol, b.trace.kind, b.trace.active,
                b.trace.decision) == (a.trace.cycle, a.trace.behavior, a.trace.symbol,
                                      a.trace.kind, a.trace.active, a.trace.decision)
        assert (b.behaviors["dodge"]._left, b.behaviors["dodge"]._side) == (
            a.behaviors["dodge"]._left, a.behaviors["dodge"]._side)
    # after sync each controller goes on alone exactly as its twin
    obs = next(observations(rng, n, 1))
    for r, (a, b) in enumerate(zip(alone, batched, strict=True)):
        assert a.act(row_view(obs, r)) == b.act(row_view(obs, r))


def test_a_behavior_without_a_batch_is_asked_robot_by_robot_on_its_row():
    seen = []

    @attrs.define
    class Look(Behavior):
        name: ClassVar[str] = "look"
        symbol: ClassVar[str] = "L"
        kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

        def applicable(self, observation):
            seen.append(float(observation["near"]))
            return True

        def command(self, observation):
            return None

    cs = [Controller({"look": Look(), "forward": Forward()},
                     Subsumption(layers=["look", "forward"])) for _ in range(3)]
    batch = ControllerBatch(cs, min_group=1)
    out = batch.act({"near": np.array([0.1, 0.2, 0.3], dtype=np.float32)})
    assert np.array_equal(out, [[0.2, 0.2]] * 3)
    assert seen == pytest.approx([0.1, 0.2, 0.3])
    assert batch.winners() == ["forward"] * 3


def test_begin_trial_goes_through_every_controller():
    cs = [robot(s) for s in range(4)]
    batch = ControllerBatch(cs, min_group=1)
    batch.act({"near": np.zeros(4, np.float32), "seen": np.zeros(4, np.int64)})
    batch.begin_trial(0)
    assert all(c.cycle == 0 and c._previous is None for c in cs)
    assert all(c.behaviors["dodge"]._left == 0 for c in cs)
    assert batch.groups[0].winners.tolist() == [-1] * 4


def test_small_groups_are_stepped_alone():
    cs = [robot(s) for s in range(5)]
    batch = ControllerBatch(cs)  # fewer than MIN_GROUP: numpy would cost more than it saves
    assert not batch.groups and [r for r, _ in batch.alone] == list(range(5))
    obs = {"near": np.full(5, 0.9, np.float32), "seen": np.zeros(5, np.int64)}
    assert np.array_equal(batch.act(obs), [[0.2, 0.2]] * 5)


def test_the_conformance_check_holds_a_batch_to_its_instances():
    check_behavior_batch(Dodge)  # the batch above: the same as the instances
    check_behavior_batch(Forward)  # no batched implementation: nothing to hold

    class Sloppy(DodgeBatch):  # forgets that the manoeuvre lasts four cycles
        def applicable(self, observations, rows):
            on = super().applicable(observations, rows)
            self.left[rows] = 0
            return on

    @attrs.define
    class SloppyDodge(Dodge):
        @classmethod
        def batched(cls, behaviors):
            return Sloppy(behaviors)

    with pytest.raises(ConformanceError, match="batched applicable"):
        check_behavior_batch(SloppyDodge)


def test_take_is_indexing_without_the_copy_of_every_row():
    array = np.arange(24, dtype=np.float32).reshape(6, 2, 2)
    assert take(array, np.arange(6)) is array
    for rows in ([0, 2, 5], [], [4]):
        rows = np.array(rows, dtype=np.intp)
        got = take(array, rows)
        assert got.shape == array[rows].shape and np.array_equal(got, array[rows])
