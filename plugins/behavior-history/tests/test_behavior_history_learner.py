"""The learner driven by hand-made symbol streams: trees, eval, TM/UO/GOT, forgetting, state."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ethogram import OBSERVE, BehaviorKind, TraceEntry
from ethogram.testing import check_learner, check_registered
from ethogram_behavior_history import BehaviorHistory, GlobalOptionsTable, HistoryTree
from ethogram_behavior_history.streams import expand, feed

OPTIONS = (OBSERVE, "follow_side", "rest", "turn_randomly")
SYMBOLS = {"follow_side": "F", "rest": "R", "turn_randomly": "T"}


def make(seed: int = 0, **params) -> BehaviorHistory:
    learner = BehaviorHistory(**params)
    learner.bind(OPTIONS)
    learner.reset(np.random.default_rng(seed))
    return learner


def trial(learner: BehaviorHistory, number: int, *streams: str) -> list[tuple[str, str]]:
    learner.begin_trial(number)
    made = []
    for stream in streams:
        made += feed(learner, stream)
    learner.end_trial({})
    return made


def tree(learner: BehaviorHistory, task: str = "S") -> str:
    return learner.trees[task].to_list_notation(trials=False)


# --- the tree the stream builds ----------------------------------------------------------------


def test_consecutive_symbols_are_one_node_and_counts_add_up():
    learner = make()
    trial(learner, 0, "S3 A2 S4")
    trial(learner, 1, "S2 A1 F3 A2 S1")
    trial(learner, 2, "S3 A2 S4")
    first = 100 * 5 / 7  # t_tb = 7, t_mb = 2
    second = 100 * (1 / 3)  # t_c = 1 holds the numerator at 0 after the second A run
    assert tree(learner) == (f"((S 3) (A 3) ((S 2) (E 2 {first!r})) "
                             f"((F 1) (A 1) (S 1) (E 1 {second!r})))")
    assert learner.trees["S"].node_count() == 8
    assert [r["trial"] for r in learner.trial_log("S")] == [1, 2, 3]
    assert [r["added"] for r in learner.trial_log("S")] == [4, 4, 0]


def test_option_symbols_are_learned_from_the_trace():
    learner = make()
    trial(learner, 0, "S2 A1 F3 A1 R2 S1")
    assert learner.option_of("F") == "follow_side"
    assert learner.option_of("R") == "rest"
    assert learner.option_of("S") == OBSERVE
    assert learner.option_of("E") == OBSERVE


def test_one_tree_per_task_and_a_task_change_ends_the_path():
    learner = make()
    trial(learner, 0, "S3 A1 S2 H4 A1 H2")
    assert tree(learner, "S") == "((S 1) (A 1) (S 1) (E 1 80))"
    assert tree(learner, "H") == f"((H 1) (A 1) (H 1) (E 1 {100 * (5 / 6)!r}))"
    assert learner.trial_log("S")[0]["cycles"] == 6
    assert learner.trial_log("H")[0]["cycles"] == 7


def test_cycles_before_the_first_task_behavior_are_ignored():
    learner = make()
    trial(learner, 0, "A3 F2 S2")
    assert tree(learner) == "((S 1) (E 1 100))"


def test_cycles_without_a_behavior_in_control_count_only_in_time():
    learner = make()
    learner.begin_trial(0)
    feed(learner, "S4")
    learner.observe(TraceEntry(symbol="", kind=None))
    feed(learner, "S4")
    learner.end_trial({})
    assert learner.trial_log("S")[0]["cycles"] == 9
    assert tree(learner) == "((S 1) (E 1 100))"  # control term only: 8/8


# --- Relation 1 --------------------------------------------------------------------------------


def test_correction_lets_eval_rise_as_soon_as_a_task_behavior_is_used():
    learner = make()
    trial(learner, 0, "S2 A6 S2")
    # after A6: t_tb - t_mb = -4, t_c = 4; after S2: (4 - 6 + 4) / 4 = 50 %
    assert learner.trial_log("S")[0]["eval"] == pytest.approx(50.0)


def test_eval_is_penalised_beyond_the_mean_duration_of_the_last_trials():
    learner = make()
    trial(learner, 0, "S10")
    trial(learner, 1, "S15")
    trial(learner, 2, "S30")
    evals = [r["eval"] for r in learner.trial_log("S")]
    assert evals == pytest.approx([100.0, 50.0, 0.0])  # TT = 10, then 12.5 (penalty 140 %)
    assert [r["TT"] for r in learner.trial_log("S")] == pytest.approx([10.0, 12.5, 55 / 3])


def test_tt_averages_only_the_last_ten_trials():
    learner = make()
    for k in range(11):
        trial(learner, k, "S100" if k == 0 else "S10")
    assert learner.trial_log("S")[-1]["TT"] == pytest.approx(10.0)


def test_end_node_performance_is_the_mean_of_the_last_ten_reuses():
    learner = make()
    # alternating lengths give alternating performances on the same path S A S
    streams = ["S4 A4 S4" if k % 2 else "S6 A2 S6" for k in range(13)]
    for k, stream in enumerate(streams):
        trial(learner, k, stream)
    end = learner.trees["S"].ends()[0]
    log = [r["eval"] for r in learner.trial_log("S")]
    assert end.n == 13
    assert end.history == pytest.approx(log[-10:])
    assert end.performance == pytest.approx(sum(log[-10:]) / 10)


# --- recommendations ---------------------------------------------------------------------------


def test_new_path_defaults_to_observe_then_try_maximum():
    learner = make()
    assert trial(learner, 0, "S3 A2 S4") == [(OBSERVE, "default")]
    assert trial(learner, 1, "S3 A2 S4") == [(OBSERVE, "TM")]
    first, second = learner.choice_trace("S")
    assert (first.eval, first.expected, first.trial) == (100.0, 0.0, 1)
    assert second.expected == pytest.approx(100 * 5 / 7)
    assert second.position == "SA"
    assert learner.last_criterion == "TM"
    assert dict(learner.last_values)["E(eval)"] == pytest.approx(100 * 5 / 7)


def test_untried_option_when_eval_falls_below_expectation():
    learner = make(seed=3)
    trial(learner, 0, "S3 A2 S4")
    learner.begin_trial(1)
    made = feed(learner, "S20 A1")  # t = 20 > TT = 9: eval(t) = 0 < E
    assert len(made) == 1
    option, criterion = made[0]
    assert criterion == "UO"
    assert option in ("follow_side", "rest", "turn_randomly")


def test_uo_draws_uniformly_among_untried_options():
    seen = set()
    for seed in range(30):
        learner = make(seed=seed)
        trial(learner, 0, "S3 A2 S4")
        learner.begin_trial(1)
        seen.add(feed(learner, "S20 A1")[0][0])
    assert seen == {"follow_side", "rest", "turn_randomly"}


GOT_TREE = ("((S 8) (A 8) ((S 1) (E 1 50)) "
            "((F 5) (A 5) ((S 1) (E 1 10)) ((F 1) (E 1 10)) ((R 2) (E 2 10)) ((T 1) (E 1 10))) "
            "((R 1) (E 1 70)) ((T 1) (E 1 80)))")


def table1() -> GlobalOptionsTable:
    """P2 Table 1: Observe 32 % (8), Follow-side 56 % (40), Turn-randomly 24 % (9), Rest 26 %
    (13)."""
    table = GlobalOptionsTable()
    table.mean = {OBSERVE: 32.0, "follow_side": 56.0, "turn_randomly": 24.0, "rest": 26.0}
    table.uses = {OBSERVE: 8, "follow_side": 40, "turn_randomly": 9, "rest": 13}
    return table


@pytest.fixture
def got_learner() -> BehaviorHistory:
    learner = make(symbols=SYMBOLS)
    trial(learner, 0, "S5")  # TT = 5
    learner.adopt(HistoryTree.from_list_notation(GOT_TREE))
    learner.got["S"] = table1()
    return learner


def test_got_recommends_the_best_option_and_never_the_same_twice_in_a_row(got_learner):
    got_learner.begin_trial(1)
    # eval(t) = 0 (t = 10 > TT) < E = 31.25, every option tried at SA: GOT -> Follow-side
    assert feed(got_learner, "S10 A1") == [("follow_side", "GOT")]
    # at SAFA (E = 10) again GOT; Follow-side was just recommended: the next best, Observe
    assert feed(got_learner, "F2 A1") == [(OBSERVE, "GOT")]
    got_learner.end_trial({})
    performance = got_learner.trial_log("S")[-1]["eval"]
    table = got_learner.got["S"]
    assert table.uses == {OBSERVE: 9, "follow_side": 41, "turn_randomly": 9, "rest": 13}
    assert table.mean["follow_side"] == pytest.approx((56 * 40 + performance) / 41)
    assert table.mean[OBSERVE] == pytest.approx((32 * 8 + performance) / 9)
    assert table.mean["rest"] == 26.0


def test_got_prefers_options_it_has_no_performance_for(got_learner):
    table = GlobalOptionsTable()
    table.update([OBSERVE, "follow_side"], 90.0)
    got_learner.got["S"] = table
    got_learner.begin_trial(1)
    option, criterion = feed(got_learner, "S10 A1")[0]
    assert criterion == "GOT"
    assert option in ("rest", "turn_randomly")


def test_got_table_formats_like_table_1(got_learner):
    text = got_learner.got_table("S")
    assert text.splitlines()[0].split() == ["option", "evalGOT", "(%)", "uses"]
    assert text.splitlines()[2].split() == ["follow_side", "56.0", "40"]


def test_try_maximum_takes_the_best_sub_path(got_learner):
    got_learner.begin_trial(1)
    assert feed(got_learner, "S2 A1") == [("turn_randomly", "TM")]  # eval 100 >= E; T: 80 %


SINGLE = ("((S 4) (A 4) (S 4) (A 4) ((S 1) (E 1 20)) ((F 1) (E 1 90)) ((R 1) (E 1 30)){})")


@pytest.mark.parametrize(("last", "expected"), [
    (" ((T 1) (E 1 40))", "follow_side"),  # all options tried at the next junction: its best
    ("", OBSERVE),  # not all tried there: the single sub-path's own option
])
def test_single_sub_path_rule(last, expected):
    learner = make(symbols=SYMBOLS)
    text = SINGLE.format(last).replace("(S 4) (A 4) (S 4) (A 4)", "(S {n}) (A {n}) (S {n}) "
                                                                     "(A {n})")
    n = 4 if last else 3
    learner.adopt(HistoryTree.from_list_notation(text.format(n=n)))
    learner.begin_trial(0)
    assert feed(learner, "S3 A1") == [(expected, "TM")]
    assert learner.choice_trace()[-1].position == "SA"


def test_uo_or_got_override_try_maximum_when_eval_falls_below_expectation_cycle_mode():
    learner = make(seed=1, mode="cycle", symbols=SYMBOLS)
    learner.adopt(HistoryTree.from_list_notation("((S 2) (A 2) ((S 1) (E 1 60)) ((F 1) (E 1 40)))"))
    learner.begin_trial(0)
    made = feed(learner, "S4 A6")
    # recommended in the cycle after Avoidance took control (eval 75 % >= E = 50 %: TM), then
    # at 25 % (< 50 %) overridden once by an untried option
    assert made[0] == (OBSERVE, "TM")
    assert made[1][1] == "UO" and made[1][0] in ("rest", "turn_randomly")
    assert len(made) == 2
    first, override = learner.choice_trace()
    assert first.eval == pytest.approx(75.0) and override.eval == pytest.approx(25.0)
    assert first.expected == override.expected == pytest.approx(50.0)
    assert first.position == override.position == "SA"


def test_no_override_once_the_robot_left_the_node():
    learner = make(mode="cycle", symbols=SYMBOLS)
    learner.adopt(HistoryTree.from_list_notation("((S 2) (A 2) ((S 1) (E 1 60)) ((F 1) (E 1 40)))"))
    learner.begin_trial(0)
    assert feed(learner, "S4 A2 S1") == [(OBSERVE, "TM")]
    assert learner.reconsider() is None


def test_maintenance_mode_recommends_on_entry_only():
    learner = make(symbols=SYMBOLS)
    learner.adopt(HistoryTree.from_list_notation("((S 2) (A 2) ((S 1) (E 1 60)) ((F 1) (E 1 40)))"))
    learner.begin_trial(0)
    assert feed(learner, "S4 A6") == [(OBSERVE, "TM")]
    assert learner.choice_trace()[0].eval == 100.0  # asked before the A cycle is counted
    # the override is computed when asked (a kernel that re-asks could apply it)
    assert learner.reconsider() in ("rest", "turn_randomly")
    assert learner.last_criterion == "UO"


def test_choice_trace_reads_like_figure_15():
    learner = make()
    trial(learner, 0, "S3 A2 S4")
    trial(learner, 1, "S3 A2 S4")
    assert learner.format_choices("S") == "(1 observe default 100 0) (2 observe TM 100 71)"


# --- forgetting --------------------------------------------------------------------------------


def test_oldest_path_is_deleted_beyond_the_threshold():
    learner = make(deletion_threshold=2)
    trial(learner, 0, "S3")
    trial(learner, 1, "S2 A1 S2")
    trial(learner, 2, "S2 A1 F1 S1")
    assert learner.trees["S"].paths == 2
    assert tree(learner).startswith("((S 2) (A 2)")
    assert [r["deleted"] for r in learner.trial_log("S")] == [0, 0, 1]
    trial(learner, 3, "S2 A1 S2")  # reusing the trial-2 path makes it the newest again
    trial(learner, 4, "S2 A1 R1 S1")
    assert learner.trees["S"].paths == 2
    assert {e.trial for e in learner.trees["S"].ends()} == {4, 5}


def test_deletion_threshold_default_is_the_papers():
    assert BehaviorHistory().deletion_threshold == 25


# --- state -------------------------------------------------------------------------------------


def _run_mixed(learner: BehaviorHistory, first: int, count: int) -> None:
    streams = ["S3 A2 S4", "S20 A1 F3 A2 S2", "S2 A3 R2 A1 S2 H3 A2 H3", "S5 A1 T2 S1 A1 S3"]
    for k in range(first, first + count):
        trial(learner, k, streams[k % len(streams)])


def test_state_round_trips_exactly_through_json_between_trials():
    a = make(seed=5, mode="cycle")
    _run_mixed(a, 0, 12)
    b = make(seed=99, mode="cycle")
    b.load_state_dict(json.loads(json.dumps(a.state_dict())))
    assert b.state_dict() == a.state_dict()
    _run_mixed(a, 12, 8)
    _run_mixed(b, 12, 8)
    assert b.state_dict() == a.state_dict()
    assert b.describe() == a.describe()


@pytest.mark.parametrize("mode", ["maintenance", "cycle"])
def test_state_round_trips_in_the_middle_of_a_trial(mode):
    a = make(seed=2, mode=mode)
    _run_mixed(a, 0, 6)
    a.begin_trial(6)
    feed(a, "S20 A1")  # a recommendation pending at an A node
    b = make(seed=7, mode=mode)
    b.load_state_dict(json.loads(json.dumps(a.state_dict())))
    assert b.state_dict() == a.state_dict()
    for learner in (a, b):
        feed(learner, "A3 F2 A2 S3")
        learner.end_trial({})
    assert b.state_dict() == a.state_dict()
    assert b.choice_trace() == a.choice_trace()


def test_unknown_state_format_is_refused():
    with pytest.raises(ValueError, match="format 0 is not one of \\[2, 3\\]"):
        make().load_state_dict({"format": 0})


@pytest.mark.parametrize("mode", ["maintenance", "cycle"])
def test_kernel_conformance(mode):
    check_learner(lambda: BehaviorHistory(mode=mode), BehaviorHistory.conformance_options())


def test_registered_and_conformant(ethogram_installed_pm):
    check_registered(ethogram_installed_pm, "learner", "behavior_history")


def test_describe_prints_trees_in_list_notation_with_counts():
    learner = make()
    assert "no trial" in learner.describe()
    trial(learner, 0, "S3 A2 S4")
    trial(learner, 1, "S2 A1 F3 A2 S1")
    text = learner.describe()
    assert "Searching task tree (S): 8 nodes, 2 paths, 2 trials" in text
    assert "((S 2) (A 2) ((S 1) (E 1 71.4 @1)) ((F 1) (A 1) (S 1) (E 1 33.3 @2)))" in text
    assert "first junction SA" in text
    assert "evalGOT" in text


# --- bad input ---------------------------------------------------------------------------------


def test_options_must_include_observe():
    with pytest.raises(ValueError, match="needs 'observe' among its options"):
        BehaviorHistory().bind(["rest", "follow_side"])


@pytest.mark.parametrize(("params", "message"), [
    ({"deletion_threshold": 0}, "deletion_threshold: expected a positive integer"),
    ({"mode": "idle"}, "mode"),
    ({"kinds": {"Q": "sideways"}}, "kinds.Q: 'sideways' is not a behavior kind"),
])
def test_bad_parameters_are_named(params, message):
    with pytest.raises(ValueError, match=message):
        BehaviorHistory(**params)


def test_symbols_must_name_options():
    with pytest.raises(ValueError, match="symbols.jump: not one of the options"):
        BehaviorHistory(symbols={"jump": "J"}).bind(OPTIONS)


def test_stream_syntax():
    assert expand("S3 A2 F") == "SSSAAF"
    with pytest.raises(ValueError, match="cannot read"):
        expand("S3 -2")


def test_robust_to_entries_of_unknown_kind():
    learner = make()
    learner.begin_trial(0)
    for symbol in "OXYS":
        learner.observe(TraceEntry(symbol=symbol, behavior=symbol.lower(), kind=None))
    learner.observe(TraceEntry(symbol="Z", behavior="z", kind=BehaviorKind.BASIC))
    learner.end_trial({})
    assert tree(learner) == "((S 1) (Z 1) (E 1 100))"


def test_task_behaviors_of_no_listed_task_count_for_the_current_task():
    learner = make(tasks=["S", "H"])
    kinds = {"V": "task", "D": "task"}
    learner.begin_trial(0)
    feed(learner, "V2 S3 V2 A1 S1 H2 D3", kinds=kinds)
    learner.end_trial({})
    assert set(learner.trees) == {"S", "H"}
    assert tree(learner, "S") == f"((S 1) (A 1) (S 1) (E 1 {100 * (5 / 6)!r}))"
    assert tree(learner, "H") == "((H 1) (E 1 100))"
    assert learner.trial_log("H")[0]["cycles"] == 5


# --- it learns ---------------------------------------------------------------------------------

#: what follows the first obstacle, by the alternative behavior activated while avoiding it:
#: Rest lets the robot see its target, the others lead to more interference (a caricature of
#: P2's configuration (b), Fig. 5)
AFTER = {OBSERVE: "S3 A8 S6 A8 S6", "rest": "R4 S10", "follow_side": "F6 A6 S2 A6 S4",
         "turn_randomly": "T4 A6 S2 A6 S4"}


def run_world(learner: BehaviorHistory, trials: int, when: str,
              after: dict[str, str] = AFTER) -> list[str]:
    """Each trial: search, then avoid an obstacle for up to 7 cycles; an alternative behavior
    recommended meanwhile takes over at once (it subsumes Avoidance here) and the trial goes
    on as that option's consequence says."""
    used = []
    for k in range(trials):
        learner.begin_trial(k)
        feed(learner, "S8", when=when)
        activated = OBSERVE
        # one stream in maintenance mode (asked once); cycle by cycle otherwise
        for part in (["A7"] if when == "maintenance" else ["A1"] * 7):
            made = [o for o, _c in feed(learner, part, when=when) if o != OBSERVE]
            if made:
                activated = made[0]
                break
        used.append(activated)
        feed(learner, after[activated], when=when)
        learner.end_trial({})
    return used


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("mode", ["auto", "cycle"])
def test_learns_an_alternative_that_beats_observe_and_keeps_it(seed, mode):
    learner = make(seed=seed, mode=mode)
    used = run_world(learner, 40, when="cycle")
    assert learner.asked == "cycle"
    assert used[0] == OBSERVE  # a new path: the default
    strategy = used[-1]
    assert strategy != OBSERVE and used[-15:] == [strategy] * 15  # a stable strategy
    junction = learner.first_junction("S")
    assert junction.path() == "SA"
    expected = learner.option_expectations(junction)
    assert max(expected, key=expected.get) == strategy
    assert expected[strategy] > expected[OBSERVE]
    # exploration came from UO overriding TM while Avoidance kept control
    second = [c for c in learner.choice_trace() if c.trial == 2]
    assert [(c.criterion, c.position) for c in second[:2]] == [("TM", "SA"), ("UO", "SA")]
    # the tree stabilises: the last trials reuse stored paths
    assert all(r["added"] == 0 for r in learner.trial_log("S")[-10:])
    assert len({r["nodes"] for r in learner.trial_log("S")[-10:]}) == 1


