"""The P2 repertoire: conformance, activation conditions, the Fig. 3 wiring, trace symbols."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram import BehaviorKind, Command
from ethogram.spec import RobotSpec
from ethogram.testing import check_behavior, check_registered
from ethogram_foraging import (
    FORAGER_BEHAVIORS,
    FORAGER_LAYERS,
    FORAGER_SPEC,
    SEARCH_DELAY,
    Avoidance,
    DropBlock,
    FollowSide,
    Homing,
    Rest,
    SearchingBlock,
    TurnRandomly,
    VelocityControl,
)

FAR = 5.0


def obs(sonar=(FAR,) * 7, block=None, home=None, carrying=0, since=1e4):
    cam = np.zeros((2, 4), np.float32)
    for row, seen in ((0, block), (1, home)):
        if seen is not None:
            cam[row] = (1.0, seen[0], seen[1], 0.2)
    return {"sonar": np.array(sonar, np.float32), "camera": cam, "bump": 0,
            "block_in_front": carrying, "since_drop": np.array([since], np.float32)}


@pytest.mark.parametrize("name", sorted(FORAGER_BEHAVIORS))
def test_conformance(name):
    check_behavior(FORAGER_BEHAVIORS[name])


@pytest.mark.parametrize("name", sorted(FORAGER_BEHAVIORS))
def test_registered_by_name(ethogram_installed_pm, name):
    check_registered(ethogram_installed_pm, "behavior", name)


def test_names_symbols_and_kinds_are_p2s():
    table = {name: (cls.symbol, cls.kind) for name, cls in FORAGER_BEHAVIORS.items()}
    task, maint, alt = BehaviorKind.TASK, BehaviorKind.MAINTENANCE, BehaviorKind.ALTERNATIVE
    assert table == {
        "searching_block": ("S", task), "homing": ("H", task), "drop_block": ("D", task),
        "velocity_control": ("V", task), "avoidance": ("A", maint),
        "follow_side": ("F", alt), "rest": ("R", alt), "turn_randomly": ("T", alt),
    }
    # P2 sec. 3: "five seconds for Rest, and ten seconds for Follow-side and Turn-randomly"
    assert (FollowSide().duration, Rest().duration, TurnRandomly().duration) == (10.0, 5.0, 10.0)


def test_searching_waits_10_s_after_a_drop_and_not_while_pushing():
    s = SearchingBlock()
    assert s.applicable(obs(since=SEARCH_DELAY))
    assert not s.applicable(obs(since=SEARCH_DELAY - 0.1))
    assert not s.applicable(obs(carrying=1))
    assert s.command(obs()) is None, "no output without a block in view"
    left = s.command(obs(block=(0.3, 2.0)))
    assert left.right > left.left, "turns towards a block on the left"


def test_homing_while_pushing_and_drop_close_to_home():
    h, d = Homing(), DropBlock()
    assert h.applicable(obs(carrying=1)) and not h.applicable(obs())
    cmd = h.command(obs(carrying=1, block=(0.0, 0.16), home=(-0.3, 2.0)))
    assert cmd.left > cmd.right > 0, "pushes on, turning towards home on the right"
    assert not d.applicable(obs(carrying=1, home=(0.0, 2.0)))
    assert not d.applicable(obs(home=(0.0, 0.5)))
    assert d.applicable(obs(carrying=1, home=(0.0, 0.5)))
    phases = [d.command(obs())]
    while d.applicable(obs()):
        phases.append(d.command(obs()))
    assert len(phases) == 55, "push 1.5 s, back off 2 s, turn 2 s"
    assert phases[0] == Command(0.15, 0.15) and phases[20] == Command(-0.2, -0.2)
    assert phases[-1].left == -phases[-1].right


def test_homing_backs_off_after_pushing_blind_for_its_patience():
    h = Homing(patience=1.0, back_time=0.5)
    carrying = obs(carrying=1, block=(0.0, 0.16))
    cmds = [h.command(carrying) for _ in range(16)]
    assert all(c.left > 0 for c in cmds[:9])
    assert all(c == Command(-0.2, -0.2) for c in cmds[9:14])
    assert cmds[14].left > 0


def test_avoidance_always_except_near_home_while_carrying():
    a = Avoidance()
    a.reset(np.random.default_rng(0))
    assert a.applicable(obs())
    assert a.applicable(obs(carrying=1, home=(0.0, 2.0)))
    assert a.applicable(obs(home=(0.0, 0.8)))
    assert not a.applicable(obs(carrying=1, home=(0.0, 0.8)))
    a.reset(np.random.default_rng(0))
    assert a.command(obs()) is None, "no output in the open"
    wall_left = a.command(obs(sonar=(FAR, 0.3, 0.4, FAR, FAR, FAR, FAR)))
    assert wall_left.left > wall_left.right, "turns right, away from the obstacle on the left"


def test_avoidance_ignores_the_block_it_pushes_or_approaches():
    a = Avoidance()
    a.reset(np.random.default_rng(0))
    nose = (FAR, FAR, 0.15, 0.15, 0.15, FAR, FAR)
    assert a.command(obs(sonar=nose, carrying=1)) is None
    a.applicable(obs(sonar=nose, block=(0.0, 0.3)))
    assert a.command(obs(sonar=nose, block=(0.0, 0.3))) is None
    a.reset(np.random.default_rng(0))
    assert a.command(obs(sonar=nose)) is not None, "the same echo without a block is a wall"


def test_rest_stops_but_turns_away_from_a_close_obstacle():
    r = Rest()
    r.reset(np.random.default_rng(0))
    assert r.command(obs()) == Command(0.0, 0.0)
    turn = r.command(obs(sonar=(FAR, FAR, FAR, 0.3, FAR, FAR, FAR)))
    assert turn.left == -turn.right != 0, "rotates in place (P2 sec. 4.1)"


def test_follow_side_holds_the_wall_distance_and_yields_without_a_wall():
    f = FollowSide()
    f.reset(np.random.default_rng(0))
    assert f.command(obs()) is None
    too_far = f.command(obs(sonar=(0.7, FAR, FAR, FAR, FAR, FAR, FAR)))
    assert too_far.right > too_far.left > 0, "steers towards the wall on the left"
    f.reset(np.random.default_rng(0))
    too_close = f.command(obs(sonar=(0.25, FAR, FAR, FAR, FAR, FAR, FAR)))
    assert too_close.left > too_close.right, "and away when too close"


def test_turn_randomly_turns_by_random_angles_at_random_intervals():
    t = TurnRandomly()
    t.reset(np.random.default_rng(4))
    pattern = ["-" if c is None else "L" if c.right > c.left else "R"
               for c in (t.command(obs()) for _ in range(100))]
    text = "".join(pattern)
    assert "-" in text and ("L" in text or "R" in text)
    runs = [len(r) for r in text.replace("R", "L").split("-") if r]
    assert len(set(runs)) > 1, "turn angles vary"


def test_velocity_control_slows_near_obstacles():
    v = VelocityControl()
    assert v.command(obs()) == Command(0.45, 0.45)
    near = v.command(obs(sonar=(FAR, FAR, 0.5, 0.5, 0.5, FAR, FAR)))
    assert 0.12 < near.left < 0.45
    assert v.command(obs(carrying=1)) == Command(0.2, 0.2)


@pytest.fixture
def forager(ethogram_installed_pm):
    controller = RobotSpec.from_toml(FORAGER_SPEC).build(ethogram_installed_pm, name="pioneer_0")
    controller.reset(0)
    controller.begin_trial(0)
    return controller


def test_spec_wires_fig3(forager):
    assert tuple(forager.behaviors) == FORAGER_LAYERS
    assert forager.arbiter.layers == list(FORAGER_LAYERS)
    assert forager.control_period == 0.1


def test_trace_symbols_follow_the_subsumption(forager):
    forager.act(obs(block=(0.1, 1.5)))
    assert (forager.trace.behavior, forager.trace.symbol) == ("searching_block", "S")
    forager.act(obs())
    assert forager.trace.symbol == "V"
    forager.act(obs(sonar=(FAR, FAR, FAR, 0.3, FAR, FAR, FAR)))
    assert (forager.trace.symbol, forager.trace.kind) == ("A", BehaviorKind.MAINTENANCE)
    forager.act(obs(carrying=1, block=(0.0, 0.16), home=(0.2, 2.0)))
    assert forager.trace.symbol == "H"
    forager.act(obs(carrying=1, block=(0.0, 0.16), home=(0.0, 0.6)))
    assert forager.trace.symbol == "D"


def test_follow_side_subsumes_the_task_but_turn_randomly_does_not(forager):
    wall = (0.5, 0.9, FAR, FAR, FAR, FAR, FAR)
    forager.activate("follow_side")
    forager.act(obs(sonar=wall, block=(0.1, 1.5)))
    assert forager.trace.symbol == "F", "Follow-side may subsume Searching-block"
    forager.begin_trial(1)
    forager.activate("turn_randomly")
    symbols = set()
    for _ in range(40):
        forager.act(obs(block=(0.1, 1.5)))
        symbols.add(forager.trace.symbol)
    assert symbols == {"S"}, "Turn-randomly may not subsume Searching-block"
    for _ in range(40):
        forager.act(obs())
        symbols.add(forager.trace.symbol)
    assert "T" in symbols, "but it turns the robot when the target is not in view"


def test_rest_runs_for_5_s(forager):
    forager.activate("rest")
    symbols = []
    for _ in range(60):
        forager.act(obs())
        symbols.append(forager.trace.symbol)
    assert symbols == ["R"] * 50 + ["V"] * 10
