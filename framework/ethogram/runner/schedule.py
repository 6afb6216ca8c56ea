"""Conditions that change mid-run (``[[schedule]]``) and what a run records (``[record]``).

A schedule entry names the trial from which it holds and what changes; changes accumulate,
so the conditions of trial *t* are the spec's, with every entry of trial <= *t* applied in
order. This is how P2's non-stationary experiments are written (Michaud & Mataric 1998,
sec. 4: a robot added or removed, the home region moved, the arena changed)::

    [[schedule]]
    trial = 60
    scene = { arena = "pen-b", home = [1.0, 1.0] }   # scene parameters, merged
    robots.r1 = { count = 1 }                         # fewer R1s from trial 60 on
    note = "two R1s leave"

    [[schedule]]
    trial = 80
    robots.helper = { spec = "r1-wanderer", count = 2 }   # a new group needs a spec

An entry may not change the scene ``type`` (a different scene is a different experiment).
Every entry is checked before the run starts: the trial is in range and unique, the keys are
known, the scene parameters fit the scene's factory, a group exists or brings its spec.

``[record]`` says what goes to disk besides the per-trial metrics::

    [record]
    snapshots = [0, 59]     # "all", "none" (default) or trial numbers: per-cycle snapshots
    snapshot_every = 1      # keep every n-th cycle of a recorded trial
    checkpoint_every = 10   # learner-state checkpoint every n trials (and after the last)
    events = true           # the event log (scene events, learner choices, schedule changes)
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.errors import SpecError, suggest
from ethogram.params import check_params
from ethogram.spec import ExperimentSpec, RobotSpec, resolve_paths, resolve_robot

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["check_scene", "Conditions", "Change", "Schedule", "Record", "parse_schedule",
           "parse_record"]

SCHEDULE_KEYS = ("trial", "scene", "robots", "note")
RECORD_KEYS = ("snapshots", "snapshot_every", "checkpoint_every", "events")


@attrs.frozen
class Conditions:
    """Everything a trial's scene and robots are made from."""

    #: scene parameters (without ``robots``)
    scene: Mapping[str, Any]
    #: group name -> (robot spec, count), in spec order (agents are ``<group>_<i>``)
    groups: Mapping[str, tuple[RobotSpec, int]]

    def robots_arg(self) -> dict[str, dict[str, Any]]:
        """The scene factory's ``robots`` argument: prefix -> robot group table (plain data,
        see :mod:`ethogram.scene`)."""
        return {g: spec.robot_request(g, n) for g, (spec, n) in self.groups.items() if n > 0}

    def agents(self) -> list[str]:
        return [f"{g}_{i}" for g, (_s, n) in self.groups.items() for i in range(n)]


@attrs.frozen
class Change:
    """One ``[[schedule]]`` entry."""

    trial: int
    scene: Mapping[str, Any] = attrs.field(factory=dict)
    #: group -> (robot spec or None to keep, count or None to keep)
    robots: Mapping[str, tuple[RobotSpec | None, int | None]] = attrs.field(factory=dict)
    note: str = ""

    def describe(self) -> dict[str, Any]:
        """Plain data for the event log."""
        return {"trial": self.trial, "scene": dict(self.scene), "note": self.note,
                "robots": {g: {"spec": None if s is None else s.name, "count": n}
                           for g, (s, n) in self.robots.items()}}


@attrs.frozen
class Schedule:
    """The base conditions and the changes, sorted by trial."""

    base: Conditions
    changes: tuple[Change, ...] = ()

    def at(self, trial: int) -> Conditions:
        """The conditions of ``trial``."""
        scene = dict(self.base.scene)
        groups = dict(self.base.groups)
        for change in self.changes:
            if change.trial > trial:
                break
            scene.update(change.scene)
            for g, (spec, count) in change.robots.items():
                old_spec, old_count = groups.get(g, (None, 0))
                groups[g] = (spec or old_spec, old_count if count is None else count)
        return Conditions(scene, groups)

    def changes_at(self, trial: int) -> list[Change]:
        return [c for c in self.changes if c.trial == trial]


