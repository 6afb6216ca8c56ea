"""The R1 escape rule over a swarm in one compiled call (numba).

Why: :class:`~ethogram_r1.behaviors.R1Escape`'s trigger — IR above a threshold, the contact
switches, dark floor — and the side to turn to are a handful of comparisons per robot, and as
numpy calls over a swarm's rows each costs microseconds whatever it computes (about thirty
calls a cycle for 900 R1s, more than the rest of their controllers). One loop over the rows
does the same comparisons, in the same ``float64``, in one call.

The random side stays with the robots' own generators: the loop only says which robots need a
draw, and the batch draws them in Python, each from its robot's instance, as the instance
would (:class:`~ethogram_r1.behaviors._EscapeBatch`).

The kernel is compiled with ``cache=True`` and calls no kernel of another file (numba checks
a cached kernel against its own file only: world2d's ``_jitcache`` explains why that matters),
and its compile-or-load holds world2d's cache lock, so that processes starting together do not
fill the cache side by side. This module is imported when a batch is first built: ``import
numba`` takes a few hundred milliseconds that a single R1 does not need.
"""

from __future__ import annotations

import numba
import numpy as np

from ethogram_world2d import _jitcache

__all__ = ["escape_applicable"]


@numba.njit(cache=True, error_model="numpy")
def escape_applicable(rows, left, direction, ir, floor, contact, has_contact, ir_threshold,
                      dark_threshold, start, on, draws):
    """:meth:`R1Escape.applicable <ethogram_r1.behaviors.R1Escape.applicable>` for the robots
    ``rows`` of a batch: ``left`` (cycles of the manoeuvre left) and ``direction`` are the
    batch's state arrays, by robot; ``ir`` ``(robots, 3)``, ``floor`` ``(robots, 1)`` and
    ``contact`` ``(robots,)`` (``float64``; read only when ``has_contact``) its observations.
    A manoeuvre that starts lasts ``start`` more cycles. ``on[k]`` receives whether row ``k``'s
    manoeuvre runs this cycle; the robots whose new manoeuvre turns to a random side are
    written to ``draws`` (ascending) and their count returned: the caller draws each side."""
    count = 0
    for k in range(rows.shape[0]):
        r = rows[k]
        if left[r] > 0:
            left[r] -= 1
            on[k] = True
            continue
        lt = np.float64(ir[r, 0])
        ct = np.float64(ir[r, 1])
        rt = np.float64(ir[r, 2])
        obstacle = lt > ir_threshold or ct > ir_threshold or rt > ir_threshold
        trigger = obstacle or np.float64(floor[r, 0]) > dark_threshold
        if has_contact and not trigger:
            c = contact[r]
            trigger = c != 0.0 and not np.isnan(c)
        if not trigger:
            on[k] = False
            continue
        if obstacle and lt > rt and lt > ir_threshold:
            direction[r] = -1.0  # obstacle on the left: turn right (clockwise)
        elif obstacle and rt > lt and rt > ir_threshold:
            direction[r] = 1.0
        else:
            draws[count] = r
            count += 1
        left[r] = start
        on[k] = True
    return count


# one process at a time compiles or loads this kernel's cache entries (see world2d's _jitcache)
_jitcache.guard(globals())
