"""``--set PATH=VALUE[,VALUE...]``: addressing any key of an experiment and its robots.

Paths are dotted keys, spelled as in the TOML files:

=====================================================  ==========================================
``experiment.trials``, ``experiment.max_cycles``        the experiment table
``scene.<param>``                                       a scene parameter (``scene.arena``)
``record.<key>``                                        the record table
``robots.<group>.count`` / ``robots.<group>.spec``      a robot group
``robots.<group>.behaviors.<name>.<param>``             a behavior's parameter in that group's robot
``robots.<group>.learners.<name>.<param>``              a learner's (also ``type``, ``options``,
                                                        ``when``)
``robots.<group>.arbiter.<param>``                      the arbiter's (``layers``...)
``robots.<group>.robot.control_period``                 the robot table
=====================================================  ==========================================

A parameter that is itself a table is entered further: ``arbiter.tasks.go.learner.type``
sets the learner type of task ``go`` of a hierarchy arbiter.

Shorthands apply to every group whose robot has the component, and must match at least one:
``behaviors.<name>.<param>``, ``learners.<name>.<param>``, ``arbiter.<param>``, and
``learner.<param>`` — the experiment's *only* learner decision point (an error lists the full
paths when there are several).

Values are TOML (``10``, ``0.5``, ``true``, ``"text"``, ``[1, 2]``); anything that is not
TOML is a string, so ``scene.arena=pen-b`` works. Commas separate the values of a sweep
(commas inside brackets or quotes do not). A path that addresses nothing is a one-line error
naming it and suggesting the nearest valid path; a value a component rejects is reported at
its key by the component's own parameter check.
"""

from __future__ import annotations

import copy
import difflib
import tomllib
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.errors import SpecError, UserError
from ethogram.params import parameters
from ethogram.runner.schedule import RECORD_KEYS, check_scene
from ethogram.spec import ComponentRef, ExperimentSpec, RobotGroup, RobotSpec

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["parse_set", "parse_value", "split_values", "valid_paths", "apply_overrides"]

EXPERIMENT_SETTABLE = ("name", "description", "trials", "seeds", "max_cycles")
LEARNER_SPECIAL = ("type", "options", "when")


def split_values(text: str) -> list[str]:
    """Split on commas outside brackets, braces and quotes."""
    parts, depth, quote, current = [], 0, "", []
    for ch in text:
        if quote:
            current.append(ch)
            if ch == quote:
                quote = ""
            continue
        if ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append("".join(current))
            current = []
            continue
        current.append(ch)
    parts.append("".join(current))
    return [p.strip() for p in parts]


