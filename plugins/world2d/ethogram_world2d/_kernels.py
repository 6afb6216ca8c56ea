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

Geometry arrays (built by :class:`ethogram_world2d.raycast.Geometry`):

* ``pose[b] = (x, y, theta)`` of dynamic body slot ``b`` (robots first, then blocks);
* polygons: ``poly_body[p]`` (body slot, or -1 for static), vertex range
  ``poly_start[p] .. poly_start[p + 1]`` into ``poly_local`` (body frame; arena frame when
  static), counter-clockwise; ``wverts``, ``edges`` and ``pbound`` receive their arena-frame
  vertices, edges and bounding circles (:func:`prepare`);
* circles: ``circ_body[c]`` (or -1), ``circ_local[c] = (x, y, r)``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ethogram_world2d import models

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

_ir = numba.njit(cache=True)(models.ir_response)
_sonar = numba.njit(cache=True)(models.sonar_response)
_wrap = numba.njit(cache=True)(models.wrap_angle)


@numba.njit(cache=True)
def _mix64(z):
    z = z + _GOLDEN
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@numba.njit(cache=True)
def _raw(key, step, slot):
    inner = _mix64((np.uint64(step) << _S20) + np.uint64(slot))
    return float(_mix64(np.uint64(key) ^ inner) >> _S11) * _SCALE


@numba.njit(cache=True)
def uniform(key, step, u):
    return _raw(key, step, _UNIFORM_BASE + u)


@numba.njit(cache=True)
def normal(key, step, g):
    u1 = _raw(key, step, 2 * g)
    u2 = _raw(key, step, 2 * g + 1)
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


@numba.njit(cache=True)
def prepare(pose, poly_body, poly_start, poly_local, wverts, edges, pbound):
    """Bring the polygons to the arena frame for this step: vertices, edges, bounds.

    ``edges[v] = (nx, ny, d0, t_min, t_max)`` for the edge from vertex ``v`` to the next:
    outward unit normal, ``n . p`` on the edge, and the edge's extent along its tangent
    (Chipmunk's splitting planes). ``pbound[p] = (cx, cy, r)`` bounds polygon ``p``.
    """
    for p in range(poly_body.shape[0]):
        b = poly_body[p]
        v0 = poly_start[p]
        v1 = poly_start[p + 1]
        if b < 0:
            for v in range(v0, v1):
                wverts[v, 0] = poly_local[v, 0]
                wverts[v, 1] = poly_local[v, 1]
        else:
            x = pose[b, 0]
            y = pose[b, 1]
            c = math.cos(pose[b, 2])
            s = math.sin(pose[b, 2])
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


@numba.njit(cache=True)
def first_hit(ax, ay, bx, by, skip1, skip2, pose, poly_body, poly_start, edges, pbound,
              circ_body, circ_local):
    """First shape the segment a->b meets, skipping body slots ``skip1`` and ``skip2``.

    Returns ``(alpha, slot)``: the fraction of the segment at the hit (1.0 and -2 when nothing
    is hit) and the body slot hit (-1 for static geometry). ``edges`` and ``pbound`` come
    from :func:`prepare`.
    """
    best = 1.0
    hit = -2
    sx = bx - ax
    sy = by - ay
    ss = sx * sx + sy * sy
    for p in range(poly_body.shape[0]):
        owner = poly_body[p]
        if owner >= 0 and (owner == skip1 or owner == skip2):
            continue
        # cull: the polygon's bounding circle is farther from the segment than its radius
        cx = pbound[p, 0] - ax
        cy = pbound[p, 1] - ay
        u = (cx * sx + cy * sy) / ss if ss > 0.0 else 0.0
        if u < 0.0:
            u = 0.0
        elif u > 1.0:
            u = 1.0
        dx = cx - u * sx
        dy = cy - u * sy
        rad = pbound[p, 2]
        if dx * dx + dy * dy > rad * rad:
            continue
        if best < 1.0 and (cx * sx + cy * sy) - rad * math.sqrt(ss) > best * ss:
            continue  # the whole polygon lies beyond the nearest hit so far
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
            if den == 0.0:
                continue
            t = d / den
            if t < 0.0 or t > 1.0 or t >= best:
                continue
            hx = ax + sx * t
            hy = ay + sy * t
            dt = nx * hy - ny * hx
            if edges[v, 3] <= dt <= edges[v, 4]:
                best = t
                hit = owner
        if deepest <= 0.0:  # the segment starts inside (or on) the polygon: Chipmunk's alpha 0
            best = 0.0
            hit = owner
    for c in range(circ_body.shape[0]):
        owner = circ_body[c]
        if owner >= 0 and (owner == skip1 or owner == skip2):
            continue
        if owner < 0:
            cx = circ_local[c, 0]
            cy = circ_local[c, 1]
        else:
            co = math.cos(pose[owner, 2])
            si = math.sin(pose[owner, 2])
            cx = pose[owner, 0] + co * circ_local[c, 0] - si * circ_local[c, 1]
            cy = pose[owner, 1] + si * circ_local[c, 0] + co * circ_local[c, 1]
        r = circ_local[c, 2]
        dax = ax - cx
        day = ay - cy
        dbx = bx - cx
        dby = by - cy
        daa = dax * dax + day * day
        dab = dax * dbx + day * dby
        dbb = dbx * dbx + dby * dby
        if daa <= r * r:  # starts inside (or on) the circle
            best = 0.0
            hit = owner
            continue
        qa = daa - 2.0 * dab + dbb
        qb = dab - daa
        det = qb * qb - qa * (daa - r * r)
        if det >= 0.0 and qa > 0.0:
            t = (-qb - math.sqrt(det)) / qa
            if 0.0 <= t <= 1.0 and t < best:
                best = t
                hit = owner
    return best, hit


