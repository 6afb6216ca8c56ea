"""The sensors' broad phase: a uniform grid, so that a robot senses only the shapes near it.

Why: the narrow phase (:func:`._kernels.first_hit`) tested every ray against every shape, so a
swarm's sensing cost grew with the square of its size (at 1,000 robots two thirds of a step).
Here every shape is binned, once per observation, into the cells of a uniform grid that its
arena-frame bounding box overlaps (a counting sort: two passes, no per-cell lists); a ray
visits only the cells its segment crosses, a camera only the cells under its field of view.
The grid is rebuilt each call rather than updated: rebuilding costs O(shapes), less than
the casts it saves, and needs no state that could drift from pymunk's.

**Same readings.** The narrow phase is unchanged and the broad phase is conservative: a cell
index is a clamped ``floor`` (monotone), so every point of a shape lies in a cell of its
bounding box, every point of a segment in a cell the walk visits (bands padded by a nano-cell),
and a shape the segment meets shares a cell with it. Candidates are tested in the order the
all-shapes path tests them (nearest bounding circle first with ties by index for beams,
index order for cameras), only fewer of them, so that the distances are the same floats
(the tests compare both paths bit for bit, and both to pymunk).

Rejected: Chipmunk's own spatial index through pymunk's queries (a Python -> C crossing per
query, the cost the compiled kernels exist to avoid); a per-ray DDA stopping at the first hit
(it tests shapes in another order than the reference path, so ties could round differently;
the staged walks of :func:`_cast_range` stop early too, keeping the order); a k-d tree (no
gain over a grid for shapes of similar size, and harder to rebuild each period).

Grid parameters (``grid``, packed with the geometry): ``(x0, y0, cell, nx, ny, on)``; cells
``(ix, iy)`` cover ``x0 + ix * cell ..`` and the border cells extend to infinity (indices are
clamped), so shapes outside the arena are still found.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ethogram_world2d import _jitcache
from ethogram_world2d._kernels import (
    _buffers,
    _beam_polygon,
    _beam_setup,
    _in_cone,
    _wrap,
    camera_aim,
    camera_mount,
    camera_noise,
    camera_record,
    first_hit,
    walls_exit,
)

#: cells of padding on either side of a walked band (conservative against rounding)
_PAD = 1e-9


@numba.njit(cache=True, error_model="numpy", inline="always")
def _params(grid):
    """``(x0, y0, 1 / cell, nx, ny, pad)`` of a grid array."""
    return grid[0], grid[1], 1.0 / grid[2], int(grid[3]), int(grid[4]), _PAD * grid[2]


@numba.njit(cache=True, error_model="numpy", inline="always")
def _cell(v, v0, inv, n):
    """The clamped cell index of coordinate ``v`` (a NaN lands in cell 0)."""
    f = (v - v0) * inv
    if not f > 0.0:
        return 0
    if f >= n:
        return n - 1
    return int(f)


@numba.njit(cache=True, error_model="numpy")
def _shape_box(it, n_poly, poly_start, wverts, wcirc, circ_local):
    """Arena-frame bounding box ``(x0, y0, x1, y1)`` of grid item ``it`` (polygon ``it`` or
    circle ``it - n_poly``)."""
    if it < n_poly:
        v0 = poly_start[it]
        x0 = x1 = wverts[v0, 0]
        y0 = y1 = wverts[v0, 1]
        for v in range(v0 + 1, poly_start[it + 1]):
            x = wverts[v, 0]
            y = wverts[v, 1]
            x0 = min(x0, x)
            x1 = max(x1, x)
            y0 = min(y0, y)
            y1 = max(y1, y)
        return x0, y0, x1, y1
    c = it - n_poly
    r = circ_local[c, 2]
    return wcirc[c, 0] - r, wcirc[c, 1] - r, wcirc[c, 0] + r, wcirc[c, 1] + r


@numba.njit(cache=True, error_model="numpy")
def build(grid, poly_start, wverts, n_poly, wcirc, circ_local, n_circ):
    """Bin every polygon and circle into the cells its bounding box overlaps.

    Returns ``(start, items)``: cell ``g``'s items are ``items[start[g]:start[g + 1]]``, an
    item being a polygon index, or ``n_poly +`` a circle index. Needs :func:`._kernels.prepare`
    for this step (``wverts``, ``wcirc``).
    """
    x0, y0, inv, nx, ny, pad = _params(grid)
    n = n_poly + n_circ
    span = np.empty((n, 4), dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for it in range(n):
        bx0, by0, bx1, by1 = _shape_box(it, n_poly, poly_start, wverts, wcirc, circ_local)
        ix0 = _cell(bx0 - pad, x0, inv, nx)
        ix1 = _cell(bx1 + pad, x0, inv, nx)
        iy0 = _cell(by0 - pad, y0, inv, ny)
        iy1 = _cell(by1 + pad, y0, inv, ny)
        span[it, 0] = ix0
        span[it, 1] = ix1
        span[it, 2] = iy0
        span[it, 3] = iy1
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                start[iy * nx + ix + 1] += 1
    for g in range(nx * ny):
        start[g + 1] += start[g]
    fill = start[:-1].copy()
    items = np.empty(start[nx * ny], dtype=np.int64)
    for it in range(n):
        for iy in range(span[it, 2], span[it, 3] + 1):
            for ix in range(span[it, 0], span[it, 1] + 1):
                g = iy * nx + ix
                items[fill[g]] = it
                fill[g] += 1
    return start, items


@numba.njit(cache=True, error_model="numpy")
def walk(ax, ay, bx, by, grid, cells):
    """The cells the segment a->b crosses, written into ``cells``; returns how many.

    Band by band of cell rows: the segment's x-extent inside the (padded) band gives the
    row's cells. Border rows extend to infinity, as the clamped indices do.
    """
    x0, y0, inv, nx, ny, pad = _params(grid)
    cs = grid[2]
    sx = bx - ax
    sy = by - ay
    iy0 = _cell(min(ay, by) - pad, y0, inv, ny)
    iy1 = _cell(max(ay, by) + pad, y0, inv, ny)
    n = 0
    for iy in range(iy0, iy1 + 1):
        if iy0 == iy1 or sy == 0.0:
            xlo = min(ax, bx)
            xhi = max(ax, bx)
        else:
            ylo = -np.inf if iy == 0 else y0 + iy * cs - pad
            yhi = np.inf if iy == ny - 1 else y0 + (iy + 1) * cs + pad
            t0 = (ylo - ay) / sy
            t1 = (yhi - ay) / sy
            if t0 > t1:
                t0, t1 = t1, t0
            t0 = max(t0, 0.0)
            t1 = min(t1, 1.0)
            if t0 > t1:
                continue
            xa = ax + sx * t0
            xb = ax + sx * t1
            xlo = min(xa, xb)
            xhi = max(xa, xb)
        ix0 = _cell(xlo - pad, x0, inv, nx)
        ix1 = _cell(xhi + pad, x0, inv, nx)
        for ix in range(ix0, ix1 + 1):
            cells[n] = iy * nx + ix
            n += 1
    return n


@numba.njit(cache=True, error_model="numpy", inline="always")
def _scratch(grid, n_items):
    """Per-call work arrays: item stamps (none yet), found items, walked cells."""
    return (np.full(n_items, -1, dtype=np.int64), np.empty(n_items, dtype=np.int64),
            np.empty(int(grid[3]) * int(grid[4]), dtype=np.int64))


@numba.njit(cache=True, error_model="numpy", inline="always")
def _insert_index(cand, n, value):
    """Insert ``value`` into the ascending ``cand[:n]``; returns the new count."""
    j = n
    while j > 0 and cand[j - 1] > value:
        cand[j] = cand[j - 1]
        j -= 1
    cand[j] = value
    return n + 1


@numba.njit(cache=True, error_model="numpy")
def segment_candidates(ax, ay, bx, by, grid, start, items, n_poly, stamp, token, cells,
                       found, cand_p, cand_c):
    """Polygons and circles sharing a cell with the segment a->b, each in ascending index
    order (the order :func:`._kernels.camera` tests all shapes in): ``(n_p, n_c)``."""
    n_p = 0
    n_c = 0
    m = walk(ax, ay, bx, by, grid, cells)
    for q in range(_fresh(m, cells, start, items, stamp, token, found)):
        it = found[q]
        if it < n_poly:
            n_p = _insert_index(cand_p, n_p, it)
        else:
            n_c = _insert_index(cand_c, n_c, it - n_poly)
    return n_p, n_c


@numba.njit(cache=True, error_model="numpy", inline="always")
def _fresh(m, cells, start, items, stamp, token, found):
    """The items of cells ``cells[:m]`` not yet stamped ``token``, into ``found`` (each
    stamped now); returns how many."""
    n = 0
    for q in range(m):
        g = cells[q]
        for idx in range(start[g], start[g + 1]):
            it = items[idx]
            if stamp[it] != token:
                stamp[it] = token
                found[n] = it
                n += 1
    return n


#: a long beam's walk goes out in stages: the first covers this many grid cells of each ray,
#: every later one as far again as all before it (see :func:`_cast_range`)
STAGE_CELLS = 2.0
#: metres: a ray's reading is final once it is nearer than its walked length by this much
#: (far above the rounding of a hit, far below any shape)
_STAGE_MARGIN = 1e-9


@numba.njit(cache=True, error_model="numpy")
def _cast_range(lo, hi, pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count,
                rd_cone, poly_body, poly_start, edges, pbound, circ_body, circ_local, wcirc, box,
                grid, start, items, out_dist, out_hit):
    """Readings ``lo .. hi - 1`` of :func:`cast_beams`, with work arrays of their own (the
    ``stamp`` tokens are the readings' indices, so ranges may be cast in any order, or by
    several threads at once).

    **Staged walks.** A beam's rays are walked out in stages (:data:`STAGE_CELLS` grid cells,
    then twice, four times as far...), each stage adding the shapes of the cells it crosses to
    the beam's candidates and casting the rays not yet final against all of them; a ray is
    final once its distance is nearer than the length walked (by :data:`_STAGE_MARGIN`), or
    walked to its end, and the beam is done once every ray is final or walked farther than
    the nearest final distance -- the reading is its rays' nearest hit
    (:func:`._kernels.respond`), which such a ray cannot undercut. Why: a swarm's 5 m sonar
    rays meet a neighbour within a metre or two (the nearest of a Pioneer sonar's three, at
    one robot per square metre, 1.1 m on average; the farthest 3.1 m), and walking and
    sorting the shapes of the cells beyond cost most of a Pioneer's sensing. The readings are
    the same floats as with the whole rays walked: a shape left out shares no cell with a
    ray's walked part, so it meets the ray only beyond it, farther than the reading;
    :func:`._kernels.first_hit` tests every candidate (it skips, never stops), so shapes that
    cannot win or tie change nothing, and the candidates keep their order (nearest bounding
    circle first, ties by index). A shape holding a ray's start lies in the first cell
    walked. So ``out_dist`` / ``out_hit`` are exact for each reading's nearest ray; a ray
    left unfinished holds a distance no nearer than the reading (or no hit).

    Each reading's loop is written out here, not called through a helper taking the 20-odd
    arrays: measured at 10,000 R1s (30,000 IR readings, CPU time), the per-reading helper cost
    about 9 ms of 37. A beam with no candidate shape -- most of a swarm's short IR beams --
    meets only the enclosing walls: its rays take :func:`._kernels.walls_exit` alone, the test
    :func:`._kernels.first_hit` makes first, on the same floats (28 -> 14 ms at 10,000 R1s).
    """
    n_poly = poly_body.shape[0]
    cand_p, near, cand_c = _buffers(n_poly, circ_body.shape[0])
    stamp, found, cells = _scratch(grid, n_poly + circ_body.shape[0])
    most = 1
    for i in range(lo, hi):
        most = max(most, rd_count[i])
    walked = np.empty(most)  # per ray of the beam: the fraction walked (1.0 at its end)
    stage0 = STAGE_CELLS * grid[2]
    for i in range(lo, hi):
        k0 = rd_first[i]
        k1 = k0 + rd_count[i]
        if k1 == k0:
            continue
        r, c, s, ox, oy, dx, dy, reach, tan_h, sec_h, cos_h, sin_h, inside = _beam_setup(
            i, pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone, box)
        n_p = 0
        n_c = 0
        for k in range(k0, k1):
            walked[k - k0] = 0.0
        reach_s = stage0
        left = k1 - k0
        while left:
            for k in range(k0, k1):
                t0 = walked[k - k0]
                if t0 < 0.0:
                    continue  # final
                lc = ray_local[k, 3]
                ls = ray_local[k, 4]
                length = ray_range[k]
                # the segment's end computed as _kernels.cast_beams and first_hit do
                ex = ox + length * (c * lc - s * ls)
                ey = oy + length * (s * lc + c * ls)
                t1 = 1.0 if length <= reach_s else reach_s / length
                ax = ox if t0 == 0.0 else ox + (ex - ox) * t0
                ay = oy if t0 == 0.0 else oy + (ey - oy) * t0
                bx = ex if t1 == 1.0 else ox + (ex - ox) * t1
                by = ey if t1 == 1.0 else oy + (ey - oy) * t1
                walked[k - k0] = t1
                m = walk(ax, ay, bx, by, grid, cells)
                for q in range(_fresh(m, cells, start, items, stamp, i, found)):
                    it = found[q]
                    if it < n_poly:
                        n_p = _beam_polygon(it, r, inside, ox, oy, dx, dy, reach, tan_h, sec_h,
                                            cos_h, sin_h, poly_body, pbound, cand_p, near, n_p)
                    else:
                        qc = it - n_poly
                        if circ_body[qc] != r and _in_cone(
                                wcirc[qc, 0] - ox, wcirc[qc, 1] - oy, circ_local[qc, 2], dx, dy,
                                reach, tan_h, sec_h, cos_h, sin_h):
                            n_c = _insert_index(cand_c, n_c, qc)
            for k in range(k0, k1):
                t1 = walked[k - k0]
                if t1 < 0.0:
                    continue
                lc = ray_local[k, 3]
                ls = ray_local[k, 4]
                length = ray_range[k]
                ex = ox + length * (c * lc - s * ls)
                ey = oy + length * (s * lc + c * ls)
                if n_p or n_c:
                    alpha, hit = first_hit(ox, oy, ex, ey, r, r, cand_p, n_p, cand_c, n_c,
                                           poly_body, poly_start, edges, pbound, circ_body,
                                           circ_local, wcirc, box)
                else:  # nothing but the walls: first_hit's first test, alone
                    alpha, hit = walls_exit(ox, oy, ex - ox, ey - oy, box[0], box[1]) if (
                        inside) else (1.0, -2)
                out_dist[k] = alpha * length
                out_hit[k] = hit
                if t1 == 1.0 or alpha * length < t1 * length - _STAGE_MARGIN:
                    walked[k - k0] = -1.0
            nearest = np.inf  # the reading (:func:`._kernels.respond`): its rays' nearest hit
            for k in range(k0, k1):
                if out_hit[k] != -2 and out_dist[k] < nearest:
                    nearest = out_dist[k]
            left = 0  # rays that may still hold a nearer hit beyond their walked part
            for k in range(k0, k1):
                t1 = walked[k - k0]
                if t1 >= 0.0 and not nearest < t1 * ray_range[k] - _STAGE_MARGIN:
                    left += 1
            reach_s *= 2.0


@numba.njit(cache=True, error_model="numpy")
def cast_beams(pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone,
               poly_body, poly_start, edges, pbound, circ_body, circ_local, wcirc, box,
               grid, start, items, out_dist, out_hit):
    """:func:`._kernels.cast_beams` with its candidates drawn from the grid: the shapes in the
    cells that some ray of the beam crosses, filtered and ordered as there."""
    _cast_range(0, rd_first.shape[0], pose, trig, ray_robot, ray_local, ray_range, rd_first,
                rd_count, rd_cone, poly_body, poly_start, edges, pbound, circ_body, circ_local,
                wcirc, box, grid, start, items, out_dist, out_hit)


#: readings from which :func:`cast_beams_threads` splits the casts between numba's threads
#: (fewer: starting the threads costs more than it saves)
THREADS_MIN = 2000


@numba.njit(cache=True, error_model="numpy", parallel=True)
def cast_beams_threads(pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone,
                       poly_body, poly_start, edges, pbound, circ_body, circ_local, wcirc, box,
                       grid, start, items, out_dist, out_hit, chunks):
    """:func:`cast_beams` split into ``chunks`` runs of consecutive readings, one per thread
    (``numba.prange``), each with its own work arrays: every reading is cast exactly as there,
    so the readings are the same floats whatever the number of threads."""
    n = rd_first.shape[0]
    size = (n + chunks - 1) // chunks
    for t in numba.prange(chunks):
        _cast_range(t * size, min(n, (t + 1) * size), pose, trig, ray_robot, ray_local,
                    ray_range, rd_first, rd_count, rd_cone, poly_body, poly_start, edges,
                    pbound, circ_body, circ_local, wcirc, box, grid, start, items, out_dist,
                    out_hit)


@numba.njit(cache=True, error_model="numpy")
def _bin_targets(grid, pose, tgt_body, tgt_xy, tgt_cls, cam_row):
    """The targets of a class some camera looks for, binned by the cell of their centre:
    ``(start, items)`` as :func:`build`, ascending within each cell. Why the class filter: a
    swarm's robots are targets too (a camera may look for them), and binning ten thousand
    of them every step for cameras that only look for blocks and homes cost most of the
    cameras' time (:func:`._kernels.camera_aim` drops them anyway)."""
    x0, y0, inv, nx, ny, _pad = _params(grid)
    wanted = np.zeros(cam_row.shape[1], dtype=np.bool_)
    for k in range(cam_row.shape[0]):
        for cls in range(cam_row.shape[1]):
            if cam_row[k, cls] >= 0:
                wanted[cls] = True
    n = tgt_body.shape[0]
    where = np.full(n, -1, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for j in range(n):
        if not wanted[tgt_cls[j]]:
            continue
        b = tgt_body[j]
        tx = pose[b, 0] if b >= 0 else tgt_xy[j, 0]
        ty = pose[b, 1] if b >= 0 else tgt_xy[j, 1]
        g = _cell(ty, y0, inv, ny) * nx + _cell(tx, x0, inv, nx)
        where[j] = g
        start[g + 1] += 1
    for g in range(nx * ny):
        start[g + 1] += start[g]
    fill = start[:-1].copy()
    items = np.empty(start[nx * ny], dtype=np.int64)
    for j in range(n):  # ascending j within each cell
        g = where[j]
        if g >= 0:
            items[fill[g]] = j
            fill[g] += 1
    return start, items


@numba.njit(cache=True, error_model="numpy")
def _sector_box(cx, cy, heading, half, reach):
    """Bounding box of the sector of radius ``reach`` and half-angle ``half`` about
    ``heading`` from ``(cx, cy)`` (the whole disc when ``half >= pi``)."""
    if half >= math.pi:
        return cx - reach, cy - reach, cx + reach, cy + reach
    x0 = x1 = cx
    y0 = y1 = cy
    # the arc's two ends, then its extreme points along the axes that lie within it
    for q in range(6):
        a = heading - half if q == 4 else heading + half if q == 5 else q * 0.5 * math.pi
        if q < 4 and abs(_wrap(a - heading)) > half:
            continue
        px = cx + reach * math.cos(a)
        py = cy + reach * math.sin(a)
        x0 = min(x0, px)
        x1 = max(x1, px)
        y0 = min(y0, py)
        y1 = max(y1, py)
    return x0, y0, x1, y1


@numba.njit(cache=True, error_model="numpy")
def camera(pose, cam_robot, cam_mount, cam_fov, cam_range, cam_noise, cam_dnoise, cam_key,
           cam_miss, cam_row, cam_off, tgt_body, tgt_xy, tgt_r, tgt_cls, poly_body, poly_start,
           edges, pbound, circ_body, circ_local, wcirc, trig, box, step, grid, start, items,
           out):
    """:func:`._kernels.camera` through the grid: the targets whose centre lies in a cell
    under the field of view (in index order), and for the line of sight to each, the shapes in
    the cells it crosses (in index order)."""
    n_poly = poly_body.shape[0]
    cand_p, _near, cand_c = _buffers(n_poly, circ_body.shape[0])
    cand_t = np.empty(tgt_body.shape[0], dtype=np.int64)
    stamp, found, cells = _scratch(grid, n_poly + circ_body.shape[0])
    tstart, titems = _bin_targets(grid, pose, tgt_body, tgt_xy, tgt_cls, cam_row)
    x0g, y0g, inv, nx, ny, pad = _params(grid)
    token = 0
    for k in range(cam_robot.shape[0]):
        r, cx, cy, ch, half = camera_mount(k, pose, trig, cam_robot, cam_mount, cam_fov,
                                           cam_off, out)
        bx0, by0, bx1, by1 = _sector_box(cx, cy, ch, half, cam_range[k])
        n_t = 0
        for iy in range(_cell(by0 - pad, y0g, inv, ny), _cell(by1 + pad, y0g, inv, ny) + 1):
            for ix in range(_cell(bx0 - pad, x0g, inv, nx), _cell(bx1 + pad, x0g, inv, nx) + 1):
                g = iy * nx + ix
                for idx in range(tstart[g], tstart[g + 1]):
                    n_t = _insert_index(cand_t, n_t, titems[idx])
        for q in range(n_t):
            j = cand_t[q]
            row, tx, ty, dist, bearing = camera_aim(k, j, r, cx, cy, ch, half, pose, cam_range,
                                                    cam_row, tgt_body, tgt_xy, tgt_r, tgt_cls)
            if row < 0:
                continue
            token += 1
            n_p, n_c = segment_candidates(cx, cy, tx, ty, grid, start, items, n_poly, stamp,
                                          token, cells, found, cand_p, cand_c)
            alpha, _hit = first_hit(cx, cy, tx, ty, r, tgt_body[j], cand_p, n_p, cand_c, n_c,
                                    poly_body, poly_start, edges, pbound, circ_body, circ_local,
                                    wcirc, box, dist, dist - tgt_r[j] - 1e-9)
            camera_record(k, j, row, dist, bearing, alpha, cam_key, cam_miss, cam_off, tgt_r,
                          tgt_cls, step, out)
        camera_noise(k, cam_noise, cam_dnoise, cam_key, cam_off, step, out)


# one process at a time compiles or loads these kernels' cache entries (see _jitcache)
_jitcache.guard(globals())
