"""The history tree: list notation, Relations 2 and 3, reuse averaging, deletion."""

from __future__ import annotations

import json

import pytest

from ethogram.errors import UserError
from ethogram_behavior_history import HistoryTree, ListNotationError

FIG1 = ("((S 5) (A 5) ((S 3) (A 3) (S 3) (E 3 60)) "
        "((F 2) (A 2) ((S 1) (E 1 80)) ((T 1) (S 1) (E 1 70))))")


@pytest.fixture
def fig1() -> HistoryTree:
    return HistoryTree.from_list_notation(FIG1)


def test_fig1_round_trips(fig1):
    assert fig1.to_list_notation() == FIG1
    assert fig1.task == "S"
    assert fig1.node_count() == 13
    assert fig1.paths == 3


def test_fig1_expected_performances(fig1):
    """Michaud & Mataric 1998, §2.3: E_S = 60 %, E_F = 75 %, E = 66 % at the bold node."""
    expected = fig1.expectations("SA")
    assert expected.by_symbol == pytest.approx({"S": 60.0, "F": 75.0})
    assert expected.total == pytest.approx(66.0)
    assert expected.counts == {"S": 3, "F": 2}
    # the same position given as a list of symbols
    assert fig1.expectations(["S", "A"]).total == pytest.approx(66.0)


@pytest.mark.parametrize(("path", "total", "by_symbol"), [
    ("SAFA", 75.0, {"S": 80.0, "T": 70.0}),
    ("S", 66.0, {"A": 66.0}),
    ("SASAS", 60.0, {"E": 60.0}),
])
def test_expectations_elsewhere_in_fig1(fig1, path, total, by_symbol):
    expected = fig1.expectations(path)
    assert expected.total == pytest.approx(total)
    assert expected.by_symbol == pytest.approx(by_symbol)


def test_unknown_path_is_a_clear_error(fig1):
    with pytest.raises(KeyError, match="no 'R' after 'SA'.*children there: S, F"):
        fig1.find("SAR")
    with pytest.raises(KeyError, match="must start with the root symbol 'S'"):
        fig1.find("HA")


def test_new_position_expects_zero():
    tree = HistoryTree("S")
    node, created = tree.step(tree.start(), "A")
    assert created
    assert tree.expectations(node).total == 0.0
    assert tree.expectations(node).by_symbol == {}


def test_counts_follow_completed_paths():
    tree = HistoryTree("S")
    a, _ = tree.step(tree.start(), "A")
    s, _ = tree.step(a, "S")
    assert (tree.root.n, a.n, s.n) == (0, 0, 0)  # a path in progress counts nothing yet
    end, new = tree.complete(s, 40.0, trial=1)
    assert new and end.n == 1
    assert (tree.root.n, a.n, s.n) == (1, 1, 1)
    f, _ = tree.step(a, "F")
    tree.complete(f, 90.0, trial=2)
    assert tree.to_list_notation(trials=False) == (
        "((S 2) (A 2) ((S 1) (E 1 40)) ((F 1) (E 1 90)))")
    assert tree.to_list_notation() == "((S 2) (A 2) ((S 1) (E 1 40 @1)) ((F 1) (E 1 90 @2)))"


def test_reused_path_averages_its_last_ten_performances():
    tree = HistoryTree("S")
    last = tree.step(tree.start(), "A")[0]
    for trial, value in enumerate(range(0, 120, 10), start=1):  # 12 uses: 0, 10, ..., 110
        end, new = tree.complete(last, float(value), trial=trial)
        assert new == (trial == 1)
    assert end.n == 12
    assert end.history == [float(v) for v in range(20, 120, 10)]
    assert end.performance == pytest.approx(65.0)  # mean of 20..110
    assert end.trial == 12
    assert tree.paths == 1


def test_delete_oldest_path_updates_counts_and_prunes(fig1):
    # give the paths trial numbers: the S path is the oldest
    ends = fig1.ends()
    for trial, end in zip((3, 5, 4), ends, strict=True):
        end.trial = trial
    removed = fig1.delete_oldest()
    assert removed == 4  # S A S E below the junction
    assert fig1.to_list_notation(trials=False) == (
        "((S 2) (A 2) (F 2) (A 2) ((S 1) (E 1 80)) ((T 1) (S 1) (E 1 70)))")
    assert fig1.paths == 2
    assert fig1.node_count() == 9
    # next oldest: the T path (trial 4)
    assert fig1.delete_oldest() == 3
    assert fig1.to_list_notation(trials=False) == "((S 1) (A 1) (F 1) (A 1) (S 1) (E 1 80))"
    assert fig1.delete_oldest() == 6
    assert fig1.root is None and fig1.node_count() == 0
    assert fig1.to_list_notation() == "()"


