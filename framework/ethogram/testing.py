"""Conformance checks every component author runs on their component.

Each ``check_*`` function raises :class:`~ethogram.errors.ConformanceError` (an
``AssertionError``) with a message that says which rule of the contract is broken. They are
plain functions, so they work under any test runner; :mod:`ethogram.pytest_plugin` adds
fixtures, and the project's own suite runs :func:`check_registered` over every installed
component, one test id per component.

Components are built with their defaults, so a component with required parameters provides
``conformance_params()`` (a classmethod returning a dict). Behaviors and learners are fed
``example_observations(rng)``; a sensor is read from ``conformance_robot()`` when it has one.
"""

from __future__ import annotations

import copy
import json
import math
import pickle
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np

from ethogram.arbiter import Arbiter
from ethogram.behavior import Behavior, always_applicable
from ethogram.body import Body
from ethogram.errors import ConformanceError
from ethogram.learner import Learner
from ethogram.sensor import Sensor
from ethogram.types import OBSERVE, BehaviorKind, Command, Decision, TraceEntry

__all__ = [
    "check_behavior",
    "check_behavior_batch",
    "check_sensor",
    "check_arbiter",
    "check_learner",
    "check_body",
    "check_plain_data",
    "check_copyable",
    "check_scene_copies",
    "check_registered",
    "check_scene",
    "check_logger",
    "build_default",
]


def _fail(component: object, rule: str) -> ConformanceError:
    name = getattr(component, "name", type(component).__name__)
    return ConformanceError(f"{name}: {rule}")


def build_default(cls: type) -> Any:
    """An instance with default parameters (plus ``conformance_params()`` if defined)."""
    params = cls.conformance_params() if hasattr(cls, "conformance_params") else {}
    return cls(**params)


def check_behavior(cls: type[Behavior], seed: int = 0) -> None:
    """Name, symbol and kind are declared; commands are finite and deterministic per seed."""
    if not (isinstance(cls.symbol, str) and len(cls.symbol) == 1):
        raise _fail(cls, f"symbol must be one character, got {cls.symbol!r}")
    if not isinstance(cls.kind, BehaviorKind):
        raise _fail(cls, f"kind must be a BehaviorKind, got {cls.kind!r}")
    observations = cls.example_observations(np.random.default_rng(seed))
    if not observations:
        raise _fail(cls, "example_observations() returned no observation")

    def run() -> list[Any]:
        behavior = build_default(cls)
        behavior.reset(np.random.default_rng(seed))
        out = []
        for obs in observations:
            on = behavior.applicable(obs)
            if not isinstance(on, bool | np.bool_):
                raise _fail(cls, f"applicable() must return a bool, got {on!r}")
            command = behavior.command(obs)
            if command is not None:
                if not isinstance(command, Command):
                    raise _fail(cls, f"command() must return a Command or None, got {command!r}")
                if not all(math.isfinite(v) for v in command):
                    raise _fail(cls, f"command() returned a non-finite command {command!r}")
            symbol = behavior.trace_symbol(obs)
            if not (isinstance(symbol, str) and len(symbol) == 1):
                raise _fail(cls, f"trace_symbol() must return one character, got {symbol!r}")
            out.append((bool(on), command, symbol))
        return out

    if run() != run():
        raise _fail(cls, "two runs from the same seed gave different commands")
    duration = build_default(cls).duration
    if cls.kind is BehaviorKind.ALTERNATIVE and duration is not None and duration <= 0:
        raise _fail(cls, f"duration must be positive seconds or None, got {duration!r}")