def parse_value(text: str) -> Any:
    """A TOML value, or the text itself when it is not one."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_set(text: str) -> tuple[str, list[Any]]:
    """``"learner.deletion=10,25"`` -> ``("learner.deletion", [10, 25])``."""
    path, sep, values = text.partition("=")
    path = path.strip()
    if not sep or not path or not values.strip():
        raise UserError(f"--set {text!r}: expected PATH=VALUE[,VALUE...], "
                        f"e.g. --set learners.pick.explore=0.1,0.3")
    parsed = [parse_value(v) for v in split_values(values)]
    if any(v == "" for v in parsed):
        raise UserError(f"--set {text!r}: an empty value; write PATH=VALUE[,VALUE...]")
    return path, parsed


# --- where a path points ----------------------------------------------------------------------


def _declared(pm: PluginManager, kind: str, ref: ComponentRef) -> list[str]:
    try:
        component = ref.resolve(pm, kind)
    except UserError:
        return list(ref.params)
    names = [n for n in parameters(component) if n != "**"]
    return sorted(set(names) | set(ref.params) | {"type"})


def valid_paths(spec: ExperimentSpec, pm: PluginManager) -> list[str]:
    """Every path ``--set`` accepts for ``spec`` (for suggestions and documentation)."""
    paths = [f"experiment.{k}" for k in EXPERIMENT_SETTABLE]
    paths += [f"record.{k}" for k in RECORD_KEYS]
    paths += [f"scene.{p}" for p in _declared(pm, "scene", spec.scene)
              if p not in ("robots", "render_mode", "type")]
    learners: list[tuple[str, str]] = []
    for g, group in spec.robots.items():
        rs = group.spec
        paths += [f"robots.{g}.count", f"robots.{g}.spec", f"robots.{g}.robot.control_period"]
        for b, ref in rs.behaviors.items():
            for p in _declared(pm, "behavior", ref):
                paths += [f"robots.{g}.behaviors.{b}.{p}", f"behaviors.{b}.{p}"]
        for p in _declared(pm, "arbiter", rs.arbiter):
            paths += [f"robots.{g}.arbiter.{p}", f"arbiter.{p}"]
        for name, (ref, _o, _w) in rs.learners.items():
            learners.append((g, name))
            for p in sorted(set(_declared(pm, "learner", ref)) | set(LEARNER_SPECIAL)):
                paths += [f"robots.{g}.learners.{name}.{p}", f"learners.{name}.{p}"]
    if len(learners) == 1:
        g, name = learners[0]
        ref = spec.robots[g].spec.learners[name][0]
        paths += [f"learner.{p}" for p in sorted(set(_declared(pm, "learner", ref))
                                                 | set(LEARNER_SPECIAL))]
    return sorted(set(paths))


def _bad_path(path: str, spec: ExperimentSpec, pm: PluginManager, why: str) -> UserError:
    valid = valid_paths(spec, pm)
    last = path.rsplit(".", 1)[-1]
    same_key = [v for v in valid if v.rsplit(".", 1)[-1] == last]
    close = (difflib.get_close_matches(path, same_key, n=1, cutoff=0.5)
             or difflib.get_close_matches(path, valid, n=1, cutoff=0.5))
    hint = f"did you mean {close[0]!r}? " if close else ""
    return UserError(f"--set {path}: {why}; {hint}"
                     f"list them with 'ethogram sweep SPEC --list-paths'")


def _targets(path: str, spec: ExperimentSpec, pm: PluginManager
             ) -> tuple[str, list[tuple[str, list[str]]]]:
    """Classify ``path``: ``("raw", [(path, keys)])`` or ``("robot", [(group, keys)])``."""
    parts = path.split(".")
    if any(not p for p in parts):
        raise _bad_path(path, spec, pm, "empty key in the path")
    head = parts[0]
    if head in ("experiment", "scene", "record"):
        if len(parts) != 2:
            raise _bad_path(path, spec, pm, f"{head} keys have two parts ({head}.<key>)")
        allowed = {"experiment": EXPERIMENT_SETTABLE, "record": RECORD_KEYS}.get(head)
        if allowed is not None and parts[1] not in allowed:
            raise _bad_path(path, spec, pm, f"[{head}] has no key {parts[1]!r}")
        if head == "scene" and parts[1] in ("type", "robots"):
            raise _bad_path(path, spec, pm, f"scene.{parts[1]} cannot be set "
                            "(a scene type is the experiment; robots are robots.<group>)")
        return "raw", [(path, parts)]
    if head == "robots":
        if len(parts) < 3:
            raise _bad_path(path, spec, pm, "a robots path is robots.<group>.<key>...")
        group = parts[1]
        if group not in spec.robots:
            raise _bad_path(path, spec, pm, f"no robot group {group!r} "
                            f"(groups: {', '.join(spec.robots)})")
        if parts[2:] in (["count"], ["spec"]):
            return "raw", [(path, parts)]
        return "robot", [(group, parts[2:])]
    if head == "learner":
        if len(parts) != 2:
            raise _bad_path(path, spec, pm, "learner.<param> has two parts")
        points = [(g, n) for g, grp in spec.robots.items() for n in grp.spec.learners]
        if len(points) != 1:
            full = ", ".join(f"robots.{g}.learners.{n}.{parts[1]}" for g, n in points)
            raise UserError(f"--set {path}: the shorthand 'learner.' needs exactly one learner in "
                            f"the experiment, found {len(points)}"
                            + (f"; write one of: {full}" if points else ""))
        g, n = points[0]
        return "robot", [(g, ["learners", n, parts[1]])]
    if head in ("behaviors", "learners", "arbiter"):
        keys = parts
        section = "learners" if head == "learners" else head
        groups = []
        for g, grp in spec.robots.items():
            rs = grp.spec
            if head == "arbiter" or (len(parts) >= 2 and parts[1] in getattr(rs, section)):
                groups.append((g, keys))
        if not groups:
            raise _bad_path(path, spec, pm, f"no robot of the experiment has {'.'.join(parts[:2])}")
        return "robot", groups
    raise _bad_path(path, spec, pm, f"{head!r} is not a section of the spec")


def _set_robot(rs: RobotSpec, keys: Sequence[str], value: Any, path: str,
               spec: ExperimentSpec, pm: PluginManager) -> RobotSpec:
    section = keys[0]

    def ref_with(ref: ComponentRef, param: str, *deeper: str) -> ComponentRef:
        if param == "type" and not deeper:
            if not isinstance(value, str):
                raise UserError(f"--set {path}: a type is a registered name, got {value!r}")
            return attrs.evolve(ref, type=value)
        params = copy.deepcopy(dict(ref.params))
        table, keys = params, (param, *deeper)
        for depth, key in enumerate(keys[:-1]):
            inner = table.get(key)
            if not isinstance(inner, Mapping):
                where = ".".join(keys[:depth + 1])
                raise _bad_path(path, spec, pm, f"{where} is not a table in the robot spec")
            table[key] = inner = dict(inner)
            table = inner
        table[keys[-1]] = value
        return attrs.evolve(ref, params=params)

    if section == "robot":
        if list(keys) != ["robot", "control_period"]:
            raise _bad_path(path, spec, pm, "the robot table takes only control_period here")
        if isinstance(value, bool) or not isinstance(value, int | float) or value <= 0:
            raise UserError(f"--set {path}: expected a positive number of seconds, got {value!r}")
        return attrs.evolve(rs, control_period=float(value))
    if section == "arbiter":
        if len(keys) < 2:
            raise _bad_path(path, spec, pm, "arbiter.<param> needs a parameter")
        return attrs.evolve(rs, arbiter=ref_with(rs.arbiter, *keys[1:]))
    if section == "body":
        if rs.body is None or len(keys) < 2:
            raise _bad_path(path, spec, pm, "this robot has no [body] table")
        return attrs.evolve(rs, body=ref_with(rs.body, *keys[1:]))
    if section in ("behaviors", "learners"):
        if len(keys) < 3:
            raise _bad_path(path, spec, pm, f"{section}.<name>.<param> has three parts")
        name, param, deeper = keys[1], keys[2], keys[3:]
        table = getattr(rs, section)
        if name not in table:
            raise _bad_path(path, spec, pm, f"robot {rs.name!r} has no {section[:-1]} {name!r}")
        if section == "behaviors":
            return attrs.evolve(rs, behaviors={**rs.behaviors,
                                               name: ref_with(rs.behaviors[name], param,
                                                              *deeper)})
        ref, options, when = rs.learners[name]
        if deeper and param in LEARNER_SPECIAL:
            raise _bad_path(path, spec, pm, f"learners.{name}.{param} is not a table")
        if param == "options":
            if not (isinstance(value, list) and value and all(isinstance(v, str) for v in value)):
                raise UserError(f"--set {path}: expected a list of behavior names, got {value!r}")
            options = tuple(value)
        elif param == "when":
            when = value
        else:
            ref = ref_with(ref, param, *deeper)
        return attrs.evolve(rs, learners={**rs.learners, name: (ref, options, when)})
    raise _bad_path(path, spec, pm, f"a robot has no section {section!r}")


def apply_overrides(spec: ExperimentSpec, overrides: Mapping[str, Any],
                    pm: PluginManager) -> ExperimentSpec:
    """``spec`` with every ``path -> value`` of ``overrides`` set, and validated."""
    if not overrides:
        return spec
    classified = [(path, value, *_targets(path, spec, pm)) for path, value in overrides.items()]
    raw = copy.deepcopy(dict(spec.raw))
    raw_changed = False
    for _path, value, kind, targets in classified:
        if kind != "raw":
            continue
        for _p, parts in targets:
            table = raw
            for key in parts[:-1]:
                table = table.setdefault(key, {})
            table[parts[-1]] = value
            raw_changed = True
    try:
        if raw_changed:
            spec = ExperimentSpec.from_dict(raw, pm, file=spec.file)
        robots = dict(spec.robots)
        for path, value, kind, targets in classified:
            if kind != "robot":
                continue
            for group, keys in targets:
                grp = robots[group]
                robots[group] = RobotGroup(grp.name, _set_robot(grp.spec, keys, value, path,
                                                                spec, pm), grp.count)
        spec = attrs.evolve(spec, robots=robots)
        check_scene(spec, pm)
        for grp in spec.robots.values():
            grp.spec.validate(pm)
    except SpecError as exc:
        paths = ", ".join(f"{p}={v!r}" for p, v in overrides.items())
        raise UserError(f"--set {paths}: {exc}") from None
    return spec