def test_forget_keeps_threshold_paths():
    tree = HistoryTree("S")
    for trial, symbol in enumerate("AFRT", start=1):
        tree.complete(tree.step(tree.start(), symbol)[0], 10.0 * trial, trial=trial)
    assert tree.paths == 4
    removed = tree.forget(2)
    assert removed == 4  # two paths of two nodes each
    assert tree.to_list_notation(trials=False) == "((S 2) ((R 1) (E 1 30)) ((T 1) (E 1 40)))"


def test_reuse_refreshes_age():
    tree = HistoryTree("S")
    a = tree.step(tree.start(), "A")[0]
    f = tree.step(tree.start(), "F")[0]
    tree.complete(a, 10.0, trial=1)
    tree.complete(f, 20.0, trial=2)
    tree.complete(a, 30.0, trial=3)  # the A path is now the most recent
    tree.forget(1)
    assert tree.to_list_notation() == "((S 2) (A 2) (E 2 20 @3))"


def test_plain_data_round_trip_is_exact(fig1):
    fig1.ends()[1].record(1.0 / 3.0)
    rows = json.loads(json.dumps(fig1.to_data()))
    back, made = HistoryTree.from_data("S", rows, fig1.end_order(fig1.row_index()))
    assert back.to_data() == fig1.to_data()
    assert back.to_list_notation() == fig1.to_list_notation()
    assert [e.performance for e in back.ends()] == [e.performance for e in fig1.ends()]
    assert len(made) == fig1.node_count()


def test_segments_round_trip_is_exact(fig1):
    fig1.ends()[1].record(1.0 / 3.0)
    data = json.loads(json.dumps(fig1.to_segments()))
    # Fig. 1 is five chains: S A | S A S E | F A | S E | T S E
    assert data["segments"] == [[-1, "SA", 5], [0, "SASE", 3], [0, "FA", 2], [2, "SE", 1],
                                [2, "TSE", 1]]
    back, made = HistoryTree.from_segments("S", data)
    assert back.to_data() == fig1.to_data()
    assert back.to_segments() == fig1.to_segments()
    assert back.to_list_notation() == fig1.to_list_notation()
    assert [e.performance for e in back.ends()] == [e.performance for e in fig1.ends()]
    assert made == list(back.nodes())


def test_segments_keep_a_path_in_progress_and_long_symbols():
    """In the middle of a trial the new nodes have n = 0, and a hand-made stream may use
    symbols longer than one letter."""
    tree = HistoryTree("S")
    a = tree.step(tree.start(), "A")[0]
    tree.complete(a, 50.0, trial=1)
    node = tree.step(tree.step(a, "Fx")[0], "A")[0]  # the trial in progress: S A Fx A
    data = json.loads(json.dumps(tree.to_segments()))
    assert data["segments"] == [[-1, "SA", 1], [0, "E", 1], [0, ["Fx", "A"], 0]]
    back, made = HistoryTree.from_segments("S", data)
    assert back.to_data() == tree.to_data()
    assert made[-1].path() == node.path() == "SAFxA"
    # counts that differ along a chain are written one per node
    mixed = {"segments": [[-1, "SAT", [2, 2, 0]]], "ends": []}
    assert [n.n for n in HistoryTree.from_segments("S", mixed)[1]] == [2, 2, 0]


def test_segments_are_a_fraction_of_the_node_rows(rng):
    """Long chains, as a forager's trials make them: one string per chain, not a row per node."""
    tree = HistoryTree("S")
    for trial in range(1, 100):
        _random_trial(tree, rng, trial, 10, 40)
        tree.forget(25)
    rows, segments = json.dumps(tree.to_data()), json.dumps(tree.to_segments())
    assert len(segments) < len(rows) / 3, (len(segments), len(rows))
    assert HistoryTree.from_segments("S", json.loads(segments))[0].to_data() == tree.to_data()