def test_changes_strategy_when_the_world_changes():
    """Non-stationary conditions (P2 §4.1, configuration (d)): the strategy learned stops
    working, its stored performance decays over its last 10 uses, and the learner moves on."""
    learner = make(seed=0, mode="cycle")
    before = run_world(learner, 30, when="cycle")
    learned = before[-1]
    assert learned != OBSERVE
    changed = dict(AFTER)
    changed[learned] = AFTER[learned].split()[0] + " A12 S2 A12 S2 A12 S2"
    after = run_world(learner, 60, when="cycle", after=changed)
    assert learned not in after[-15:]


def test_asked_only_on_arrival_the_learner_does_not_explore_here():
    """With one question per maintenance node (``when = "maintenance"``), eval(t) is 100 % on
    arrival, TM keeps Observe, and no override can follow: the reason to ask every cycle."""
    learner = make(seed=0)
    used = run_world(learner, 20, when="maintenance")
    assert learner.asked == "unknown"
    assert set(used) == {OBSERVE}
    assert {c.criterion for c in learner.choice_trace()} <= {"default", "TM"}


def test_auto_mode_recognises_how_it_is_asked():
    every = make()
    every.begin_trial(0)
    feed(every, "S3", when="cycle")
    assert every.asked == "cycle"
    entry = make()
    entry.begin_trial(0)
    feed(entry, "S3 A2 S2 A1 S1", when="maintenance")
    assert entry.asked == "unknown"  # i.e. answered as a maintenance decision point
    assert [c.criterion for c in entry.choice_trace()] == ["default", "default"]


