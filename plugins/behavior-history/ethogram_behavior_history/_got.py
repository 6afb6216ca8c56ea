"""The Global Options Table of one task (Michaud & Mataric 1998, §2.3; Tables 1 and 2).

For each option, the average of the performances of the trials in which it was recommended
and how many such trials there were. It is consulted when eval(t) < E(eval) and every option
was already tried at the junction: it then recommends the option with the best overall
performance, never the option recommended just before in the same trial, and it prefers
options it has no performance for yet, so that exploration stays uniform early on.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["GlobalOptionsTable"]


class GlobalOptionsTable:
    """Option -> (mean performance in %, number of trials it was used in)."""

    __slots__ = ("mean", "uses")

    def __init__(self) -> None:
        self.mean: dict[str, float] = {}
        self.uses: dict[str, int] = {}

    def update(self, options: Iterable[str], performance: float) -> None:
        """A trial ended with ``performance``: average it into every option used in it."""
        for option in options:
            k = self.uses.get(option, 0)
            self.mean[option] = (self.mean.get(option, 0.0) * k + performance) / (k + 1)
            self.uses[option] = k + 1

    def choose(self, options: Sequence[str], previous: str | None,
               rng: np.random.Generator) -> str:
        """The GOT recommendation among ``options``, never ``previous`` (unless it is alone)."""
        candidates = [o for o in options if o != previous] or list(options)
        untried = [o for o in candidates if self.uses.get(o, 0) == 0]
        if untried:
            return untried[int(rng.integers(len(untried)))] if len(untried) > 1 else untried[0]
        best = candidates[0]
        for option in candidates[1:]:
            if self.mean[option] > self.mean[best]:
                best = option
        return best

    def rows(self, options: Sequence[str] = ()) -> list[tuple[str, float, int]]:
        """``(option, eval_GOT %, number of uses)``, bound options first, as in Table 1."""
        names = list(options) + [o for o in self.uses if o not in options]
        return [(o, self.mean.get(o, 0.0), self.uses.get(o, 0)) for o in names]

    def format(self, options: Sequence[str] = (), labels: Mapping[str, str] | None = None) -> str:
        """A text table like P2's Tables 1 and 2."""
        labels = labels or {}
        rows = self.rows(options)
        width = max([len("option")] + [len(labels.get(o, o)) for o, _m, _u in rows])
        lines = [f"{'option':<{width}}  evalGOT (%)  uses"]
        for option, mean, uses in rows:
            shown = f"{mean:11.1f}" if uses else f"{'-':>11}"
            lines.append(f"{labels.get(option, option):<{width}}  {shown}  {uses:4d}")
        return "\n".join(lines)

    def to_markdown(self, options: Sequence[str] = (),
                    labels: Mapping[str, str] | None = None) -> str:
        """A Markdown table like P2's Tables 1 and 2."""
        labels = labels or {}
        lines = ["| option | evalGOT (%) | number of uses |", "|---|---:|---:|"]
        for option, mean, uses in self.rows(options):
            shown = f"{mean:.1f}" if uses else "-"
            lines.append(f"| {labels.get(option, option)} | {shown} | {uses} |")
        return "\n".join(lines)

    def to_data(self) -> dict[str, list[Any]]:
        return {o: [self.mean[o], self.uses[o]] for o in self.uses}

    @classmethod
    def from_data(cls, data: Mapping[str, Sequence[Any]]) -> GlobalOptionsTable:
        table = cls()
        for option, (mean, uses) in data.items():
            table.mean[str(option)] = float(mean)
            table.uses[str(option)] = int(uses)
        return table
