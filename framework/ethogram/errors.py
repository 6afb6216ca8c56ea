"""The one hierarchy of errors ethogram raises on purpose.

Errors are API: every message says *what* went wrong, *where* (file, key, plugin) and *how to
fix it*, and the CLI turns any :class:`UserError` into one line on stderr and exit status 2.
Anything that is not a :class:`UserError` is a bug and keeps its traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "EthogramError",
    "UserError",
    "SpecError",
    "UnknownComponentError",
    "DuplicateComponentError",
    "ComponentConflictError",
    "BrokenPluginError",
    "ParameterError",
    "ConformanceError",
    "Interrupted",
    "suggest",
]


class EthogramError(Exception):
    """Base class of every error ethogram raises deliberately."""


class UserError(EthogramError):
    """Something the user can fix: bad input, unknown name, broken plugin.

    The CLI prints ``error: <message>`` and exits with status 2.
    """


def suggest(name: str, candidates: Iterable[str]) -> str | None:
    """Return the installed name closest to ``name``, or ``None`` when nothing is close."""
    matches = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


class UnknownComponentError(UserError, KeyError):
    """A component name that no registry of that kind holds."""

    def __init__(self, kind: str, name: str, installed: Iterable[str], hint: str = "") -> None:
        self.kind = kind
        self.name = name
        self.installed = sorted(installed)
        close = suggest(name, self.installed)
        listing = ", ".join(self.installed) if self.installed else "none"
        message = f"unknown {kind} {name!r}; "
        if close is not None:
            message += f"did you mean {close!r}? "
        message += f"installed {kind}s: {listing}"
        if hint:
            message += f"; {hint}"
        self.message = message
        super().__init__(self.message)

    def __str__(self) -> str:  # KeyError would quote the message
        return self.message


class DuplicateComponentError(UserError):
    """Two plugins registered the same name for the same kind of component."""

    def __init__(self, kind: str, name: str, first: str, second: str) -> None:
        self.kind, self.name, self.first, self.second = kind, name, first, second
        super().__init__(
            f"{kind} {name!r} is registered twice: by {first} and by {second}; "
            f"uninstall one of them or block one with ETHOGRAM_BLOCK_PLUGINS"
        )


class ComponentConflictError(UserError):
    """Two or more plugins provide the same name; the user must say which one to use."""

    def __init__(self, kind: str, name: str, providers: list[tuple[str, str | None]]) -> None:
        self.kind, self.name, self.providers = kind, name, list(providers)
        who = " and ".join(f"plugin {p!r} (distribution {d})" if d else f"plugin {p!r}"
                           for p, d in self.providers)
        qualified = " or ".join(repr(f"{d or p}:{name}") for p, d in self.providers)
        blocks = " or ".join(f"ETHOGRAM_BLOCK_PLUGINS={p}" for p, _d in self.providers)
        super().__init__(
            f"{kind} {name!r} is provided by {len(self.providers)} plugins: {who}; choose one by writing the "
            f"qualified name {qualified}, or set {blocks} (or list the plugins to load in "
            f"ETHOGRAM_PLUGINS); 'ethogram plugins' lists the conflict"
        )


class BrokenPluginError(UserError):
    """A component is wanted from a plugin that failed to load."""

    def __init__(self, plugin: str, error: str, wanted: str = "") -> None:
        self.plugin, self.error = plugin, error
        what = f"{wanted} comes from plugin {plugin!r}, which" if wanted else f"plugin {plugin!r}"
        super().__init__(
            f"{what} failed to load: {error}; run 'ethogram plugins' for details, "
            f"fix or reinstall the plugin"
        )


class ParameterError(UserError):
    """A component was given a parameter it does not take, or of the wrong type."""


class SpecError(UserError):
    """A spec (robot, experiment, arena) is malformed.

    Attributes:
        file: the file the spec came from (``None`` for specs built in memory).
        key: the dotted key path of the offending entry, e.g. ``behaviors.avoid.type``.
        problem: what is wrong.
        fix: what to do about it.
    """

    def __init__(self, file: object, key: str, problem: str, fix: str = "") -> None:
        self.file = None if file is None else str(file)
        self.key = key
        self.problem = problem
        self.fix = fix
        where = self.file or "<spec>"
        if key:
            where = f"{where}: {key}"
        message = f"{where}: {problem}"
        if fix:
            message = f"{message}; {fix}"
        super().__init__(message)


class Interrupted(EthogramError):
    """A command was stopped (Ctrl-C); the message says how to continue it.

    The CLI prints ``interrupted: <message>`` and exits with status 130.
    """


class ConformanceError(EthogramError, AssertionError):
    """A component breaks its kind's contract (raised by :mod:`ethogram.testing`)."""