def test_got_markdown_table():
    text = table1().to_markdown([OBSERVE, "follow_side", "turn_randomly", "rest"])
    assert text.splitlines()[2:] == ["| observe | 32.0 | 8 |", "| follow_side | 56.0 | 40 |",
                                     "| turn_randomly | 24.0 | 9 |", "| rest | 26.0 | 13 |"]


def test_bench_smoke(capsys):
    from ethogram_behavior_history.bench import bench_learner, main

    result = bench_learner(trials=3, cycles=100)
    assert result["cycles"] == 300 and result["paths"] == 3
    assert main(["--only", "learner", "--quick"]) == 0
    assert "us per observed cycle" in capsys.readouterr().out


def test_resume_bytes_bench_smoke(capsys):
    """The state stays bounded: bytes per trial do not grow with the trial count."""
    from ethogram_behavior_history.bench import bench_resume_bytes, main

    sizes = {k: v["total"] for k, v in
             bench_resume_bytes(trials=80, cycles=300, at=(10, 40, 80)).items()}
    assert sizes[80] <= 2 * sizes[10], sizes
    assert sizes[80] <= 1.2 * sizes[40], sizes  # the tree is full: flat
    assert main(["--only", "resume-bytes", "--quick"]) == 0
    assert "resume bytes written per trial: " in capsys.readouterr().out


