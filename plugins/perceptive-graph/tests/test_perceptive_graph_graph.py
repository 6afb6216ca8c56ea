"""The perceptive graph: minimax law on hand-built cases, incremental back-propagation, data."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest

from ethogram_perceptive_graph.graph import P_ERR, PerceptiveGraph


def make(n_states: int, n_choices: int) -> PerceptiveGraph:
    graph = PerceptiveGraph(n_choices)
    for p in range(n_states):
        assert graph.node(p, (p,)) == p
    return graph


def naive_qualities(graph: PerceptiveGraph) -> tuple[list[int], list[int]]:
    """Greatest fixed point of P1 eqs. (1) and (2) by plain iteration (the reference)."""
    n = graph.n_choices
    qp = [1] * len(graph.states)
    qb = [1] * len(graph.b_successors)
    changed = True
    while changed:
        changed = False
        for b, succ in enumerate(graph.b_successors):
            q = min((0 if s == P_ERR else qp[s] for s in succ), default=1)
            if q != qb[b]:
                qb[b], changed = q, True
        for p in range(len(qp)):
            q = max(qb[p * n:(p + 1) * n])
            if q != qp[p]:
                qp[p], changed = q, True
    return qp, qb


def test_new_nodes_are_optimistic_and_counted_as_in_p1():
    graph = make(64, 3)
    assert graph.p_quality == [1] * 64 and graph.b_quality == [1] * 192
    # P1 §3.3: "the maximal number of nodes ... is 64 + 3 x 64 + 1 = 257"
    assert len(graph) == 257
    assert graph.summary()["nodes"] == 257


def test_fig4_one_losing_outcome_makes_the_choice_losing_not_the_state():
    # P1 Fig. 4: choice C1 led to three states, one of them P_err; C2 is still winning
    graph = make(4, 2)
    c1, c2 = 0 * 2 + 0, 0 * 2 + 1
    for target in (1, 2):
        graph.add_arc(c1, target)
    assert graph.b_quality[c1] == 1  # min over winning children
    graph.add_arc(c1, P_ERR)
    assert graph.b_quality[c1] == 0  # eq. (2): the dynamics can force the loss
    assert graph.p_quality[0] == 1  # eq. (1): C2 still wins
    graph.add_arc(c2, 3)
    assert graph.b_quality[c2] == 1 and graph.p_quality[0] == 1
    assert graph.consistency_errors() == []


def test_state_loses_only_when_every_choice_loses():
    graph = make(1, 3)
    for k in range(2):
        graph.add_arc(k, P_ERR)
        assert graph.p_quality[0] == 1
    graph.add_arc(2, P_ERR)
    assert graph.p_quality[0] == 0


def test_back_propagation_runs_up_a_chain_of_forced_moves():
    # one choice per state: P0 -> P1 -> ... -> P9 -> P_err; every node must end up losing
    graph = make(10, 1)
    for p in range(9):
        graph.add_arc(p, p + 1)
    assert graph.p_quality == [1] * 10
    graph.add_arc(9, P_ERR)
    assert graph.p_quality == [0] * 10 and graph.b_quality == [0] * 10


def test_back_propagation_stops_where_a_winning_alternative_remains():
    # P0 has two choices: C0 -> P1 (which will lose), C1 -> P2 (winning); P3 -C0-> P0
    graph = make(4, 2)
    graph.add_arc(0 * 2 + 0, 1)
    graph.add_arc(0 * 2 + 1, 2)
    graph.add_arc(3 * 2 + 0, 0)
    graph.add_arc(1 * 2 + 0, P_ERR)
    graph.add_arc(1 * 2 + 1, P_ERR)
    assert graph.p_quality[1] == 0
    assert graph.b_quality[0] == 0  # C0 of P0 leads into the lost state
    assert graph.p_quality[0] == 1  # but C1 still wins, so propagation stops here
    assert graph.b_quality[3 * 2 + 0] == 1 and graph.p_quality[3] == 1


def test_an_arc_into_an_already_losing_state_forces_the_choice_at_once():
    graph = make(3, 1)
    graph.add_arc(0, P_ERR)
    assert graph.p_quality[0] == 0
    graph.add_arc(1, 0)
    assert graph.b_quality[1] == 0 and graph.p_quality[1] == 0


def test_an_arc_is_created_once():
    graph = make(2, 1)
    assert graph.add_arc(0, 1) is True
    assert graph.add_arc(0, 1) is False
    assert graph.arc_count == 1 and graph.b_successors[0] == [1]
    assert graph.add_arc(0, P_ERR) is True and graph.add_arc(0, P_ERR) is False
    assert graph.summary()["failure_arcs"] == 1


def test_arcs_to_unknown_nodes_are_refused():
    graph = make(2, 2)
    with pytest.raises(IndexError, match="N_P 5"):
        graph.add_arc(0, 5)
    with pytest.raises(IndexError, match="N_B 9"):
        graph.add_arc(9, 0)


@pytest.mark.parametrize("seed", range(8))
def test_incremental_qualities_equal_the_fixed_point_after_every_arc(seed):
    rng = np.random.default_rng(seed)
    n_states, n_choices = 30, 2
    graph = make(n_states, n_choices)
    for _ in range(120):
        b = int(rng.integers(n_states * n_choices))
        p = P_ERR if rng.random() < 0.25 else int(rng.integers(n_states))
        graph.add_arc(b, p)
        assert graph.consistency_errors() == []
    assert (graph.p_quality, graph.b_quality) == naive_qualities(graph)
    assert 0 < graph.p_quality.count(0) < n_states  # the case is not trivial


def test_qualities_only_go_down():
    rng = np.random.default_rng(3)
    graph = make(20, 2)
    previous = list(graph.b_quality)
    for _ in range(200):
        graph.add_arc(int(rng.integers(40)), P_ERR if rng.random() < 0.05 else
                      int(rng.integers(20)))
        assert all(now <= before for now, before in zip(graph.b_quality, previous))
        previous = list(graph.b_quality)


def _chain_with_bystanders(chain: int, bystanders: int) -> PerceptiveGraph:
    """A chain of forced moves plus a large winning region wired to nothing losing."""
    graph = make(chain + bystanders, 2)
    for p in range(chain - 1):
        graph.add_arc(p * 2 + 0, p + 1)
        graph.add_arc(p * 2 + 1, p + 1)
    for p in range(chain, chain + bystanders):
        for k, q in itertools.product(range(2), range(3)):
            graph.add_arc(p * 2 + k, chain + (p - chain + 1 + q) % bystanders)
    return graph


@pytest.mark.parametrize("bystanders", [10, 1000, 10000])
def test_back_propagation_work_is_proportional_to_changed_nodes_not_graph_size(bystanders):
    chain = 40
    graph = _chain_with_bystanders(chain, bystanders)
    visits, changed = graph.visits, graph.changed
    graph.add_arc((chain - 1) * 2 + 0, P_ERR)
    graph.add_arc((chain - 1) * 2 + 1, P_ERR)
    work = graph.visits - visits
    nodes = graph.changed - changed
    # every node of the chain (40 N_P + 80 N_B) and nothing else changed ...
    assert nodes == 3 * chain
    assert graph.p_quality[:chain] == [0] * chain
    assert graph.p_quality[chain:] == [1] * bystanders
    # ... and the work is a fixed multiple of that, whatever the size of the rest:
    # one visit per changed N_B (its parent) + one per arc into a changed N_P
    in_arcs = sum(len(graph._predecessors[p]) for p in range(chain))
    assert work == 2 * chain + in_arcs
    assert work <= 2 * nodes
    # a new arc into a winning state costs nothing at all
    visits = graph.visits
    graph.add_arc(chain * 2, chain + 5)
    assert graph.visits == visits


def test_round_trip_through_plain_data_is_exact():
    rng = np.random.default_rng(0)
    graph = make(15, 3)
    for _ in range(80):
        graph.add_arc(int(rng.integers(45)), P_ERR if rng.random() < 0.1 else
                      int(rng.integers(15)))
    data = graph.to_data()
    copy = PerceptiveGraph.from_data(data)
    assert copy.to_data() == data
    assert copy.summary() == graph.summary()
    copy.add_arc(0, P_ERR), graph.add_arc(0, P_ERR)
    assert copy.to_data() == graph.to_data()


def test_loading_qualities_that_break_the_law_is_refused():
    graph = make(2, 1)
    graph.add_arc(0, P_ERR)
    data = graph.to_data()
    data["p_quality"][0] = 1
    with pytest.raises(ValueError, match="consistency law"):
        PerceptiveGraph.from_data(data)
    data = graph.to_data()
    data["successors"][1] = [7]
    with pytest.raises(ValueError, match=r"successors\[1\]: N_P 7 does not exist"):
        PerceptiveGraph.from_data(data)


def test_dot_export_shows_every_node_arc_and_quality():
    graph = make(2, 2)
    graph.add_arc(0, 1)
    graph.add_arc(1, P_ERR)
    dot = graph.to_dot("a2", ["forward", "turn_right"], lambda s: f"box {s[0]}")
    assert dot.startswith('digraph "a2" {') and dot.rstrip().endswith("}")
    assert 'perr [label="P_err\\nq=-"' in dot
    assert 'p0 [label="box 0\\nq=+"' in dot
    assert 'b1 [label="turn_right\\nq=-"' in dot
    assert "b0 -> p1;" in dot and "b1 -> perr;" in dot
    assert len(re.findall(r"^  b\d+ -> (?:p\d+|perr);$", dot, re.M)) == 2  # experienced
    assert len(re.findall(r"^  p\d+ -> b\d+ ", dot, re.M)) == 4  # N_P -> its N_B


def naive_depths(graph: PerceptiveGraph) -> list[int]:
    """Loss depths by plain iteration of their definition (the reference)."""
    n = graph.n_choices
    big = 10**9
    db = [0 if q else big for q in graph.b_quality]
    changed = True
    while changed:
        changed = False
        for b, succ in enumerate(graph.b_successors):
            if graph.b_quality[b]:
                continue
            options = [0 if s == P_ERR else max(db[s * n:(s + 1) * n])
                       for s in succ if s == P_ERR or not graph.p_quality[s]]
            d = 1 + min(options)
            if d < db[b]:
                db[b], changed = d, True
    return db


def test_loss_depth_counts_the_decisions_the_dynamics_needs_to_force_p_err():
    graph = make(3, 2)
    graph.add_arc(2 * 2 + 0, P_ERR), graph.add_arc(2 * 2 + 1, P_ERR)  # state 2 lost
    graph.add_arc(1 * 2 + 0, 2), graph.add_arc(1 * 2 + 1, P_ERR)  # state 1: depths 2 and 1
    graph.add_arc(0 * 2 + 0, 1)  # state 0, choice 0: forced to state 1, which holds out 2
    assert graph.loss_depths() == [3, 0, 2, 1, 1, 1]
    graph.add_arc(0 * 2 + 0, 2)  # a quicker way for the dynamics
    assert graph.loss_depths()[0] == 2


@pytest.mark.parametrize("seed", range(5))
def test_loss_depths_equal_their_definition_after_every_arc(seed):
    rng = np.random.default_rng(seed)
    graph = make(12, 3)
    for _ in range(120):
        graph.add_arc(int(rng.integers(36)), P_ERR if rng.random() < 0.15 else
                      int(rng.integers(12)))
        assert graph.loss_depths() == naive_depths(graph)


def test_failures_are_counted_beyond_the_single_arc_and_saved():
    graph = make(2, 2)
    assert graph.fail(1) is True and graph.fail(1) is False  # the arc exists once ...
    assert graph.b_failures == [0, 2, 0, 0]  # ... the failures are counted
    data = graph.to_data()
    assert PerceptiveGraph.from_data(data).b_failures == [0, 2, 0, 0]
    data["failures"] = [1]
    with pytest.raises(ValueError, match="failures: expected 4 counts"):
        PerceptiveGraph.from_data(data)
