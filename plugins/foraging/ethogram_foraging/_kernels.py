"""Compiled loops of the foraging scene's swarm bookkeeping (numba).

Why: at a swarm's sizes each numpy call costs microseconds whatever it computes, and the
foragers' block memories (:class:`~ethogram_foraging._memory.BlockMemories`: about thirty
calls a period) and the rescue's first pass over the blocks (about ten) are a few
comparisons per row. One loop over the rows makes the same comparisons, in the same
precision, in one call: a camera reading is ``float32``, compared with limits that are
``float32`` values (so comparing in ``float64``, as the loop does, gives the ``float32``
answers), everything else ``float64``.

The kernels are compiled with ``cache=True`` and call no kernel of another file (numba checks
a cached kernel against its own file only: world2d's ``_jitcache`` explains why that
matters), and their compile-or-load holds world2d's cache lock, so that processes starting
together do not fill the cache side by side. The module is imported on first use: ``import
numba`` takes a few hundred milliseconds that the papers' five robots do not need.
"""

from __future__ import annotations

import numba

from ethogram_world2d import _jitcache

__all__ = ["update_memories", "still_blocks"]


@numba.njit(cache=True, error_model="numpy")
def update_memories(cameras, forward, carrying, since, unseen, home_ago, limits, period,
                    since_max, lose_cycles, drop_cycles, changes):
    """:meth:`BlockMemory.update <ethogram_foraging._memory.BlockMemory.update>` of each row:
    ``cameras`` ``(k, 2, 4)`` (rows block, home), ``forward`` ``(k,)``; the state arrays
    ``carrying`` (bool), ``since``, ``unseen`` and ``home_ago`` are updated in place;
    ``limits`` are ``BlockMemory._limits``; ``changes[k]`` receives 0 (none), 1 (acquired),
    2 (lost) or 3 (dropped)."""
    drop, acquire, acquire_bearing, lose, lose_bearing = (limits[0], limits[1], limits[2],
                                                          limits[3], limits[4])
    for k in range(cameras.shape[0]):
        if since[k] < since_max:
            grown = since[k] + period
            since[k] = grown if grown < since_max else since_max
        if cameras[k, 1, 0] > 0.5 and cameras[k, 1, 2] < drop:
            home_ago[k] = 0
        else:
            home_ago[k] += 1
        seen = cameras[k, 0, 0] > 0.5
        distance = cameras[k, 0, 2]
        bearing = cameras[k, 0, 1]
        changes[k] = 0
        if not carrying[k]:
            if (seen and forward[k] > 0.02 and distance < acquire
                    and -acquire_bearing < bearing and bearing < acquire_bearing):
                carrying[k] = True
                unseen[k] = 0
                changes[k] = 1
            continue
        if seen:
            unseen[k] = 0
            if distance <= lose and -lose_bearing < bearing and bearing < lose_bearing:
                continue
        else:
            unseen[k] += 1
            if unseen[k] < lose_cycles:
                continue
        carrying[k] = False
        if home_ago[k] < drop_cycles:
            since[k] = 0.0
            changes[k] = 3
        else:
            changes[k] = 2


@numba.njit(cache=True, error_model="numpy")
def still_blocks(xy, anchor, states, cycle, move, limit, due):
    """The rescue's first pass: a block in play (``states`` 0) that moved more than ``move``
    (either coordinate) from its ``anchor`` ``(x, y, cycle)`` is anchored where it is now
    (``xy``); the others anchored ``limit`` cycles ago or more are written to ``due``
    (ascending); returns how many."""
    count = 0
    for j in range(xy.shape[0]):
        if states[j] != 0:
            continue
        x = xy[j, 0]
        y = xy[j, 1]
        if abs(x - anchor[j, 0]) > move or abs(y - anchor[j, 1]) > move:
            anchor[j, 0] = x
            anchor[j, 1] = y
            anchor[j, 2] = cycle
        elif cycle - anchor[j, 2] >= limit:
            due[count] = j
            count += 1
    return count


# one process at a time compiles or loads these kernels' cache entries (see world2d's _jitcache)
_jitcache.guard(globals())
