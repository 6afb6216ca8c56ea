"""A short version of every stage of P1's protocol, the Fig. 6 spec, the go-to-goal context."""

from __future__ import annotations

import json
import math

import pytest
from ethogram.spec import RobotSpec
from ethogram.testing import check_behavior

from ethogram_perceptive_graph import MASTER_AGENT_INPUTS
from ethogram_perceptive_graph.behaviors import GoToGoal
from ethogram_perceptive_graph.figures import plot_goal_paths
from ethogram_perceptive_graph.reproduce import (
    MAX_LOWER_NODES,
    PATH_EVERY,
    STAGES,
    Stage,
    build_controller,
    main,
    make_env,
    run_attempt,
    train,
)

pytest.importorskip("ethogram_navigation")

SHORT = {"criterion": 600, "max_trials": 150, "a0_max_trials": 3, "a0_max_steps": 300}


def test_fig6_spec_is_registered_and_builds(ethogram_installed_pm):
    path = ethogram_installed_pm.registry("robot").get("khepera-goal-seeker")
    controller = RobotSpec.from_toml(path).build(ethogram_installed_pm)
    learners = controller.learners()
    assert sorted(learners) == ["a0", "a1", "a1_prime", "a2", "a2_prime"]
    assert learners["a0"].inputs == list(MASTER_AGENT_INPUTS)
    assert learners["a0"].options == ("go_to_goal", "a1", "a1_prime")
    # lost states: A0 delays the loss (README, "Deviations"); the lower agents as P1 reads
    assert learners["a0"].lost == "delay" and learners["a2"].lost == "priority"
    assert learners["a2"].options == ("forward", "move_right", "turn_right")
    tasks = controller.arbiter.tasks
    assert tasks["a0"]["constraint"] == ["!bump", "!blk"]  # P1 Fig. 6
    assert tasks["a1"]["constraint"] == ["!bump", "fwl"]
    assert tasks["a1_prime"]["constraint"] == ["!bump", "fwr"]


def test_a_stage_controller_is_the_sub_hierarchy(ethogram_installed_pm):
    controller = build_controller(ethogram_installed_pm, "a1")
    assert controller.arbiter.root == "a1"
    assert sorted(controller.learners()) == ["a1", "a2"]
    with pytest.raises(ValueError, match="'a9' is not a task"):
        build_controller(ethogram_installed_pm, "a9")


def test_go_to_goal_steers_by_alpha():
    check_behavior(GoToGoal)
    rule = GoToGoal()
    assert rule.command({"alpha": 0.1}) == (0.012, 0.012)  # B1
    assert rule.command({"alpha": 1.0}) == (0.0, 0.008)  # B3 toward a goal on the left
    assert rule.command({"alpha": -1.0}) == (0.008, 0.0)  # B2
    assert rule.command({"alpha": 3.0}) == (-0.008, 0.008)  # B5, goal behind on the left
    with pytest.raises(ValueError, match="tolerance"):
        GoToGoal(tolerance=math.pi)


@pytest.fixture(scope="module")
def attempt():
    learned = {}
    return run_attempt(0, list(STAGES), learned=learned, **SHORT), learned


def test_stage_one_agents_reach_the_criterion(attempt):
    result, _ = attempt
    for name in ("a2", "a2_prime", "a1", "a1_prime"):
        stage = result["stages"][name]
        assert stage["success"], name
        trials = stage["trials"]
        assert trials[-1]["steps"] == SHORT["criterion"]
        assert all(t["outcome"] == "failure" and t["blamed"] for t in trials[:-1])
        # a failure names the literals of the trained agent's constraint that broke
        allowed = {"a2": {"!bump"}, "a1": {"!bump", "fwl"}}[name.removesuffix("_prime")]
        allowed = {"fwr" if x == "fwl" and name == "a1_prime" else x for x in allowed}
        assert all(t["broke"] and set(t["broke"]) <= allowed for t in trials[:-1])
        assert "broke" not in trials[-1]
        assert stage["agents"][name]["nodes"] <= MAX_LOWER_NODES  # P1 §3.3 bound
        # P1 Fig. 9: failures add nodes, trial after trial
        nodes = [t["nodes"] for t in trials]
        assert nodes == sorted(nodes)


