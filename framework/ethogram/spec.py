"""Robot and experiment specs: TOML files that name components and give their parameters.

A **robot spec** composes one robot from installed components::

    [robot]
    name = "pioneer-forager"
    control_period = 0.1            # seconds per control cycle (behaviors' `period`)
    # roles = ["forager"]           # optional: override the body's roles
    # repertoire = ["homing", ...]  # optional: override the body's behaviors-as-actions

    [body]                          # the body it is meant for, and its parameters
    type = "pioneer"
    color = [200, 60, 40]

    [sensors.rear]                  # optional: one more sensor, read as observation "rear"
    type = "sonar"                  # a registered sensor; its placement is its parameter
    mounts = [[-0.2, 0.0, 3.14159]]

    [behaviors.avoidance]           # instance name; `type` defaults to it
    type = "avoidance"
    distance = 0.4                  # parameters of the component

    [arbiter]
    type = "subsumption"
    layers = ["avoidance", "searching_block"]

    [learners.history]              # a decision point
    type = "behavior_history"
    options = ["observe", "follow_side", "rest"]
    when = "maintenance"

An **experiment spec** names a scene, the robots, trials and seeds::

    [experiment]
    name = "forage"
    trials = 60
    seeds = [0, 1, 2]               # or "0:10"

    [scene]
    type = "foraging"
    arena = "pen-multi"

    [robots.pioneer]
    spec = "pioneer-forager"        # a registered robot spec, or a path relative to this file
    count = 1

Every error names the file, the dotted key and the fix (:class:`~ethogram.errors.SpecError`).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.controller import WHEN, Controller, DecisionPoint
from ethogram.errors import SpecError, UnknownComponentError, UserError, suggest
from ethogram.params import build

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = [
    "ComponentRef",
    "RobotSpec",
    "RobotGroup",
    "ExperimentSpec",
    "load_toml",
    "load_spec",
    "parse_seeds",
    "spec_path",
    "is_robot_spec",
]

ROBOT_KEYS = ("robot", "body", "sensors", "behaviors", "arbiter", "learners")
ROBOT_TABLE_KEYS = ("name", "description", "control_period", "roles", "repertoire")
EXPERIMENT_KEYS = ("experiment", "scene", "robots", "schedule", "record", "log")


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; a syntax error becomes a SpecError with line and column."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError(path, "", "no such file", "check the path") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise SpecError(path, "", f"cannot read: {exc}", "give a UTF-8 TOML file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(path, "", f"malformed TOML: {exc}",
                        "fix the syntax at that line (see https://toml.io)") from None
    except RecursionError:
        data = None
    deep = _too_deep(data) if data is not None else ""
    if data is None or deep:
        raise SpecError(path, deep, f"nested more than {MAX_DEPTH} tables or arrays deep",
                        "no spec needs that; flatten it")
    return data


#: deepest nesting of tables and arrays a spec may have (deeper input is refused, not
#: recursed into until Python's stack runs out)
MAX_DEPTH = 32


def _too_deep(value: Any, depth: int = 0, key: str = "") -> str:
    """The key path at which ``value`` passes :data:`MAX_DEPTH`, or ``""``."""
    if not isinstance(value, dict | list):
        return ""
    if depth >= MAX_DEPTH:
        return key or "<top>"
    items = value.items() if isinstance(value, dict) else enumerate(value)
    for k, v in items:
        found = _too_deep(v, depth + 1, f"{key}.{k}" if key else str(k))
        if found:
            return found
    return ""


def _table(data: Mapping[str, Any], key: str, file: object, *, required: bool = False) -> dict:
    value = data.get(key.rsplit(".", 1)[-1], None)
    if value is None:
        if required:
            raise SpecError(file, key, "missing table", f"add a [{key}] table")
        return {}
    if not isinstance(value, Mapping):
        raise SpecError(file, key, f"expected a table, got {type(value).__name__} {value!r}",
                        f"write it as [{key}]")
    return dict(value)


def _unknown_keys(data: Mapping[str, Any], allowed: tuple[str, ...], file: object,
                  prefix: str = "") -> None:
    for key in data:
        if key not in allowed:
            close = suggest(key, allowed)
            fix = f"did you mean {close!r}? " if close else ""
            raise SpecError(file, f"{prefix}{key}", "unknown key",
                            fix + f"allowed here: {', '.join(allowed)}")


def _name_list(table: Mapping[str, Any], key: str, file: object) -> tuple[str, ...] | None:
    value = table.get(key)
    if value is None:
        return None
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise SpecError(file, f"robot.{key}", f"expected a list of names, got {value!r}",
                        f'write {key} = ["<name>", ...]')
    twice = sorted({v for v in value if value.count(v) > 1})
    if twice:
        raise SpecError(file, f"robot.{key}", f"names {', '.join(map(repr, twice))} twice",
                        "give each name once")
    if key == "repertoire" and not value:
        raise SpecError(file, "robot.repertoire", "is empty: a policy choosing among behaviors "
                        "would have nothing to choose", "name at least one behavior, or leave "
                        "the key out for the body's own repertoire")
    return tuple(value)


@attrs.frozen
class ComponentRef:
    """A reference to a registered component: its type name and parameters, and where it was."""

    type: str
    params: Mapping[str, Any]
    key: str
    file: str | None = None

    @classmethod
    def from_table(cls, table: Any, key: str, file: object, default_type: str | None = None
                   ) -> ComponentRef:
        if isinstance(table, str):
            return cls(table, {}, key, None if file is None else str(file))
        if not isinstance(table, Mapping):
            raise SpecError(file, key, f"expected a table or a name, got {table!r}",
                            f'write {key} = {{ type = "<name>" }}')
        params = dict(table)
        type_name = params.pop("type", default_type)
        if type_name is None:
            raise SpecError(file, f"{key}.type", "missing component type",
                            'add type = "<registered name>"')
        if not isinstance(type_name, str):
            raise SpecError(file, f"{key}.type", f"expected a string, got {type_name!r}",
                            'write type = "<registered name>"')
        return cls(type_name, params, key, None if file is None else str(file))

    def resolve(self, pm: PluginManager, kind: str) -> Any:
        """The registered component, or a SpecError at ``<key>.type`` with suggestions."""
        try:
            return pm.registry(kind).get(self.type)
        except UnknownComponentError as exc:
            raise SpecError(self.file, f"{self.key}.type", exc.message) from None
        except UserError as exc:
            raise SpecError(self.file, f"{self.key}.type", str(exc)) from None

    def build(self, pm: PluginManager, kind: str, *, control_period: float | None = None
              ) -> Any:
        """Resolve and instantiate with the parameters checked.

        Args:
            control_period: for a behavior, the robot's control period, handed to it as its
                ``period`` parameter if it takes one (a spec that sets ``period`` is an error).
        """
        component = self.resolve(pm, kind)
        params = self.params
        if control_period is not None:
            from ethogram.behavior import PERIOD, with_period

            try:
                params = with_period(component, params, control_period)
            except ValueError as exc:
                raise SpecError(self.file, f"{self.key}.{PERIOD}",
                                str(exc).split(": ", 1)[1]) from None

        def create(sub_kind: str, table: Any, sub_key: str) -> Any:
            ref = ComponentRef.from_table(table, f"{self.key}.{sub_key}", self.file)
            return ref.build(pm, sub_kind)

        return build(kind, self.type, component, params, file=self.file, key=self.key,
                     create=create)


_KEYED = re.compile(r"^([A-Za-z_][\w.\-]*): (.*)$", re.S)


def _spec_error_from(exc: Exception, file: object, key: str) -> SpecError:
    """Turn ``ValueError('layers: ...')`` into a SpecError at ``<key>.layers``."""
    text = str(exc)
    match = _KEYED.match(text)
    if match:
        return SpecError(file, f"{key}.{match.group(1)}", match.group(2))
    return SpecError(file, key, text)


@attrs.frozen
class RobotSpec:
    """A parsed robot spec; :meth:`build` makes its :class:`Controller`."""

    name: str
    behaviors: Mapping[str, ComponentRef]
    arbiter: ComponentRef
    learners: Mapping[str, tuple[ComponentRef, tuple[str, ...], str]]
    body: ComponentRef | None = None
    control_period: float = 0.1
    description: str = ""
    file: str | None = None
    #: extra sensors by observation key (``[sensors.<key>]``)
    sensors: Mapping[str, ComponentRef] = attrs.field(factory=dict)
    #: ``[robot] roles`` / ``repertoire``: override the body's (``None``: the body's)
    roles: tuple[str, ...] | None = None
    repertoire: tuple[str, ...] | None = None

    @classmethod
    def from_toml(cls, path: str | Path) -> RobotSpec:
        return cls.from_dict(load_toml(path), file=path)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], file: object = None) -> RobotSpec:
        _unknown_keys(data, ROBOT_KEYS, file)
        robot = _table(data, "robot", file)
        _unknown_keys(robot, ROBOT_TABLE_KEYS, file, "robot.")
        name = robot.get("name", Path(str(file)).stem if file else "robot")
        period = robot.get("control_period", 0.1)
        if isinstance(period, bool) or not isinstance(period, int | float) or \
                not 0 < period < math.inf:
            raise SpecError(file, "robot.control_period",
                            f"expected a positive number of seconds, got {period!r}",
                            "write control_period = 0.1")
        body = None
        if "body" in data:
            body = ComponentRef.from_table(data["body"], "body", file)
        sensors = {
            key: ComponentRef.from_table(table, f"sensors.{key}", file)
            for key, table in _table(data, "sensors", file).items()
        }
        if sensors and body is None:
            raise SpecError(file, "sensors", "sensors need a body to be mounted on",
                            'add [body] with type = "<registered body>"')
        roles = _name_list(robot, "roles", file)
        repertoire = _name_list(robot, "repertoire", file)
        behaviors_table = _table(data, "behaviors", file, required=True)
        if not behaviors_table:
            raise SpecError(file, "behaviors", "no behaviors",
                            "add at least one [behaviors.<name>] table")
        behaviors = {
            bname: ComponentRef.from_table(table if table else {}, f"behaviors.{bname}", file,
                                           default_type=bname)
            for bname, table in behaviors_table.items()
        }
        arbiter = ComponentRef.from_table(_table(data, "arbiter", file, required=True),
                                          "arbiter", file)
        learners = {}
        for lname, table in _table(data, "learners", file).items():
            key = f"learners.{lname}"
            if not isinstance(table, Mapping):
                raise SpecError(file, key, f"expected a table, got {table!r}",
                                f"write it as [{key}]")
            table = dict(table)
            options = table.pop("options", None)
            if (not isinstance(options, list) or not options
                    or not all(isinstance(o, str) for o in options)):
                raise SpecError(file, f"{key}.options",
                                "missing or not a list of behavior names",
                                'write options = ["observe", "<alternative behavior>", ...]')
            when = table.pop("when", "maintenance")
            if when not in WHEN:
                raise SpecError(file, f"{key}.when", f"{when!r} is not a decision moment",
                                f"use one of: {', '.join(WHEN)}")
            ref = ComponentRef.from_table(table, key, file, default_type=lname)
            learners[lname] = (ref, tuple(options), when)
        return cls(
            name=str(name), behaviors=behaviors, arbiter=arbiter, learners=learners, body=body,
            control_period=float(period), description=str(robot.get("description", "")),
            file=None if file is None else str(file), sensors=sensors, roles=roles,
            repertoire=repertoire,
        )

    def build(self, pm: PluginManager, name: str | None = None) -> Controller:
        """A new controller with freshly built components (the spec is validated on the way)."""
        behaviors = {n: ref.build(pm, "behavior", control_period=self.control_period)
                     for n, ref in self.behaviors.items()}
        arbiter = self.arbiter.build(pm, "arbiter")
        points = []
        for lname, (ref, options, when) in self.learners.items():
            points.append(DecisionPoint(lname, ref.build(pm, "learner"), options, when))
        try:
            return Controller(behaviors, arbiter, points, control_period=self.control_period,
                              name=name or self.name)
        except ValueError as exc:
            text = str(exc)
            for lname in self.learners:
                if text.startswith(f"{lname}."):
                    raise _spec_error_from(exc, self.file, "learners") from None
            raise _spec_error_from(exc, self.file, "arbiter") from None

    def build_body(self, pm: PluginManager) -> Any:
        """The body this robot is meant for, with its parameters and extra sensors (``None``
        without a ``[body]`` table); every parameter is checked on the way."""
        if self.body is None:
            return None
        body = self.body.build(pm, "body")
        for key, ref in self.sensors.items():
            sensor = ref.build(pm, "sensor")
            try:
                body.attach(key, sensor)
            except ValueError as exc:
                raise SpecError(self.file, f"sensors.{key}", str(exc).split(": ", 1)[-1],
                                "choose another observation key") from None
        for name in self.repertoire or ():
            try:
                pm.registry("behavior").get(name)
            except UserError as exc:
                raise SpecError(self.file, "robot.repertoire", str(exc)) from None
        return body

    def validate(self, pm: PluginManager) -> None:
        """Build the controller and the body once (every name and parameter checked)."""
        self.build(pm)
        self.build_body(pm)

    def robot_request(self, group: str, count: int) -> dict[str, Any]:
        """The scene's ``robots`` entry for ``count`` robots of this spec (plain data, see
        :mod:`ethogram.scene`): the body by name with its parameters and extra sensors."""
        out: dict[str, Any] = {"body": self.body.type if self.body is not None else group,
                               "count": count}
        if self.body is not None and self.body.params:
            out["params"] = dict(self.body.params)
        if self.sensors:
            out["sensors"] = {k: {"type": r.type, **r.params} for k, r in self.sensors.items()}
        if self.repertoire is not None:
            out["repertoire"] = list(self.repertoire)
        if self.roles is not None:
            out["roles"] = list(self.roles)
        return out


@attrs.frozen
class RobotGroup:
    """``count`` robots with the same spec."""

    name: str
    spec: RobotSpec
    count: int = 1


#: most seeds one experiment may have (a range is expanded into a list before anything runs)
MAX_SEEDS = 100_000
#: most robots one group may have (each is a controller and a body in the world)
MAX_ROBOTS = 10_000
#: what an experiment name may look like: it names the run directory under ``runs/``
NAME_PATTERN = re.compile(r"\w[\w .+-]{0,99}")


def resolve_paths(params: Mapping[str, Any], base: Path) -> dict[str, Any]:
    """Scene parameters with every relative ``*.toml`` path (an arena file) made relative to
    ``base``, the spec's own directory, rather than to wherever the command runs."""
    out = dict(params)
    for name, value in params.items():
        if isinstance(value, str) and value.endswith(".toml") and not Path(value).is_absolute():
            out[name] = str(base / value)
    return out