def test_the_activated_task_behavior_decides_the_task():
    """P2 sec. 3: trees are per task, "determined by the activated task-behavior"; V and D in
    use are recorded as the task's letter."""
    learner = make(task_behaviors={"searching_block": "S", "homing": "H", "drop_block": "H"})
    kinds = {"V": BehaviorKind.TASK, "S": BehaviorKind.TASK, "H": BehaviorKind.TASK,
             "D": BehaviorKind.TASK, "A": BehaviorKind.MAINTENANCE}
    search = ("searching_block", "velocity_control", "avoidance")
    home = ("homing", "velocity_control", "avoidance")
    drop = ("homing", "drop_block", "velocity_control")
    after = ("velocity_control", "avoidance")
    script = ([("V", search)] * 4 + [("A", search)] * 2 + [("S", search)] * 3
              + [("V", home)] * 2 + [("H", home)] * 2 + [("D", drop)] * 3
              + [("V", after)] * 5 + [("V", search)] * 2)
    learner.begin_trial(0)
    for symbol, active in script:
        learner.observe(TraceEntry(symbol=symbol, kind=kinds[symbol], behavior=symbol.lower(),
                                   active=active))
    learner.end_trial({})
    assert tree(learner, "S") == f"((S 2) ((A 1) (S 1) (E 1 {100 * 5 / 7!r})) ((E 1 100)))"
    assert tree(learner, "H") == "((H 1) (E 1 100))"
    assert [r["cycles"] for r in learner.trial_log("S")] == [9, 2]
    assert learner.trial_log("H")[0]["cycles"] == 7  # the 5 cycles after the drop: no task


def test_task_behaviors_validated():
    with pytest.raises(ValueError, match="task_behaviors.homing: the task is one letter"):
        BehaviorHistory(task_behaviors={"homing": "Home"})


def test_first_junction_skips_trials_without_interference():
    learner = make(symbols=SYMBOLS)
    learner.adopt(HistoryTree.from_list_notation(
        "((S 9) ((E 6 100)) ((A 3) ((S 2) (E 2 50)) ((R 1) (E 1 80))))"))
    junction = learner.first_junction("S")
    assert junction.path() == "SA"
    assert learner.option_expectations(junction) == {OBSERVE: 50.0, "rest": 80.0}
