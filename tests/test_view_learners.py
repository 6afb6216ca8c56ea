"""``ethogram view`` shows runs of every shipped scene and learner: for each learner that can
serve the demo's decision point (as ``ethogram compare`` finds them, plus no learning) and for a
hierarchy of perceptive-graph agents on the navigation scene, the page's data has the behavior
in control of every robot in every recorded cycle, the choices the event log has, and a page
is written. (The pages in a browser: ``tests/test_view_browser.py``.)"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip("ethogram_foraging")
pytest.importorskip("ethogram_behavior_history")


@pytest.fixture(scope="module")
def pm():
    from ethogram import get_plugin_manager

    return get_plugin_manager()


@pytest.fixture(scope="module")
def demo(pm, tmp_path_factory):
    """The demo's experiment, one recorded trial of 120 cycles."""
    from ethogram.spec import ExperimentSpec

    folder = tmp_path_factory.mktemp("spec")
    text = (ROOT / "docs" / "examples" / "demo.toml").read_text()
    for key, short in (("trials", "1"), ("max_cycles", "120"), ("snapshots", "[0]")):
        text, n = re.subn(rf"^{key} = .*$", f"{key} = {short}", text, flags=re.M)
        assert n == 1, key
    (folder / "demo.toml").write_text(text)
    return ExperimentSpec.from_toml(folder / "demo.toml", pm)


def learners_of(spec, pm):
    from ethogram.runner.compare import candidates

    serving, _rejected, params = candidates(spec, pm, "pioneer", "history")
    return [(learner, params.get(learner)) for learner in serving]


def check_page(run: Path, pm) -> dict:
    """The page of ``run``: each recorded cycle's behavior in control is the snapshot label."""
    from ethogram.runner.view import page_html, run_data

    data = run_data(run, pm)
    assert data["trials"], "no recorded trial"
    for trial in data["trials"]:
        lines = [json.loads(x) for x in (run / "snapshots" / f"seed-{trial['seed']}" /
                                         f"trial-{trial['trial']}.jsonl").read_text().splitlines()]
        for line in lines[2:]:
            for agent, label in line["labels"].items():
                d = trial["control"][agent][line["cycle"] - 1]
                assert trial["decisions"][d]["winner"] == label
        logged = [(e["cycle"], e["agent"], e["learner"], e["option"])
                  for e in map(json.loads, (run / "events.jsonl").read_text().splitlines())
                  if "learner" in e and e["trial"] == trial["trial"]
                  and e["seed"] == trial["seed"]]
        assert sorted(c[:4] for c in trial["choices"]) == sorted(map(list, logged))
        assert trial["layout"] and trial["layout"]["robots"].keys() == set(trial["agents"])
    page = page_html(data)
    assert page.startswith("<!DOCTYPE html>")
    return data


def test_every_learner_of_the_demo_decision_point(demo, pm, tmp_path):
    from ethogram.runner import run_experiment
    from ethogram.runner.compare import swap_learner

    learners = learners_of(demo, pm)
    names = [name for name, _params in learners]
    assert None in names and "behavior_history" in names and len(names) > 2
    for learner, params in learners:  # with the parameters `ethogram compare` runs it with
        spec = swap_learner(demo, pm, "pioneer", "history", learner, params)
        run = tmp_path / str(learner)
        run_experiment(spec, pm, run)
        data = check_page(run, pm)
        panels = {p["plugin"] for p in data["panels"]}
        if learner == "behavior_history":
            assert "behavior-history" in panels
        else:
            assert "behavior-history" not in panels, learner


def test_a_hierarchy_of_perceptive_graph_agents_on_the_navigation_scene(pm, tmp_path):
    pytest.importorskip("ethogram_navigation")
    pytest.importorskip("ethogram_perceptive_graph")
    from ethogram.runner import run_experiment
    from ethogram.spec import ExperimentSpec

    browser = (ROOT / "tests" / "test_view_browser.py").read_text()
    spec_text = re.search(r'^NAVIGATION = """\n(.*?)^"""', browser, re.M | re.S).group(1)
    robot_text = re.search(r'^AVOIDER = """\n(.*?)^"""', browser, re.M | re.S).group(1)
    (tmp_path / "goal.toml").write_text(spec_text.replace("trials = 3", "trials = 2"))
    (tmp_path / "avoider.toml").write_text(robot_text)
    run_experiment(ExperimentSpec.from_toml(tmp_path / "goal.toml", pm), pm, tmp_path / "run")
    data = check_page(tmp_path / "run", pm)
    trial = data["trials"][0]
    assert {d["path"][0] for d in trial["decisions"] if d["path"]} == {"a2"}  # the task path
    # the task's learner reports its choices through the hierarchy (Arbiter.choices), each
    # with its criterion, and only when the answer or the criterion changes
    choices = [c for t in data["trials"] for c in t["choices"]]
    assert choices and {c[2] for c in choices} == {"a2"}
    assert {c[4] for c in choices} <= {"quality", "priority", "lost", "execute"}
    for t in data["trials"]:  # a2 is the root: it never leaves the path within a trial
        mine = sorted(t["choices"], key=lambda c: c[0])
        assert all((a[3], a[4]) != (b[3], b[4]) for a, b in zip(mine, mine[1:]))
    titles = [p["title"] for p in data["panels"] if p["plugin"] == "perceptive_graph"]
    assert titles == ["Perceptive graph nodes per agent", "Constraint failures blamed on each agent",
                      "Perceptive graphs at the last checkpoint"]
