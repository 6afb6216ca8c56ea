"""What the kernel expects of a scene, and the conventions scenes share.

A scene is a Gymnasium ``Env`` (one robot) or a PettingZoo ``ParallelEnv`` (several), built
by a factory registered through ``ethogram_register_scenes``. The kernel never imports a
scene and a scene never imports a controller or a body plugin; the experiment runner joins
them through these conventions:

* **Robots.** A factory takes ``robots``: a mapping *agent prefix* -> robot group, either
  ``(body name, count)``, the shorthand ``{body: count}`` (prefix = body name), or a table
  (plain data, so that it can be recorded and replayed)::

      {"mine": {"body": "pioneer", "count": 2,
                "params": {"color": [40, 160, 90]},          # body parameters
                "sensors": {"ir": {"type": "infrared", "mounts": [[0.1, 0.0, 0.0]]}},
                "repertoire": ["searching_block", "homing"],  # for action_type="behavior"
                "roles": ["forager"]}}

  :func:`normalise_robots` reads every form into :class:`RobotRequest` values, and
  :meth:`RobotRequest.make_body` builds each robot's body from the body registry — a scene
  never special-cases a body by name. Agents are named ``<prefix>_<i>`` (``pioneer_0``,
  ``r1_2``) in the order of the mapping. What a scene asks of a body beyond the kernel's
  :class:`~ethogram.Body` contract it reads from the request, which falls back on the body's
  class attributes: :attr:`~ethogram.Body.repertoire` (the behaviors offered as discrete
  actions) and :attr:`~ethogram.Body.roles` (what the robot is for, e.g. ``"forager"``).
* **Observations** are dicts of sensor readings keyed by observation key, plus the scene's
  event flags the behaviors need (``bump``...). **Actions** are wheel commands
  (``Command`` or a length-2 array, m/s) unless the scene was made with
  ``action_type="behavior"``.
* **Events.** ``infos[agent]["events"]`` is a tuple of event names that happened to that agent
  during the step (``"bump"``, ``"block_acquired"``, ``"delivered"``...); the runner counts them
  into per-trial metrics.
* **Trials.** One trial is one episode: ``reset(seed=...)`` then ``step`` until every agent is
  terminated or truncated.
* **Seeding** only through ``reset(seed=)``; the same seed gives bit-identical episodes.
* **Files.** A string scene parameter ending in ``.toml`` (an arena file) is a path; the
  experiment runner resolves a relative one against the experiment spec's directory.
* **Rendering.** ``render_mode="rgb_array"`` returns frames. A scene that can label robots
  with the behavior in control implements ``set_labels({agent: text})``.
* **Replay.** A scene that supports ``ethogram replay`` implements ``snapshot() -> dict``
  (plain data: every body's pose and whatever else drawing needs, small enough to record
  every cycle) and ``render_snapshot(snapshot, labels=None) -> np.ndarray`` (an RGB frame of
  that snapshot, without touching the simulation).
* **View.** A scene that ``ethogram view`` can draw implements ``drawing() -> dict``: the
  arena as vector shapes, in metres (``{"bounds": [x0, y0, x1, y1], "background": "#rrggbb",
  "shapes": [{"polygon": [[x, y], ...]} or {"circle": [x, y, r]}, each with "fill" and
  "solid"], "robots": {agent: {"color", "radius", "footprint", "parts", "rays"}}, "blocks":
  [{"color", "polygon" or "radius"}]}``, see :mod:`ethogram.runner.view`); its snapshots then
  carry ``"robots": {agent: [x, y, theta]}`` and, if it has blocks, ``"blocks": [[x, y,
  theta], ...]`` (``"touching": {agent: bool}`` outlines a robot in contact). A scene without
  ``drawing()`` is drawn as circles at the snapshots' poses.

Which plugins a scene builds bodies and behaviors from: the plugin manager the caller set
with :func:`using_plugins` (the runner sets its own, so that a test's inline plugins are
seen), else the installed plugins (:func:`~ethogram.plugins.get_plugin_manager`).
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.errors import SpecError, UserError

if TYPE_CHECKING:
    from ethogram.body import Body
    from ethogram.plugins import PluginManager

__all__ = ["RobotRequest", "normalise_robots", "agent_names", "using_plugins",
           "scene_plugins", "make_behavior", "ROBOT_KEYS"]

#: the keys of a robot group given as a table
ROBOT_KEYS = ("body", "count", "params", "sensors", "repertoire", "roles")

_PLUGINS: contextvars.ContextVar[PluginManager | None] = contextvars.ContextVar(
    "ethogram_scene_plugins", default=None)


@contextlib.contextmanager
def using_plugins(pm: PluginManager) -> Iterator[PluginManager]:
    """Within the block, scenes build bodies and behaviors from ``pm``'s registries."""
    token = _PLUGINS.set(pm)
    try:
        yield pm
    finally:
        _PLUGINS.reset(token)


def scene_plugins() -> PluginManager:
    """The plugin manager a scene resolves names with (see :func:`using_plugins`)."""
    pm = _PLUGINS.get()
    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = _PLUGINS_CACHE.get(0)
        if pm is None:
            pm = _PLUGINS_CACHE[0] = get_plugin_manager()
    return pm


# one plugin manager per process for scenes made outside a runner (loading entry points is
# not free, and a vector env makes many scenes)
_PLUGINS_CACHE: dict[int, PluginManager] = {}


def _names(value: Any, key: str) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"{key}: expected a list of names, got {value!r}")
    if key.endswith("repertoire") and not value:
        raise ValueError(f"{key}: is empty (a policy choosing among behaviors would have "
                         f"nothing to choose); name at least one behavior, or leave it out")
    return tuple(value)


