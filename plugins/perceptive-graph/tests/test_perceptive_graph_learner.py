"""The learner: P1 §2.5's four steps, the areas, the blame rule through the kernel hierarchy."""

from __future__ import annotations

import json
import math

import pytest
from ethogram import Behavior, BehaviorKind, Command, Hierarchy
from ethogram.testing import check_learner, check_registered

from ethogram_perceptive_graph import Area, PerceptiveGraphLearner, agents, export_dot, summaries
from ethogram_perceptive_graph.graph import P_ERR

FREE = {"d_left": 0.0, "d_forward": 0.0, "d_right": 0.0, "alpha": 0.0}


def obs(**values):
    return FREE | values


def agent(choices=("b1", "b2", "b4"), **params) -> PerceptiveGraphLearner:
    learner = PerceptiveGraphLearner(**params)
    learner.bind(choices)
    return learner


def test_passes_the_kernel_learner_conformance_check():
    check_learner(PerceptiveGraphLearner, PerceptiveGraphLearner.conformance_options())


def test_is_registered_with_the_robot_specs(ethogram_installed_pm):
    assert "perceptive_graph" in ethogram_installed_pm.registry("learner")
    check_registered(ethogram_installed_pm, "learner", "perceptive_graph")


# --- areas --------------------------------------------------------------------------------------


def test_p1_grid_is_4_regular_intervals_of_the_ir_range():
    area = Area.from_params(["d_left", "d_forward", "d_right"])
    assert area.n_boxes == 64  # P1 §3.2
    assert area.edges[0] == (0.0, 255.75, 511.5, 767.25, 1023.0)
    assert area.box(obs()) == 0
    assert area.box(obs(d_left=1023.0, d_forward=1023.0, d_right=1023.0)) == 63
    assert area.box(obs(d_left=300.0, d_forward=600.0, d_right=100.0)) == 1 * 16 + 2 * 4 + 0
    assert area.box(obs(d_left=255.75)) == 16  # m <= X < M
    assert area.box(obs(d_left=2000.0, d_right=-5.0)) == 3 * 16  # noise overshoot is clamped


def test_master_area_has_256_boxes_over_alpha_and_distances():
    area = Area.from_params(["alpha", "d_left", "d_forward", "d_right"])
    assert area.n_boxes == 256  # P1 §3.2: 4 x 4 x 4 x 4
    assert area.box(obs(alpha=-math.pi)) == 0
    assert area.box(obs(alpha=0.1)) == 2 * 64


def test_explicit_edges_and_box_lists():
    area = Area.from_params(["d_forward"], edges={"d_forward": [0, 10, 500, 1023]})
    assert [area.box({"d_forward": x}) for x in (0, 9.9, 10, 499, 800)] == [0, 0, 1, 1, 2]
    boxes = Area.from_params(["x", "y"], boxes=[[[0, 1], [0, 1]], [[0, 1], [1, 2]]])
    assert boxes.box({"x": 0.5, "y": 1.5}) == 1
    with pytest.raises(ValueError, match="in none of the 2 boxes"):
        boxes.box({"x": 3.0, "y": 0.0})


def test_indexed_inputs_read_arrays():
    area = Area.from_params(["ir[2]"], ranges={"ir[2]": [0, 4]}, bins=4)
    assert area.box({"ir": [0.0, 0.0, 3.5]}) == 3


@pytest.mark.parametrize("params, message", [
    ({"inputs": ["speed"]}, r"ranges\.speed: no range known for input 'speed'"),
    ({"edges": {"d_left": [5, 1]}}, r"edges\.d_left: give at least two strictly increasing"),
    ({"bins": 0}, r"bins: expected a positive integer"),
    ({"ranges": {"alpha": [0, 1]}}, r"ranges\.alpha: not one of the inputs"),
    ({"areas": {"b1": {"bin": 3}}}, r"areas\.b1\.bin: unknown key"),
    ({"priorities": {"b1": 0}}, r"priorities\.b1: a branching priority is a positive integer"),
])
def test_bad_parameters_are_reported_at_their_key(params, message):
    with pytest.raises(ValueError, match=message):
        PerceptiveGraphLearner(**params)


