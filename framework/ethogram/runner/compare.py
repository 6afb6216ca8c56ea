"""``ethogram compare``: every installed learner on the same task and seeds, ranked.

**How a learner is swapped in.** The spec names a decision point — a ``[learners.<name>]``
table of a robot spec: its ``options`` and ``when`` stay, only the learner changes. A candidate
replaces the table's ``type``; it keeps the table's parameters only if it is the same type as
the spec's (the spec's parameters belong to its learner), otherwise it gets the parameters its
class ships for this scene (:meth:`ethogram.Learner.settings_for`: a discretiser for a tabular
learner, goal activations for a modular one — the configuration under which it can learn here)
or, without any, its defaults; ``compare`` prints which. A candidate *can serve* the point when
the robot builds with them (it takes no required parameter, binds to the options, acts on the
scene's observations); the others are listed with the reason and skipped.

The **no-learning baseline** removes the decision point: no learner ever activates an
alternative behavior, which is the no-learning forager of the behavior-history comparison
(Michaud & Mataric 1998, sec. 4). The kernel's ``random_choice`` learner is always a
candidate, so every comparison has a "chooses at random" reference too.

Runs are ordinary run directories under ``OUT/<index>-<learner>/seed-<s>`` (the sweep
machinery runs them, on any backend). The ranking score is the mean, over seeds, of each run's
mean ``--metric`` over its last trials (``--last``, default
:data:`~ethogram.runner.sweep.LAST_FRACTION`; 1 = every trial). Each learner's score gets its
95 % t interval over seeds and the two-sided permutation p-value of its difference from the
no-learning baseline (:mod:`ethogram.runner.stats`): a rank is worth reading only where the
intervals part.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.errors import SpecError, UserError, suggest
from ethogram.spec import ExperimentSpec, RobotGroup

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["BASELINE", "decision_points", "find_point", "swap_learner", "settings",
           "candidates", "compare_jobs", "learner_folders", "seed_scores", "significance",
           "pairwise", "describe_pairs", "describe_settings"]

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
                 learner: str | None, params: Mapping[str, Any] | None = None
                 ) -> ExperimentSpec:
    """``spec`` with the learner at ``group``'s ``point`` replaced (``None``: removed), with
    ``params`` (default: none) unless it is the spec's own learner type."""
    grp = spec.robots[group]
    rs = grp.spec
    ref, options, when = rs.learners[point]
    learners = dict(rs.learners)
    if learner is None:
        del learners[point]
    elif learner != ref.type:
        learners[point] = (attrs.evolve(ref, type=learner, params=dict(params or {})),
                           options, when)
    robots = dict(spec.robots)
    robots[group] = RobotGroup(grp.name, attrs.evolve(rs, learners=learners), grp.count)
    return attrs.evolve(spec, robots=robots)


def settings(spec: ExperimentSpec, pm: PluginManager, group: str, point: str, learner: str,
             observation: Any) -> dict[str, Any]:
    """The parameters ``learner`` runs with at the point: none for the spec's own learner
    type (it keeps the spec's), else what its class ships for the scene
    (:meth:`ethogram.Learner.settings_for`), else none (its defaults).

    Raises:
        ValueError: the learner says it cannot learn in this scene (the message says why), or
            its ``settings_for`` failed or returned something else than a table: either way
            ``compare`` lists it with the reason and skips it.
    """
    ref = spec.robots[group].spec.learners[point][0]
    if learner == ref.type:
        return {}
    ship = getattr(pm.learners.get(learner), "settings_for", None)
    if ship is None:
        return {}
    try:
        shipped = ship(spec.scene.type, observation)
    except ValueError:
        raise
    except Exception as exc:  # a plugin's bug (or its damaged data) skips its learner, loudly
        raise ValueError(f"its settings_for failed ({type(exc).__name__}: {exc})") from None
    if shipped is not None and not isinstance(shipped, Mapping):
        raise ValueError(f"its settings_for returned {type(shipped).__name__} "
                         f"{shipped!r:.40}, not a table of parameters")
    return dict(shipped or {})


def candidates(spec: ExperimentSpec, pm: PluginManager, group: str, point: str,
               only: Sequence[str] | None = None
               ) -> tuple[list[str | None], dict[str, str], dict[str, dict[str, Any]]]:
    """The learners that can serve the point (``None`` = baseline first), why the others
    cannot, and the parameters each serving learner runs with (see :func:`settings`)."""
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
    used: dict[str, dict[str, Any]] = {}
    observation = _first_observation(spec, pm, group) if names else None
    for name in names:
        try:
            params = settings(spec, pm, group, point, name, observation)
        except ValueError as exc:  # the learner says it cannot learn in this scene
            rejected[name] = str(exc)
            continue
        swapped = swap_learner(spec, pm, group, point, name, params)
        try:
            controller = swapped.robots[group].spec.build(pm)
        except (SpecError, UserError, ValueError, TypeError) as exc:
            rejected[name] = str(exc)
            continue
        problem = _probe(controller, observation)
        if problem:
            rejected[name] = problem
            continue
        serving.append(name)
        used[name] = params
    return serving, rejected, used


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
                 trials: int | None, overrides: dict,
                 params: Mapping[str, Mapping[str, Any]] | None = None) -> list:
    """One job per learner and seed; ``params`` are the parameters each learner runs with
    (the third value of :func:`candidates`)."""
    from ethogram.runner.sweep import Job

    params = params or {}
    labels = [BASELINE if learner is None else learner for learner in learners]
    folders = learner_folders(out, labels)
    jobs = []
    for learner, label in zip(learners, labels, strict=True):
        given = dict(params.get(label, {}))
        folder = folders[label]
        for seed in seeds:
            jobs.append(Job(str(spec_file), dict(overrides), int(seed),
                            str(folder / f"seed-{seed}"), trials,
                            (group, point, learner, given), {"learner": label}))
    return jobs


