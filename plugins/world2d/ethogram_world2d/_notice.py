"""One line on stderr while the compiled kernels are first built, if that takes long.

Why: the first ``reset`` after an install compiles world2d's numba kernels, which took about
37 s on a 2-core machine, and a user saw nothing but a hang. The kernels are cached
(``numba.njit(cache=True)``: later processes load them in a fraction of a second), so the
notice is needed once; it is printed only if the first reset-and-step of the process has spent
more than :data:`NOTICE_AFTER` seconds inside the world, so that a warm start stays silent. Time
between the two, spent by the caller (building controllers, rendering a replay that never
steps), does not count: the clock is paused when :meth:`World.reset` returns.
"""

from __future__ import annotations

import sys
import threading
import time

__all__ = ["first_use_started", "first_use_paused", "first_use_finished", "NOTICE_AFTER",
           "MESSAGE"]

#: seconds of a first reset-and-step after which the notice is printed
NOTICE_AFTER = 5.0
MESSAGE = ("ethogram-world2d: preparing the compiled physics and sensor kernels (numba); the "
           "first run after an install compiles them (up to a minute), later runs load them "
           "from the cache")

_state: dict[str, object] = {"timer": None, "done": False}


def _say() -> None:
    print(MESSAGE, file=sys.stderr, flush=True)


def first_use_started() -> None:
    """A world starts (or goes on with) its first episode of this process: arm the notice
    for what is left of :data:`NOTICE_AFTER`."""
    if _state["done"] or _state["timer"] is not None:
        return
    left = NOTICE_AFTER - float(_state.get("spent", 0.0))
    timer = threading.Timer(max(left, 0.0), _say)
    timer.daemon = True
    _state["timer"], _state["since"] = timer, time.monotonic()
    timer.start()


def first_use_paused() -> None:
    """The world hands control back before its first step (``reset`` returned): stop the
    clock until :func:`first_use_started` is called again."""
    timer = _state["timer"]
    if _state["done"] or not isinstance(timer, threading.Timer):
        return
    timer.cancel()
    _state["spent"] = float(_state.get("spent", 0.0)) + time.monotonic() - float(_state["since"])
    _state["timer"] = None


def first_use_finished() -> None:
    """A world has stepped: the kernels are built; disarm the notice for good."""
    if _state["done"]:
        return
    timer = _state["timer"]
    if isinstance(timer, threading.Timer):
        timer.cancel()
    _state["done"] = True