def test_choice_dependent_parameters_are_checked_at_bind():
    with pytest.raises(ValueError, match=r"areas\.b9: not one of the choices \(b1, b2\)"):
        agent(("b1", "b2"), areas={"b9": {"bins": 2}})
    with pytest.raises(ValueError, match="missing b2"):
        agent(("b1", "b2"), priorities={"b1": 2})


def test_each_choice_may_have_its_own_area():
    learner = agent(("goal", "wall"), inputs=["alpha"],
                    areas={"wall": {"inputs": ["d_left", "d_right"], "bins": 2}})
    # the perceptive state is the tuple of fired boxes, one per choice (P1 §2.2)
    assert learner.perceptive_state(obs(alpha=0.1, d_left=1000.0)) == (2, 2)
    assert learner.perceptive_state(obs(alpha=-3.0, d_right=1000.0)) == (0, 1)
    assert learner.state_key(obs(alpha=0.1, d_left=1000.0)) != learner.state_key(
        obs(alpha=0.1, d_right=1000.0))


# --- the four steps -----------------------------------------------------------------------------


def test_decides_by_priority_while_every_quality_is_one():
    learner = agent()
    assert learner.choose(obs()) == "b1"
    assert learner.last_criterion == "priority"
    custom = agent(priorities={"b1": 1, "b2": 5, "b4": 3})
    assert custom.choose(obs()) == "b2"


def test_executes_while_the_perceptive_state_is_unchanged():
    learner = agent()
    learner.choose(obs())
    for d in (10.0, 100.0, 250.0):  # still the first interval: same state
        assert learner.choose(obs(d_forward=d)) == "b1"
        assert learner.last_criterion == "execute"
    assert learner.graph.arc_count == 0 and learner.decisions == 1


def test_a_state_change_adds_the_experienced_arc_once():
    learner = agent()
    learner.choose(obs())
    learner.choose(obs(d_forward=600.0))
    graph = learner.graph
    assert graph.arc_count == 1 and graph.has_arc(0 * 3 + 0, 1)
    learner.release()
    learner.choose(obs())
    learner.choose(obs(d_forward=600.0))
    assert graph.arc_count == 1  # the same transition again: no new arc


def test_failure_moves_to_p_err_and_the_next_choice_avoids_the_losing_one():
    learner = agent()
    learner.choose(obs(d_forward=900.0))
    learner.feedback(failure=True)
    assert learner.graph.has_arc(0, P_ERR) and learner.current is None
    learner.begin_trial(1)
    assert learner.choose(obs(d_forward=900.0)) == "b2"  # b1 is losing there now
    assert learner.last_criterion == "quality"
    assert learner.qualities(obs(d_forward=900.0)) == {"b1": 0, "b2": 1, "b4": 1}
    learner.feedback(failure=True)
    assert learner.choose(obs(d_forward=900.0)) == "b4"
    learner.feedback(failure=True)
    # every choice lost: the state is losing; the agent still acts, by priority
    assert learner.choose(obs(d_forward=900.0)) == "b1"
    assert learner.last_criterion == "lost"
    assert learner.graph.p_quality[0] == 0


def test_losing_states_propagate_back_to_the_choice_that_led_there():
    learner = agent(("b1", "b4"))
    learner.choose(obs())  # free space: b1
    learner.choose(obs(d_forward=900.0))  # b1 led to "wall ahead"; decide there: b1
    learner.feedback(failure=True)
    learner.choose(obs(d_forward=900.0))  # b4 there
    learner.feedback(failure=True)  # "wall ahead" is now lost ...
    assert learner.qualities(obs()) == {"b1": 0, "b4": 1}  # ... so b1 in free space is too


