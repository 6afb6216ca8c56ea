"""Finding, loading and describing plugins.

:func:`get_plugin_manager` is the one place plugins come from. The kernel's own components
(:mod:`ethogram._builtin`) are registered exactly like a third-party plugin; then every entry
point of group ``ethogram.plugins`` is loaded, unless the environment says otherwise:

``ETHOGRAM_PLUGINS``
    comma-separated allow-list of plugin (entry point) names; only these are loaded.
``ETHOGRAM_BLOCK_PLUGINS``
    comma-separated names never to load.
``ETHOGRAM_DISABLE_PLUGIN_AUTOLOAD``
    ``1``: load no entry point at all (the built-ins still register).
``ETHOGRAM_TRACE_PLUGINS``
    ``1``: trace every hook call to stderr.
``ETHOGRAM_STRICT_PLUGINS``
    ``1``: a broken plugin is fatal instead of being listed as broken and skipped.

A plugin that fails to import, fails pluggy's hook validation, or raises in a registration hook
is *broken*: it is recorded with its error, everything it registered is withdrawn, and asking
for one of its components raises an error that names it. ``sys.exit()`` at import or in a
registration hook counts as raising (``SystemExit`` is caught like any exception), so one bad
plugin cannot end every command. Two plugins registering one name are not broken: the name is
*contested* (see :mod:`ethogram.registry`), listed under each plugin's ``conflicts``, and
unusable until the user chooses. Nothing loads at ``import ethogram``.
"""

from __future__ import annotations

import importlib.metadata
import os
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import attrs
import pluggy

from ethogram import hookspecs
from ethogram.errors import UserError
from ethogram.registry import KINDS, Registry

__all__ = [
    "ENTRY_POINT_GROUP",
    "PluginInfo",
    "PluginManager",
    "get_plugin_manager",
]

ENTRY_POINT_GROUP = "ethogram.plugins"
ENV_ALLOW = "ETHOGRAM_PLUGINS"
ENV_BLOCK = "ETHOGRAM_BLOCK_PLUGINS"
ENV_DISABLE = "ETHOGRAM_DISABLE_PLUGIN_AUTOLOAD"
ENV_TRACE = "ETHOGRAM_TRACE_PLUGINS"
ENV_STRICT = "ETHOGRAM_STRICT_PLUGINS"

_PLURAL = {
    "behavior": "behaviors",
    "sensor": "sensors",
    "arbiter": "arbiters",
    "learner": "learners",
    "body": "bodies",
    "scene": "scenes",
    "arena": "arenas",
    "robot": "robots",
    "experiment": "experiments",
    "logger": "loggers",
}


