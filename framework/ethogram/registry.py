"""Typed registries: one per kind of component, filled by the registration hooks.

A registry maps a name to a component (a class, a factory or a data file path) and remembers
which plugin provided it, so that a duplicate names both providers and an unknown name can be
answered with "did you mean" and the installed names of that kind.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Generic, TypeVar

import attrs

from ethogram.errors import (
    BrokenPluginError,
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
        old = self._entries.get(name)
        if old is not None:
            raise DuplicateComponentError(
                self.kind, name, _who(old.plugin, old.distribution),
                _who(self.current_plugin, self.current_distribution),
            )
        self._entries[name] = Entry(name, component, self.current_plugin, self.current_distribution)
        return component

    def __call__(self, component: T, *, name: str | None = None) -> T:
        """Same as :meth:`add`."""
        return self.add(component, name=name)

    def entry(self, name: str) -> Entry[T]:
        """The entry for ``name``; :class:`UnknownComponentError` with suggestions otherwise."""
        try:
            return self._entries[name]
        except KeyError:
            pass
        plugin = self.withdrawn.get(name)
        if plugin is not None:
            raise BrokenPluginError(plugin, self.broken.get(plugin, "?"), f"{self.kind} {name!r}")
        hint = ""
        if self.broken:
            hint = "broken plugins that may provide it: " + ", ".join(
                f"{p!r} ({e})" for p, e in sorted(self.broken.items())
            ) + "; run 'ethogram plugins'"
        raise UnknownComponentError(self.kind, name, self._entries, hint) from None

    def get(self, name: str) -> T:
        """The component registered as ``name``."""
        return self.entry(name).component

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._entries)

    def by_plugin(self, plugin: str) -> list[str]:
        """Names registered by ``plugin``, sorted."""
        return sorted(n for n, e in self._entries.items() if e.plugin == plugin)

    def withdraw(self, plugin: str) -> None:
        """Remove everything ``plugin`` registered (it turned out broken)."""
        for name in self.by_plugin(plugin):
            del self._entries[name]
            self.withdrawn[name] = plugin

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(sorted(self._entries))

    def __len__(self) -> int:
        return len(self._entries)


def _who(plugin: str, distribution: str | None) -> str:
    return f"plugin {plugin!r}" + (f" ({distribution})" if distribution else "")
