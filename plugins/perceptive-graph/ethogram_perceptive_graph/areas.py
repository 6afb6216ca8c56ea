"""Perceptual areas cut into boxes (Davesne & Barret 1999, §2.1).

Each choice ``C_ik`` of an agent has a perceptual area ``Z_ik`` over some of the bounded input
signals; the area is partitioned into boxes, each given by a ``(m, M)`` pair per dimension
(``m <= X < M``). The index of the box a reading falls in is what the agent perceives through
that choice; the tuple of those indices over all choices is the agent's perceptive state.

Two ways to cut an area:

* a **grid** (the paper's experiments: "regularly divided into 4 x 4 x 4 = 64 boxes", §3.2):
  per dimension either ``bins`` regular intervals of a ``[low, high]`` range or explicit
  ``edges`` (the interval boundaries, ``low`` and ``high`` included). Box index = mixed radix
  of the interval indices, first input most significant;
* an explicit **box list**: each box a list of ``[m, M]`` per input; the first box that holds
  the reading wins, and a reading in no box is an error (the boxes must cover the area).

A grid box is found by bisection of each reading among the interior boundaries, the same
code for regular and explicit edges (so that a reading on a boundary goes to the upper
interval, ``m <= X < M``, without floating-point disagreement between two code paths).
Readings outside ``[low, high]`` of a grid fall into the outer intervals: the signals are
bounded (P1 §2.1) but sensor noise can overshoot the nominal bound by a little.

Plain Python on purpose: with 3 or 4 inputs, a numpy call costs more than the arithmetic.
Readings are converted with ``float()`` first: a Gymnasium scene hands out 0-d arrays, and
bisecting a 0-d array costs 20 times more than bisecting its float (measured: 2.9 us vs 0.17).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs

__all__ = ["Area", "DEFAULT_RANGES", "DEFAULT_BINS", "IR_MAX"]

#: Khepera IR proximity readings range from 0 (nothing) to 1023 (very near) (P1 §3.1)
IR_MAX = 1023.0
#: regular intervals per dimension in the experiments (P1 §3.2: 4 x 4 x 4 = 64 boxes)
DEFAULT_BINS = 4
#: the nominal range of P1's inputs (§3.1): the three distances and the goal bearing alpha
DEFAULT_RANGES: Mapping[str, tuple[float, float]] = {
    "d_left": (0.0, IR_MAX),
    "d_forward": (0.0, IR_MAX),
    "d_right": (0.0, IR_MAX),
    "alpha": (-math.pi, math.pi),
}


def _parse_input(text: str) -> tuple[str, int | None]:
    """``"d_left"`` -> (``"d_left"``, None); ``"ir[3]"`` -> (``"ir"``, 3)."""
    if text.endswith("]") and "[" in text:
        key, _, index = text[:-1].partition("[")
        try:
            return key, int(index)
        except ValueError:
            pass
        raise ValueError(f"input {text!r}: write an observation key or key[index]")
    return text, None


@attrs.define(eq=False)
class Area:
    """A perceptual area over ``inputs``, cut into boxes.

    Build it with :meth:`from_params`; :meth:`box` is the hot path.
    """

    inputs: tuple[str, ...]
    #: per input: the interior boundaries (grid areas) - a reading's interval is bisect_right
    interior: tuple[tuple[float, ...], ...] = ()
    #: per input: the full interval boundaries, for labels
    edges: tuple[tuple[float, ...], ...] = ()
    #: explicit boxes: per box, per input, (m, M); empty for grid areas
    boxes: tuple[tuple[tuple[float, float], ...], ...] = ()
    _keys: tuple[tuple[str, int | None], ...] = ()
    _radix: tuple[int, ...] = ()
    n_boxes: int = 0

    @classmethod
    def from_params(cls, inputs: Sequence[str], *, bins: int = DEFAULT_BINS,
                    ranges: Mapping[str, Sequence[float]] | None = None,
                    edges: Mapping[str, Sequence[float]] | None = None,
                    boxes: Sequence[Sequence[Sequence[float]]] | None = None,
                    where: str = "area") -> Area:
        """Check the parameters and build the area; errors name ``where`` and the key."""
        if not inputs or not all(isinstance(i, str) and i for i in inputs):
            raise ValueError(f"{where}.inputs: give a non-empty list of observation keys")
        if len(set(inputs)) != len(inputs):
            raise ValueError(f"{where}.inputs: {list(inputs)} names an input twice")
        keys = tuple(_parse_input(i) for i in inputs)
        ranges = dict(ranges or {})
        edges = dict(edges or {})
        for table, label in ((ranges, "ranges"), (edges, "edges")):
            for name in table:
                if name not in inputs:
                    raise ValueError(f"{where}.{label}.{name}: not one of the inputs "
                                     f"({', '.join(inputs)})")
        if boxes:
            return cls._from_boxes(tuple(inputs), keys, boxes, where)
        if not isinstance(bins, int) or bins < 1:
            raise ValueError(f"{where}.bins: expected a positive integer, got {bins!r}")
        interior, full = [], []
        for name in inputs:
            if name in edges:
                cuts = [float(x) for x in edges[name]]
                if len(cuts) < 2 or any(b <= a for a, b in zip(cuts, cuts[1:])):
                    raise ValueError(f"{where}.edges.{name}: give at least two strictly "
                                     f"increasing boundaries (low, ..., high), got {cuts}")
                interior.append(tuple(cuts[1:-1]))
                full.append(tuple(cuts))
                continue
            span = ranges.get(name, DEFAULT_RANGES.get(name))
            if span is None:
                raise ValueError(f"{where}.ranges.{name}: no range known for input {name!r}; "
                                 f"add ranges.{name} = [low, high] or edges.{name} = [...]")
            low, high = (float(x) for x in span)
            if not high > low:
                raise ValueError(f"{where}.ranges.{name}: need low < high, got {list(span)}")
            width = (high - low) / bins
            cuts = [low + i * width for i in range(bins)] + [high]
            interior.append(tuple(cuts[1:-1]))
            full.append(tuple(cuts))
        radix = tuple(len(e) - 1 for e in full)
        return cls(tuple(inputs), tuple(interior), tuple(full), (), keys, radix, math.prod(radix))

    @classmethod
    def _from_boxes(cls, inputs: tuple[str, ...], keys: tuple[tuple[str, int | None], ...],
                    boxes: Sequence[Sequence[Sequence[float]]], where: str) -> Area:
        parsed = []
        for j, box in enumerate(boxes):
            if len(box) != len(inputs):
                raise ValueError(f"{where}.boxes[{j}]: expected one [m, M] per input "
                                 f"({len(inputs)}), got {len(box)}")
            bounds = []
            for d, pair in enumerate(box):
                if len(pair) != 2 or not float(pair[0]) < float(pair[1]):
                    raise ValueError(f"{where}.boxes[{j}][{d}]: expected [m, M] with m < M, "
                                     f"got {list(pair)}")
                bounds.append((float(pair[0]), float(pair[1])))
            parsed.append(tuple(bounds))
        return cls(inputs, boxes=tuple(parsed), keys=keys, n_boxes=len(parsed))

    def values(self, observation: Mapping[str, Any]) -> list[float]:
        """The readings of this area's inputs in ``observation``."""
        out = []
        for key, index in self._keys:
            try:
                value = observation[key]
            except KeyError:
                raise KeyError(f"perceptual area needs observation key {key!r}, which is "
                               f"missing (keys: {', '.join(sorted(observation))})") from None
            out.append(float(value if index is None else value[index]))
        return out

    def box(self, observation: Mapping[str, Any]) -> int:
        """The index of the box the observation falls in (P1 §2.1, ``X in Box_j``)."""
        if self.boxes:
            return self._box_of_list(self.values(observation))
        j = 0
        d = 0
        for key, index in self._keys:
            x = observation[key]
            if index is not None:
                x = x[index]
            j = j * self._radix[d] + bisect.bisect_right(self.interior[d], float(x))
            d += 1
        return j

    def _box_of_list(self, values: list[float]) -> int:
        for j, box in enumerate(self.boxes):
            for x, (m, big_m) in zip(values, box):
                if not m <= x < big_m:
                    break
            else:
                return j
        raise ValueError(f"reading {dict(zip(self.inputs, values))} is in none of the "
                         f"{len(self.boxes)} boxes; the boxes must cover the whole area")

    def intervals(self, j: int) -> tuple[int, ...]:
        """Per input, the interval index of grid box ``j`` (for labels)."""
        if self.boxes:
            return (j,)
        out = []
        for r in reversed(self._radix):
            out.append(j % r)
            j //= r
        return tuple(reversed(out))

    def spec(self) -> tuple[Any, ...]:
        """A value equal for areas that cut the same inputs the same way (to share them)."""
        return (self.inputs, self.edges, self.boxes)