def check_behavior_batch(cls: type[Behavior], robots: int = 6, seed: int = 0) -> None:
    """A behavior's batched implementation (:meth:`Behavior.batched`), if it has one, gives
    each robot what its instance gives: over the example observations, robot ``r`` a step
    ahead of robot ``r - 1``, the same activations, the same commands (or none) and, once
    stored back, the same state, from the same seeds (see :mod:`ethogram.batch`)."""
    batched = getattr(cls, "batched", None)
    if batched is None or getattr(batched, "__func__", None) is Behavior.batched.__func__:
        return  # no batched implementation: each instance is asked on its own row
    observations = cls.example_observations(np.random.default_rng(seed))
    keys = set(observations[0])
    if any(set(obs) != keys for obs in observations):
        raise _fail(cls, "example_observations() must give the same keys in every observation "
                         "for the batched implementation to be checked")

    def twins() -> list[Behavior]:
        made = [build_default(cls) for _ in range(robots)]
        for r, behavior in enumerate(made):
            behavior.reset(np.random.default_rng(seed + r))
        return made

    alone, together = twins(), twins()
    batch = cls.batched(together)
    if batch is None:
        return
    checked = not always_applicable(alone[0])
    rows = np.arange(robots, dtype=np.intp)
    for t in range(len(observations)):
        mine = [observations[(t + r) % len(observations)] for r in range(robots)]
        arrays = {k: np.stack([np.asarray(obs[k]) for obs in mine]) for k in keys}
        expected = [b.applicable(obs) if checked else True for b, obs in zip(alone, mine)]
        on = np.asarray(batch.applicable(arrays, rows), dtype=bool) if checked else rows >= 0
        if on.tolist() != [bool(x) for x in expected]:
            raise _fail(cls, f"batched applicable() gave {on.tolist()} at example step {t}, "
                             f"the instances {expected}")
        active = rows[on]
        wheels, has = batch.command(arrays, active)
        for k, r in enumerate(active.tolist()):
            command = alone[r].command(mine[r])
            got = Command(*map(float, wheels[k])) if has[k] else None
            if got != command:
                raise _fail(cls, f"batched command() gave {got} for robot {r} at example "
                                 f"step {t}, the instance {command}")
    batch.store()
    for r, (a, b) in enumerate(zip(alone, together)):
        found = _compare(_state(a), _state(b), "state", set())
        if found:
            raise _fail(cls, f"after the batched run robot {r}'s stored state differs from "
                             f"its instance's: {found}")


def _state(behavior: Behavior) -> dict[str, Any]:
    """What a copy of ``behavior`` keeps, but its generator (compared by the draws made)."""
    return {k: v for k, v in (behavior.__getstate__() or {}).items() if k != "_rng"}


def check_sensor(cls: type[Sensor], robot: Any = None, seed: int = 0) -> None:
    """``space`` is a Space returned as the same object; readings (if a robot is given) fit it."""
    sensor = build_default(cls)
    space = sensor.space
    if not isinstance(space, gymnasium.spaces.Space):
        raise _fail(cls, f"space must be a gymnasium Space, got {space!r}")
    if sensor.space is not space:
        raise _fail(cls, "space must return the same object on every call")
    if robot is None and hasattr(cls, "conformance_robot"):
        robot = cls.conformance_robot()
    if robot is not None:
        sensor.reset(np.random.default_rng(seed))
        reading = sensor.read(robot)
        if not space.contains(reading):
            raise _fail(cls, f"reading {reading!r} is not in its space {space}")


def check_body(cls: type[Body]) -> None:
    """Positive geometry; sensors are Sensors; spaces are well formed."""
    body = build_default(cls)
    for attr in ("radius", "wheel_base", "max_wheel_speed"):
        value = getattr(body, attr, None)
        if not isinstance(value, int | float) or not value > 0:
            raise _fail(cls, f"{attr} must be a positive number (SI units), got {value!r}")
    sensors = body.sensors()
    if not isinstance(sensors, Mapping):
        raise _fail(cls, "sensors() must return a mapping of observation key -> Sensor")
    for key, sensor in sensors.items():
        if not isinstance(sensor, Sensor):
            raise _fail(cls, f"sensor {key!r} is not an ethogram.Sensor: {sensor!r}")
    if list(body.sensors()) != list(sensors):
        raise _fail(cls, "sensors() must return the same keys on every call")
    space = body.action_space
    if not isinstance(space, gymnasium.spaces.Box) or space.shape != (2,):
        raise _fail(cls, f"action_space must be a Box of shape (2,), got {space!r}")
    if not isinstance(body.observation_space, gymnasium.spaces.Dict):
        raise _fail(cls, "observation_space must be a gymnasium Dict")


