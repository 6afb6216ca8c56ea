"""Subsumption edges and hierarchical task arbitration (with P1's blame rule)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np
import pytest

from ethogram import Behavior, BehaviorKind, Command, Hierarchy, Learner, Subsumption
from ethogram.learners import RandomChoice
from ethogram.testing import check_arbiter

from .conftest import Avoid, Forward, Rest, Seek, Wiggle

GO = Command(0.2, 0.2)


def bound(arbiter, names=("avoid", "rest", "seek", "forward", "wiggle")):
    classes = {"avoid": Avoid, "rest": Rest, "seek": Seek, "forward": Forward, "wiggle": Wiggle}
    arbiter.bind({n: classes[n]() for n in names})
    return arbiter


def select(arbiter, outputs: Mapping[str, bool], active: Mapping[str, bool] | None = None):
    names = arbiter.order
    act = [bool((active or outputs).get(n, False)) for n in names]
    props = [GO if outputs.get(n) else None for n in names]
    return arbiter.select({}, act, props)


def test_plain_priority_without_edges():
    arb = bound(Subsumption(layers=["avoid", "rest", "seek", "forward", "wiggle"]))
    d = select(arb, {"seek": True, "forward": True, "wiggle": True})
    assert d.winner == "seek"
    assert {(s.behavior, s.by, s.how) for s in d.suppressed} == {
        ("forward", "seek", "suppressed"), ("wiggle", "seek", "suppressed")}


def test_p2_designer_bias_is_the_layer_order():
    """Follow-side may subsume the task behaviors; Turn-randomly may not (P2 sec. 3)."""
    layers = ["avoid", "rest", "seek", "wiggle", "forward"]  # wiggle plays Turn-randomly
    arb = bound(Subsumption(layers=layers))
    # Searching sees the block: Turn-randomly does not take over.
    assert select(arb, {"seek": True, "wiggle": True, "forward": True}).winner == "seek"
    # Searching has no output: Turn-randomly turns the robot instead of Velocity-control.
    assert select(arb, {"wiggle": True, "forward": True}).winner == "wiggle"


def test_explicit_suppression_edges_only():
    arb = bound(Subsumption(layers=["avoid", "rest", "seek", "forward", "wiggle"],
                            suppress={"avoid": ["seek"]}))
    d = select(arb, {"avoid": True, "seek": True, "forward": True})
    assert d.winner == "avoid"
    assert ("seek", "avoid", "suppressed") in {(s.behavior, s.by, s.how) for s in d.suppressed}
    assert ("forward", "avoid", "priority") in {(s.behavior, s.by, s.how) for s in d.suppressed}


def test_inhibition_blocks_even_without_output():
    arb = bound(Subsumption(layers=["avoid", "rest", "seek", "forward", "wiggle"],
                            inhibit={"rest": ["forward"]}))
    d = select(arb, {"forward": True}, active={"forward": True, "rest": True})
    assert d.winner is None
    assert [(s.behavior, s.by, s.how) for s in d.suppressed] == [("forward", "rest", "inhibited")]


def test_decisions_are_cached_objects():
    arb = bound(Subsumption(layers=["avoid", "rest", "seek", "forward", "wiggle"]))
    assert select(arb, {"forward": True}) is select(arb, {"forward": True})


@pytest.mark.parametrize("params, message", [
    ({"layers": ["avoid", "seek"]}, "layers: behaviors rest, forward, wiggle are in no layer"),
    ({"layers": ["avoid", "rest", "seek", "forward", "wiggle", "fly"]}, "layers: 'fly' is not"),
    ({"layers": ["avoid", "rest", "seek", "forward", "wiggle", "avoid"]}, "appears twice"),
    ({"layers": ["avoid", "rest", "seek", "forward", "wiggle"], "inhibit": {"x": ["seek"]}},
     "inhibit.x: not a behavior"),
])
def test_bad_wiring_is_reported_at_its_key(params, message):
    with pytest.raises(ValueError, match=message):
        bound(Subsumption(**params))


def test_subsumption_conformance():
    check_arbiter(*Subsumption.conformance_case())


class Scripted(Learner):
    """Chooses from a script; records failures and releases."""

    name: ClassVar[str] = "scripted"

    def __init__(self, script):
        self.script = list(script)
        self.failures = 0
        self.releases = 0

    def choose(self, observation: Mapping[str, Any]) -> str:
        return self.script.pop(0) if len(self.script) > 1 else self.script[0]

    def feedback(self, reward=0.0, *, failure=False):
        self.failures += failure

    def release(self):
        self.releases += 1

    def state_dict(self):
        return {}

    def load_state_dict(self, state):
        pass


def make_hierarchy(top_script, low_script):
    top, low = Scripted(top_script), Scripted(low_script)
    h = Hierarchy(root="A0", tasks={
        "A0": {"choices": ["A1", "forward"], "constraint": ["!bump", "!blk"], "learner": top},
        "A1": {"choices": ["seek", "wiggle"], "constraint": ["!bump", "fwl"], "learner": low},
    })
    h.bind({"forward": Forward(), "seek": Seek(), "wiggle": Wiggle()})
    h.reset(np.random.default_rng(0))
    return h, top, low


OK = {"bump": False, "blk": False, "fwl": True}


def test_hierarchy_descends_to_one_behavior():
    h, top, low = make_hierarchy(["A1"], ["wiggle"])
    d = h.select(OK, [], [])
    assert d.winner == "wiggle"
    assert d.path == ("A0", "A1")


def test_blame_goes_to_the_deepest_failing_task():
    """P1 sec. 2.3: A0 fails because A1 failed; only A1 blames its decision."""
    h, top, low = make_hierarchy(["A1"], ["seek"])
    h.select(OK, [], [])
    h.select({**OK, "bump": True}, [], [])
    assert h.blamed == "A1"
    assert (top.failures, low.failures) == (0, 1)


def test_a_task_blames_itself_when_lower_tasks_met_their_constraints():
    h, top, low = make_hierarchy(["A1"], ["seek"])
    h.select(OK, [], [])
    h.select({**OK, "blk": True}, [], [])
    assert h.blamed == "A0"
    assert (top.failures, low.failures) == (1, 0)


def test_switching_away_releases_the_lower_task():
    h, top, low = make_hierarchy(["A1", "forward"], ["seek"])
    h.select(OK, [], [])
    assert h.select(OK, [], []).winner == "forward"
    assert low.releases == 1


def test_a_hierarchy_reports_its_tasks_choices_when_they_change():
    """Arbiter.choices: a task's answer is a choice when the option or the criterion changes,
    or when the task comes back on the path; the cycles that repeat it report nothing."""
    h, top, low = make_hierarchy(["A1", "A1", "forward", "A1"], ["seek", "seek", "wiggle"])
    low.last_criterion = "scripted"
    said = []
    for _ in range(6):
        h.select(OK, [], [])
        said.append([(c.learner, c.option, c.criterion) for c in h.choices])
    assert said == [
        [("A0", "A1", ""), ("A1", "seek", "scripted")],  # both tasks choose first
        [],                                                # the same again: nothing to say
        [("A0", "forward", "")],                           # A1 leaves the path
        [("A0", "A1", ""), ("A1", "wiggle", "scripted")],  # and chooses anew when back
        [], [],
    ]
    h.conclude(OK)
    assert h.choices == ()


def test_the_controller_traces_the_arbiter_s_choices():
    """A third party's arbiter sets ``choices``; the trace entry carries them after the
    decision points' choices of the cycle."""
    from ethogram import Arbiter, Controller
    from ethogram.types import Decision, LearnerChoice

    class Picky(Arbiter):
        name = "picky"

        def select(self, observation, active, proposals):
            decision = Decision("forward")
            first = observation.get("first", False)
            self.choices = (LearnerChoice("mine", decision.winner, "because", (("x", 1.0),)),
                            ) if first else ()
            return decision

    controller = Controller({"forward": Forward()}, Picky())
    controller.reset(0)
    controller.act({"first": True})
    assert controller.trace.choices == (LearnerChoice("mine", "forward", "because",
                                                      (("x", 1.0),)),)
    controller.act({})
    assert controller.trace.choices == ()
    assert isinstance(controller.trace.decision, Decision)