def test_release_and_new_trials_add_no_arc():
    learner = agent()
    learner.choose(obs())
    learner.release()
    learner.choose(obs(d_forward=900.0))
    learner.begin_trial(3)
    learner.choose(obs(d_left=900.0))
    assert learner.graph.arc_count == 0
    learner.feedback(failure=True)  # a failure right after a decision is still that decision's
    assert learner.graph.arc_count == 1


def test_state_round_trip_mid_execution_is_exact():
    learner = agent()
    for d in (0.0, 600.0, 900.0, 300.0, 900.0):
        learner.choose(obs(d_forward=d))
        if d == 900.0:
            learner.feedback(failure=True)
    learner.choose(obs(d_right=700.0))
    state = json.loads(json.dumps(learner.state_dict()))
    restored = agent()
    restored.load_state_dict(state)
    assert restored.state_dict() == learner.state_dict()
    assert restored.current == learner.current
    for d in (700.0, 0.0, 900.0):
        assert restored.choose(obs(d_right=d)) == learner.choose(obs(d_right=d))


def test_loading_into_an_agent_with_other_choices_is_refused():
    state = agent().state_dict()
    with pytest.raises(ValueError, match=r"differ from this learner's choices \['b1', 'b3'\]"):
        agent(("b1", "b3")).load_state_dict(state)
    with pytest.raises(ValueError, match="not a perceptive_graph learner's state"):
        agent().load_state_dict({"counts": {}})


def test_summary_describe_and_dot():
    learner = agent()
    learner.choose(obs(d_forward=900.0))
    learner.feedback(failure=True)
    summary = learner.summary()
    assert summary == {"perceptive_nodes": 1, "choice_nodes": 3, "nodes": 5, "arcs": 1,
                       "failure_arcs": 1, "losing_perceptive_nodes": 0,
                       "losing_choice_nodes": 1, "failures": 1, "decisions": 1}
    assert "1 perceptive states, 5 nodes, 1 arcs (1 to P_err)" in learner.describe()
    dot = learner.to_dot("a2")
    assert 'label="d_left 0 d_forward 3 d_right 0\\nq=+"' in dot
    assert 'b0 [label="b1\\nq=-"' in dot and "b0 -> perr;" in dot


# --- in the kernel's hierarchy ------------------------------------------------------------------


class Basic(Behavior):
    symbol = "B"
    kind = BehaviorKind.BASIC

    def __init__(self, name):
        self.name = name

    def command(self, observation):
        return Command(0.0, 0.0)


def two_level() -> Hierarchy:
    tasks = {
        "a1": {"choices": ["a2", "b3"], "constraint": ["!bump", "fwl"],
               "learner": PerceptiveGraphLearner()},
        "a2": {"choices": ["b1", "b4"], "constraint": ["!bump"],
               "learner": PerceptiveGraphLearner()},
    }
    hierarchy = Hierarchy(root="a1", tasks=tasks)
    hierarchy.bind({n: Basic(n) for n in ("b1", "b3", "b4")})
    return hierarchy


def step(hierarchy, **values):
    return hierarchy.select(obs(bump=False, fwl=True) | values, (), ())


def test_in_the_hierarchy_the_deepest_failing_agent_takes_the_blame():
    hierarchy = two_level()
    a1, a2 = hierarchy.learners()["a1"], hierarchy.learners()["a2"]
    assert step(hierarchy).path == ("a1", "a2")
    # BUMP while a2 was in control: a2's constraint fails, a1's too, a2 is blamed (P1 §1.2)
    step(hierarchy, bump=True)
    assert hierarchy.blamed == "a2"
    assert a2.graph.summary()["failure_arcs"] == 1 and a1.graph.summary()["failure_arcs"] == 0
    # the wall is lost while a2 kept its constraint: a1's own decision is blamed
    step(hierarchy)
    step(hierarchy, fwl=False)
    assert hierarchy.blamed == "a1"
    assert a1.graph.summary()["failure_arcs"] == 1


