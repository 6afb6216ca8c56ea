"""The progress bar of ``ethogram run``, ``sweep``, ``compare``, ``plot`` and ``replay``.

It shows trials (runs, figures, frames) done out of the total and tqdm's ETA; for simulation,
also the simulated-to-wall time factor (how many seconds of robot life one second of
computing buys). It writes to stderr and only when
stderr is a terminal, so logs and pipes stay clean; ``--quiet`` silences it anyway.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["Progress"]


class Progress:
    """Callable progress reporter: ``progress(done, total[, sim_seconds, wall_seconds])``.

    Args:
        description: the bar's label (the experiment's name).
        enabled: ``None``: only when stderr is a TTY.
        unit: what is counted (``"trial"``; sweeps count ``"run"``, replay ``"frame"``).
    """

    def __init__(self, description: str, *, enabled: bool | None = None,
                 unit: str = "trial") -> None:
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.description = description
        self.unit = unit
        self._bar: Any = None

    def __call__(self, done: int, total: int, sim: float | None = None,
                 wall: float | None = None) -> None:
        if not self.enabled:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done - 1 if done else 0, unit=self.unit,
                             desc=self.description, file=sys.stderr, dynamic_ncols=True,
                             leave=True)
        self._bar.total = total
        self._bar.n = done
        if sim is not None and wall is not None:
            factor = sim / wall if wall > 0 else 0.0
            self._bar.set_postfix_str(f"sim/wall {factor:,.0f}x", refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