@attrs.define
class PluginInfo:
    """What ``ethogram plugins`` says about one plugin."""

    name: str
    distribution: str | None = None
    version: str | None = None
    #: ``"ok"``, ``"broken"`` or ``"blocked"``
    status: str = "ok"
    error: str | None = None
    builtin: bool = False
    #: component names by kind (filled once the registries are built)
    components: dict[str, list[str]] = attrs.field(factory=dict)
    #: names of its components that another plugin registers too, by kind
    conflicts: dict[str, list[str]] = attrs.field(factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """Plain data, as printed by ``ethogram plugins --json`` and stored in run metadata."""
        return attrs.asdict(self)


def _check_component(kind: str):
    """The check a registry of ``kind`` runs on each component added."""
    from ethogram.arbiter import Arbiter
    from ethogram.behavior import Behavior
    from ethogram.body import Body
    from ethogram.learner import Learner
    from ethogram.sensor import Sensor
    from ethogram.types import BehaviorKind

    bases = {"behavior": Behavior, "sensor": Sensor, "arbiter": Arbiter, "learner": Learner,
             "body": Body}

    def check(component: Any) -> str | None:
        if kind in bases:
            base = bases[kind]
            if not (isinstance(component, type) and issubclass(component, base)):
                return f"expected a subclass of ethogram.{base.__name__}, got {component!r}"
            if kind == "behavior":
                symbol = getattr(component, "symbol", None)
                if not (isinstance(symbol, str) and len(symbol) == 1):
                    return f"'symbol' must be one character, got {symbol!r}"
                if not isinstance(getattr(component, "kind", None), BehaviorKind):
                    return "'kind' must be an ethogram.BehaviorKind"
            return None
        if kind == "scene":
            return None if callable(component) else f"expected a callable factory, got {component!r}"
        if kind == "logger":
            return None if isinstance(component, type) else f"expected a class, got {component!r}"
        if not isinstance(component, Path):
            return f"expected a pathlib.Path of a TOML file, got {component!r}"
        return None

    return check


class PluginManager(pluggy.PluginManager):
    """pluggy's manager plus plugin bookkeeping and the typed registries."""

    def __init__(self, *, strict: bool = False) -> None:
        super().__init__(hookspecs.PROJECT)
        self.add_hookspecs(hookspecs)
        self.strict = strict
        self.infos: dict[str, PluginInfo] = {}
        self._registries: dict[str, Registry] | None = None

    # --- loading ------------------------------------------------------------------------------

    def add_plugin(
        self,
        plugin: object,
        name: str,
        *,
        distribution: str | None = None,
        version: str | None = None,
        builtin: bool = False,
    ) -> None:
        """Register ``plugin`` (a module or object with hook implementations) under ``name``.

        Tests use this to register inline plugins; the registries are rebuilt on next use.
        """
        info = PluginInfo(name, distribution, version, builtin=builtin)
        self.infos[name] = info
        try:
            _check_hook_names(plugin)
            self.register(plugin, name=name)
        except (Exception, SystemExit) as exc:  # pluggy.PluginValidationError, ValueError
            self._mark_broken(name, exc)
        self._registries = None

    def remove_plugin(self, name: str) -> None:
        """Unregister plugin ``name``; the registries are rebuilt on next use."""
        plugin = self.get_plugin(name)
        if plugin is not None:
            self.unregister(plugin, name=name)
        self.infos.pop(name, None)
        self._registries = None

    def load_entrypoints(
        self, allow: Iterable[str] | None = None, block: Iterable[str] = ()
    ) -> None:
        """Load every entry point of group ``ethogram.plugins`` that is allowed and not blocked."""
        allowed = None if allow is None else set(allow)
        blocked = set(block)
        eps = sorted(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name)
        for ep in eps:
            dist = ep.dist.name if ep.dist is not None else None
            version = ep.dist.version if ep.dist is not None else None
            if ep.name in self.infos:
                continue
            if ep.name in blocked or (allowed is not None and ep.name not in allowed):
                self.infos[ep.name] = PluginInfo(ep.name, dist, version, status="blocked")
                continue
            try:
                plugin = ep.load()
            except (Exception, SystemExit) as exc:  # sys.exit() at import is contained too
                self.infos[ep.name] = PluginInfo(ep.name, dist, version)
                self._mark_broken(ep.name, exc)
                continue
            self.add_plugin(plugin, ep.name, distribution=dist, version=version)

    def _mark_broken(self, name: str, exc: BaseException) -> None:
        info = self.infos[name]
        info.status = "broken"
        info.error = (f"{type(exc).__name__}: {exc}" if not isinstance(exc, SystemExit)
                      else f"SystemExit: called sys.exit({exc.code!r})")
        if self.get_plugin(name) is not None:
            self.unregister(name=name)
        if self.strict:
            raise UserError(
                f"plugin {name!r} is broken: {info.error} (strict mode, {ENV_STRICT}=1); "
                f"fix it or block it with {ENV_BLOCK}={name}"
            ) from exc

    # --- registries ---------------------------------------------------------------------------

    def registry(self, kind: str) -> Registry:
        """The registry of ``kind`` (one of :data:`ethogram.registry.KINDS`)."""
        if kind not in _PLURAL:
            raise ValueError(f"unknown component kind {kind!r}; kinds: {', '.join(KINDS)}")
        if self._registries is None:
            self._registries = self._build_registries()
        return self._registries[kind]

    def _build_registries(self) -> dict[str, Registry]:
        registries = {kind: Registry(kind, check=_check_component(kind)) for kind in KINDS}
        broken: dict[str, str] = {}
        for kind in KINDS:
            registry = registries[kind]
            caller = getattr(self.hook, f"ethogram_register_{_PLURAL[kind]}")
            for impl in caller.get_hookimpls():
                plugin = impl.plugin_name
                if plugin in broken:
                    continue
                info = self.infos.get(plugin) or PluginInfo(plugin)
                registry.current_plugin = plugin
                registry.current_distribution = info.distribution
                try:
                    impl.function(registry=registry)
                except (Exception, SystemExit) as exc:
                    for other in registries.values():
                        other.withdraw(plugin)
                    self.infos.setdefault(plugin, info)
                    self._mark_broken(plugin, exc)
                    broken[plugin] = self.infos[plugin].error or ""
            registry.current_plugin = "<code>"
            registry.current_distribution = None
        for name, info in self.infos.items():
            if info.status == "broken":
                broken.setdefault(name, info.error or "")
        for registry in registries.values():
            registry.broken = dict(broken)
        for name, info in self.infos.items():
            info.components = {
                kind: names for kind in KINDS if (names := registries[kind].by_plugin(name))
            }
            info.conflicts = {
                kind: names for kind in KINDS
                if (names := [n for n, es in registries[kind].contested().items()
                              if any(e.plugin == name for e in es)])
            }
        return registries

    @property
    def behaviors(self) -> Registry:
        return self.registry("behavior")

    @property
    def sensors(self) -> Registry:
        return self.registry("sensor")

    @property
    def arbiters(self) -> Registry:
        return self.registry("arbiter")

    @property
    def learners(self) -> Registry:
        return self.registry("learner")

    @property
    def bodies(self) -> Registry:
        return self.registry("body")

    @property
    def scenes(self) -> Registry:
        return self.registry("scene")

    @property
    def arenas(self) -> Registry:
        return self.registry("arena")

    @property
    def robots(self) -> Registry:
        return self.registry("robot")

    def conflicts(self) -> list[dict[str, Any]]:
        """Every contested name: ``{"kind", "name", "providers": [{plugin, distribution}]}``."""
        out = []
        for kind in KINDS:
            for name, entries in self.registry(kind).contested().items():
                out.append({"kind": kind, "name": name, "providers": [
                    {"plugin": e.plugin, "distribution": e.distribution} for e in entries]})
        return out

    @property
    def experiments(self) -> Registry:
        return self.registry("experiment")

    def plugin_infos(self) -> list[PluginInfo]:
        """Every plugin known, built-ins first, with the components each contributes."""
        self.registry("behavior")  # fills PluginInfo.components
        return sorted(self.infos.values(), key=lambda i: (not i.builtin, i.name))


def _check_hook_names(plugin: object) -> None:
    """Refuse ``ethogram_*`` hook implementations that match no hook spec (typos)."""
    from ethogram.errors import suggest

    known = [n for n in dir(hookspecs) if n.startswith("ethogram_")]
    for attr in dir(plugin):
        if not attr.startswith("ethogram_") or attr in known:
            continue
        function = getattr(plugin, attr, None)
        if getattr(function, hookspecs.PROJECT + "_impl", None) is None:
            continue
        close = suggest(attr, known)
        hint = f"; did you mean {close!r}?" if close else ""
        raise UserError(f"unknown hook {attr!r}{hint}")


def _env_list(environ: Mapping[str, str], key: str) -> list[str] | None:
    value = environ.get(key)
    if value is None:
        return None
    return [part.strip() for part in value.split(",") if part.strip()]


def _truthy(value: str | None) -> bool:
    return value is not None and value.strip().lower() in {"1", "true", "yes", "on"}


def get_plugin_manager(
    *,
    load_entrypoints: bool | None = None,
    strict: bool | None = None,
    environ: Mapping[str, str] | None = None,
) -> PluginManager:
    """A new plugin manager with the built-ins and (by default) the installed plugins.

    Args:
        load_entrypoints: load entry points of group ``ethogram.plugins``; default: unless
            ``ETHOGRAM_DISABLE_PLUGIN_AUTOLOAD`` is set.
        strict: make a broken plugin fatal; default: ``ETHOGRAM_STRICT_PLUGINS``.
        environ: the environment to read switches from (default ``os.environ``).
    """
    env = os.environ if environ is None else environ
    if strict is None:
        strict = _truthy(env.get(ENV_STRICT))
    if load_entrypoints is None:
        load_entrypoints = not _truthy(env.get(ENV_DISABLE))
    pm = PluginManager(strict=strict)
    if _truthy(env.get(ENV_TRACE)):
        pm.trace.root.setwriter(sys.stderr.write)
        pm.enable_tracing()
    from ethogram import _builtin

    version = importlib.metadata.version("ethogram") if _installed("ethogram") else None
    pm.add_plugin(_builtin, "ethogram", distribution="ethogram", version=version, builtin=True)
    if load_entrypoints:
        pm.load_entrypoints(allow=_env_list(env, ENV_ALLOW), block=_env_list(env, ENV_BLOCK) or ())
    return pm


def _installed(distribution: str) -> bool:
    try:
        importlib.metadata.distribution(distribution)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True
