"""From a robot's observation dict to a tabular learner's discrete state.

Tabular learners (P3 §3) need a finite state; a robot's decision point hands them a dict of
sensor readings whose keys depend on the scene. Rather than hard-wiring one scene's keys, a
:class:`Discretiser` is built from a list of ``(observation key, bin edges)`` pairs given in
the robot spec::

    [learners.q]
    type = "q_learning"
    options = ["search", "home", "rest"]
    state = [["carrying", []], ["sonar:min", [0.3, 1.0]], ["blob[0]", [0.5]]]

Keys name a reading (``carrying``), an element of an array reading (``blob[0]``,
``camera[0][0]``) or a reduction of one (``sonar:min``, ``camera[1]:max``; ``min``, ``max``,
``mean``). A value falls in bin
``bisect_right(edges, value)`` (so ``edges = [0.3, 1.0]`` gives bins ``< 0.3``, ``[0.3, 1.0)``,
``>= 1.0``); empty edges take the value itself as a discrete level (booleans, small ints).

When no pairs are given, the state is ``observation["state"]`` (any hashable value; arrays
become tuples), which is what the plugin's Gymnasium domains provide; with neither, every
observation is the same state (a bandit).
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Hashable, Mapping, Sequence
from typing import Any

from ethogram.errors import UserError

__all__ = ["Discretiser", "to_hashable", "from_plain", "to_plain"]

_KEY = re.compile(r"^(?P<name>[^\[\]:]+)(?P<index>(?:\[-?\d+\])*)(?::(?P<reduce>min|max|mean))?$")
_INDEX = re.compile(r"\[(-?\d+)\]")


class Discretiser:
    """Maps an observation dict to a tuple of bin indices.

    Args:
        spec: ``(key, edges)`` pairs, or tables ``{key = ..., edges = [...]}``.
        state_key: the key read as the state when ``spec`` is empty.
        where: what to name in error messages (e.g. ``"learner q_learning: state"``).
    """

    def __init__(self, spec: Sequence[Any] = (), state_key: str = "state",
                 where: str = "state") -> None:
        self.where = where
        self.state_key = state_key
        self.features: list[tuple[str, str, tuple[int, ...], str | None, tuple[float, ...]]] = []
        for i, item in enumerate(spec):
            if isinstance(item, Mapping):
                key, edges = item.get("key"), item.get("edges", [])
            elif isinstance(item, list | tuple) and len(item) == 2:
                key, edges = item
            else:
                raise ValueError(f"{where}[{i}]: expected a pair [key, [edges...]] or a table "
                                 f"{{key = ..., edges = [...]}}, got {item!r}")
            if not isinstance(key, str):
                raise ValueError(f"{where}[{i}]: the observation key must be a string, got {key!r}")
            match = _KEY.match(key)
            if match is None:
                raise ValueError(f"{where}[{i}]: key {key!r} is not 'name', 'name[i]...' or "
                                 f"'name[i]...:min|max|mean'")
            if not isinstance(edges, list | tuple) or not all(
                    isinstance(e, int | float) and not isinstance(e, bool) for e in edges):
                raise ValueError(f"{where}[{i}]: edges of {key!r} must be a list of numbers, "
                                 f"got {edges!r}")
            edges = tuple(float(e) for e in edges)
            if any(b <= a for a, b in zip(edges, edges[1:])):
                raise ValueError(f"{where}[{i}]: edges of {key!r} must be strictly increasing, "
                                 f"got {list(edges)}")
            index = tuple(int(j) for j in _INDEX.findall(match.group("index")))
            self.features.append((key, match.group("name"), index, match.group("reduce"), edges))

    def keys(self) -> tuple[str, ...]:
        """The observation keys the features read (none for the whole-state and bandit
        forms, which read ``observation.get(state_key)``)."""
        return tuple(dict.fromkeys(name for _key, name, _i, _r, _e in self.features))

    def __call__(self, observation: Mapping[str, Any]) -> Hashable:
        """The discrete state of ``observation``."""
        if not self.features:
            value = observation.get(self.state_key, ())
            return value if type(value) is int else to_hashable(value)
        out = []
        for key, name, index, reduce, edges in self.features:
            try:
                value = observation[name]
            except KeyError:
                raise UserError(
                    f"{self.where}: observation has no key {name!r} (from {key!r}); it has "
                    f"{', '.join(sorted(map(str, observation))) or 'no keys'}; fix the key "
                    f"in the learner's 'state' list") from None
            for j in index:
                value = value[j]
            if reduce is not None:
                values = [float(v) for v in value]
                value = (min(values) if reduce == "min" else max(values) if reduce == "max"
                         else sum(values) / len(values))
            if edges:
                out.append(bisect.bisect_right(edges, float(value)))
            else:
                out.append(int(value))
        return tuple(out)

    def levels(self) -> list[int | None]:
        """Number of bins per feature (``None`` for a feature taken as-is)."""
        return [len(f[4]) + 1 if f[4] else None for f in self.features]


def to_hashable(value: Any) -> Hashable:
    """A hashable, JSON-friendly form of a state value (numbers, strings, nested tuples)."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int | str):
        return value
    if isinstance(value, float):
        return int(value) if value.is_integer() else value
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return to_hashable(value.tolist())
    if isinstance(value, list | tuple):
        return tuple(to_hashable(v) for v in value)
    if isinstance(value, Mapping):
        return tuple((str(k), to_hashable(v)) for k, v in sorted(value.items()))
    raise UserError(f"state value {value!r} ({type(value).__name__}) cannot be a table key; "
                    f"give the learner a 'state' list of (key, edges) pairs")


def to_plain(state: Hashable) -> Any:
    """A state as JSON data (tuples become lists)."""
    if isinstance(state, tuple):
        return [to_plain(s) for s in state]
    return state


def from_plain(value: Any) -> Hashable:
    """Inverse of :func:`to_plain`."""
    if isinstance(value, list):
        return tuple(from_plain(v) for v in value)
    return value
