"""``ethogram compare``: every installed learner on the same task and seeds, ranked.

**How a learner is swapped in.** The spec names a decision point — a ``[learners.<name>]``
table of a robot spec: its ``options`` and ``when`` stay, only the learner changes. A candidate
replaces the table's ``type``; it keeps the table's parameters only if it is the same type as
the spec's (the spec's parameters belong to its learner), otherwise it gets its defaults. A
candidate *can serve* the point when the robot builds with it (it takes no required
parameter, binds to the options); the others are listed with the reason and skipped.

The **no-learning baseline** removes the decision point: no learner ever activates an
alternative behavior, which is the no-learning forager of the behavior-history comparison
(Michaud & Mataric 1998, sec. 4). The kernel's ``random_choice`` learner is always a
candidate, so every comparison has a "chooses at random" reference too.

Runs are ordinary run directories under ``OUT/<index>-<learner>/seed-<s>`` (the sweep
machinery runs them, on any backend). The ranking score is the mean, over seeds, of each run's
mean ``--metric`` over its last trials (:data:`~ethogram.runner.sweep.LAST_FRACTION`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.errors import SpecError, UserError, suggest
from ethogram.spec import ExperimentSpec, RobotGroup

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["BASELINE", "decision_points", "find_point", "swap_learner", "candidates",
           "compare_jobs"]

#: the label of the no-learning baseline
BASELINE = "none"


def decision_points(spec: ExperimentSpec) -> list[tuple[str, str]]:
    """``(group, learner name)`` of every ``[learners.*]`` decision point of the experiment."""
    return [(g, n) for g, grp in spec.robots.items() for n in grp.spec.learners]


def find_point(spec: ExperimentSpec, point: str | None) -> tuple[str, str]:
    """The decision point ``--point`` names (``name`` or ``group.name``), or the only one."""
    points = decision_points(spec)
    if not points:
        raise UserError(f"{spec.file or '<spec>'}: no robot of the experiment has a "
                        f"[learners.<name>] decision point, so there is nothing to compare")
    if point is None:
        if len(points) > 1:
            raise UserError("the experiment has several decision points; choose one with "
                            "--point " + " or ".join(f"{g}.{n}" for g, n in points))
        return points[0]
    matches = [(g, n) for g, n in points if point in (n, f"{g}.{n}")]
    if len(matches) == 1:
        return matches[0]
    names = [f"{g}.{n}" for g, n in points]
    if matches:
        raise UserError(f"--point {point}: several groups have it; write one of "
                        f"{', '.join(names)}")
    close = suggest(point, names + [n for _g, n in points])
    raise UserError(f"--point {point}: no such decision point; "
                    + (f"did you mean {close!r}? " if close else "")
                    + f"decision points: {', '.join(names)}")


def swap_learner(spec: ExperimentSpec, pm: PluginManager, group: str, point: str,
                 learner: str | None) -> ExperimentSpec:
    """``spec`` with the learner at ``group``'s ``point`` replaced (``None``: removed)."""
    grp = spec.robots[group]
    rs = grp.spec
    ref, options, when = rs.learners[point]
    learners = dict(rs.learners)
    if learner is None:
        del learners[point]
    elif learner != ref.type:
        learners[point] = (attrs.evolve(ref, type=learner, params={}), options, when)
    robots = dict(spec.robots)
    robots[group] = RobotGroup(grp.name, attrs.evolve(rs, learners=learners), grp.count)
    return attrs.evolve(spec, robots=robots)


def candidates(spec: ExperimentSpec, pm: PluginManager, group: str, point: str,
               only: Sequence[str] | None = None
               ) -> tuple[list[str | None], dict[str, str]]:
    """The learners that can serve the point (``None`` = baseline first), and why others not."""
    names = pm.learners.names()
    if only is not None:
        for name in only:
            if name != BASELINE and name not in names:
                close = suggest(name, names)
                raise UserError(f"--learners: unknown learner {name!r}; "
                                + (f"did you mean {close!r}? " if close else "")
                                + f"installed learners: {', '.join(names)}")
        names = [n for n in names if n in only]
    serving: list[str | None] = [None] if only is None or BASELINE in only else []
    rejected: dict[str, str] = {}
    observation = None
    for name in names:
        swapped = swap_learner(spec, pm, group, point, name)
        try:
            controller = swapped.robots[group].spec.build(pm)
        except (SpecError, UserError, ValueError, TypeError) as exc:
            rejected[name] = str(exc)
            continue
        if observation is None:
            observation = _first_observation(spec, pm, group)
        problem = _probe(controller, observation)
        if problem:
            rejected[name] = problem
            continue
        serving.append(name)
    return serving, rejected


#: control cycles a candidate is tried on the scene's first observation before it is run
PROBE_CYCLES = 20


def _first_observation(spec: ExperimentSpec, pm: PluginManager, group: str) -> Any:
    """What the group's first robot observes at the start of trial 0 (seed 0)."""
    from ethogram.runner.experiment import is_parallel, make_scene, scene_kwargs
    from ethogram.runner.schedule import parse_schedule

    factory = spec.scene.resolve(pm, "scene")
    conditions = parse_schedule(spec, pm).at(0)
    env = make_scene(spec.scene.type, factory, scene_kwargs(spec, factory, conditions),
                     spec.file, pm=pm)
    try:
        if is_parallel(env):
            observations, _ = env.reset(seed=0)
            return observations[f"{group}_0"]
        observation, _ = env.reset(seed=0)
        return observation
    finally:
        env.close()


def _probe(controller: Any, observation: Any) -> str | None:
    """Why the controller cannot act on the scene's observations, or ``None``.

    The controller is a throw-away: it acts a few cycles and each learner is asked once.
    """
    controller.reset(0)
    controller.begin_trial(0)
    try:
        for _ in range(PROBE_CYCLES):
            controller.act(observation)
        for learner in controller.learners().values():  # its moment may not come in a probe
            learner.choose(observation)
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        return (f"fails on this scene's observations ({type(exc).__name__}: {exc}); "
                f"it needs other inputs")
    return None


def compare_jobs(spec_file: str | Path, spec: ExperimentSpec, learners: Sequence[str | None],
                 group: str, point: str, seeds: Sequence[int], out: Path,
                 trials: int | None, overrides: dict) -> list:
    """One job per learner and seed."""
    from ethogram.runner.sweep import Job

    jobs = []
    for index, learner in enumerate(learners):
        label = BASELINE if learner is None else learner
        for seed in seeds:
            jobs.append(Job(str(spec_file), dict(overrides), int(seed),
                            str(out / f"{index:03d}-{label}" / f"seed-{seed}"), trials,
                            (group, point, learner), {"learner": label}))
    return jobs
