"""The panels ``ethogram view`` shows of a behavior-history learner (``ethogram_view_panels``)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from ethogram import OBSERVE
from ethogram_behavior_history import BehaviorHistory
from ethogram_behavior_history._tree import HistoryTree
from ethogram_behavior_history.panels import run_panels, tree_roots
from ethogram_behavior_history.streams import feed

STREAMS = ["S3 A2 S4 H3 A1 H2", "S20 A1 F3 A2 S2 H2", "S2 A3 R2 A1 S2 H3 A2 H3"]


def flatten(segment) -> str:
    """A page segment back in list notation: "(" label branches... ")"."""
    inner = segment["label"] + "".join(" " + flatten(c) for c in segment["children"])
    return f"({inner})"


def test_a_tree_is_folded_at_its_junctions_in_list_notation():
    text = ("((S 5) (A 5) ((S 3) (A 3) (S 3) (E 3 60)) ((F 2) (A 2) ((S 1) (E 1 80)) "
            "((T 1) (S 1) (E 1 70))))")  # P2 Fig. 1
    tree = HistoryTree.from_list_notation(text)
    (root,) = tree_roots(tree)
    assert root["label"] == "(S 5) (A 5)"
    assert [c["label"] for c in root["children"]] == ["(S 3) (A 3) (S 3) (E 3 60)",
                                                       "(F 2) (A 2)"]
    assert flatten(root) == text  # nothing lost, nothing added
    # E(eval) where the paths part (Relation 2): (60 * 3 + 80 + 70) / 5 = 66
    assert root["detail"].startswith("E(eval) 66.0; E_i S 60.0, F 75.0")
    assert "detail" not in root["children"][0]  # a path's end: its eval is in its end node
    assert tree_roots(HistoryTree("S")) == []


def test_panels_walk_the_checkpoints(tmp_path, ethogram_installed_pm):
    learner = BehaviorHistory()
    learner.bind((OBSERVE, "follow_side", "rest", "turn_randomly"))
    learner.reset(np.random.default_rng(0))
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    for k in range(4):
        learner.begin_trial(k)
        feed(learner, STREAMS[k % len(STREAMS)])
        learner.end_trial({})
        if k % 2:
            data = {"seed": 0, "trial": k, "learners": {"pioneer_0": {
                "history": learner.state_dict()}, "r1_0": {"other": {"format": 9}}}}
            (run / "checkpoints" / f"seed-0-trial-{k}.json").write_text(json.dumps(data))
    panels = run_panels(run)
    trees = [p for p in panels if p["kind"] == "tree"]
    assert [p["title"] for p in trees] == ["Searching task tree: seed 0, pioneer_0, history",
                                           "Homing task tree: seed 0, pioneer_0, history"]
    labels = [v["label"] for v in trees[0]["versions"]]
    assert [re.match(r"after trial (\d+):", x).group(1) for x in labels] == ["1", "3"]
    nodes = learner.trees["S"].node_count()
    assert labels[-1] == f"after trial 3: {nodes} nodes, {learner.trees['S'].paths} paths"
    assert flatten(trees[0]["versions"][-1]["roots"][0]) == \
        learner.trees["S"].to_list_notation(digits=1)
    series = [p for p in panels if p["kind"] == "series"]
    assert {p["title"] for p in series} >= {"Nodes in the Searching tree per trial of the task",
                                            "E(eval) at the first junction, Searching task"}
    nodes_line = series[0]["lines"][0]
    assert nodes_line["label"] == "seed 0 pioneer_0" and nodes_line["y"][-1] == nodes
    # the hook as the view calls it: plain data, checked by the kernel
    from ethogram.runner.view import check_panel

    for result in ethogram_installed_pm.hook.ethogram_view_panels(run_dir=run, metadata={}):
        for panel in result or ():
            check_panel(panel, "behavior-history")
    assert run_panels(tmp_path) is None  # no checkpoint of this learner: no panel


@pytest.mark.parametrize("stream", STREAMS)
def test_every_stored_path_is_in_the_folded_tree(stream):
    learner = BehaviorHistory()
    learner.bind((OBSERVE, "follow_side", "rest", "turn_randomly"))
    learner.reset(np.random.default_rng(1))
    learner.begin_trial(0)
    feed(learner, stream)
    learner.end_trial({})
    for tree in learner.trees.values():
        (root,) = tree_roots(tree)
        assert flatten(root) == tree.to_list_notation(digits=1)


def _run_with_checkpoints(run):
    """A run directory with two checkpoints of a learner and its records in learners.jsonl."""
    from ethogram.runner.rundir import learner_line

    learner = BehaviorHistory()
    learner.bind((OBSERVE, "follow_side", "rest", "turn_randomly"))
    learner.reset(np.random.default_rng(0))
    (run / "checkpoints").mkdir(parents=True)
    lines = []
    for k in range(4):
        learner.begin_trial(k)
        feed(learner, STREAMS[k % len(STREAMS)])
        learner.end_trial({})
        lines += [learner_line(0, k, "pioneer_0", "history", r) for r in learner.records()]
        if k % 2:
            data = {"seed": 0, "trial": k, "learners": {"pioneer_0": {
                "history": learner.state_dict()}}}
            (run / "checkpoints" / f"seed-0-trial-{k}.json").write_text(json.dumps(data))
    (run / "learners.jsonl").write_text("".join(line + "\n" for line in lines))
    return run / "checkpoints" / "seed-0-trial-3.json"


def _damage_state(path, edit):
    data = json.loads(path.read_text())
    edit(data["learners"]["pioneer_0"]["history"])
    path.write_text(json.dumps(data))


@pytest.mark.parametrize(("damage", "where", "message"), [
    (lambda c: c.write_text("{zz"), "checkpoint", "cannot be read: not valid JSON"),
    (lambda c: c.write_text('{"learners": [1]}'), "checkpoint", "damaged or not written"),
    (lambda c: _damage_state(c, lambda s: s["trees"].update(
        S={"segments": [[5, "SA", 1]], "ends": []})), "checkpoint",
     "segment 0 has parent 5, not an earlier segment"),
    (lambda c: _damage_state(c, lambda s: s.update(got=[1])), "checkpoint",
     "damaged or not written"),
    (lambda c: _damage_state(c, lambda s: s.update(rng={"x": 1})), "checkpoint",
     "damaged or not written"),
    (lambda c: (c.parent.parent / "learners.jsonl").write_text(
        json.dumps({"seed": 0, "trial": 0, "record": {"choice": "x"}}) + "\n"),
     "learners.jsonl:1", "not a behavior-history record"),
    (lambda c: (c.parent.parent / "learners.jsonl").write_text(
        json.dumps({"seed": "a", "trial": 0, "record": {}}) + "\n"),
     "learners.jsonl:1", "'seed' and 'trial' must be integers"),
])
def test_a_damaged_checkpoint_or_record_is_an_error_naming_the_file(tmp_path, damage, where,
                                                                     message):
    """What ``ethogram view`` and ``ethogram plot`` read of this learner, crafted or damaged:
    one UserError naming the file (the CLI prints it as one line, exit 2)."""
    from ethogram.errors import UserError
    from ethogram_behavior_history.figures import learners_in

    checkpoint = _run_with_checkpoints(tmp_path / "run")
    assert run_panels(tmp_path / "run") and learners_in(tmp_path / "run")  # intact: fine
    damage(checkpoint)
    name = checkpoint.name if where == "checkpoint" else where
    for read in (run_panels, learners_in):
        with pytest.raises(UserError, match=message) as info:
            read(tmp_path / "run")
        assert name in str(info.value) and "\n" not in str(info.value)