def parse_schedule(spec: ExperimentSpec, pm: PluginManager) -> Schedule:
    """The spec's schedule, validated; a :class:`SpecError` at the offending key otherwise."""
    file = spec.file
    factory = spec.scene.resolve(pm, "scene")
    base = Conditions(dict(spec.scene.params),
                      {g.name: (g.spec, g.count) for g in spec.robots.values()})
    base_dir = Path(file).parent if file else Path.cwd()
    changes: list[Change] = []
    seen: dict[int, int] = {}
    groups = set(base.groups)
    entries = sorted(enumerate(spec.schedule), key=lambda e: _trial_of(e[1]))
    for index, entry in entries:
        key = f"schedule[{index}]"
        for name in entry:
            if name not in SCHEDULE_KEYS:
                close = suggest(name, SCHEDULE_KEYS)
                raise SpecError(file, f"{key}.{name}", "unknown key",
                                (f"did you mean {close!r}? " if close else "")
                                + f"a schedule entry takes: {', '.join(SCHEDULE_KEYS)}")
        trial = entry.get("trial")
        if isinstance(trial, bool) or not isinstance(trial, int):
            raise SpecError(file, f"{key}.trial", f"expected a trial number, got {trial!r}",
                            "write trial = 60 (trials count from 0)")
        written = _written_trials(spec)
        if not 0 <= trial < written:
            raise SpecError(file, f"{key}.trial",
                            f"trial {trial} is outside the run (trials 0..{written - 1})",
                            "give a trial number below experiment.trials")
        if trial in seen:
            raise SpecError(file, f"{key}.trial",
                            f"trial {trial} already has a schedule entry (schedule[{seen[trial]}])",
                            "merge the two entries into one")
        seen[trial] = index
        scene = entry.get("scene", {})
        if not isinstance(scene, Mapping):
            raise SpecError(file, f"{key}.scene", f"expected a table, got {scene!r}",
                            'write scene = { arena = "..." }')
        if "type" in scene:
            raise SpecError(file, f"{key}.scene.type", "a schedule cannot change the scene type",
                            "change its parameters, or run a separate experiment")
        if "robots" in scene:
            raise SpecError(file, f"{key}.scene.robots", "robots are not a scene parameter here",
                            "write robots.<group> = { count = N } in the entry instead")
        check_params("scene", spec.scene.type, factory,
                     {**spec.scene.params, **scene, **_robots_placeholder(factory)},
                     file=file, key=f"{key}.scene")
        robots_table = entry.get("robots", {})
        if not isinstance(robots_table, Mapping):
            raise SpecError(file, f"{key}.robots", f"expected a table, got {robots_table!r}",
                            "write robots.<group> = { count = N }")
        robots: dict[str, tuple[RobotSpec | None, int | None]] = {}
        for group, table in robots_table.items():
            gkey = f"{key}.robots.{group}"
            if not isinstance(table, Mapping):
                raise SpecError(file, gkey, f"expected a table, got {table!r}",
                                f"write robots.{group} = {{ count = N }}")
            for name in table:
                if name not in ("count", "spec"):
                    raise SpecError(file, f"{gkey}.{name}", "unknown key",
                                    "a robot group change takes: count, spec")
            count = table.get("count")
            if count is not None and (isinstance(count, bool) or not isinstance(count, int)
                                      or count < 0):
                raise SpecError(file, f"{gkey}.count",
                                f"expected a non-negative integer, got {count!r}",
                                "write count = 0 to remove the group's robots")
            robot = None
            if "spec" in table:
                if not isinstance(table["spec"], str):
                    raise SpecError(file, f"{gkey}.spec", f"expected a string, got "
                                    f"{table['spec']!r}", 'write spec = "<robot spec>"')
                robot = resolve_robot(table["spec"], pm, base_dir, file, f"{gkey}.spec")
                robot.build(pm)
            elif group not in groups:
                close = suggest(group, groups)
                raise SpecError(file, gkey, f"no robot group {group!r}",
                                (f"did you mean {close!r}? " if close else "")
                                + f'groups: {", ".join(sorted(groups))}; a new group needs '
                                f'spec = "<robot spec>"')
            if group not in groups and count is None:
                count = 1
            groups.add(group)
            robots[group] = (robot, count)
        note = entry.get("note", "")
        changes.append(Change(trial, resolve_paths(scene, base_dir), robots, str(note)))
    return Schedule(base, tuple(changes))


