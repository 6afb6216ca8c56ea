"""What a run directory says about how it was made: the spec as resolved, and the plugins.

The metadata holds no clock and no path of the output directory, so two runs of the same spec
with the same seeds write byte-identical metadata (wall-clock times go to ``timing.jsonl``).
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ethogram.params import parameters
from ethogram.spec import ComponentRef, ExperimentSpec, RobotSpec

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager
    from ethogram.runner.schedule import Record, Schedule

__all__ = ["FORMAT", "SEEDING", "robot_data", "resolved_parameters", "build_metadata"]

#: version of the run directory layout
FORMAT = 1
SEEDING = ("one run per seed; scene reset with SeedSequence(seed, spawn_key=(0, trial)); "
           "controller of agent a reset with SeedSequence(seed, spawn_key=(1, crc32(a)))")


def _ref_data(ref: ComponentRef) -> dict[str, Any]:
    return {"type": ref.type, **_plain(ref.params)}


def robot_data(spec: RobotSpec) -> dict[str, Any]:
    """A robot spec as plain data, in the shape of its TOML file."""
    data: dict[str, Any] = {
        "robot": {"name": spec.name, "control_period": spec.control_period},
        "behaviors": {n: _ref_data(r) for n, r in spec.behaviors.items()},
        "arbiter": _ref_data(spec.arbiter),
    }
    if spec.body is not None:
        data["body"] = _ref_data(spec.body)
    if spec.learners:
        data["learners"] = {n: {**_ref_data(r), "options": list(o), "when": w}
                            for n, (r, o, w) in spec.learners.items()}
    return data


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [_plain(v) for v in value]
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return repr(value)


def _with_defaults(ref: ComponentRef, pm: PluginManager, kind: str,
                   skip: tuple[str, ...] = ()) -> dict[str, Any]:
    component = ref.resolve(pm, kind)
    out: dict[str, Any] = {"type": ref.type}
    for name, p in parameters(component).items():
        if name != "**" and not p.required and name not in skip:
            out[name] = _plain(p.default)
    out.update(_plain(ref.params))
    return out


def resolved_parameters(spec: ExperimentSpec, pm: PluginManager) -> dict[str, Any]:
    """Every component's parameters with the defaults filled in."""
    robots = {}
    for group in spec.robots.values():
        rs = group.spec
        robots[group.name] = {
            "count": group.count,
            "control_period": rs.control_period,
            "behaviors": {n: _with_defaults(r, pm, "behavior") for n, r in rs.behaviors.items()},
            "arbiter": _with_defaults(rs.arbiter, pm, "arbiter"),
            "learners": {n: {**_with_defaults(r, pm, "learner"), "options": list(o), "when": w}
                         for n, (r, o, w) in rs.learners.items()},
        }
    scene = _with_defaults(spec.scene, pm, "scene", skip=("robots", "render_mode"))
    return {"scene": scene, "robots": robots}


def build_metadata(spec: ExperimentSpec, pm: PluginManager, schedule: Schedule, record: Record,
                   seeds: list[int], trials: int, overrides: Mapping[str, Any]) -> dict[str, Any]:
    """The metadata of a run (plain data)."""
    try:
        version = importlib.metadata.version("ethogram")
    except importlib.metadata.PackageNotFoundError:
        version = None
    experiment = {k: v for k, v in spec.raw.items() if k != "robots"}
    return _plain({
        "format": FORMAT,
        "ethogram": version,
        "name": spec.name,
        "spec_file": spec.file,
        "spec": experiment,
        "robots": {g.name: {"count": g.count, "spec": robot_data(g.spec)}
                   for g in spec.robots.values()},
        "overrides": dict(overrides),
        "resolved": resolved_parameters(spec, pm),
        "seeds": list(seeds),
        "trials": trials,
        "max_cycles": spec.max_cycles,
        "seeding": SEEDING,
        "schedule": [c.describe() for c in schedule.changes],
        "record": {"snapshots": "all" if record.snapshots is None else sorted(record.snapshots),
                   "snapshot_every": record.snapshot_every,
                   "checkpoint_every": record.checkpoint_every, "events": record.events},
        "plugins": [{"name": i.name, "distribution": i.distribution, "version": i.version,
                     "status": i.status, "components": i.components}
                    for i in pm.plugin_infos()],
    })