def test_missing_observation_key_is_named():
    h, _, _ = make_hierarchy(["A1"], ["seek"])
    h.select(OK, [], [])
    with pytest.raises(KeyError, match="needs observation key 'fwl'"):
        h.select({"bump": False, "blk": False}, [], [])


def test_hierarchy_rejects_cycles_and_unknown_choices():
    with pytest.raises(ValueError, match="cycle A0 -> A1 -> A0"):
        Hierarchy(root="A0", tasks={"A0": {"choices": ["A1"]}, "A1": {"choices": ["A0"]}}).bind({})
    with pytest.raises(ValueError, match="tasks.A0.choices: 'fly' is neither"):
        Hierarchy(root="A0", tasks={"A0": {"choices": ["fly"]}}).bind({"forward": Forward()})


def test_hierarchy_conformance():
    check_arbiter(*Hierarchy.conformance_case())


def test_scene_feedback_reaches_arbiter_learners_but_not_hierarchy_tasks():
    from ethogram import Controller

    h, top, low = make_hierarchy(["A1"], ["seek"])
    c = Controller({"forward": Forward(), "seek": Seek(), "wiggle": Wiggle()}, h)
    c.feedback(1.0, failure=True)
    assert (top.failures, low.failures) == (0, 0)

    class Owning(Subsumption):
        def learners(self):
            return {"low": low}

    c = Controller({"seek": Seek()}, Owning(layers=["seek"]))
    c.feedback(1.0, failure=True)
    assert low.failures == 1


