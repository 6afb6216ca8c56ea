"""``ethogram view`` works for runs of every shipped scene and learner that ``ethogram run``
accepts: for each, a short run's page opens in headless Chromium with no console error, draws
the arena and every robot's ribbon, and renders every panel the plugins contribute.

What is run comes from the registries, not from a list kept here:

* every registered robot spec on every registered scene, where ``run`` accepts the pair (its
  preflight: the scene builds with the robot and gives every observation the robot reads) —
  each robot with its own learners (the tabular RL scenes take no shipped robot: their agents
  are driven through Gymnasium, see docs/rl.md);
* every registered learner (and no learning) at the decision point of the demo's Pioneer on
  the foraging scene, with the parameters ``ethogram compare`` runs it with, where it can serve
  there (else the test says why it is skipped);
* every registered learner (and the priority rule) as the task learner of a one-task hierarchy
  on the navigation scene (P1's obstacle avoider; the shipped goal seeker needs P1's signals
  applied, which ``run`` does not do), where the robot builds with it.

Runs are 1 trial of 40 cycles; the browser tests of one page in depth are in
``tests/test_view_browser.py``.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest


def _sibling(name: str):
    """A module of this folder (the tests import in importlib mode: no sys.path entry)."""
    spec = importlib.util.spec_from_file_location(f"_{name}", Path(__file__).with_name(f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_browser = _sibling("test_view_browser")
AVOIDER, browser_missing, chromium = _browser.AVOIDER, _browser.browser_missing, _browser.chromium
console_errors, open_page = _browser.console_errors, _browser.open_page
CYCLES = 40


def _pm():
    from ethogram import get_plugin_manager

    return get_plugin_manager()


def _names(registry: str) -> list[str]:
    try:
        return getattr(_pm(), registry).names()
    except Exception:  # noqa: BLE001 - collection must not fail; the tests below will
        return []


LEARNERS = [None, *_names("learners")]
ROBOTS = _names("robots")


def _experiment(scene: str, robot: str, extra: str = "") -> str:
    return (f'[experiment]\nname = "{scene}-view"\ntrials = 1\nseeds = [0]\n'
            f'max_cycles = {CYCLES}\n\n[scene]\ntype = "{scene}"\n{extra}\n'
            f'[robots.a]\nspec = "{robot}"\ncount = 1\n\n'
            f'[record]\nsnapshots = [0]\ncheckpoint_every = 1\n')


@pytest.fixture(scope="module")
def pm():
    return _pm()


@pytest.fixture(scope="module")
def driver():
    reason = browser_missing()
    if reason:
        pytest.skip(reason)
    with chromium(1280, 1200) as d:
        yield d


@pytest.fixture(scope="module")
def accepted(pm, tmp_path_factory):
    """``{scene: [robot spec names run accepts on it]}`` over the registries."""
    from ethogram.errors import UserError
    from ethogram.runner.experiment import Runner
    from ethogram.spec import ExperimentSpec

    folder = tmp_path_factory.mktemp("accepted")
    found: dict[str, list[str]] = {}
    for scene in pm.scenes.names():
        found[scene] = []
        for robot in pm.robots.names():
            path = folder / f"{scene}-{robot}.toml"
            path.write_text(_experiment(scene, robot))
            try:
                Runner(ExperimentSpec.from_toml(path, pm), pm, folder / path.stem).preflight()
            except (UserError, ValueError):
                continue
            found[scene].append(robot)
    return found


def check_page(driver, run: Path, pm) -> None:
    """Write ``run``'s page, open it; no console error, the arena, ribbons and panels drawn."""
    from ethogram.runner.view import write_view

    page = write_view(run, None, pm)
    open_page(driver, str(page))
    assert console_errors(driver) == []
    data = driver.execute_script("return window.ethogramView.data")
    assert data["trials"] and data["trials"][0]["agents"]
    assert driver.execute_script("const c = document.getElementById('ribbons');"
                                 "return c.width > 0 && c.height > 0")
    shown = driver.find_elements("css selector", "#panels .panel")
    assert len(shown) == len(data["panels"])
    assert [p.get_attribute("data-kind") for p in shown] == [p["kind"] for p in data["panels"]]


