"""Typed registries: one per kind of component, filled by the registration hooks.

A registry maps a name to a component (a class, a factory or a data file path) and remembers
which plugin provided it, so that an unknown name can be answered with "did you mean" and the
installed names of that kind.

**Two plugins, one name.** When two plugins register the same name, neither wins: the name is
*contested*. Both entries are kept (and listed by ``ethogram plugins`` as a conflict), asking
for the bare name raises :class:`~ethogram.errors.ComponentConflictError` naming both
distributions and how to choose, and everything else either plugin registered stays usable.
Every entry can also be asked for by a *qualified* name, ``<distribution>:<name>`` or
``<plugin>:<name>`` (``ethogram-foraging:avoidance``), which is how a spec picks one provider
of a contested name. Rejected: deciding by load order (entry points load alphabetically, so a
plugin called ``aa...`` silently replaced a shipped component) and marking the second plugin
broken (which withdrew all of it for one shared name). A plugin registering one name twice is
still a bug in that plugin (:class:`~ethogram.errors.DuplicateComponentError`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Generic, TypeVar

import attrs

from ethogram.errors import (
    BrokenPluginError,
    ComponentConflictError,
    DuplicateComponentError,
    UnknownComponentError,
    UserError,
)

__all__ = ["Registry", "Entry", "KINDS"]

T = TypeVar("T")

#: The kinds of component, in the order ``ethogram plugins`` lists them.
KINDS = ("behavior", "sensor", "arbiter", "learner", "body", "scene", "arena", "robot",
         "experiment", "logger")


@attrs.frozen
class Entry(Generic[T]):
    """One registered component."""

    name: str
    component: T
    #: name of the plugin that registered it
    plugin: str
    #: distribution of that plugin (``None`` for plugins registered in code)
    distribution: str | None = None


@attrs.define
class Registry(Generic[T]):
    """The components of one kind, by name.

    Plugins call :meth:`add` from their registration hook; users of the kernel call
    :meth:`get`. ``check`` validates each component as it is added (a class must subclass the
    kind's ABC, a data file must exist).
    """

    kind: str
    check: Callable[[Any], str | None] | None = None
    _entries: dict[str, Entry[T]] = attrs.field(factory=dict, alias="_entries")
    #: plugin being registered right now (set by the plugin manager around each hook call)
    current_plugin: str = "<code>"
    current_distribution: str | None = None
    #: plugins that failed to load: name -> error (for hints on unknown names)
    broken: dict[str, str] = attrs.field(factory=dict)
    #: names withdrawn because their plugin broke while registering: name -> plugin
    withdrawn: dict[str, str] = attrs.field(factory=dict)
    #: contested names: name -> every entry registered under it (two or more plugins)
    conflicts: dict[str, list[Entry[T]]] = attrs.field(factory=dict)

    def add(self, component: T, *, name: str | None = None) -> T:
        """Register ``component`` under ``name`` (default: its ``name`` attribute).

        Returns the component, so that ``registry.add`` can be used as a class decorator.
        """
        if name is None:
            name = getattr(component, "name", None)
            if not isinstance(name, str):
                raise UserError(
                    f"plugin {self.current_plugin!r} registered a {self.kind} without a name; "
                    f"give the class a 'name' attribute or pass name="
                )
        if self.check is not None:
            problem = self.check(component)
            if problem:
                raise UserError(
                    f"plugin {self.current_plugin!r} registered {self.kind} {name!r}: {problem}"
                )
        if isinstance(component, Path) and not component.is_file():
            raise UserError(
                f"plugin {self.current_plugin!r} registered {self.kind} {name!r} "
                f"as {component}, which is not a file"
            )
        if ":" in name:
            raise UserError(f"plugin {self.current_plugin!r} registered {self.kind} {name!r}: "
                            f"a name may not contain ':' (it separates a distribution from a "
                            f"name)")
        entry = Entry(name, component, self.current_plugin, self.current_distribution)
        providers = self.conflicts.get(name) or ([self._entries[name]] if name in self._entries
                                                 else [])
        for old in providers:
            if old.plugin == entry.plugin:
                raise DuplicateComponentError(
                    self.kind, name, _who(old.plugin, old.distribution),
                    _who(entry.plugin, entry.distribution),
                )
        if providers:
            self._entries.pop(name, None)
            self.conflicts[name] = [*providers, entry]
        else:
            self._entries[name] = entry
        return component

    def __call__(self, component: T, *, name: str | None = None) -> T:
        """Same as :meth:`add`."""
        return self.add(component, name=name)

    def entry(self, name: str) -> Entry[T]:
        """The entry for ``name`` (bare or qualified, ``<distribution>:<name>``).

        Raises:
            ComponentConflictError: two plugins provide the bare ``name``.
            BrokenPluginError: its plugin failed to load.
            UnknownComponentError: nothing has that name (with suggestions).
        """
        try:
            return self._entries[name]
        except KeyError:
            pass
        if name in self.conflicts:
            raise ComponentConflictError(
                self.kind, name, [(e.plugin, e.distribution) for e in self.conflicts[name]])
        if ":" in name:
            return self._qualified(name)
        plugin = self.withdrawn.get(name)
        if plugin is not None:
            raise BrokenPluginError(plugin, self.broken.get(plugin, "?"), f"{self.kind} {name!r}")
        hint = ""
        if self.broken:
            hint = "broken plugins that may provide it: " + ", ".join(
                f"{p!r} ({e})" for p, e in sorted(self.broken.items())
            ) + "; run 'ethogram plugins'"
        raise UnknownComponentError(self.kind, name, self._entries, hint) from None

    def _qualified(self, qualified: str) -> Entry[T]:
        owner, _, name = qualified.partition(":")
        candidates = self.conflicts.get(name) or (
            [self._entries[name]] if name in self._entries else [])
        for entry in candidates:
            if owner in (entry.plugin, entry.distribution):
                return entry
        if candidates:
            offered = ", ".join(f"{_owner(e)}:{name}" for e in candidates)
            raise UserError(f"{self.kind} {qualified!r}: {owner!r} provides no {self.kind} "
                            f"{name!r}; it is provided as {offered}")
        return self.entry(name)  # unknown (or broken) bare name: the usual message

    def get(self, name: str) -> T:
        """The component registered as ``name``."""
        return self.entry(name).component

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._entries)

    def by_plugin(self, plugin: str) -> list[str]:
        """Names registered by ``plugin`` (contested ones too), sorted."""
        mine = {n for n, e in self._entries.items() if e.plugin == plugin}
        mine |= {n for n, es in self.conflicts.items() if any(e.plugin == plugin for e in es)}
        return sorted(mine)

    def contested(self) -> dict[str, list[Entry[T]]]:
        """Names two or more plugins registered, with every provider's entry."""
        return {n: list(es) for n, es in sorted(self.conflicts.items())}

    def withdraw(self, plugin: str) -> None:
        """Remove everything ``plugin`` registered (it turned out broken)."""
        for name in self.by_plugin(plugin):
            if name in self._entries:
                del self._entries[name]
                self.withdrawn[name] = plugin
                continue
            rest = [e for e in self.conflicts[name] if e.plugin != plugin]
            if len(rest) > 1:
                self.conflicts[name] = rest
            else:
                del self.conflicts[name]
                self._entries[name] = rest[0]

    def __contains__(self, name: object) -> bool:
        if name in self._entries or name in self.conflicts:
            return True
        if isinstance(name, str) and ":" in name:
            try:
                self._qualified(name)
            except UserError:
                return False
            return True
        return False

    def __iter__(self) -> Iterator[str]:
        return iter(sorted(self._entries))

    def __len__(self) -> int:
        return len(self._entries)


def _owner(entry: Entry[Any]) -> str:
    return entry.distribution or entry.plugin


def _who(plugin: str, distribution: str | None) -> str:
    return f"plugin {plugin!r}" + (f" ({distribution})" if distribution else "")