#: the ways a behavior can lose control (:attr:`ethogram.Suppression.how`)
SUPPRESSION_HOW = ("suppressed", "inhibited", "priority")


def check_arbiter(arbiter: Arbiter, behaviors: Mapping[str, Behavior],
                  observations: Sequence[Mapping[str, Any]] = ({},), seed: int = 0) -> None:
    """``select`` returns a Decision naming a bound behavior (or nobody) for every pattern,
    and, for an arbiter that reads proposals, accounts for every behavior that proposed and
    lost: each appears once in ``Decision.suppressed``, with who took control (or inhibited
    it) and how. The trace and the learners read who was suppressed; an arbiter that leaves
    the losers out makes them invisible.
    """
    arbiter.bind(behaviors)
    arbiter.reset(np.random.default_rng(seed))
    names = list(behaviors)
    rng = np.random.default_rng(seed)
    for obs in observations:
        for _ in range(32):
            active = [bool(x) for x in rng.integers(0, 2, len(names))]
            proposals = [Command(0.1, 0.1) if on and rng.random() < 0.8 else None
                         for on in active]
            decision = arbiter.select(obs, active, proposals)
            if not isinstance(decision, Decision):
                raise _fail(arbiter, f"select() must return a Decision, got {decision!r}")
            if decision.winner is not None and decision.winner not in behaviors:
                raise _fail(arbiter, f"winner {decision.winner!r} is not a bound behavior")
            if arbiter.uses_proposals and decision.winner is not None:
                if proposals[names.index(decision.winner)] is None:
                    raise _fail(arbiter, f"winner {decision.winner!r} had no proposal")
            if arbiter.uses_proposals:
                _check_suppressed(arbiter, decision, names, proposals)


def _check_suppressed(arbiter: Arbiter, decision: Decision, names: Sequence[str],
                      proposals: Sequence[Command | None]) -> None:
    """Every proposer but the winner is in ``decision.suppressed``, once, by a bound behavior."""
    proposed = [n for n, p in zip(names, proposals) if p is not None]
    seen: set[str] = set()
    for s in decision.suppressed:
        if s.behavior not in proposed:
            raise _fail(arbiter, f"{s.behavior!r} is recorded as suppressed but did not propose "
                                 f"(proposers: {proposed})")
        if s.behavior == decision.winner:
            raise _fail(arbiter, f"the winner {s.behavior!r} is also recorded as suppressed")
        if s.behavior in seen:
            raise _fail(arbiter, f"{s.behavior!r} is recorded as suppressed twice")
        if s.by not in names:
            raise _fail(arbiter, f"{s.behavior!r} was suppressed by {s.by!r}, not a bound "
                                 f"behavior")
        if s.how not in SUPPRESSION_HOW:
            raise _fail(arbiter, f"suppression of {s.behavior!r}: how={s.how!r} is not one of "
                                 f"{', '.join(SUPPRESSION_HOW)}")
        seen.add(s.behavior)
    missing = [n for n in proposed if n != decision.winner and n not in seen]
    if missing:
        who = f"winner {decision.winner!r}" if decision.winner else "no winner"
        raise _fail(arbiter, f"{who}, yet {missing} proposed and were not recorded in "
                             f"Decision.suppressed (say who lost, to whom and how)")


def check_plain_data(value: Any, where: str = "state") -> None:
    """``value`` is JSON-able plain data (numpy arrays allowed, as for npz), nothing pickled."""
    if value is None or isinstance(value, bool | int | float | str):
        return
    if isinstance(value, np.ndarray):
        if value.dtype == object:
            raise ConformanceError(f"{where}: object arrays are not plain data")
        return
    if isinstance(value, list | tuple):
        for i, v in enumerate(value):
            check_plain_data(v, f"{where}[{i}]")
        return
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                raise ConformanceError(f"{where}: key {k!r} is not a string")
            check_plain_data(v, f"{where}.{k}")
        return
    raise ConformanceError(f"{where}: {type(value).__name__} {value!r} is not plain data")