def check_scene(spec: ExperimentSpec, pm: PluginManager) -> None:
    """The spec's scene parameters fit the scene factory (``robots`` is the runner's)."""
    factory = spec.scene.resolve(pm, "scene")
    if "robots" in spec.scene.params:
        raise SpecError(spec.file, "scene.robots", "robots are not a scene parameter here",
                        "give [robots.<group>] tables; the runner passes them to the scene")
    check_params("scene", spec.scene.type, factory,
                 {**spec.scene.params, **_robots_placeholder(factory)}, file=spec.file,
                 key="scene")


def _trial_of(entry: Mapping[str, Any]) -> int:
    trial = entry.get("trial")
    return trial if isinstance(trial, int) and not isinstance(trial, bool) else -1


def _robots_placeholder(factory: Any) -> dict[str, Any]:
    from ethogram.params import parameters

    declared = parameters(factory)
    return {"robots": {}} if "robots" in declared and declared["robots"].required else {}


@attrs.frozen
class Record:
    """What a run records besides the per-trial metrics."""

    #: ``None``: every trial; otherwise the trial numbers recorded
    snapshots: frozenset[int] | None = frozenset()
    snapshot_every: int = 1
    checkpoint_every: int = 10
    events: bool = True
    #: trials ``snapshots`` names that this run does not reach (its trial count was cut with
    #: ``--trials``): not recorded, and said so
    beyond: tuple[int, ...] = ()

    def records(self, trial: int) -> bool:
        return self.snapshots is None or trial in self.snapshots

    def note(self, trials: int) -> str | None:
        """One line saying which asked-for trials a run of ``trials`` trials will not record."""
        if not self.beyond:
            return None
        kept = sorted(self.snapshots or ())
        return (f"[record] snapshots names trials {list(self.beyond)}, beyond this run's "
                f"{trials} trial{'s' if trials != 1 else ''}; recording "
                + (f"trials {kept}" if kept else "no trial"))


def parse_record(spec: ExperimentSpec) -> Record:
    """The spec's ``[record]`` table, validated."""
    table = dict(spec.record)
    file = spec.file
    for name in table:
        if name not in RECORD_KEYS:
            close = suggest(name, RECORD_KEYS)
            raise SpecError(file, f"record.{name}", "unknown key",
                            (f"did you mean {close!r}? " if close else "")
                            + f"[record] takes: {', '.join(RECORD_KEYS)}")
    snaps = table.get("snapshots", "none")
    beyond: tuple[int, ...] = ()
    if snaps == "all":
        snapshots = None
    elif snaps == "none":
        snapshots = frozenset()
    elif isinstance(snaps, list) and all(isinstance(t, int) and not isinstance(t, bool)
                                         for t in snaps):
        written = _written_trials(spec)
        bad = [t for t in snaps if not 0 <= t < written]
        if bad:
            raise SpecError(file, "record.snapshots", f"trials {bad} are outside the run "
                            f"(trials 0..{written - 1})", "give trial numbers of this run")
        beyond = tuple(sorted({t for t in snaps if t >= spec.trials}))
        snapshots = frozenset(t for t in snaps if t < spec.trials)
    else:
        raise SpecError(file, "record.snapshots", f"cannot read {snaps!r}",
                        'write "all", "none" or a list of trial numbers like [0, 59]')
    ints = {}
    for name, default in (("snapshot_every", 1), ("checkpoint_every", 10)):
        value = table.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise SpecError(file, f"record.{name}", f"expected a positive integer, got {value!r}",
                            f"write {name} = {default}")
        ints[name] = value
    events = table.get("events", True)
    if not isinstance(events, bool):
        raise SpecError(file, "record.events", f"expected true or false, got {events!r}",
                        "write events = true")
    return Record(snapshots, ints["snapshot_every"], ints["checkpoint_every"], events, beyond)


def _written_trials(spec: ExperimentSpec) -> int:
    """The trial count the spec's file gives, or the run's when that is larger: trials named
    in ``[record]`` are checked against the former, so that a run cut short with ``--trials``
    still accepts its spec."""
    written = spec.raw.get("experiment", {}).get("trials", spec.trials)
    if isinstance(written, bool) or not isinstance(written, int):
        return spec.trials
    return max(written, spec.trials)