def _run(spec, pm, out: Path) -> Path:
    from ethogram.runner import run_experiment

    result = run_experiment(spec, pm, out)
    assert result.status == "completed"
    return out


def test_the_shipped_scenes_take_shipped_robots(accepted):
    """Foraging runs the shipped robots; navigation is covered by the avoider below."""
    assert {"pioneer-history", "r1-wanderer"} <= set(accepted.get("foraging", []))


@pytest.mark.parametrize("robot", ROBOTS)
def test_every_shipped_robot_on_every_scene_run_accepts(robot, accepted, driver, pm, tmp_path):
    from ethogram.spec import ExperimentSpec

    scenes = [scene for scene, robots in accepted.items() if robot in robots]
    if not scenes:
        pytest.skip(f"'ethogram run' accepts robot {robot!r} on no scene as it is "
                    f"(scenes: {', '.join(accepted)})")
    for scene in scenes:
        path = tmp_path / f"{scene}.toml"
        path.write_text(_experiment(scene, robot))
        check_page(driver, _run(ExperimentSpec.from_toml(path, pm), pm, tmp_path / scene), pm)


@pytest.fixture(scope="module")
def demo_point(pm, tmp_path_factory):
    """The demo's experiment cut to the Pioneer alone, and which learners can serve its point."""
    from ethogram.runner.compare import candidates
    from ethogram.spec import ExperimentSpec

    folder = tmp_path_factory.mktemp("demo")
    text = _experiment("foraging", "pioneer-history", 'arena = "pen-multi"\n')
    (folder / "demo.toml").write_text(text.replace("[robots.a]", "[robots.pioneer]"))
    spec = ExperimentSpec.from_toml(folder / "demo.toml", pm)
    serving, rejected, params = candidates(spec, pm, "pioneer", "history")
    return spec, serving, rejected, params


@pytest.mark.parametrize("learner", LEARNERS, ids=lambda n: n or "no-learning")
def test_every_learner_at_the_foraging_decision_point(learner, demo_point, driver, pm, tmp_path):
    from ethogram.runner.compare import swap_learner

    spec, serving, rejected, params = demo_point
    if learner not in serving:
        pytest.skip(f"{learner} cannot serve the demo's decision point: {rejected[learner]}")
    swapped = swap_learner(spec, pm, "pioneer", "history", learner, params.get(learner))
    check_page(driver, _run(swapped, pm, tmp_path / "run"), pm)


@pytest.mark.parametrize("learner", LEARNERS, ids=lambda n: n or "priority-rule")
def test_every_learner_in_a_hierarchy_task_on_the_navigation_scene(learner, driver, pm,
                                                                    tmp_path):
    from ethogram.errors import SpecError, UserError
    from ethogram.spec import ExperimentSpec

    if "navigation" not in pm.scenes.names():
        pytest.skip("ethogram-navigation is not installed")
    table = "" if learner is None else f'learner = {{ type = "{learner}" }}'
    robot, n = re.subn(r"^learner = \{.*\}$", table, AVOIDER, flags=re.M)
    assert n == 1
    (tmp_path / "avoider.toml").write_text(robot)
    (tmp_path / "spec.toml").write_text(_experiment("navigation", "avoider.toml",
                                                    'arena = "khepera-goal"\n'))
    try:
        spec = ExperimentSpec.from_toml(tmp_path / "spec.toml", pm)
        from ethogram.runner.experiment import Runner

        Runner(spec, pm, tmp_path / "probe").preflight()
    except (SpecError, UserError, ValueError) as exc:
        pytest.skip(f"{learner} cannot be a hierarchy task's learner on navigation: {exc}")
    check_page(driver, _run(spec, pm, tmp_path / "run"), pm)
