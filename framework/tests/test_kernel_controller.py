"""The control cycle: activation, timed alternatives, decision points, trace, state."""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np
import pytest

from ethogram import (OBSERVE, Behavior, BehaviorKind, Command, Controller, DecisionPoint,
                      Hierarchy, Subsumption)
from ethogram.behavior import always_applicable
from ethogram.learners import RandomChoice

from .conftest import Avoid, Forward, Rest, Seek, Wiggle


def make(when="maintenance", options=(OBSERVE, "rest", "wiggle"), seed=0):
    behaviors = {"avoid": Avoid(), "rest": Rest(), "seek": Seek(), "wiggle": Wiggle(),
                 "forward": Forward()}
    c = Controller(behaviors, Subsumption(layers=list(behaviors)),
                   [DecisionPoint("pick", RandomChoice(), options, when)], control_period=0.1)
    c.reset(seed)
    return c


def test_task_behavior_drives_when_nothing_else_wants_control():
    c = make()
    assert c.act({"near": 1.0}) == Command(0.2, 0.2)
    assert (c.trace.behavior, c.trace.symbol, c.trace.kind) == ("forward", "S", BehaviorKind.TASK)
    assert c.trace.active == ("seek", "forward")


def test_maintenance_takes_over_and_opens_a_decision_point():
    c = make()
    c.act({"near": 1.0})
    c.act({"near": 0.1})
    assert c.trace.behavior == "avoid"
    assert [ch.learner for ch in c.trace.choices] == ["pick"]
    c.act({"near": 0.1})
    assert c.trace.choices == ()  # still in avoidance: no new decision


def test_alternative_runs_for_its_preset_time():
    c = make(when="cycle", options=("rest",))
    ran = []
    for _ in range(8):
        c.act({"near": 1.0})
        ran.append(c.trace.behavior)
    # chosen every cycle, so rest keeps control; check the timer itself with activate()
    assert set(ran) == {"rest"}
    c = make(options=("rest",))
    c.activate("rest")  # 0.5 s at 0.1 s per cycle = 5 cycles
    ran = []
    for _ in range(7):
        c.act({"near": 1.0})
        ran.append(c.trace.behavior)
    assert ran == ["rest"] * 5 + ["forward"] * 2


def test_idle_decision_point_asks_only_when_nothing_runs():
    c = make(when="idle", options=("rest",))
    asked = 0
    for _ in range(12):
        c.act({"near": 1.0})
        asked += len(c.trace.choices)
    assert asked == 3  # cycles 0, 5 and 10: rest runs for 5 cycles after each


def test_same_seed_same_choices():
    def run(seed):
        c = make(seed=seed)
        out = []
        for i in range(200):
            c.act({"near": 0.1 if i % 7 == 0 else 1.0})
            out.append(c.trace.behavior)
        return out

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_state_dict_round_trip():
    c = make()
    for i in range(50):
        c.act({"near": 0.1 if i % 5 == 0 else 1.0})
    state = c.state_dict()
    d = make(seed=99)
    d.load_state_dict(state)
    assert d.state_dict() == state
    with pytest.raises(ValueError, match="unknown learners"):
        d.load_state_dict({"nobody": {}})


def test_options_must_be_behaviors():
    with pytest.raises(ValueError, match="pick.options: 'fly' is not a behavior"):
        make(options=(OBSERVE, "fly"))


def test_options_must_be_alternative_behaviors():
    with pytest.raises(ValueError, match="pick.options: 'forward' is a task behavior; a learner "
                                         "activates alternative behaviors only"):
        make(options=(OBSERVE, "forward"))


def test_stop_when_nobody_has_output():
    behaviors = {"seek": Seek()}
    c = Controller(behaviors, Subsumption(layers=["seek"]))
    c.reset(0)
    assert c.act({}) == Command(0.0, 0.0)
    assert c.trace.behavior is None and c.trace.symbol == ""


class Reconsidering(RandomChoice):
    """Chooses rest on entering avoidance, then switches to observe on its third cycle."""

    def choose(self, observation):
        self.cycles = 0
        self.last_criterion = "TM"
        return "rest"

    def reconsider(self, observation):
        self.cycles += 1
        if self.cycles == 2:
            self.last_criterion = "UO"
            return OBSERVE
        return None


def test_reconsider_replaces_the_running_activation():
    behaviors = {"avoid": Avoid(), "rest": Rest(), "forward": Forward()}
    c = Controller(behaviors, Subsumption(layers=["avoid", "rest", "forward"]),
                   [DecisionPoint("pick", Reconsidering(), (OBSERVE, "rest"), "maintenance")])
    c.reset(0)
    c.act({"near": 0.1})
    assert [(ch.option, ch.criterion) for ch in c.trace.choices] == [("rest", "TM")]
    assert c.running("rest")
    c.act({"near": 0.1})
    assert c.trace.choices == () and c.running("rest")
    c.act({"near": 0.1})
    assert [(ch.option, ch.criterion) for ch in c.trace.choices] == [(OBSERVE, "UO")]
    assert not c.running("rest")
    c.act({"near": 1.0})
    assert c.trace.behavior == "forward"


@attrs.define
class Gated(Behavior):
    """An alternative behavior with its own activation condition (asked every cycle)."""

    name: ClassVar[str] = "gated"
    symbol: ClassVar[str] = "G"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    duration: float | None = 0.3

    def applicable(self, observation):
        return observation.get("near", 1.0) > 0.3

    def command(self, observation):
        return Command(0.1, 0.0)


def test_always_applicable_means_the_default_activation_condition():
    assert always_applicable(Forward()) and always_applicable(Rest())
    assert not always_applicable(Avoid()) and not always_applicable(Gated())


def _repertoire():
    return {"avoid": Avoid(), "gated": Gated(), "rest": Rest(), "seek": Seek(),
            "wiggle": Wiggle(), "forward": Forward()}


@pytest.mark.parametrize("arbiter", ["subsumption", "hierarchy"])
def test_active_behaviors_follow_the_contract_whatever_the_fast_path_skips(arbiter):
    """trace.active is every behavior whose condition holds (an alternative one only while its
    activation runs), asked as the contract says, though the controller skips the calls whose
    answer is known (default ``applicable``) — with and without proposals."""
    behaviors = _repertoire()
    if arbiter == "subsumption":
        arb = Subsumption(layers=list(behaviors))
    else:
        arb = Hierarchy(root="top", tasks={"top": {"choices": list(behaviors)}})
    c = Controller(behaviors, arb,
                   [DecisionPoint("pick", RandomChoice(), (OBSERVE, "rest", "wiggle", "gated"),
                                  "maintenance")])
    c.reset(5)
    rng = np.random.default_rng(5)
    seen = set()
    for _ in range(300):
        obs = {"near": float(rng.uniform(0, 1)), "seen": bool(rng.integers(2))}
        expected = tuple(n for n, b in behaviors.items()
                         if (b.kind is not BehaviorKind.ALTERNATIVE or c.running(n))
                         and b.applicable(obs))
        c.act(obs)
        assert c.trace.active == expected
        seen.add(expected)
    assert len(seen) >= 4  # alternatives ran and the conditions switched
