"""Drive a learner with a hand-written symbol stream, as the kernel's controller would.

Useful to explore the learner without a scene, and in tests. A stream is a string of symbols
with optional repeat counts, ``"S4 A3 F10 A2 S5"`` (spaces are ignored): four cycles of the
Searching task, three of Avoidance, and so on. Each cycle becomes a kernel
:class:`~ethogram.types.TraceEntry` with the symbol's kind (the paper's table by default) and
a behavior name; the learner is asked to choose exactly when a kernel decision point would ask
it: for ``mode = "maintenance"`` in the cycle control passes to a maintenance behavior, before
that cycle is observed; for ``mode = "cycle"`` before every cycle.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from ethogram.learner import Learner
from ethogram.types import BehaviorKind, TraceEntry

from ethogram_behavior_history._learner import PAPER_SYMBOLS

__all__ = ["BEHAVIOR_NAMES", "expand", "feed"]

#: Behavior names of the paper's symbols (§3, Fig. 3), as the foraging repertoire names them.
BEHAVIOR_NAMES = {"S": "searching_block", "H": "homing", "A": "avoidance",
                  "F": "follow_side", "R": "rest", "T": "turn_randomly"}

_RUN = re.compile(r"([A-Za-z])(\d*)")


def expand(stream: str) -> str:
    """``"S3 A2" -> "SSSAA"``."""
    text = stream.replace(" ", "")
    out = []
    pos = 0
    for match in _RUN.finditer(text):
        if match.start() != pos:
            break
        out.append(match.group(1) * (int(match.group(2)) if match.group(2) else 1))
        pos = match.end()
    if pos != len(text):
        raise ValueError(f"stream {stream!r}: cannot read {text[pos:]!r}; write symbols with "
                         f"optional repeat counts, e.g. 'S4 A3 S5'")
    return "".join(out)


def feed(learner: Learner, stream: str, *, when: str | None = None,
         kinds: Mapping[str, str] | None = None,
         names: Mapping[str, str] | None = None) -> list[tuple[str, str]]:
    """Feed ``stream`` cycle by cycle; returns the ``(option, criterion)`` of every choice.

    Args:
        learner: the learner.
        stream: symbols with repeat counts.
        when: ask as a decision point with this ``when`` would (``"maintenance"`` or
            ``"cycle"``; default: the learner's ``mode``, ``"auto"`` meaning maintenance).
        kinds: kinds of symbols beyond the paper's (``{"V": "task"}``).
        names: behavior names of symbols beyond the paper's.

    Answers that recommend nothing (criterion ``""``, every cycle) are left out.
    """
    kinds = {**PAPER_SYMBOLS, **(kinds or {})}
    names = {**BEHAVIOR_NAMES, **(names or {})}
    if when is None:
        when = "cycle" if getattr(learner, "mode", "maintenance") == "cycle" else "maintenance"
    if when not in ("cycle", "maintenance"):
        raise ValueError(f"when: {when!r} is not 'cycle' or 'maintenance'")
    every_cycle = when == "cycle"
    entry = TraceEntry()
    previous = None
    made = []
    for cycle, symbol in enumerate(expand(stream)):
        if symbol not in kinds:
            raise ValueError(f"stream {stream!r}: symbol {symbol!r} has no kind; pass "
                             f"kinds={{{symbol!r}: 'task'}} (or maintenance, alternative)")
        kind = BehaviorKind(kinds[symbol])
        behavior = names.get(symbol, symbol.lower())
        if every_cycle or (kind is BehaviorKind.MAINTENANCE and behavior != previous):
            option = learner.choose({})
            if learner.last_criterion:
                made.append((option, learner.last_criterion))
        entry.cycle = cycle
        entry.behavior = behavior
        entry.symbol = symbol
        entry.kind = kind
        learner.observe(entry)
        previous = behavior
    return made
