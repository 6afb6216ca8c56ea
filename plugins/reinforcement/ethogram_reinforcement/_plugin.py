"""The plugin's hook implementations: registration only, imports inside the hooks."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_learners(registry):
    from ethogram_reinforcement.lion import LionLearner
    from ethogram_reinforcement.modular import HybridQ, ModularQ
    from ethogram_reinforcement.qlearning import MonolithicQ, QLearner
    from ethogram_reinforcement.social import ExternalCriticQ, WatchingQ
    from ethogram_reinforcement.statistics import StatisticalPlanner

    for cls in (QLearner, MonolithicQ, LionLearner, ModularQ, HybridQ, ExternalCriticQ,
                WatchingQ, StatisticalPlanner):
        registry.add(cls)


@hookimpl
def ethogram_register_arbiters(registry):
    from ethogram_reinforcement.modular import QMergingArbiter

    registry.add(QMergingArbiter)


@hookimpl
def ethogram_register_scenes(registry):
    from ethogram_reinforcement.envs import BlockStackingEnv, GridWorldEnv, MultiGoalGridEnv

    registry.add(BlockStackingEnv, name="block_stacking")
    registry.add(MultiGoalGridEnv, name="multigoal_grid")
    registry.add(GridWorldEnv, name="grid_world")


@hookimpl
def ethogram_register_robots(registry):
    from importlib.resources import files

    robots = files("ethogram_reinforcement") / "robots"
    for name in ("pioneer-q-learning", "pioneer-statistical", "pioneer-modular-q"):
        registry.add(robots / f"{name}.toml", name=name)


@hookimpl
def ethogram_view_panels(run_dir, metadata):
    from ethogram_reinforcement.panels import run_panels

    return run_panels(run_dir, metadata)