def test_the_final_observation_of_an_episode_is_blamed_too():
    from ethogram import Controller

    h, top, low = make_hierarchy(["A1"], ["seek"])
    c = Controller({"forward": Forward(), "seek": Seek(), "wiggle": Wiggle()}, h)
    c.reset(0)
    c.act(OK)
    c.conclude({**OK, "bump": True})   # the bump ended the episode: no further act()
    assert h.blamed == "A1" and low.failures == 1 and low.releases == 1
    assert h.satisfied("A0", OK) and not h.satisfied("A1", {**OK, "fwl": False})


def test_a_controller_does_not_build_lists_for_a_hierarchy_unless_its_select_reads_them():
    from ethogram import Controller

    class Counting(Controller):
        built = 0

        def _lists(self, mask, pmask):
            Counting.built += 1
            return super()._lists(mask, pmask)

    behaviors = {"forward": Forward(), "seek": Seek(), "wiggle": Wiggle()}
    h, _, _ = make_hierarchy(["A1"], ["wiggle"])
    c = Counting(behaviors, h)
    c.reset(0)
    c.act(OK)
    assert c.trace.behavior == "wiggle" and Counting.built == 0

    class Reading(Hierarchy):
        seen: ClassVar[list] = []

        def select(self, observation, active, proposals):
            Reading.seen.append(list(active))
            return super().select(observation, active, proposals)

    r = Reading(root="A0", tasks={"A0": {"choices": ["seek", "forward"]}})
    c = Counting({"forward": Forward(), "seek": Seek()}, r)
    c.reset(0)
    c.act(OK)
    assert Counting.built == 1 and len(Reading.seen) == 1 and len(Reading.seen[0]) == 2


@attrs.define
class Gate(Behavior):
    """A behavior with its own activation condition, for the priority rule."""

    name: ClassVar[str] = "gate"
    symbol: ClassVar[str] = "g"
    kind: ClassVar[BehaviorKind] = BehaviorKind.BASIC
    key: str = "near"

    def applicable(self, observation):
        return observation[self.key] < 0.5

    def command(self, observation):
        return GO


class Logged(RandomChoice):
    """A random learner that logs what the hierarchy tells it."""

    def __init__(self, task, log):
        super().__init__()
        self.task, self.log = task, log

    def choose(self, observation):
        option = super().choose(observation)
        self.log.append(("choose", self.task, option))
        return option

    def feedback(self, reward=0.0, *, failure=False):
        self.log.append(("feedback", self.task, failure))

    def release(self):
        self.log.append(("release", self.task))