@attrs.frozen
class RobotRequest:
    """One group of robots a scene is asked for: a body by name and what goes with it."""

    #: body registry name
    body: str
    count: int = 1
    #: body parameters (checked against the body's own)
    params: Mapping[str, Any] = attrs.field(factory=dict)
    #: extra sensors: observation key -> ``{"type": <sensor name>, <parameters>...}``
    sensors: Mapping[str, Mapping[str, Any]] = attrs.field(factory=dict)
    #: behaviors offered as discrete actions; ``None``: the body's :attr:`~Body.repertoire`
    repertoire: tuple[str, ...] | None = None
    #: what the robots are for; ``None``: the body's :attr:`~Body.roles`
    roles: tuple[str, ...] | None = None

    @classmethod
    def read(cls, prefix: str, value: Any) -> RobotRequest:
        """A request from any of the forms of the ``robots`` convention."""
        key = f"robots.{prefix}"
        if isinstance(value, RobotRequest):
            return value
        if isinstance(value, int) and not isinstance(value, bool):
            body, count, table = prefix, value, {}
        elif isinstance(value, Mapping):
            unknown = sorted(set(value) - set(ROBOT_KEYS))
            if unknown:
                raise ValueError(f"{key}: unknown keys {unknown}; a robot group takes "
                                 f"{', '.join(ROBOT_KEYS)}")
            table = value
            body, count = value.get("body", prefix), value.get("count", 1)
        elif isinstance(value, list | tuple) and len(value) == 2:
            (body, count), table = value, {}
        else:
            raise ValueError(f"{key}: expected (body, count), a count or a table, got {value!r}")
        if not isinstance(body, str):
            raise ValueError(f"{key}: the body is a registry name, got {body!r}")
        if not isinstance(count, int) or isinstance(count, bool) or count < 0:
            raise ValueError(f"{key}: count must be a non-negative integer, got {count!r}")
        params = table.get("params") or {}
        sensors = table.get("sensors") or {}
        if not isinstance(params, Mapping):
            raise ValueError(f"{key}.params: expected a table of body parameters")
        if not isinstance(sensors, Mapping) or not all(
                isinstance(s, Mapping) and isinstance(s.get("type"), str)
                for s in sensors.values()):
            raise ValueError(f"{key}.sensors: expected {{key: {{type = <sensor>, ...}}}}")
        return cls(body, count, dict(params), {k: dict(v) for k, v in sensors.items()},
                   _names(table.get("repertoire"), f"{key}.repertoire"),
                   _names(table.get("roles"), f"{key}.roles"))

    def as_plain(self) -> dict[str, Any]:
        """The table form (plain data, as the runner records it)."""
        out: dict[str, Any] = {"body": self.body, "count": self.count}
        if self.params:
            out["params"] = dict(self.params)
        if self.sensors:
            out["sensors"] = {k: dict(v) for k, v in self.sensors.items()}
        if self.repertoire is not None:
            out["repertoire"] = list(self.repertoire)
        if self.roles is not None:
            out["roles"] = list(self.roles)
        return out

    def make_body(self, pm: PluginManager | None = None) -> Body:
        """A new body: the registered class built with :attr:`params`, the extra sensors
        attached. Raises ``ValueError`` naming the group's key for anything that does not fit.
        """
        from ethogram.params import build

        pm = pm or scene_plugins()
        try:
            cls = pm.registry("body").get(self.body)
            body = build("body", self.body, cls, self.params, file=None, key="params")
            for key, table in self.sensors.items():
                params = dict(table)
                type_name = params.pop("type")
                sensor_cls = pm.registry("sensor").get(type_name)
                sensor = build("sensor", type_name, sensor_cls, params, file=None,
                               key=f"sensors.{key}")
                body.attach(key, sensor)
        except SpecError as exc:
            fix = f"; {exc.fix}" if exc.fix else ""
            raise ValueError(f"robots: body {self.body!r}: {exc.key}: {exc.problem}{fix}"
                             ) from None
        except UserError as exc:
            raise ValueError(f"robots: body {self.body!r}: {exc}") from None
        return body

    def body_repertoire(self, body: Body) -> tuple[str, ...]:
        """The behaviors offered as actions: the request's, else the body's."""
        return tuple(self.repertoire if self.repertoire is not None
                     else getattr(body, "repertoire", ()))

    def body_roles(self, body: Body) -> frozenset[str]:
        """What the robots are for: the request's roles, else the body's."""
        return frozenset(self.roles if self.roles is not None else getattr(body, "roles", ()))


def make_behavior(name: str, control_period: float, pm: PluginManager | None = None) -> Any:
    """A registered behavior with its default parameters, given ``control_period`` as its
    ``period`` if it takes one (for scenes that offer behaviors as actions)."""
    from ethogram.behavior import with_period
    from ethogram.params import build

    cls = (pm or scene_plugins()).registry("behavior").get(name)
    return build("behavior", name, cls, with_period(cls, {}, control_period), file=None,
                 key=name)


def normalise_robots(robots: Mapping[str, Any]) -> dict[str, RobotRequest]:
    """``{prefix: RobotRequest}`` from any form of the ``robots`` convention."""
    return {str(prefix): RobotRequest.read(str(prefix), value)
            for prefix, value in robots.items()}


def agent_names(robots: Mapping[str, Any]) -> list[str]:
    """Agent names in order: ``<prefix>_<i>``."""
    return [f"{p}_{i}" for p, r in normalise_robots(robots).items() for i in range(r.count)]