@numba.njit(cache=True)
def cast(pose, ray_robot, ray_local, ray_range, poly_body, poly_start, edges, pbound,
         circ_body, circ_local, out_dist, out_hit):
    """Distance along each ray to the first shape (``ray_range`` when none), and what it hit.

    Needs :func:`prepare` for this step's poses first.
    """
    for k in range(ray_robot.shape[0]):
        r = ray_robot[k]
        x = pose[r, 0]
        y = pose[r, 1]
        c = math.cos(pose[r, 2])
        s = math.sin(pose[r, 2])
        ox = x + c * ray_local[k, 0] - s * ray_local[k, 1]
        oy = y + s * ray_local[k, 0] + c * ray_local[k, 1]
        a = pose[r, 2] + ray_local[k, 2]
        length = ray_range[k]
        ex = ox + length * math.cos(a)
        ey = oy + length * math.sin(a)
        alpha, hit = first_hit(ox, oy, ex, ey, r, r, pose, poly_body, poly_start, edges,
                               pbound, circ_body, circ_local)
        out_dist[k] = alpha * length
        out_hit[k] = hit


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def sense(pose, ray_robot, ray_local, ray_range, poly_body, poly_start, poly_local, wverts,
          edges, pbound, circ_body, circ_local, out_dist, out_hit, rd_first, rd_count,
          rd_sensor, rd_index, s_model, s_params, s_key, step, out):
    """:func:`prepare`, :func:`cast` then :func:`respond`, in one call."""
    prepare(pose, poly_body, poly_start, poly_local, wverts, edges, pbound)
    cast(pose, ray_robot, ray_local, ray_range, poly_body, poly_start, edges, pbound,
         circ_body, circ_local, out_dist, out_hit)
    respond(out_dist, out_hit, rd_first, rd_count, rd_sensor, rd_index, s_model, s_params,
            s_key, step, out)


@numba.njit(cache=True)
def camera(pose, cam_robot, cam_mount, cam_fov, cam_range, cam_noise, cam_dnoise, cam_key,
           cam_miss, cam_row, cam_off, tgt_body, tgt_xy, tgt_r, tgt_cls, poly_body, poly_start,
           edges, pbound, circ_body, circ_local, step, out):
    """Colour-blob camera: per camera and class, the nearest visible, unmissed target.

    ``out[cam_off[k] + row] = (seen, bearing, distance, angular width)``. ``edges`` and
    ``pbound`` must be current (call after :func:`sense` or :func:`prepare`).
    """
    for k in range(cam_robot.shape[0]):
        r = cam_robot[k]
        c = math.cos(pose[r, 2])
        s = math.sin(pose[r, 2])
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
            alpha, _hit = first_hit(cx, cy, tx, ty, r, b, pose, poly_body, poly_start,
                                    edges, pbound, circ_body, circ_local)
            if alpha * dist < dist - tgt_r[j] - 1e-9:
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


@numba.njit(cache=True)
def control(cmd, queue, lat, head, freeze_left, freeze_len, freeze_p, applied, u, z, top,
            noise, base, pose, ctrl_row, period, out):
    """From commands to control-body velocities, for every robot at once.

    Per robot ``i``: a non-finite command is refused (returns ``i``; -1 when all are fine);
    the command goes through a ring buffer of ``lat[i]`` control periods (sense-act latency);
    a control freeze starts with probability ``freeze_p[i]`` (uniform draw ``u[i]``) and for
    ``freeze_len[i]`` periods holds the last applied command; wheel speeds are clipped to
    ``top[i]`` and multiplied by ``1 + noise[i] * z[i, wheel]``; then the control body is aimed
    along the chord of the arc the command describes: direction ``theta + w T / 2``, speed
    ``v sinc(w T / 2)`` — a free robot ends the period exactly where the arc ends, and strays
    from it by at most ``v T (w T) / 8`` inside (0.6 mm for a Pioneer at 0.5 m/s, 1 rad/s).
    That is one write per control period instead of one per physics sub-step.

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
        out[ctrl_row[i], 0] = speed * math.cos(th)
        out[ctrl_row[i], 1] = speed * math.sin(th)
        out[ctrl_row[i], 2] = w
    return -1


@numba.njit(cache=True)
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
