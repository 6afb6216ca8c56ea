"""The compiled hot path: one numba call casts every ray of every robot.

Why numba and not numpy: at 10 robots the arrays have tens of rows, and each small numpy call
costs more than the arithmetic it does (DESIGN.md, performance notes); a compiled loop over
all rays and all shapes does the whole sweep in one call. Why not pymunk's own queries: each
``segment_query_first`` is a Python -> C crossing of about 3 us, and a 10-robot scene casts
hundreds of rays per step. pymunk stays the reference (:mod:`ethogram_world2d.raycast`) and
the tests hold this module to it.

The geometry tests copy Chipmunk's own segment queries (``cpShapeSegmentQuery``,
``cpPolyShapeSegmentQuery``, ``CircleSegmentQuery``), so the two paths agree to rounding,
including in the corner cases: a ray that starts inside (or on) a shape hits it at distance 0
— a sensor buried in an obstacle reads it as touching.

This module is imported lazily by the world (``import numba`` alone takes a few hundred
milliseconds) and every kernel is compiled with ``cache=True``: the first call in a fresh
environment compiles, later processes load the cached machine code.

Geometry arrays (built by :class:`ethogram_world2d.geometry.Geometry`):

* ``pose[b] = (x, y, theta)`` of dynamic body slot ``b`` (robots first, then blocks);
* polygons: ``poly_body[p]`` (body slot, -1 for static, -3 for the enclosing walls), range
  ``poly_start[p] .. poly_start[p + 1]`` into ``poly_local`` (body frame; arena frame when
  static), counter-clockwise; ``wverts``, ``edges`` and ``pbound`` receive their arena-frame
  vertices, edges and bounding circles (:func:`prepare`);
* circles: ``circ_body[c]`` (or -1), ``circ_local[c] = (x, y, r)``;
* ``box = (width, height, walls)``: a segment starting inside the walled arena meets the
  enclosing walls where it leaves the box — one test instead of sixteen edges (the walls are
  boxes outside ``0..width x 0..height``, so their inner faces are exactly its sides).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ethogram_world2d import _jitcache, models

_U = np.uint64
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S20 = np.uint64(20)
_S11 = np.uint64(11)
_SCALE = 2.0**-53
_UNIFORM_BASE = 1 << 19
#: normal slots of a camera's distance noise start here (bearing noise uses the row)
_CAM_DIST_BASE = 1 << 18

_ir = numba.njit(cache=True, error_model="numpy")(models.ir_response)
_sonar = numba.njit(cache=True, error_model="numpy")(models.sonar_response)
_wrap = numba.njit(cache=True, error_model="numpy")(models.wrap_angle)

# before any kernel of the package runs (and loads its cache entry): drop entries compiled from
# other sources than these (numba checks only each function's own file; see _jitcache)
_jitcache.refresh(_wrap)


@numba.njit(cache=True, error_model="numpy")
def _mix64(z):
    z = z + _GOLDEN
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@numba.njit(cache=True, error_model="numpy")
def _raw(key, step, slot):
    inner = _mix64((np.uint64(step) << _S20) + np.uint64(slot))
    return float(_mix64(np.uint64(key) ^ inner) >> _S11) * _SCALE


@numba.njit(cache=True, error_model="numpy")
def uniform(key, step, u):
    return _raw(key, step, _UNIFORM_BASE + u)


@numba.njit(cache=True, error_model="numpy")
def normal(key, step, g):
    u1 = _raw(key, step, 2 * g)
    u2 = _raw(key, step, 2 * g + 1)
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


@numba.njit(cache=True, error_model="numpy")
def prepare(pose, poly_body, poly_start, poly_local, wverts, edges, pbound, circ_body,
            circ_local, wcirc, trig):
    """Bring the shapes to the arena frame for this step: vertices, edges, bounds, centres.

    ``trig[b] = (cos, sin)`` of body ``b``'s heading; ``wcirc[c]`` is circle ``c``'s centre.

    ``edges[v] = (nx, ny, d0, t_min, t_max)`` for the edge from vertex ``v`` to the next:
    outward unit normal, ``n . p`` on the edge, and the edge's extent along its tangent
    (Chipmunk's splitting planes). ``pbound[p] = (cx, cy, r)`` bounds polygon ``p``. Static
    polygons are done once: their ``pbound`` radius is then positive (the arrays start zeroed).
    """
    for b in range(pose.shape[0]):
        trig[b, 0] = math.cos(pose[b, 2])
        trig[b, 1] = math.sin(pose[b, 2])
    for k in range(circ_body.shape[0]):
        b = circ_body[k]
        if b < 0:
            wcirc[k, 0] = circ_local[k, 0]
            wcirc[k, 1] = circ_local[k, 1]
        else:
            c = trig[b, 0]
            s = trig[b, 1]
            wcirc[k, 0] = pose[b, 0] + c * circ_local[k, 0] - s * circ_local[k, 1]
            wcirc[k, 1] = pose[b, 1] + s * circ_local[k, 0] + c * circ_local[k, 1]
    for p in range(poly_body.shape[0]):
        b = poly_body[p]
        v0 = poly_start[p]
        v1 = poly_start[p + 1]
        if b < 0:
            if pbound[p, 2] > 0.0:
                continue  # static, and brought to the arena frame by an earlier call
            for v in range(v0, v1):
                wverts[v, 0] = poly_local[v, 0]
                wverts[v, 1] = poly_local[v, 1]
        else:
            x = pose[b, 0]
            y = pose[b, 1]
            c = trig[b, 0]
            s = trig[b, 1]
            for v in range(v0, v1):
                lx = poly_local[v, 0]
                ly = poly_local[v, 1]
                wverts[v, 0] = x + c * lx - s * ly
                wverts[v, 1] = y + s * lx + c * ly
        cx = 0.0
        cy = 0.0
        for v in range(v0, v1):
            cx += wverts[v, 0]
            cy += wverts[v, 1]
        cx /= v1 - v0
        cy /= v1 - v0
        r2 = 0.0
        for v in range(v0, v1):
            dx = wverts[v, 0] - cx
            dy = wverts[v, 1] - cy
            if dx * dx + dy * dy > r2:
                r2 = dx * dx + dy * dy
        pbound[p, 0] = cx
        pbound[p, 1] = cy
        pbound[p, 2] = math.sqrt(r2) + 1e-9
        for v in range(v0, v1):
            w = v + 1 if v + 1 < v1 else v0
            px = wverts[v, 0]
            py = wverts[v, 1]
            qx = wverts[w, 0]
            qy = wverts[w, 1]
            ex = qx - px
            ey = qy - py
            length = math.sqrt(ex * ex + ey * ey)
            if length == 0.0:
                edges[v, 0] = 0.0
                edges[v, 1] = 0.0
                edges[v, 2] = np.inf
                edges[v, 3] = 0.0
                edges[v, 4] = 0.0
                continue
            nx = ey / length  # outward normal of a counter-clockwise polygon
            ny = -ex / length
            edges[v, 0] = nx
            edges[v, 1] = ny
            edges[v, 2] = px * nx + py * ny
            edges[v, 3] = nx * py - ny * px
            edges[v, 4] = nx * qy - ny * qx


@numba.njit(cache=True, error_model="numpy", inline="always")
def _axis_exit(p, d, size):
    """The fraction along ``d`` at which a coordinate ``p`` inside ``0..size`` leaves it
    (infinite when ``d`` is 0)."""
    if d > 0.0:
        return (size - p) / d
    if d < 0.0:
        return -p / d
    return np.inf


@numba.njit(cache=True, error_model="numpy", inline="always")
def walls_exit(ax, ay, sx, sy, width, height):
    """Where the segment from ``(ax, ay)`` along ``(sx, sy)``, starting inside the box
    ``0..width x 0..height``, leaves it: ``(alpha, -1)`` at the first inner wall face it meets
    within the segment, else ``(1.0, -2)`` (:func:`first_hit`'s test of the enclosing walls;
    scalars only, so that a caller with no candidate shape can take it alone)."""
    best = 1.0
    hit = -2
    t = _axis_exit(ax, sx, width)
    if t < best:
        best = t
        hit = -1
    t = _axis_exit(ay, sy, height)
    if t < best:
        best = t
        hit = -1
    return best, hit


@numba.njit(cache=True, error_model="numpy", inline="always")
def first_hit(ax, ay, bx, by, skip1, skip2, cand_p, n_p, cand_c, n_c, poly_body,
              poly_start, edges, pbound, circ_body, circ_local, wcirc, box, scale=0.0,
              stop=-1.0):
    """First shape the segment a->b meets, skipping body slots ``skip1`` and ``skip2``.

    Returns ``(alpha, slot)``: the fraction of the segment at the hit (1.0 and -2 when nothing
    is hit) and the body slot hit (-1 for static geometry). ``edges``, ``pbound`` and
    ``wcirc`` come from :func:`prepare`.

    Only polygons ``cand_p[:n_p]`` and circles ``cand_c[:n_c]`` are tested (the caller may
    have culled the rest). The arithmetic is Chipmunk's; the order is not: shapes whose
    bounding circle misses the segment, or lies wholly beyond the nearest hit so far, are
    skipped, and divisions and square roots are only taken for candidates that can still be
    nearer (they dominate the cost of a test).

    ``scale`` and ``stop`` (a camera's line of sight, :func:`camera_record`): return as soon
    as ``best * scale < stop`` -- the target is hidden, and the nearest hit could only be
    nearer still. The defaults never stop.
    """
    best = 1.0
    hit = -2
    sx = bx - ax
    sy = by - ay
    ss = sx * sx + sy * sy
    inv_ss = 1.0 / ss if ss > 0.0 else 0.0
    length = math.sqrt(ss)
    # the enclosing walls (polygons of owner -3) from inside the arena: where the segment
    # leaves the box 0..box[0] x 0..box[1], the first inner wall face it meets
    inside = box[2] > 0.0 and 0.0 < ax < box[0] and 0.0 < ay < box[1]
    if inside:
        best, hit = walls_exit(ax, ay, sx, sy, box[0], box[1])
    for q in range(n_p):
        p = cand_p[q]
        owner = poly_body[p]
        if owner >= 0 and (owner == skip1 or owner == skip2):
            continue
        if owner == -3:
            if inside:
                continue
            owner = -1
        cx = pbound[p, 0] - ax
        cy = pbound[p, 1] - ay
        rad = pbound[p, 2]
        proj = cx * sx + cy * sy
        if proj - rad * length > best * ss:
            continue  # the whole polygon lies beyond the nearest hit so far
        u = proj * inv_ss
        if u < 0.0:
            u = 0.0
        elif u > 1.0:
            u = 1.0
        dx = cx - u * sx
        dy = cy - u * sy
        if dx * dx + dy * dy > rad * rad:
            continue  # its bounding circle misses the segment
        deepest = -np.inf
        for v in range(poly_start[p], poly_start[p + 1]):
            nx = edges[v, 0]
            ny = edges[v, 1]
            an = ax * nx + ay * ny
            d = an - edges[v, 2]
            if d > deepest:
                deepest = d
            if d < 0.0:
                continue
            den = an - (bx * nx + by * ny)
            if den <= 0.0 or d > den or d >= best * den:
                continue  # not crossing this edge's line inward, or not nearer
            t = d / den
            hx = ax + sx * t
            hy = ay + sy * t
            dt = nx * hy - ny * hx
            if edges[v, 3] <= dt <= edges[v, 4]:
                best = t
                hit = owner
        if deepest <= 0.0:  # the segment starts inside (or on) the polygon: Chipmunk's alpha 0
            best = 0.0
            hit = owner
        if best * scale < stop:
            return best, hit
    for q in range(n_c):
        c = cand_c[q]
        owner = circ_body[c]
        if owner >= 0 and (owner == skip1 or owner == skip2):
            continue
        cx = wcirc[c, 0]
        cy = wcirc[c, 1]
        r = circ_local[c, 2]
        dax = ax - cx
        day = ay - cy
        daa = dax * dax + day * day
        if daa <= r * r:  # starts inside (or on) the circle
            best = 0.0
            hit = owner
            if best * scale < stop:
                return best, hit
            continue
        proj = -(dax * sx + day * sy)
        if proj <= 0.0 or proj - r * length > best * ss:
            continue  # behind the start, or wholly beyond the nearest hit
        u = proj * inv_ss
        if u > 1.0:
            u = 1.0
        ex = dax + u * sx
        ey = day + u * sy
        if ex * ex + ey * ey > r * r:
            continue  # the segment passes it by
        dbx = bx - cx
        dby = by - cy
        dab = dax * dbx + day * dby
        dbb = dbx * dbx + dby * dby
        qa = daa - 2.0 * dab + dbb
        qb = dab - daa
        det = qb * qb - qa * (daa - r * r)
        if det >= 0.0 and qa > 0.0:
            t = (-qb - math.sqrt(det)) / qa
            if 0.0 <= t <= 1.0 and t < best:
                best = t
                hit = owner
                if best * scale < stop:
                    return best, hit
    return best, hit


@numba.njit(cache=True, error_model="numpy")
def cast(pose, trig, ray_robot, ray_local, ray_range, poly_body, poly_start, edges, pbound,
         circ_body, circ_local, wcirc, box, out_dist, out_hit):
    """Distance along each ray to the first shape (``ray_range`` when none), and what it hit.

    ``ray_local[k] = (x, y, angle, cos angle, sin angle)`` in the body frame. Needs
    :func:`prepare` for this step's poses first.
    """
    all_p = np.arange(poly_body.shape[0])
    all_c = np.arange(circ_body.shape[0])
    for k in range(ray_robot.shape[0]):
        r = ray_robot[k]
        x = pose[r, 0]
        y = pose[r, 1]
        c = trig[r, 0]
        s = trig[r, 1]
        ox = x + c * ray_local[k, 0] - s * ray_local[k, 1]
        oy = y + s * ray_local[k, 0] + c * ray_local[k, 1]
        # the ray's direction: its body-frame unit vector (cos, sin of the mount angle,
        # cached in ray_local[k, 3:5]) rotated by the heading -- no trigonometry per ray
        lc = ray_local[k, 3]
        ls = ray_local[k, 4]
        length = ray_range[k]
        ex = ox + length * (c * lc - s * ls)
        ey = oy + length * (s * lc + c * ls)
        alpha, hit = first_hit(ox, oy, ex, ey, r, r, all_p, all_p.shape[0], all_c,
                               all_c.shape[0], poly_body, poly_start, edges, pbound,
                               circ_body, circ_local, wcirc, box)
        out_dist[k] = alpha * length
        out_hit[k] = hit


# The all-shapes cast_beams and camera below keep their loops written out rather than calling
# the helpers above (which the broad phase shares): called through them, the 10-robot
# Pioneer sensing call measured 2x slower (beams 55 -> 114 us, camera 7 -> 18 us, min of
# 3,000 calls), and the papers' scale must not get slower.
@numba.njit(cache=True, error_model="numpy")
def cast_beams(pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone,
               poly_body, poly_start, edges, pbound, circ_body, circ_local, wcirc, box,
               out_dist, out_hit):
    """:func:`cast`, one reading (beam) at a time: the shapes that can meet any ray of a beam
    are found once per beam, then only those are tested against its rays.

    The rays of a reading share their origin; ``rd_cone[i] = (cos, sin, tan h, 1 / cos h)``
    gives the beam's axis in the body frame and its half-opening ``h``. A shape's bounding
    circle (centre ``v`` from the origin, radius ``R``) can meet the beam only if it holds the
    origin, or lies within reach and ``perp <= along tan h + R / cos h`` with its projection on
    the nearer edge of the cone ahead of the origin — a conservative test, so the result equals
    :func:`cast`'s.
    """
    n_poly = poly_body.shape[0]
    n_circ = circ_body.shape[0]
    cand_p = np.empty(n_poly, dtype=np.int64)
    near = np.empty(n_poly)
    cand_c = np.empty(n_circ, dtype=np.int64)
    for i in range(rd_first.shape[0]):
        if rd_count[i] == 0:
            continue
        k0 = rd_first[i]
        r, c, s, ox, oy, dx, dy, reach, tan_h, sec_h, cos_h, sin_h, inside = _beam_setup(
            i, pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone, box)
        n_p = 0
        for p in range(n_poly):
            owner = poly_body[p]
            if owner == r or (owner == -3 and inside):
                continue
            vx = pbound[p, 0] - ox
            vy = pbound[p, 1] - oy
            if owner == -3 or _in_cone(vx, vy, pbound[p, 2], dx, dy, reach, tan_h, sec_h,
                                       cos_h, sin_h):
                # nearest first (insertion sort on the near side of the bounding circle),
                # so that the nearest hit is found early and cuts the rest short
                key = vx * dx + vy * dy - pbound[p, 2]
                j = n_p
                while j > 0 and near[j - 1] > key:
                    near[j] = near[j - 1]
                    cand_p[j] = cand_p[j - 1]
                    j -= 1
                near[j] = key
                cand_p[j] = p
                n_p += 1
        n_c = 0
        for q in range(n_circ):
            if circ_body[q] == r:
                continue
            if _in_cone(wcirc[q, 0] - ox, wcirc[q, 1] - oy, circ_local[q, 2], dx, dy, reach,
                        tan_h, sec_h, cos_h, sin_h):
                cand_c[n_c] = q
                n_c += 1
        for k in range(k0, k0 + rd_count[i]):
            lc = ray_local[k, 3]
            ls = ray_local[k, 4]
            length = ray_range[k]
            ex = ox + length * (c * lc - s * ls)
            ey = oy + length * (s * lc + c * ls)
            alpha, hit = first_hit(ox, oy, ex, ey, r, r, cand_p, n_p, cand_c, n_c, poly_body,
                                   poly_start, edges, pbound, circ_body, circ_local, wcirc,
                                   box)
            out_dist[k] = alpha * length
            out_hit[k] = hit


@numba.njit(cache=True, error_model="numpy", inline="always")
def _buffers(n_poly, n_circ):
    """A beam's candidate buffers: polygons, their sort keys, circles."""
    return (np.empty(n_poly, dtype=np.int64), np.empty(n_poly),
            np.empty(n_circ, dtype=np.int64))


@numba.njit(cache=True, error_model="numpy", inline="always")
def _beam_setup(i, pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone,
                box):
    """Reading ``i``'s beam in the arena frame: ``(robot, cos, sin of its heading, origin x,
    y, axis x, y, reach, tan h, sec h, cos h, sin h, inside)`` (:func:`cast_beams`)."""
    k0 = rd_first[i]
    r = ray_robot[k0]
    c = trig[r, 0]
    s = trig[r, 1]
    ox = pose[r, 0] + c * ray_local[k0, 0] - s * ray_local[k0, 1]
    oy = pose[r, 1] + s * ray_local[k0, 0] + c * ray_local[k0, 1]
    dx = c * rd_cone[i, 0] - s * rd_cone[i, 1]
    dy = s * rd_cone[i, 0] + c * rd_cone[i, 1]
    tan_h = rd_cone[i, 2]
    sec_h = rd_cone[i, 3]
    cos_h = 1.0 / sec_h
    sin_h = tan_h * cos_h
    reach = 0.0
    for k in range(k0, k0 + rd_count[i]):
        if ray_range[k] > reach:
            reach = ray_range[k]
    # from inside the walled arena, first_hit meets the enclosing walls through its box
    # test and skips their polygons: the candidates leave them out
    inside = box[2] > 0.0 and 0.0 < ox < box[0] and 0.0 < oy < box[1]
    return r, c, s, ox, oy, dx, dy, reach, tan_h, sec_h, cos_h, sin_h, inside


@numba.njit(cache=True, error_model="numpy", inline="always")
def _beam_polygon(p, r, inside, ox, oy, dx, dy, reach, tan_h, sec_h, cos_h, sin_h, poly_body,
                  pbound, cand_p, near, n_p):
    """Add polygon ``p`` to a beam's candidates ``cand_p[:n_p]`` if it may meet the beam
    (:func:`cast_beams`); returns the new count. The candidates stay ordered nearest first
    (insertion sort on the near side of the bounding circle, ties by index), so that the
    nearest hit is found early and cuts the rest short."""
    owner = poly_body[p]
    if owner == r or (owner == -3 and inside):
        return n_p  # from inside the walled arena first_hit meets the walls through its box
    vx = pbound[p, 0] - ox
    vy = pbound[p, 1] - oy
    if not (owner == -3 or _in_cone(vx, vy, pbound[p, 2], dx, dy, reach, tan_h, sec_h, cos_h,
                                    sin_h)):
        return n_p
    key = vx * dx + vy * dy - pbound[p, 2]
    j = n_p
    while j > 0 and (near[j - 1] > key or (near[j - 1] == key and cand_p[j - 1] > p)):
        near[j] = near[j - 1]
        cand_p[j] = cand_p[j - 1]
        j -= 1
    near[j] = key
    cand_p[j] = p
    return n_p + 1


@numba.njit(cache=True, error_model="numpy", inline="always")
def _in_cone(vx, vy, rad, dx, dy, reach, tan_h, sec_h, cos_h, sin_h):
    """Whether a circle (centre ``v`` from the apex, radius ``rad``) may meet the cone of axis
    ``d``, half-opening ``h`` and length ``reach`` (conservative)."""
    vv = vx * vx + vy * vy
    if vv <= rad * rad:
        return True  # it holds the apex
    along = vx * dx + vy * dy
    if along - rad > reach:
        return False
    perp = abs(vx * dy - vy * dx)
    if along * cos_h + perp * sin_h <= 0.0:
        return False  # behind the apex, and the apex is outside it
    return perp <= along * tan_h + rad * sec_h


@numba.njit(cache=True, error_model="numpy")
def respond(out_dist, out_hit, rd_first, rd_count, rd_sensor, rd_index, s_model, s_params,
            s_key, step, out):
    """Turn ray distances into readings: per reading, the nearest of its rays, then the model."""
    for i in range(rd_first.shape[0]):
        d = 1e300
        hit = False
        for k in range(rd_first[i], rd_first[i] + rd_count[i]):
            if out_hit[k] != -2 and out_dist[k] < d:
                d = out_dist[k]
                hit = True
        s = rd_sensor[i]
        p = s_params[s]
        model = s_model[s]
        if model == 0:
            if not hit:
                d = 1e300
            z = normal(s_key[s], step, rd_index[i])
            out[i] = _ir(d, p[0], p[1], p[2], p[3], p[4], z)
        elif model == 1:
            z = normal(s_key[s], step, rd_index[i])
            u = uniform(s_key[s], step, rd_index[i])
            out[i] = _sonar(d, hit, p[0], p[1], p[2], p[3], z, u)
        else:
            out[i] = d if hit else np.inf


@numba.njit(cache=True, error_model="numpy", inline="always")
def camera_mount(k, pose, trig, cam_robot, cam_mount, cam_fov, cam_off, out):
    """Camera ``k``'s ``(robot, x, y, heading, half field of view)`` this step, its output
    rows cleared (:func:`camera`)."""
    r = cam_robot[k]
    c = trig[r, 0]
    s = trig[r, 1]
    for row in range(cam_off[k], cam_off[k + 1]):
        out[row, 0] = 0.0
        out[row, 1] = 0.0
        out[row, 2] = 0.0
        out[row, 3] = 0.0
    return (r, pose[r, 0] + c * cam_mount[k, 0] - s * cam_mount[k, 1],
            pose[r, 1] + s * cam_mount[k, 0] + c * cam_mount[k, 1], pose[r, 2] + cam_mount[k, 2],
            cam_fov[k] * 0.5)


@numba.njit(cache=True, error_model="numpy", inline="always")
def camera_aim(k, j, r, cx, cy, ch, half, pose, cam_range, cam_row, tgt_body, tgt_xy, tgt_r,
               tgt_cls):
    """Whether target ``j`` lies in camera ``k``'s field and range, before the line of sight:
    ``(row, x, y, distance, bearing)``, ``row`` -1 when it does not (:func:`camera`)."""
    b = tgt_body[j]
    if b == r:
        return -1, 0.0, 0.0, 0.0, 0.0
    row = cam_row[k, tgt_cls[j]]
    if row < 0:
        return -1, 0.0, 0.0, 0.0, 0.0
    if b >= 0:
        tx = pose[b, 0]
        ty = pose[b, 1]
    else:
        tx = tgt_xy[j, 0]
        ty = tgt_xy[j, 1]
    dx = tx - cx
    dy = ty - cy
    dist = math.sqrt(dx * dx + dy * dy)
    if dist > cam_range[k] or dist <= tgt_r[j]:
        return -1, 0.0, 0.0, 0.0, 0.0
    bearing = _wrap(math.atan2(dy, dx) - ch)
    if bearing < -half or bearing > half:
        return -1, 0.0, 0.0, 0.0, 0.0
    return row, tx, ty, dist, bearing


@numba.njit(cache=True, error_model="numpy", inline="always")
def camera_record(k, j, row, dist, bearing, alpha, cam_key, cam_miss, cam_off, tgt_r, tgt_cls,
                  step, out):
    """Keep target ``j`` in camera ``k``'s row ``row`` if it is in sight (``alpha``: the line
    of sight's first hit), not missed and the nearest of its class so far."""
    if alpha * dist < dist - tgt_r[j] - 1e-9:  # hidden (the stop of its first_hit)
        return
    if uniform(cam_key[k], step, j) < cam_miss[k, tgt_cls[j]]:
        return
    slot = cam_off[k] + row
    if out[slot, 0] == 0.0 or dist < out[slot, 2]:
        out[slot, 0] = 1.0
        out[slot, 1] = bearing
        out[slot, 2] = dist
        out[slot, 3] = 2.0 * math.asin(min(1.0, tgt_r[j] / dist))


@numba.njit(cache=True, error_model="numpy", inline="always")
def camera_noise(k, cam_noise, cam_dnoise, cam_key, cam_off, step, out):
    """Bearing and distance noise on camera ``k``'s seen rows."""
    for slot in range(cam_off[k], cam_off[k + 1]):
        if out[slot, 0] != 0.0:
            row = slot - cam_off[k]
            out[slot, 1] = _wrap(out[slot, 1] + cam_noise[k] * normal(cam_key[k], step, row))
            out[slot, 2] *= 1.0 + cam_dnoise[k] * normal(cam_key[k], step, _CAM_DIST_BASE + row)


@numba.njit(cache=True, error_model="numpy")
def camera(pose, cam_robot, cam_mount, cam_fov, cam_range, cam_noise, cam_dnoise, cam_key,
           cam_miss, cam_row, cam_off, tgt_body, tgt_xy, tgt_r, tgt_cls, poly_body, poly_start,
           edges, pbound, circ_body, circ_local, wcirc, trig, box, step, out):
    """Colour-blob camera: per camera and class, the nearest visible, unmissed target.

    ``out[cam_off[k] + row] = (seen, bearing, distance, angular width)``. The prepared arrays
    must be current (call after :func:`prepare`).
    """
    all_p = np.arange(poly_body.shape[0])
    all_c = np.arange(circ_body.shape[0])
    for k in range(cam_robot.shape[0]):
        r = cam_robot[k]
        c = trig[r, 0]
        s = trig[r, 1]
        cx = pose[r, 0] + c * cam_mount[k, 0] - s * cam_mount[k, 1]
        cy = pose[r, 1] + s * cam_mount[k, 0] + c * cam_mount[k, 1]
        ch = pose[r, 2] + cam_mount[k, 2]
        half = cam_fov[k] * 0.5
        for row in range(cam_off[k], cam_off[k + 1]):
            out[row, 0] = 0.0
            out[row, 1] = 0.0
            out[row, 2] = 0.0
            out[row, 3] = 0.0
        for j in range(tgt_body.shape[0]):
            b = tgt_body[j]
            if b == r:
                continue
            row = cam_row[k, tgt_cls[j]]
            if row < 0:
                continue
            if b >= 0:
                tx = pose[b, 0]
                ty = pose[b, 1]
            else:
                tx = tgt_xy[j, 0]
                ty = tgt_xy[j, 1]
            dx = tx - cx
            dy = ty - cy
            dist = math.sqrt(dx * dx + dy * dy)
            if dist > cam_range[k] or dist <= tgt_r[j]:
                continue
            bearing = _wrap(math.atan2(dy, dx) - ch)
            if bearing < -half or bearing > half:
                continue
            hidden = dist - tgt_r[j] - 1e-9  # a first hit nearer than this hides the target
            alpha, _hit = first_hit(cx, cy, tx, ty, r, b, all_p, all_p.shape[0], all_c,
                                    all_c.shape[0], poly_body, poly_start, edges, pbound,
                                    circ_body, circ_local, wcirc, box, dist, hidden)
            if alpha * dist < hidden:
                continue
            if uniform(cam_key[k], step, j) < cam_miss[k, tgt_cls[j]]:
                continue
            slot = cam_off[k] + row
            if out[slot, 0] == 0.0 or dist < out[slot, 2]:
                out[slot, 0] = 1.0
                out[slot, 1] = bearing
                out[slot, 2] = dist
                out[slot, 3] = 2.0 * math.asin(min(1.0, tgt_r[j] / dist))
        for slot in range(cam_off[k], cam_off[k + 1]):
            if out[slot, 0] != 0.0:
                row = slot - cam_off[k]
                out[slot, 1] = _wrap(out[slot, 1] + cam_noise[k] * normal(cam_key[k], step, row))
                out[slot, 2] *= 1.0 + cam_dnoise[k] * normal(cam_key[k], step,
                                                             _CAM_DIST_BASE + row)


@numba.njit(cache=True, error_model="numpy")
def control(cmd, queue, lat, head, freeze_left, freeze_len, freeze_p, applied, u, z, top,
            noise, base, pose, ctrl_row, robot_row, touch_n, period, out):
    """From commands to control-body velocities, for every robot at once.

    Per robot ``i``: a non-finite command is refused (returns ``i``; -1 when all are fine);
    the command goes through a ring buffer of ``lat[i]`` control periods (sense-act latency);
    a control freeze starts with probability ``freeze_p[i]`` (uniform draw ``u[i]``) and for
    ``freeze_len[i]`` periods holds the last applied command; wheel speeds are clipped to
    ``top[i]`` and multiplied by ``1 + noise[i] * z[i, wheel]``; then the control body is aimed
    along the chord of the arc the command describes: direction ``theta + w T / 2``, speed
    ``v sinc(w T / 2)`` — a free robot ends the period exactly where the arc ends, and strays
    from it by at most ``v T (w T) / 8`` inside (0.6 mm for a Pioneer at 0.5 m/s, 1 rad/s).
    That is one write per control period instead of one per physics sub-step. A robot that
    touches nothing (``touch_n[i] == 0``) gets the same velocity on its own body: pymunk
    integrates positions before it solves constraints, so without it every command would act
    one sub-step late. A robot in contact is left to the joints and the contact solver, so
    that it cannot be driven into what it touches.

    ``out`` rows are ``(vx, vy, w)`` in pymunk's native order and already hold every other
    body's current velocity (:func:`gather`).
    """
    n = cmd.shape[0]
    for i in range(n):
        if not (math.isfinite(cmd[i, 0]) and math.isfinite(cmd[i, 1])):
            return i
    for i in range(n):
        left = cmd[i, 0]
        right = cmd[i, 1]
        if lat[i] > 0:
            h = head[i]
            ql = queue[i, h, 0]
            qr = queue[i, h, 1]
            queue[i, h, 0] = left
            queue[i, h, 1] = right
            head[i] = (h + 1) % lat[i]
            left = ql
            right = qr
        if freeze_p[i] > 0.0:
            if freeze_left[i] == 0 and u[i] < freeze_p[i]:
                freeze_left[i] = freeze_len[i]
            if freeze_left[i] > 0:
                freeze_left[i] -= 1
                left = applied[i, 0]
                right = applied[i, 1]
        applied[i, 0] = left
        applied[i, 1] = right
        t = top[i]
        left = min(t, max(-t, left)) * (1.0 + noise[i] * z[i, 0])
        right = min(t, max(-t, right)) * (1.0 + noise[i] * z[i, 1])
        v = 0.5 * (left + right)
        w = (right - left) / base[i]
        half = 0.5 * w * period
        speed = v * (math.sin(half) / half if abs(half) > 1e-9 else 1.0)
        th = pose[i, 2] + half
        vx = speed * math.cos(th)
        vy = speed * math.sin(th)
        out[ctrl_row[i], 0] = vx
        out[ctrl_row[i], 1] = vy
        out[ctrl_row[i], 2] = w
        if touch_n[i] == 0:
            out[robot_row[i], 0] = vx
            out[robot_row[i], 1] = vy
            out[robot_row[i], 2] = w
    return -1


#: the arrays :func:`control_packed` unpacks, in its order (``World`` attributes)
CONTROL_PACKED = ("_queue", "_lat", "_head", "_freeze_left", "_freeze_len", "_freeze_p",
                  "_applied", "_u", "_z", "_top", "_noise", "_base", "_ctrl_row", "_robot_row")


@numba.njit(cache=True, error_model="numpy")
def control_packed(cmd, fbuf, ibuf, layout, pose, touch_n, period, out):
    """:func:`control` with its per-reset arrays packed into ``fbuf`` (float64) and ``ibuf``
    (int64) by :func:`ethogram_world2d.geometry.pack`, laid out by ``layout`` in
    :data:`CONTROL_PACKED` order; the latency queue is packed as ``(robot, 2 x periods)``.

    Why: 19 arguments cost about 2 us of numba's argument checks per control period, more
    than the kernel itself (see :func:`observe_packed`).
    """
    queue = fbuf[layout[0, 0]:layout[0, 1]].reshape(layout[0, 2], layout[0, 3] // 2, 2)
    lat = ibuf[layout[1, 0]:layout[1, 1]]
    head = ibuf[layout[2, 0]:layout[2, 1]]
    freeze_left = ibuf[layout[3, 0]:layout[3, 1]]
    freeze_len = ibuf[layout[4, 0]:layout[4, 1]]
    freeze_p = fbuf[layout[5, 0]:layout[5, 1]]
    applied = fbuf[layout[6, 0]:layout[6, 1]].reshape(layout[6, 2], layout[6, 3])
    u = fbuf[layout[7, 0]:layout[7, 1]]
    z = fbuf[layout[8, 0]:layout[8, 1]].reshape(layout[8, 2], layout[8, 3])
    top = fbuf[layout[9, 0]:layout[9, 1]]
    noise = fbuf[layout[10, 0]:layout[10, 1]]
    base = fbuf[layout[11, 0]:layout[11, 1]]
    ctrl_row = ibuf[layout[12, 0]:layout[12, 1]]
    robot_row = ibuf[layout[13, 0]:layout[13, 1]]
    return control(cmd, queue, lat, head, freeze_left, freeze_len, freeze_p, applied, u, z,
                   top, noise, base, pose, ctrl_row, robot_row, touch_n, period, out)


@numba.njit(cache=True, error_model="numpy")
def contacts(ints, floats, rows, ids, slots, n_robots, n_slots, first, final, touch_n,
             touch_pt, touch_other, bump, block_bump):
    """Fold one physics sub-step's contacts into the robots' contact state.

    ``ints`` rows are pymunk arbiters ``(body A id, body B id, is first contact, contact
    count)`` and ``floats`` rows ``(point on A x, y, point on B x, y)``
    (``pymunk.batch.get_space_arbiters``), of which the first ``rows`` are read; ``ids``
    (sorted) and ``slots`` map body ids to body slots (absent: static). ``bump[i]`` /
    ``block_bump[i]`` become 1 when a contact of robot ``i`` (with a block) began in this
    sub-step; ``first`` clears them (the first sub-step of a control period). On the
    ``final`` sub-step ``touch_*`` record what each robot touches: up to
    ``touch_pt.shape[1]`` contact points and the slot of the other body (-1: static).
    """
    if first:
        for i in range(n_robots):
            bump[i] = 0
            block_bump[i] = 0
    if final:
        for i in range(n_robots):
            touch_n[i] = 0
    for k in range(rows):
        if ints[k, 3] <= 0:
            continue
        sa = -1
        sb = -1
        for side in range(2):
            key = ints[k, side]
            lo = 0
            hi = ids.shape[0]
            while lo < hi:
                mid = (lo + hi) // 2
                if ids[mid] < key:
                    lo = mid + 1
                else:
                    hi = mid
            slot = slots[lo] if lo < ids.shape[0] and ids[lo] == key else -1
            if side == 0:
                sa = slot
            else:
                sb = slot
        for side in range(2):
            me = sa if side == 0 else sb
            other = sb if side == 0 else sa
            if me < 0 or me >= n_robots:
                continue
            if ints[k, 2] != 0:
                bump[me] = 1
                if n_robots <= other < n_slots:
                    block_bump[me] = 1
            if final and touch_n[me] < touch_pt.shape[1]:
                j = touch_n[me]
                touch_pt[me, j, 0] = floats[k, 2 * side]
                touch_pt[me, j, 1] = floats[k, 2 * side + 1]
                touch_other[me, j] = other
                touch_n[me] = j + 1


@numba.njit(cache=True, error_model="numpy")
def contacts_period(ints, floats, counts, idmap, cints, touch_pt, n_robots):
    """:func:`contacts` over every sub-step of a control period, in one call.

    Sub-step ``k``'s arbiters are the first ``counts[k] // 4`` rows of ``ints[k]`` and
    ``floats[k]`` (flat, 4 per arbiter: ``counts[k]`` is pymunk's element count); the first
    sub-step clears the bumps and the last one records the touches, as when :func:`contacts`
    is called after each sub-step. ``idmap`` is ``(sorted body ids, their slots)``; ``cints``
    holds ``touch_n``, ``bump`` and ``block_bump`` (``n_robots`` each) then ``touch_other``
    (``n_robots x touch_pt.shape[1]``), end to end. ``counts`` is zeroed once read, so that
    the caller only writes the counts of sub-steps that had arbiters.

    Why: a numba call costs about 0.3 us per argument, and 14 arguments after each of four
    sub-steps was a tenth of a navigation step. Returns 1 when some robot is left with a bump
    or a touch, 0 when the contact state is all clear (then a period without arbiters would
    change nothing, and the caller may skip the call).
    """
    n = n_robots
    touch_n = cints[0:n]
    bump = cints[n:2 * n]
    block_bump = cints[2 * n:3 * n]
    touch_other = cints[3 * n:3 * n + n * touch_pt.shape[1]].reshape(n, touch_pt.shape[1])
    ids = idmap[0]
    slots = idmap[1]
    last = counts.shape[0] - 1
    for k in range(counts.shape[0]):
        rows = counts[k] // 4
        contacts(ints[k, :4 * rows].reshape(rows, 4), floats[k, :4 * rows].reshape(rows, 4),
                 rows, ids, slots, n, ids.shape[0], k == 0, k == last, touch_n, touch_pt,
                 touch_other, bump, block_bump)
        counts[k] = 0
    for i in range(n):
        if touch_n[i] != 0 or bump[i] != 0 or block_bump[i] != 0:
            return 1
    return 0


@numba.njit(cache=True, error_model="numpy")
def gather(bodies, slot_row, pose, velocities):
    """``pose[slot] = (x, y, theta)`` and ``velocities[row] = (vx, vy, w)`` from pymunk's
    native-order rows ``(angle, x, y, vx, vy, w)``."""
    for b in range(slot_row.shape[0]):
        row = slot_row[b]
        pose[b, 0] = bodies[row, 1]
        pose[b, 1] = bodies[row, 2]
        pose[b, 2] = bodies[row, 0]
    for row in range(bodies.shape[0]):
        velocities[row, 0] = bodies[row, 3]
        velocities[row, 1] = bodies[row, 4]
        velocities[row, 2] = bodies[row, 5]


@numba.njit(cache=True, error_model="numpy")
def drive_forces(vel, col, slot_row, target, inertia, cap, dt, out):
    """The force drive of one sub-step (:mod:`ethogram_world2d.physics`), for every body.

    ``out`` rows (pymunk's native order) become ``(vx, vy, w, fx, fy, torque)``: the current
    velocity, read from columns ``col .. col + 2`` of ``vel`` (the same rows), and for body
    slot ``s`` (robots, then blocks) at row ``slot_row[s]`` the force and torque that bring
    its velocity to ``target[s] = (vx, vy, w)`` in ``dt`` — ``inertia[s] * (target - v) /
    dt`` — capped at ``cap[s]`` (the force's length, then the torque's size), as the capped
    pivot and gear joints of the reference drive would in their first iteration. ``inertia``
    rows are ``(mass, moment)``, ``cap`` rows ``(force, torque)``; a block's target is zero
    and its caps its floor friction. Returns 1 when some force or torque is not zero.
    """
    for row in range(out.shape[0]):
        out[row, 0] = vel[row, col]
        out[row, 1] = vel[row, col + 1]
        out[row, 2] = vel[row, col + 2]
        out[row, 3] = 0.0
        out[row, 4] = 0.0
        out[row, 5] = 0.0
    found = 0
    for b in range(slot_row.shape[0]):
        row = slot_row[b]
        fx = inertia[b, 0] * (target[b, 0] - out[row, 0]) / dt
        fy = inertia[b, 0] * (target[b, 1] - out[row, 1]) / dt
        t = inertia[b, 1] * (target[b, 2] - out[row, 2]) / dt
        size = math.sqrt(fx * fx + fy * fy)
        if size > cap[b, 0]:
            scale = cap[b, 0] / size
            fx *= scale
            fy *= scale
        t = min(cap[b, 1], max(-cap[b, 1], t))
        if fx != 0.0 or fy != 0.0 or t != 0.0:
            found = 1
        out[row, 3] = fx
        out[row, 4] = fy
        out[row, 5] = t
    return found


@numba.njit(cache=True, error_model="numpy")
def darkness(px, py, reg_kind, reg_geom, reg_dark, reg_start, reg_pts):
    """Darkness of the floor at ``(px, py)``: the darkest region holding the point, else 0.

    The arithmetic is :meth:`ethogram_world2d.arena.Shape.contains`'s, in its order.
    ``reg_kind[g]``: 0 circle, 1 box, 2 polygon; ``reg_geom[g] = (x, y, cos theta,
    sin theta, w / 2 or radius, h / 2)``; a polygon's points (its own frame) are
    ``reg_pts[reg_start[g]:reg_start[g + 1]]``.
    """
    v = 0.0
    for g in range(reg_kind.shape[0]):
        if not reg_dark[g] > v:
            continue
        dx = px - reg_geom[g, 0]
        dy = py - reg_geom[g, 1]
        kind = reg_kind[g]
        if kind == 0:
            r = reg_geom[g, 4]
            inside = dx * dx + dy * dy <= r * r
        else:
            c = reg_geom[g, 2]
            s = reg_geom[g, 3]
            lx = c * dx + s * dy
            ly = -s * dx + c * dy
            if kind == 1:
                inside = abs(lx) <= reg_geom[g, 4] and abs(ly) <= reg_geom[g, 5]
            else:
                inside = False
                p0 = reg_start[g]
                p1 = reg_start[g + 1]
                j = p1 - 1
                for i in range(p0, p1):
                    xi = reg_pts[i, 0]
                    yi = reg_pts[i, 1]
                    xj = reg_pts[j, 0]
                    yj = reg_pts[j, 1]
                    if (yi > ly) != (yj > ly) and lx < (xj - xi) * (ly - yi) / (yj - yi) + xi:
                        inside = not inside
                    j = i
        if inside:
            v = reg_dark[g]
    return v


@numba.njit(cache=True, error_model="numpy")
def floor(pose, trig, fl_robot, fl_mount, fl_noise, fl_key, reg_kind, reg_geom, reg_dark,
          reg_start, reg_pts, step, out, first):
    """Floor-darkness sensors: ``out[first + f]`` is sensor ``f``'s reading (before float32),
    as :meth:`ethogram_world2d.FloorSensor.read` computes it. Needs :func:`prepare`'s
    ``trig`` for this step."""
    for f in range(fl_robot.shape[0]):
        r = fl_robot[f]
        c = trig[r, 0]
        s = trig[r, 1]
        mx = fl_mount[f, 0]
        my = fl_mount[f, 1]
        v = darkness(pose[r, 0] + c * mx - s * my, pose[r, 1] + s * mx + c * my, reg_kind,
                     reg_geom, reg_dark, reg_start, reg_pts)
        v += fl_noise[f] * normal(fl_key[f], step, 0)
        out[first + f] = min(1.0, max(0.0, v))


@numba.njit(cache=True, error_model="numpy")
def touches(pose, ct_robot, ct_arc, touch_n, touch_pt, bump, out):
    """Contact sensors: ``out[k]`` is 1 when sensor ``k`` reads a contact, as
    :meth:`ethogram_world2d.World.touched` decides; ``ct_arc[k] = (bearing, arc)``."""
    two_pi = 2 * math.pi
    for k in range(ct_robot.shape[0]):
        i = ct_robot[k]
        n = touch_n[i]
        bearing = ct_arc[k, 0]
        arc = ct_arc[k, 1]
        if arc >= two_pi:
            out[k] = 1 if (n > 0 or bump[i] != 0) else 0
            continue
        out[k] = 0
        x = pose[i, 0]
        y = pose[i, 1]
        th = pose[i, 2]
        half = arc / 2
        for j in range(n):
            rel = (math.atan2(touch_pt[i, j, 1] - y, touch_pt[i, j, 0] - x) - th - bearing
                   + math.pi) % two_pi - math.pi
            if -half <= rel <= half:
                out[k] = 1
                break


# one process at a time compiles or loads these kernels' cache entries (see _jitcache)
_jitcache.guard(globals())