@pytest.mark.parametrize(("data", "message"), [
    ({"segments": [[-1, "SA", 1], [-1, "SE", 1]], "ends": []}, "second root"),
    ({"segments": [[1, "SA", 1]], "ends": []}, "not an earlier segment"),
    ({"segments": [[-1, "SE", 1], [0, "A", 1]], "ends": [[0, [5.0], 1]]}, "cannot follow"),
    ({"segments": [[-1, "SA", 1], [0, "E", 1], [0, "E", 1]], "ends": []}, "cannot follow"),
    ({"segments": [[-1, "SE", 1]], "ends": []}, "0 end entries for 1 end nodes"),
    ({"segments": [[-1, "SA", 1]], "ends": [[0, [5.0], 1]]}, "does not end in"),
    ({"segments": [[-1, "SE", [1]]], "ends": []}, "2 symbols and 1 counts"),
    ({"segments": [[-1, "SE", 1]], "ends": [[0, [], 1]]}, "has no performance"),
])
def test_segments_that_are_no_tree_are_refused(data, message):
    with pytest.raises(ValueError, match=message):
        HistoryTree.from_segments("S", data)


def test_exact_floats_round_trip_through_notation():
    text = "((H 2) (A 2) ((R 1) (E 1 33.333333333333336 @7)) ((H 1) (E 1 0.1)))"
    assert HistoryTree.from_list_notation(text).to_list_notation() == text
    assert HistoryTree.from_list_notation(text).to_list_notation(digits=1) == (
        "((H 2) (A 2) ((R 1) (E 1 33.3 @7)) ((H 1) (E 1 0.1)))")


def test_deep_paths_do_not_hit_the_recursion_limit():
    tree = HistoryTree("S")
    node = tree.start()
    for i in range(3000):
        node = tree.step(node, "A" if i % 2 == 0 else "S")[0]
    tree.complete(node, 50.0, trial=1)
    text = tree.to_list_notation()
    assert HistoryTree.from_list_notation(text).node_count() == 3002
    assert tree.expectations("S").total == 50.0


@pytest.mark.parametrize(("text", "message"), [
    ("((S 5) (A 4) (E 4 60))", "has n = 5 but its sub-paths add up to 4"),
    ("((S 1) (A 1))", "path 'SA' has no end node"),
    ("((S 1) (E 1 60) (A 1))", "nothing can follow an end node"),
    ("((S 1) (E 1))", "expected the end node's performance"),
    ("((S 1) (A x))", "unexpected character 'x'|expected the node's count"),
    ("((S 1) (A 1) (E 1 60)", "expected '\\)' closing the segment"),
    ("((S 2) (A 2) ((F 1) (E 1 5)) ((F 1) (E 1 7)))", "two sub-paths start with 'F'"),
    ("((S 1) (E 1 60 12))", "the trial number is written @12"),
    ("(S 1)", "a tree starts with its root node"),
])
def test_malformed_notation_names_the_problem(text, message):
    with pytest.raises(ListNotationError, match=message) as info:
        HistoryTree.from_list_notation(text)
    assert isinstance(info.value, UserError)
    assert "Fig. 1" in str(info.value)


def test_cached_masses_and_size_match_a_fresh_recomputation(rng):
    """After many stores, reuses and deletions the cached sums are exactly what a tree rebuilt
    from plain data computes (so checkpoints reproduce decisions bit for bit)."""
    tree = HistoryTree("S")
    for trial in range(1, 300):
        _random_trial(tree, rng, trial, 0, 6)
        tree.forget(12)
        if trial % 37 == 0:
            rebuilt, _ = HistoryTree.from_data("S", tree.to_data(),
                                               tree.end_order(tree.row_index()))
            assert [n.mass for n in rebuilt.nodes()] == [n.mass for n in tree.nodes()]
            compact, _ = HistoryTree.from_segments("S", tree.to_segments())
            assert [n.mass for n in compact.nodes()] == [n.mass for n in tree.nodes()]
            assert rebuilt.node_count() == tree.node_count() == sum(1 for _ in tree.nodes())
            for node in tree.nodes():
                if not node.is_end:
                    assert node.n == sum(c.n for c in node.children.values())
    assert tree.paths == 12


def _random_trial(tree: HistoryTree, rng, trial: int, low: int, high: int) -> None:
    """Store one path of ``low`` to ``high`` random symbols after the root."""
    node = tree.start()
    for _ in range(int(rng.integers(low, high))):
        node = tree.step(node, "AFRTS"[int(rng.integers(5))])[0]
    tree.complete(node, float(rng.uniform(0, 100)), trial=trial)