def test_a_lower_agent_released_by_its_master_adds_no_arc():
    hierarchy = two_level()
    a1, a2 = hierarchy.learners()["a1"], hierarchy.learners()["a2"]
    step(hierarchy)  # a1 -> a2 -> b1
    a1.graph.add_arc(a1.current[0] * 2 + 0, P_ERR)  # make a2 losing for a1 in this state
    a1.release()
    assert step(hierarchy).path == ("a1",)  # a1 now takes b3, a2 is released
    assert a2.current is None
    step(hierarchy, d_forward=900.0)
    assert a2.graph.arc_count == 0


def test_agents_export_and_summaries(tmp_path):
    hierarchy = two_level()
    step(hierarchy)
    step(hierarchy, bump=True)
    found = agents(hierarchy)
    assert sorted(found) == ["a1", "a2"]
    files = export_dot(hierarchy, tmp_path)
    assert sorted(p.name for p in files) == ["a1.dot", "a2.dot"]
    assert "-> perr;" in (tmp_path / "a2.dot").read_text()
    assert summaries(hierarchy)["a2"]["failure_arcs"] == 1


def test_a_lost_state_delays_the_loss_then_spreads_the_failures():
    learner = agent(lost="delay")
    wall = obs(d_forward=900.0)
    learner.choose(obs())  # free space: b1, then b1 leads to the wall
    learner.choose(wall)
    learner.feedback(failure=True)  # b1 at the wall: a direct failure
    learner.choose(wall)
    learner.feedback(failure=True)  # b2 too
    learner.begin_trial(1)
    assert learner.choose(wall) == "b4"  # still winning
    learner.feedback(failure=True)
    # every choice at the wall lost, each directly: the least failed, then priority
    assert learner.choose(wall) == "b1" and learner.last_criterion == "lost"
    learner.feedback(failure=True)
    assert learner.choose(wall) == "b2"  # b1 has failed twice now
    # free space is lost too (its b1 leads to the wall): b1 there loses in 2 decisions,
    # the untried b2 and b4 are winning
    learner.begin_trial(2)
    assert learner.choose(obs()) == "b2" and learner.last_criterion == "quality"


def test_a_lost_state_takes_turns_between_equally_bad_choices():
    learner = agent(lost="delay")
    wall = obs(d_forward=900.0)
    for _ in range(3):  # each choice at the wall fails once, directly: all lose in 1 decision
        learner.choose(wall)
        learner.feedback(failure=True)
    taken = []
    for trial in range(1, 7):
        learner.begin_trial(trial)  # the robot is placed again: no arc, a fresh decision
        taken.append(learner.choose(wall))
        assert learner.last_criterion == "lost"
    # equal loss depth and blame: the choice taken least often in this lost state, by priority
    assert taken == ["b1", "b2", "b4", "b1", "b2", "b4"]
    p = learner.graph.find(learner.state_key(wall))
    assert learner.graph.b_tries[3 * p:3 * p + 3] == [2, 2, 2]
    # the counts are learned state: they survive a save / load exactly
    clone = agent(lost="delay")
    clone.load_state_dict(json.loads(json.dumps(learner.state_dict())))
    assert clone.state_dict() == learner.state_dict()
    clone.begin_trial(7), learner.begin_trial(7)
    assert clone.choose(wall) == learner.choose(wall) == "b1"


def test_a_lost_state_by_priority_repeats_the_same_choice():
    learner = agent()  # lost="priority": P1 §2.5 step 2 read literally
    wall = obs(d_forward=900.0)
    for _ in range(3):
        learner.choose(wall)
        learner.feedback(failure=True)
    for _ in range(3):
        assert learner.choose(wall) == "b1"
        learner.feedback(failure=True)
    with pytest.raises(ValueError, match="lost: 'random' is not a rule"):
        agent(lost="random")