def parse_seeds(value: Any, file: object = None, key: str = "experiment.seeds") -> list[int]:
    """Seeds from ``[0, 1, 2]``, ``7``, or a range ``"0:10"`` (half-open, like Python).

    Seeds must be distinct (a repeated seed would run the same trials twice into one run
    directory), and at most :data:`MAX_SEEDS`.
    """
    if isinstance(value, bool):
        value = None
    seeds: list[int] | None = None
    if isinstance(value, int):
        seeds = [value]
    elif isinstance(value, list) and value and all(
            isinstance(v, int) and not isinstance(v, bool) for v in value):
        seeds = list(value)
    elif isinstance(value, str):
        match = re.fullmatch(r"\s*(-?\d+)\s*:\s*(-?\d+)\s*", value)
        if match and int(match.group(1)) < int(match.group(2)):
            start, stop = int(match.group(1)), int(match.group(2))
            if stop - start > MAX_SEEDS:
                raise SpecError(file, key, f"{stop - start} seeds in {value!r}, more than the "
                                f"{MAX_SEEDS} an experiment may have",
                                "give a smaller range, or split the work into several runs")
            seeds = list(range(start, stop))
    if seeds is None:
        raise SpecError(file, key, f"cannot read seeds from {value!r}",
                        'write a list of integers ([0, 1, 2]) or a range ("0:10")')
    check_seeds(seeds, file, key)
    return seeds