def _normalise(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return {"__array__": value.tolist(), "dtype": str(value.dtype)}
    if isinstance(value, dict):
        return {k: _normalise(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_normalise(v) for v in value]
    return value


def _drive(learner: Learner, options: Sequence[str], observations: Sequence[Mapping[str, Any]],
           seed: int, trials: int, steps: int) -> list[str]:
    rng = np.random.default_rng(seed + 1)
    chosen = []
    entry = TraceEntry()
    for trial in range(trials):
        learner.begin_trial(trial)
        for step in range(steps):
            obs = observations[(trial * steps + step) % len(observations)]
            option = learner.choose(obs)
            if option not in options:
                raise _fail(learner, f"choose() returned {option!r}, not one of {options}")
            chosen.append(option)
            entry.cycle = step
            entry.behavior = option
            entry.symbol = option[:1].upper()
            learner.observe(entry)
            learner.feedback(float(rng.normal()), failure=bool(rng.random() < 0.05))
        learner.end_trial({"success": float(trial % 2), "cycles": float(steps)})
    return chosen


def check_learner(
    factory: Callable[[], Learner],
    options: Sequence[str] = (OBSERVE, "a", "b"),
    observations: Sequence[Mapping[str, Any]] | None = None,
    *,
    seed: int = 0,
    trials: int = 4,
    steps: int = 50,
) -> None:
    """Same seed, same choices; ``state_dict`` is plain data and round-trips exactly.

    The round trip is checked three ways: through JSON (the checkpoint format), by loading into
    a fresh learner and comparing its ``state_dict``, and by continuing both the original and
    the restored learner on the same inputs and comparing their choices.
    """
    probe = factory()
    if observations is None:
        observations = type(probe).example_observations(np.random.default_rng(seed))

    def fresh() -> Learner:
        learner = factory()
        learner.bind(tuple(options))
        learner.reset(np.random.default_rng(seed))
        return learner

    a, b = fresh(), fresh()
    if _drive(a, options, observations, seed, trials, steps) != _drive(
            b, options, observations, seed, trials, steps):
        raise _fail(a, "two learners reset with the same seed chose differently")
    state = a.state_dict()
    check_plain_data(state, f"{a.name}.state_dict()")
    if not any(isinstance(v, np.ndarray) for v in _walk(state)):
        state = json.loads(json.dumps(state))
    restored = fresh()
    restored.load_state_dict(state)
    if _normalise(restored.state_dict()) != _normalise(a.state_dict()):
        raise _fail(a, "load_state_dict(state_dict()) does not give back the same state")
    if _drive(a, options, observations, seed + 7, 2, steps) != _drive(
            restored, options, observations, seed + 7, 2, steps):
        raise _fail(a, "a restored learner does not behave like the original")
    text = a.describe()
    if not isinstance(text, str) or not text:
        raise _fail(a, "describe() must return a non-empty string")


def _walk(value: Any):
    yield value
    if isinstance(value, dict):
        for v in value.values():
            yield from _walk(v)
    elif isinstance(value, list | tuple):
        for v in value:
            yield from _walk(v)


# --- pickle and deepcopy ----------------------------------------------------------------------
#
# Vector envs (SuperSuit's concat_vec_envs, Gymnasium's AsyncVectorEnv) and Ray send scenes and
# the components inside them to other processes by pickling them, and deep-copy them. Both go
# through ``__reduce_ex__``; an attrs class with slots (the default of ``attrs.define``) pickles
# only its declared fields, so state a set-up method puts on the instance beyond them (into the
# ``__dict__`` a non-slotted base class gives it) silently disappears. The checks compare the
# whole object graph of the copy with the original's, and then let both run on.

_SKIP_TYPES = (type, type(math), type(len), type(check_plain_data))


def _attributes(obj: Any) -> dict[str, Any] | None:
    """An object's attributes (``__dict__`` and set slots), or ``None`` for a leaf."""
    names: dict[str, Any] = {}
    found = False
    for klass in type(obj).__mro__:
        slots = klass.__dict__.get("__slots__", ())
        for slot in (slots,) if isinstance(slots, str) else slots:
            if slot in ("__dict__", "__weakref__"):
                continue
            found = True
            try:
                names[slot] = object.__getattribute__(obj, slot)
            except AttributeError:
                pass
    d = getattr(obj, "__dict__", None)
    if isinstance(d, dict):
        found = True
        names.update(d)
    return names if found else None


def _same_leaf(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and bool(
            np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 - an object whose == is unusual: compare types only
        return True


def _compare(a: Any, b: Any, where: str, seen: set[int], depth: int = 0) -> str | None:
    """Where the object graphs of ``a`` and ``b`` first differ (``None``: nowhere)."""
    if id(a) in seen or depth > 60:
        return None
    seen.add(id(a))
    if type(a) is not type(b):
        return f"{where}: {type(a).__name__} became {type(b).__name__}"
    if isinstance(a, _SKIP_TYPES) or callable(getattr(a, "__self__", None)) and hasattr(
            a, "__func__"):
        return None
    if isinstance(a, np.random.Generator):
        same = a.bit_generator.state == b.bit_generator.state
        return None if same else f"{where}: the random generator's state differs"
    if isinstance(a, dict):
        if list(a) != list(b):
            return f"{where}: keys {list(a)} became {list(b)}"
        for k in a:
            found = _compare(a[k], b[k], f"{where}[{k!r}]", seen, depth + 1)
            if found:
                return found
        return None
    if isinstance(a, list | tuple):
        if len(a) != len(b):
            return f"{where}: length {len(a)} became {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            found = _compare(x, y, f"{where}[{i}]", seen, depth + 1)
            if found:
                return found
        return None
    attrs_a = None if isinstance(a, np.ndarray | str | bytes | int | float | complex) \
        else _attributes(a)
    if attrs_a is None:
        return None if _same_leaf(a, b) else f"{where}: {a!r} became {b!r}"
    attrs_b = _attributes(b) or {}
    lost = sorted(set(attrs_a) - set(attrs_b))
    if lost:
        return (f"{where}: attributes {lost} of {type(a).__qualname__} are lost (an attrs "
                f"class with slots pickles only its fields: declare each as a field, e.g. "
                f"`{lost[0]}: T = attrs.field(init=False, default=..., repr=False)`)")
    for k, v in attrs_a.items():
        found = _compare(v, attrs_b[k], f"{where}.{k}", seen, depth + 1)
        if found:
            return found
    return None


def check_copyable(obj: Any, where: str | None = None,
                   run: Callable[[Any], Any] | None = None) -> None:
    """``pickle`` and ``copy.deepcopy`` give back ``obj`` whole, and the copies run on alike.

    Args:
        obj: a component, controller or scene, in the state to copy (after set-up and a few
            steps, which is where lost set-up state shows).
        where: a name for messages (default: the object's ``name`` or type).
        run: a function driving an object a little further and returning what it did; the
            original and each copy are driven and must return equal results (objects driven
            from their own generators: the copies carry the generator's state).

    Raises:
        ConformanceError: the object does not pickle or deep-copy, the copy's object graph
            differs (an attribute lost, a value changed) or the copy runs differently.
    """
    where = where or str(getattr(obj, "name", type(obj).__name__))
    copies = {}
    for how, make in (("pickle", lambda o: pickle.loads(pickle.dumps(o))),
                      ("deepcopy", copy.deepcopy)):
        try:
            copies[how] = make(obj)
        except Exception as exc:  # noqa: BLE001 - any failure to copy is the finding
            raise ConformanceError(f"{where}: {how} fails: {type(exc).__name__}: {exc}") from exc
        found = _compare(obj, copies[how], where, set())
        if found:
            raise ConformanceError(f"{how}: {found}")
    if run is not None:
        expected = run(obj)
        for how, other in copies.items():
            got = run(other)
            if _compare(expected, got, "result", set()):
                raise ConformanceError(f"{where}: after {how}, the copy runs differently "
                                       f"from the original ({_compare(expected, got, 'result', set())})")


def _first_half(observations: Sequence[Any]) -> tuple[Sequence[Any], Sequence[Any]]:
    k = max(1, len(observations) // 2)
    return observations[:k], observations[k:] or observations


def _behavior_run(observations: Sequence[Mapping[str, Any]]) -> Callable[[Any], Any]:
    def run(behavior: Any) -> list[Any]:
        out = []
        for obs in observations:
            on = bool(behavior.applicable(obs))
            out.append((on, behavior.command(obs), behavior.trace_symbol(obs)))
        return out

    return run


def check_behavior_copyable(cls: type[Behavior], seed: int = 0) -> None:
    """A behavior part-way through its example observations pickles and deep-copies whole."""
    observations = cls.example_observations(np.random.default_rng(seed))
    before, after = _first_half(observations)
    behavior = build_default(cls)
    behavior.reset(np.random.default_rng(seed))
    _behavior_run(before)(behavior)
    check_copyable(behavior, cls.name, _behavior_run(after))


def check_learner_copyable(factory: Callable[[], Learner],
                           options: Sequence[str] = (OBSERVE, "a", "b"), seed: int = 0) -> None:
    """A learner that has learned a little pickles and deep-copies whole, and chooses alike."""
    learner = factory()
    observations = type(learner).example_observations(np.random.default_rng(seed))
    learner.bind(tuple(options))
    learner.reset(np.random.default_rng(seed))
    _drive(learner, options, observations, seed, 2, 20)
    check_copyable(learner, learner.name,
                   lambda lr: _drive(lr, options, observations, seed + 3, 1, 20))


def check_scene_copies(factory: Callable[[], Any], where: str = "scene", steps: int = 20,
                       seed: int = 0) -> None:
    """A scene pickles and deep-copies, mid-episode, into one that runs the same episodes.

    A scene's copy is the scene as built (a running physics simulation does not copy; see
    ``ethogram_world2d.World.__getstate__``): it must be reset before it steps. The check
    resets and steps the scene, copies it, then resets the original and each copy with the
    same seed and steps them with the same actions (sampled from the action spaces seeded
    with ``seed``): observations and rewards must be equal. State a component kept from its
    set-up and lost in the copy shows here. Works for Gymnasium envs and PettingZoo parallel
    envs.
    """
    env = factory()
    parallel = hasattr(env, "possible_agents")

    def run(e: Any) -> list[Any]:
        e.reset(seed=seed)
        rng = np.random.default_rng(seed + 1)
        got = []
        for _ in range(steps):
            if parallel:
                if not e.agents:
                    break
                acts = {}
                for a in e.agents:
                    space = e.action_space(a)
                    space.seed(int(rng.integers(2**31)))
                    acts[a] = space.sample()
            else:
                e.action_space.seed(int(rng.integers(2**31)))
                acts = e.action_space.sample()
            out = e.step(acts)
            got.append(out[:2])
            if not parallel and (out[2] or out[3]):
                break
        return got

    run(env)
    for how, make in (("pickle", lambda o: pickle.loads(pickle.dumps(o))),
                      ("deepcopy", copy.deepcopy)):
        try:
            other = make(env)
        except Exception as exc:  # noqa: BLE001 - any failure to copy is the finding
            raise ConformanceError(f"{where}: {how} fails: {type(exc).__name__}: {exc}") from exc
        expected, got = run(env), run(other)
        if not expected:
            raise ConformanceError(f"{where}: no step was taken")
        found = _compare(expected, got, "steps", set())
        if found:
            raise ConformanceError(f"{where}: after {how}, the copy steps differently from "
                                   f"the original: {found}")


def check_registered(pm: Any, kind: str, name: str) -> None:
    """Run the conformance check of ``kind`` on the registered component ``name``."""
    component = pm.registry(kind).get(name)
    if kind == "behavior":
        check_behavior(component)
        check_behavior_copyable(component)
        check_behavior_batch(component)
    elif kind == "sensor":
        check_sensor(component)
        check_copyable(build_default(component), f"sensor {name}")
    elif kind == "body":
        check_body(component)
        body = build_default(component)
        body.sensors()
        check_copyable(body, f"body {name}")
    elif kind == "learner":
        options = getattr(component, "conformance_options", None)
        options = options() if callable(options) else (OBSERVE, "a", "b")
        check_learner(lambda: build_default(component), options)
        check_learner_copyable(lambda: build_default(component), options)
    elif kind == "arbiter":
        if hasattr(component, "conformance_case"):
            arbiter, behaviors, observations = component.conformance_case()
        else:
            arbiter, behaviors, observations = build_default(component), _dummy_behaviors(), [{}]
        check_arbiter(arbiter, behaviors, observations)
        check_copyable(arbiter, f"arbiter {name}")
    elif kind == "logger":
        check_logger(component, name)
    elif kind in ("arena", "experiment"):
        if not component.is_file():
            raise ConformanceError(f"{kind} {name}: {component} is not a file")
    elif kind == "robot":
        if not component.is_file():
            raise ConformanceError(f"{kind} {name}: {component} is not a file")
        from ethogram.errors import SpecError
        from ethogram.spec import RobotSpec

        try:  # a spec naming components of plugins this manager lacks is checked elsewhere
            controller = RobotSpec.from_toml(component).build(pm, name=name)
        except SpecError:
            return
        controller.reset(0)
        check_copyable(controller, f"robot {name}")
    elif kind == "scene":
        if not callable(component):
            raise ConformanceError(f"scene {name}: not callable")
        check_scene(component, name)
        check_scene_copies(component, f"scene {name}")
    else:
        raise ValueError(f"unknown kind {kind!r}")


def check_logger(cls: type, name: str = "logger") -> None:
    """A logger class: every option has a plain-data default (a bare ``--log NAME`` works),
    and building it with those defaults touches nothing (it may not open files before the
    run starts)."""
    from ethogram.params import parameters

    for option, p in parameters(cls).items():
        if option == "**":
            raise ConformanceError(f"logger {name}: options must be named, not **kwargs")
        if p.required:
            raise ConformanceError(f"logger {name}: option {option!r} needs a default, so "
                                   f"that --log {name} works without a [log.{name}] table")
        check_plain_data(p.default, f"logger {name}: default of {option!r}")
    build_default(cls)


class _Dummy(Behavior):
    name = "dummy"
    symbol = "X"
    kind = BehaviorKind.TASK

    def command(self, observation):
        return Command(0.0, 0.0)


def _dummy_behaviors() -> dict[str, Behavior]:
    return {n: _Dummy() for n in ("a", "b", "c")}


# --- scenes -----------------------------------------------------------------------------------


def check_scene(factory: Callable[..., Any], name: str = "scene", *,
                kwargs: Mapping[str, Any] | None = None, seed: int = 0,
                cycles: int = 40) -> None:
    """The Gymnasium or PettingZoo API checker, then ethogram's scene conventions.

    A ParallelEnv (it has ``possible_agents``) goes through
    ``pettingzoo.test.parallel_api_test``, a Gymnasium Env through
    ``gymnasium.utils.env_checker.check_env``. Then, on a fresh scene reset with ``seed`` and
    stepped ``cycles`` times with actions sampled from seeded action spaces: the same seed
    gives the same observations; ``infos[agent]["events"]``, when present, is a tuple of
    names; ``snapshot()``, when the scene has it, is plain data that survives JSON, and
    ``render_snapshot(snapshot)`` gives an ``H x W x 3`` uint8 frame — the frame ``render()``
    gave at that moment, in ``rgb_array`` mode. See :mod:`ethogram.scene`.

    Args:
        factory: the registered scene factory.
        name: its registered name (for messages).
        kwargs: factory arguments (default: the factory's ``conformance_params()`` if it has
            one, else none).
        seed: the reset seed.
        cycles: steps of the convention checks (and of PettingZoo's checker).
    """
    if kwargs is None:
        params = getattr(factory, "conformance_params", None)
        kwargs = params() if callable(params) else {}

    def make(**extra: Any) -> Any:
        try:
            return factory(**{**kwargs, **extra})
        except Exception as exc:  # the check reports any failure to build as a broken rule
            raise ConformanceError(f"scene {name}: the factory failed with {kwargs or 'no'} "
                                   f"arguments: {exc!r}") from exc

    env = make()
    parallel = hasattr(env, "possible_agents")
    if parallel:
        try:
            from pettingzoo.test import parallel_api_test
        except ImportError:
            raise ConformanceError(f"scene {name}: a ParallelEnv is checked with PettingZoo's "
                                   f"parallel_api_test; pip install pettingzoo") from None
        _checker(name, "pettingzoo parallel_api_test", parallel_api_test, env, num_cycles=cycles)
    else:
        from gymnasium.utils.env_checker import check_env

        _checker(name, "gymnasium check_env", check_env, env, skip_render_check=True)
    env.close()
    runs = [_drive_scene(make, name, parallel, seed, cycles) for _ in range(2)]
    if _normalise(runs[0][0]) != _normalise(runs[1][0]):
        raise ConformanceError(f"scene {name}: two resets with seed {seed} and the same actions "
                               f"gave different observations (seed only through reset(seed=))")
    try:
        rendering = make(render_mode="rgb_array")
    except ConformanceError:
        rendering = None  # a scene without rendering: the snapshot checks need it
    if rendering is not None and hasattr(rendering, "snapshot"):
        _check_snapshots(rendering, name, parallel, seed)


def _checker(name: str, what: str, check: Callable[..., Any], env: Any, **kw: Any) -> None:
    try:
        check(env, **kw)
    except Exception as exc:  # the checkers raise AssertionError and others
        raise ConformanceError(f"scene {name}: {what} failed: {exc!r}") from exc


def _sample(env: Any, parallel: bool, rng: np.random.Generator) -> Any:
    if not parallel:
        space = env.action_space
        space.seed(int(rng.integers(2**31)))
        return space.sample()
    actions = {}
    for agent in env.agents:
        space = env.action_space(agent)
        space.seed(int(rng.integers(2**31)))
        actions[agent] = space.sample()
    return actions


def _drive_scene(make: Callable[..., Any], name: str, parallel: bool, seed: int,
                 cycles: int) -> tuple[list[Any], list[Any]]:
    """Observations and infos of ``cycles`` seeded random steps (stops when the episode does)."""
    env = make()
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    seen, infos = [obs], [info]
    for _ in range(cycles):
        if parallel and not env.agents:
            break
        obs, _r, term, trunc, info = env.step(_sample(env, parallel, rng))
        seen.append(obs)
        infos.append(info)
        for agent, agent_info in (info.items() if parallel else [(None, info)]):
            events = agent_info.get("events", ()) if isinstance(agent_info, Mapping) else ()
            if not (isinstance(events, tuple) and all(isinstance(e, str) for e in events)):
                raise ConformanceError(f"scene {name}: infos[{agent!r}]['events'] must be a "
                                       f"tuple of event names, got {events!r}")
        if not parallel and (term or trunc):
            break
    env.close()
    return seen, infos


def _check_snapshots(env: Any, name: str, parallel: bool, seed: int) -> None:
    if not hasattr(env, "render_snapshot"):
        raise ConformanceError(f"scene {name}: it has snapshot() but no render_snapshot(); "
                               f"replay needs both")
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for step in range(3):
        snapshot = env.snapshot()
        check_plain_data(snapshot, f"scene {name}: snapshot()")
        if json.loads(json.dumps(snapshot)) != _normalise(snapshot):
            raise ConformanceError(f"scene {name}: snapshot() does not survive JSON")
        now = np.asarray(env.render())
        frame = np.asarray(env.render_snapshot(json.loads(json.dumps(snapshot))))
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ConformanceError(f"scene {name}: render_snapshot() must return an H x W x 3 "
                                   f"uint8 frame, got {frame.dtype} {frame.shape}")
        if now.shape != frame.shape or not np.array_equal(now, frame):
            raise ConformanceError(f"scene {name}: render_snapshot(snapshot()) differs from "
                                   f"render() at step {step}")
        if parallel and not env.agents:
            break
        env.step(_sample(env, parallel, rng))
    env.close()