#: priority tasks (one whose every behavior may be inapplicable: its last choice is taken),
#: learner tasks, a task reached by two paths, literals repeated down a path with the same and
#: with the opposite sign
TREE = {
    "top": {"choices": ["gate_a", "mid", "forward"], "constraint": ["!bump", "!blk"]},
    "mid": {"choices": ["low", "pri", "gate_b", "seek"], "constraint": ["!bump", "fwl"],
            "learner": True},
    "low": {"choices": ["wiggle", "pri", "forward"], "constraint": ["blk", "!bump"],
            "learner": True},
    "pri": {"choices": ["gate_b", "gate_a"], "constraint": ["fwl", "!blk"]},
}


def _tree(log, seed):
    tables = {}
    for name, table in TREE.items():
        table = dict(table)
        if table.pop("learner", False):
            table["learner"] = Logged(name, log)
            table["learner"].bind(table["choices"])
            table["learner"].reset(np.random.default_rng([seed, len(tables)]))
        tables[name] = table
    behaviors = {"gate_a": Gate("near"), "gate_b": Gate("far"), "forward": Forward(),
                 "seek": Seek(), "wiggle": Wiggle()}
    return tables, behaviors


def _plain_walk(tables, behaviors, observations):
    """P1's rules as plainly as they can be written: the reference for the fast walk."""
    def holds(text, obs):
        return not obs[text[1:]] if text.startswith("!") else bool(obs[text])

    path, out = [], []
    for obs in observations:
        blamed = None
        for name in reversed(path):
            if not all(holds(x, obs) for x in tables[name].get("constraint", ())):
                if "learner" in tables[name]:
                    tables[name]["learner"].feedback(failure=True)
                blamed = name
                break
        new, name = [], "top"
        while True:
            new.append(name)
            table = tables[name]
            if "learner" in table:
                choice = table["learner"].choose(obs)
            else:
                choice = next((c for c in table["choices"]
                               if c in tables or behaviors[c].applicable(obs)),
                              table["choices"][-1])
            if choice not in tables:
                break
            name = choice
        for old in path:
            if old not in new and "learner" in tables[old]:
                tables[old]["learner"].release()
        path = new
        out.append((choice, tuple(new), blamed))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("through", ["select", "controller"])
def test_the_walk_follows_the_plain_rules(seed, through):
    """Decisions, blame, and every call the tasks' learners get (choices, failures, releases)
    are those of the rules written plainly, on a tree with both rules, a task on two paths and
    a priority task whose behaviors may all be inapplicable; directly and on the controller's
    fast path."""
    from ethogram import Controller

    rng = np.random.default_rng(seed)
    observations = [{"near": rng.uniform(), "far": rng.uniform(), "bump": rng.uniform() < 0.1,
                     "fwl": rng.uniform() < 0.8, "blk": rng.uniform() < 0.1}
                    for _ in range(400)]
    expected_log: list = []
    expected = _plain_walk(*_tree(expected_log, seed), observations)
    log: list = []
    tables, behaviors = _tree(log, seed)
    h = Hierarchy(root="top", tasks=tables)
    got = []
    if through == "select":
        h.bind(behaviors)
        h.reset(np.random.default_rng(0))
        for obs in observations:
            d = h.select(obs, [], [])
            got.append((d.winner, d.path, h.blamed))
    else:
        c = Controller(behaviors, h)
        for task, learner in h.learners().items():  # the seeds of the reference, not reset's
            learner.reset(np.random.default_rng([seed, list(TREE).index(task)]))
        for obs in observations:
            c.act(obs)
            d = c.trace.decision
            got.append((c.trace.behavior, d.path, h.blamed))
    assert got == expected
    assert log == expected_log
    assert len({g[1] for g in got}) >= 5
    assert {g[2] for g in got} == {None, "top", "mid", "low", "pri"}


def test_a_learner_answer_outside_the_task_choices_is_named():
    h, top, low = make_hierarchy(["A1"], ["fly"])
    with pytest.raises(ValueError, match="tasks.A1.learner chose 'fly'"):
        h.select(OK, [], [])
