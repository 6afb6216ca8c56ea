"""Every agent of a robot at once: find them, export their graphs, summarise them."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ethogram_perceptive_graph.learner import PerceptiveGraphLearner

__all__ = ["agents", "export_dot", "summaries"]


def agents(robot: Any) -> dict[str, PerceptiveGraphLearner]:
    """The perceptive-graph learners of a controller or arbiter, by task name."""
    learners = robot.learners() if hasattr(robot, "learners") else robot
    if not isinstance(learners, Mapping):
        raise TypeError(f"expected a Controller, an arbiter or a mapping of learners, "
                        f"got {type(robot).__name__}")
    return {n: lr for n, lr in learners.items() if isinstance(lr, PerceptiveGraphLearner)}


def export_dot(robot: Any, directory: str | Path) -> list[Path]:
    """Write each agent's graph to ``<directory>/<task>.dot``; returns the files written."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, learner in agents(robot).items():
        path = directory / f"{name}.dot"
        path.write_text(learner.to_dot(name), encoding="utf-8")
        written.append(path)
    return written


def summaries(robot: Any) -> dict[str, dict[str, int]]:
    """Each agent's :meth:`~PerceptiveGraphLearner.summary`, by task name."""
    return {name: learner.summary() for name, learner in agents(robot).items()}