def check_seeds(seeds: list[int], file: object = None, key: str = "experiment.seeds") -> None:
    """Refuse repeated seeds and more than :data:`MAX_SEEDS`, at ``key``."""
    if len(seeds) > MAX_SEEDS:
        raise SpecError(file, key, f"{len(seeds)} seeds, more than the {MAX_SEEDS} an "
                        f"experiment may have", "split the work into several runs")
    if len(set(seeds)) != len(seeds):
        twice = sorted({s for s in seeds if seeds.count(s) > 1})
        raise SpecError(file, key, f"seed {twice[0]} is given twice (a seed determines a run: "
                        f"its trials would run twice into one directory)",
                        "give each seed once")


def _experiment_name(exp: Mapping[str, Any], file: object) -> str:
    if "name" not in exp:  # from the file name, made plain
        stem = Path(str(file)).stem if file else "experiment"
        return re.sub(r"[^\w .+-]", "_", stem.lstrip(".") or "experiment")[:100]
    name = exp["name"]
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise SpecError(file, "experiment.name",
                        f"{name!r} is not a plain name (it names the run directory under "
                        f"runs/, so no '/', '\\' or leading '.')",
                        'write letters, digits, spaces and . _ + -, e.g. name = "forage"')
    return name


@attrs.frozen
class ExperimentSpec:
    """A parsed experiment spec."""

    name: str
    scene: ComponentRef
    robots: Mapping[str, RobotGroup]
    trials: int = 1
    seeds: tuple[int, ...] = (0,)
    max_cycles: int | None = None
    schedule: tuple[Mapping[str, Any], ...] = ()
    record: Mapping[str, Any] = attrs.field(factory=dict)
    #: the ``[log]`` table as written (checked by :func:`ethogram.runner.logs.parse_log`)
    log: Mapping[str, Any] = attrs.field(factory=dict)
    raw: Mapping[str, Any] = attrs.field(factory=dict)
    file: str | None = None

    @classmethod
    def from_toml(cls, path: str | Path, pm: PluginManager) -> ExperimentSpec:
        return cls.from_dict(load_toml(path), pm, file=path)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], pm: PluginManager, file: object = None
                  ) -> ExperimentSpec:
        _unknown_keys(data, EXPERIMENT_KEYS, file)
        exp = _table(data, "experiment", file, required=True)
        _unknown_keys(exp, ("name", "description", "trials", "seeds", "max_cycles"),
                      file, "experiment.")
        trials = exp.get("trials", 1)
        if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
            raise SpecError(file, "experiment.trials",
                            f"expected a positive integer, got {trials!r}", "write trials = 60")
        max_cycles = exp.get("max_cycles")
        if max_cycles is not None and (isinstance(max_cycles, bool)
                                       or not isinstance(max_cycles, int) or max_cycles < 1):
            raise SpecError(file, "experiment.max_cycles",
                            f"expected a positive integer, got {max_cycles!r}",
                            "write max_cycles = 3000")
        seeds = parse_seeds(exp.get("seeds", [0]), file)
        scene = ComponentRef.from_table(_table(data, "scene", file, required=True), "scene", file)
        scene.resolve(pm, "scene")
        robots = {}
        base = Path(str(file)).parent if file is not None else Path.cwd()
        scene = attrs.evolve(scene, params=resolve_paths(scene.params, base))
        for gname, table in _table(data, "robots", file).items():
            key = f"robots.{gname}"
            if not isinstance(table, Mapping):
                raise SpecError(file, key, f"expected a table, got {table!r}",
                                f"write it as [{key}]")
            _unknown_keys(table, ("spec", "count"), file, f"{key}.")
            count = table.get("count", 1)
            if isinstance(count, bool) or not isinstance(count, int) or count < 0:
                raise SpecError(file, f"{key}.count",
                                f"expected a non-negative integer, got {count!r}",
                                "write count = 1")
            if count > MAX_ROBOTS:
                raise SpecError(file, f"{key}.count", f"{count} robots, more than the "
                                f"{MAX_ROBOTS} an experiment may have",
                                f"give at most {MAX_ROBOTS}")
            ref = table.get("spec")
            if not isinstance(ref, str):
                raise SpecError(file, f"{key}.spec", "missing robot spec",
                                'write spec = "<registered robot>" or a path to a robot TOML')
            robots[gname] = RobotGroup(gname, resolve_robot(ref, pm, base, file, f"{key}.spec"),
                                       count)
        schedule = data.get("schedule", [])
        if not isinstance(schedule, list) or not all(isinstance(s, Mapping) for s in schedule):
            raise SpecError(file, "schedule", "expected an array of tables",
                            "write each change as [[schedule]] with trial = N and what changes")
        record = _table(data, "record", file)
        log = _table(data, "log", file)
        return cls(
            name=_experiment_name(exp, file),
            scene=scene, robots=robots, trials=trials, seeds=tuple(seeds),
            max_cycles=max_cycles, schedule=tuple(dict(s) for s in schedule), record=record,
            log=log, raw=dict(data), file=None if file is None else str(file),
        )

    def validate(self, pm: PluginManager) -> None:
        """Build every robot once, and check the scene's parameters, without running."""
        from ethogram.params import check_params

        check_params("scene", self.scene.type, self.scene.resolve(pm, "scene"),
                     self.scene.params, file=self.file, key="scene")
        for group in self.robots.values():
            group.spec.validate(pm)  # the controller and the body (its sensors, repertoire)


