"""Hook implementations of the behavior-history plugin: registration only; the learner and
the figures are imported inside the hooks."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_learners(registry):
    from ethogram_behavior_history._learner import BehaviorHistory

    registry.add(BehaviorHistory)


@hookimpl
def ethogram_figures(run_dir, out_dir, metadata):
    from ethogram_behavior_history.figures import run_figures

    return run_figures(run_dir, out_dir, metadata)


@hookimpl
def ethogram_view_panels(run_dir, metadata):
    from ethogram_behavior_history.panels import run_panels

    return run_panels(run_dir, metadata)


@hookimpl
def ethogram_register_robots(registry):
    from pathlib import Path

    robots = Path(__file__).parent / "robots"
    registry.add(robots / "pioneer-history.toml", name="pioneer-history")
    registry.add(robots / "pioneer-random.toml", name="pioneer-random")