def test_wall_followers_start_from_the_trained_avoiders(attempt):
    result, learned = attempt
    a2_end = result["stages"]["a2"]["agents"]["a2"]["nodes"]
    assert result["stages"]["a1"]["agents"]["a2"]["nodes"] >= a2_end
    assert set(result["stages"]["a1"]["blamed"]) <= {"a1", "a2"}
    assert set(learned) == {"a0", "a1", "a1_prime", "a2", "a2_prime"}


def test_stage_two_runs_a0_over_the_contexts(attempt):
    result, _ = attempt
    stage = result["stages"]["a0"]
    assert 1 <= stage["trials_to_success"] <= SHORT["a0_max_trials"]
    assert all(t["outcome"] in ("failure", "goal", "timeout") for t in stage["trials"])
    assert stage["agents"]["a0"]["perceptive_nodes"] >= 1


def test_a_goal_trial_keeps_the_robots_path_for_fig7(ethogram_installed_pm, rng, tmp_path):
    # above the wall before the goal of khepera-goal (0.88, 0.88): "go to the goal" gets there
    stage = Stage("a0", "khepera-goal", [0.68, 0.9, 0.0], goal=True)
    controller = build_controller(ethogram_installed_pm, "a0")
    controller.reset(rng)
    env = make_env(stage, 0)
    [record] = train(controller, env, stage, criterion=0, max_trials=1, max_steps=3000, rng=rng)
    assert record["outcome"] == "goal"
    path = record["path"]
    assert len(path) == record["steps"] // PATH_EVERY + 2  # one point every PATH_EVERY, and the end
    assert math.dist(path[0], (0.68, 0.9)) < 1e-3
    assert math.dist(path[-1], (0.88, 0.88)) <= 0.06 + 1e-3  # inside the goal region
    figure = plot_goal_paths({0: path, 1: path[: len(path) // 2]}, "khepera-goal",
                             tmp_path / "fig7.png")
    assert figure.read_bytes().startswith(b"\x89PNG")


def test_the_command_writes_table_json_and_figures(tmp_path, capsys):
    assert main(["--attempts", "1", "--criterion", "200", "--stages", "a2",
                 "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["fig8_a2.png", "fig9_a2.png", "results.json", "results.md", "states"]
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["criterion"] == 200 and len(data["attempts"]) == 1
    table = (tmp_path / "results.md").read_text()
    assert "| a2 | 1/1 |" in table and "32 to 56 trials" in table
    saved = json.loads((tmp_path / "states" / "seed0-a2.json").read_text())
    assert set(saved) == {"a2"} and saved["a2"]["format"] == "perceptive_graph/1"


def test_resume_continues_the_protocol_from_the_saved_states(tmp_path):
    out = str(tmp_path)
    assert main(["--attempts", "1", "--criterion", "200", "--stages", "a2", "--out", out]) == 0
    first = json.loads((tmp_path / "results.json").read_text())["attempts"][0]
    assert main(["--attempts", "1", "--stages", "a1", "--resume", "--out", out]) == 0
    data = json.loads((tmp_path / "results.json").read_text())
    attempt = data["attempts"][0]
    assert list(attempt["stages"]) == ["a2", "a1"]
    assert attempt["stages"]["a2"] == first["stages"]["a2"]  # kept, not run again
    assert data["criterion"] == 200 and "--resume" in data["command"]
    # A1 started from the saved A2: A2's graph is at least as big as at the end of its stage
    a2_nodes = attempt["stages"]["a2"]["agents"]["a2"]["nodes"]
    assert attempt["stages"]["a1"]["agents"]["a2"]["nodes"] >= a2_nodes
    assert "| a1 | 1/1 |" in (tmp_path / "results.md").read_text()
    with pytest.raises(SystemExit):
        main(["--attempts", "2", "--stages", "a1", "--resume", "--out", out])


def test_a_stage_can_be_run_again_from_the_state_saved_before_it(tmp_path):
    out = str(tmp_path)
    assert main(["--attempts", "1", "--criterion", "200", "--stages", "a2,a1", "--out", out]) == 0
    # a state is saved after every stage of the attempt, not only after the last one
    assert sorted(p.name for p in (tmp_path / "states").iterdir()) == ["seed0-a1.json",
                                                                      "seed0-a2.json"]
    first = json.loads((tmp_path / "results.json").read_text())["attempts"][0]
    assert main(["--attempts", "1", "--stages", "a1", "--resume", "--out", out]) == 0
    again = json.loads((tmp_path / "results.json").read_text())["attempts"][0]
    assert list(again["stages"]) == ["a2", "a1"] and again["stages"]["a2"] == first["stages"]["a2"]
    # each stage has its own random numbers: resumed, A1 learns exactly as it did the first time
    for key in ("trials", "agents", "blamed", "steps"):
        assert again["stages"]["a1"][key] == first["stages"]["a1"][key]


def test_resume_of_some_attempts_keeps_the_others(tmp_path):
    out = str(tmp_path)
    assert main(["--attempts", "2", "--criterion", "200", "--stages", "a2", "--out", out]) == 0
    before = json.loads((tmp_path / "results.json").read_text())["attempts"]
    assert main(["--seed", "1", "--attempts", "1", "--stages", "a1", "--resume",
                 "--out", out]) == 0
    after = json.loads((tmp_path / "results.json").read_text())["attempts"]
    assert [a["seed"] for a in after] == [0, 1]
    assert after[0] == before[0]  # not named: kept as it was
    assert list(after[1]["stages"]) == ["a2", "a1"]


def test_add_reports_new_attempts_with_the_earlier_ones(tmp_path, capsys):
    out = str(tmp_path)
    assert main(["--attempts", "1", "--criterion", "200", "--stages", "a2", "--out", out]) == 0
    first = json.loads((tmp_path / "results.json").read_text())["attempts"][0]
    assert main(["--seed", "1", "--attempts", "1", "--criterion", "200", "--stages", "a2",
                 "--add", "--out", out]) == 0
    data = json.loads((tmp_path / "results.json").read_text())
    assert [a["seed"] for a in data["attempts"]] == [0, 1]
    assert data["attempts"][0] == first  # kept as it was
    assert "; then " in data["command"] and "--add" in data["command"]
    assert "| a2 | 2/2 |" in (tmp_path / "results.md").read_text()
    for argv, message in ((["--criterion", "300", "--stages", "a2"], "--criterion 200"),
                          (["--criterion", "200", "--stages", "a1"], "--stages a2")):
        with pytest.raises(SystemExit):
            main(["--seed", "2", "--attempts", "1", *argv, "--add", "--out", out])
        assert message in capsys.readouterr().err


def test_blk_window_sets_when_a_trap_is_punished(tmp_path, capsys):
    runs = {}
    for window in (1, 10**6):
        out = tmp_path / str(window)
        assert main(["--attempts", "1", "--stages", "a0", "--a0-max-trials", "4",
                     "--a0-max-steps", "3000", "--blk-window", str(window),
                     "--out", str(out)]) == 0
        runs[window] = json.loads((out / "results.json").read_text())["attempts"][0]
        assert runs[window]["stages"]["a0"]["blk_window"] == window
        assert runs[window]["stages"]["a0"]["max_steps"] == 3000  # the fig8 time-out line
        assert f"BLK after {window:,} learning step" in (out / "results.md").read_text()
    broke = {w: [t.get("broke") for t in r["stages"]["a0"]["trials"]] for w, r in runs.items()}
    assert ["!blk"] in broke[1]  # sent as soon as a cycle is seen
    assert ["!blk"] not in broke[10**6]  # never within a trial of 3,000 steps
    with pytest.raises(SystemExit) as exit_:
        main(["--stages", "a0", "--blk-window", "0", "--out", str(tmp_path / "x")])
    assert exit_.value.code == 2 and "--blk-window: 0" in capsys.readouterr().err


def test_unknown_stage_is_refused(capsys):
    with pytest.raises(SystemExit):
        main(["--stages", "a3"])
    assert "unknown stage 'a3'" in capsys.readouterr().err