def resolve_robot(ref: str, pm: PluginManager, base: Path, file: object, key: str) -> RobotSpec:
    """A robot spec by registered name, or by path (relative to ``base``)."""
    if ref in pm.robots:
        return RobotSpec.from_toml(pm.robots.get(ref))
    path = Path(ref)
    if not path.is_absolute():
        path = base / path
    if ref.endswith(".toml") or path.is_file():
        if not path.is_file():
            raise SpecError(file, key, f"robot spec file {ref!r} not found",
                            "give a path relative to this file")
        return RobotSpec.from_toml(path)
    try:
        pm.robots.get(ref)
    except UnknownComponentError as exc:
        raise SpecError(file, key, exc.message, "or give a path to a robot TOML file") from None
    raise AssertionError("unreachable")


def spec_path(ref: str | Path, pm: PluginManager,
              kinds: tuple[str, ...] = ("experiment", "robot")) -> Path:
    """The file of spec ``ref``: a path, else the name of a registered spec of ``kinds``.

    A file wins over a registered name, so that a local ``forage`` file is never shadowed.
    """
    path = Path(ref)
    text = str(ref)
    if path.is_file() or text.endswith(".toml") or len(path.parts) > 1 or path.exists():
        return path  # a path: reading it reports what is wrong with it
    for kind in kinds:
        if text in pm.registry(kind):
            return Path(pm.registry(kind).get(text))
    names = sorted({n for kind in kinds for n in pm.registry(kind)})
    what = " or ".join(f"{kind} spec" for kind in kinds)
    close = suggest(text, names)
    raise UserError(f"{text}: neither a file nor a registered {what}; "
                    + (f"did you mean {close!r}? " if close else "")
                    + f"registered: {', '.join(names) or 'none'}; see 'ethogram plugins'")


def is_robot_spec(data: Mapping[str, Any]) -> bool:
    """Whether parsed TOML ``data`` is a robot spec (it has no ``[experiment]`` table)."""
    return "experiment" not in data and ("behaviors" in data or "robot" in data)


def load_spec(path: str | Path, pm: PluginManager) -> RobotSpec | ExperimentSpec:
    """A robot or experiment spec, told apart by its tables."""
    data = load_toml(path)
    if "experiment" in data:
        return ExperimentSpec.from_dict(data, pm, file=path)
    if is_robot_spec(data):
        return RobotSpec.from_dict(data, file=path)
    raise SpecError(path, "", "neither a robot spec nor an experiment spec",
                    "a robot spec has [behaviors.*] tables, an experiment spec an [experiment] "
                    "table")