def learner_folders(out: Path, labels: Sequence[str]) -> dict[str, Path]:
    """``OUT/<index>-<label>`` for each learner: the folder of its runs — the one ``out``
    already holds for ``label`` when there is one, so that a comparison extended with more
    ``--seeds`` or another ``--learners`` set (whose positions differ) resumes the runs it has;
    a learner new to ``out`` takes the next index no folder there has (in a new comparison,
    its position)."""
    held: dict[str, Path] = {}
    for p in sorted(out.glob("[0-9][0-9][0-9]-*")) if out.is_dir() else []:
        if p.is_dir():
            held.setdefault(p.name[4:], p)
    taken = {int(p.name[:3]) for p in held.values()}
    folders = {}
    for position, label in enumerate(labels):
        if label in held:
            folders[label] = held[label]
            continue
        index = position if not taken else max(taken) + 1
        taken.add(index)
        folders[label] = out / f"{index:03d}-{label}"
    return folders


def seed_scores(rows: Sequence[Mapping[str, Any]], metric: str, last_fraction: float
                ) -> dict[str, list[float]]:
    """Per learner label, one score per seed: the run's mean ``metric`` over its last
    ``ceil(last_fraction x trials)`` trials (the score the ranking averages)."""
    import math

    runs: dict[str, dict[int, list[Mapping[str, Any]]]] = {}
    for row in rows:
        runs.setdefault(str(row["learner"]), {}).setdefault(int(row["seed"]), []).append(row)
    out = {}
    for label, seeds in runs.items():
        out[label] = []
        for seed in sorted(seeds):
            trials = sorted(seeds[seed], key=lambda r: r["trial"])
            tail = trials[-max(1, math.ceil(last_fraction * len(trials))):]
            out[label].append(sum(float(r.get(metric, 0.0)) for r in tail) / len(tail))
    return out


def significance(summary: Sequence[dict[str, Any]], rows: Sequence[Mapping[str, Any]],
                 metric: str, last_fraction: float) -> None:
    """Add to each summary row ``<metric> 95% CI`` (t interval over seeds) and ``p vs none``
    (permutation test against the baseline's seeds, when the baseline ran)."""
    import math

    from ethogram.runner.stats import permutation_p, t_interval

    scores = seed_scores(rows, metric, last_fraction)
    base = scores.get(BASELINE)
    for s in summary:
        mine = scores.get(str(s["learner"]), [])
        _m, low, high = t_interval(mine)
        s[f"{metric} 95% CI"] = (f"{low:.4g} .. {high:.4g}" if not math.isnan(low) else
                                 "n/a: 1 seed" if len(mine) == 1 else "n/a")
        if base is not None and s["learner"] != BASELINE:
            s["p vs none"] = permutation_p(mine, base)


def pairwise(summary: Sequence[Mapping[str, Any]], rows: Sequence[Mapping[str, Any]],
             metric: str, last_fraction: float) -> list[tuple[str, str, float]]:
    """``(higher-ranked, lower-ranked, p)`` for every pair of learners of the ranked
    ``summary``, in rank order: the two-sided permutation test over seeds of each pair, so that
    a rank can be read as apart from the next only where its p is small."""
    from ethogram.runner.stats import permutation_p

    scores = seed_scores(rows, metric, last_fraction)
    labels = [str(s["learner"]) for s in summary]
    return [(a, b, permutation_p(scores.get(a, []), scores.get(b, [])))
            for i, a in enumerate(labels) for b in labels[i + 1:]]


def describe_pairs(pairs: Sequence[tuple[str, str, float]], alpha: float = 0.05) -> list[str]:
    """The lines ``compare`` prints from :func:`pairwise`: each rank against the next, every
    pair that differs at ``alpha`` taken alone, and those that still do after Holm's
    correction for testing every pair (:func:`~ethogram.runner.stats.holm`: the chance that
    any of the claimed pairs differs by chance alone stays below ``alpha``)."""
    from ethogram.runner.stats import holm

    order = list(dict.fromkeys([a for a, _b, _p in pairs] + [b for _a, b, _p in pairs]))
    p = {(a, b): v for a, b, v in pairs}
    steps = [f"{a} / {b} {p[(a, b)]:.2g}" for a, b in zip(order, order[1:])]
    apart = [f"{a} above {b} ({v:.2g})" for a, b, v in pairs if v < alpha]
    adjusted = holm([v for _a, _b, v in pairs])
    family = [f"{a} above {b} ({h:.2g})" for (a, b, _v), h in zip(pairs, adjusted) if h < alpha]
    return ["rank against the next (p, two-sided permutation test over seeds): "
            + (", ".join(steps) or "-"),
            f"pairs apart at p < {alpha:g}: " + (", ".join(apart) or "none"),
            f"pairs apart at p < {alpha:g} after Holm's correction for the {len(pairs)} pairs "
            f"(Holm p): " + (", ".join(family) or "none")]


def describe_settings(used: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """One line per learner that runs with shipped parameters: ``q_learning ran with state =
    [...]`` (TOML-like values), for the command's output."""
    from ethogram.runner import rundir

    return [f"{name} ran with " + ", ".join(f"{k} = {rundir.dumps(v)}" for k, v in p.items())
            for name, p in used.items() if p]
