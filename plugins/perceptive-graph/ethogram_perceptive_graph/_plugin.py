"""Registration only; the learner module is imported when a registry is first filled."""

from __future__ import annotations

from pathlib import Path

from ethogram import hookimpl

_ROBOTS = Path(__file__).parent / "robots"


@hookimpl
def ethogram_register_learners(registry):
    from ethogram_perceptive_graph.learner import PerceptiveGraphLearner

    registry.add(PerceptiveGraphLearner)


@hookimpl
def ethogram_register_behaviors(registry):
    from ethogram_perceptive_graph.behaviors import GoToGoal

    registry.add(GoToGoal)


@hookimpl
def ethogram_register_robots(registry):
    for path in sorted(_ROBOTS.glob("*.toml")):
        registry.add(path, name=path.stem)


@hookimpl
def ethogram_view_panels(run_dir, metadata):
    from ethogram_perceptive_graph.panels import run_panels

    return run_panels(run_dir, metadata)
