"""Every batched reading of a step in one compiled call, from two packed buffers.

Why a module of its own: this is the one entry point :class:`ethogram_world2d.raycast.SensorPlan`
calls, and it sits above both the narrow phase (:mod:`._kernels`) and the broad phase
(:mod:`._broadphase`), choosing the all-shapes path for a few shapes and the grid for many
(the grid's ``on`` flag, set per reset by :class:`ethogram_world2d.geometry.GeometryBuilder`).

numba's cache (``cache=True``) checks only each function's own file, while these kernels embed
those of :mod:`._kernels` and :mod:`._broadphase`: :mod:`._jitcache` drops every cached entry of
the package when any of the kernel modules changes (a stale one crashed: a segfault, or
``NRT_adapt_ndarray_to_python: 'descr' is NULL``).
"""

from __future__ import annotations

import numba
import numpy as np

from ethogram_world2d import _broadphase, _jitcache
from ethogram_world2d._kernels import camera, cast_beams, floor, prepare, respond, touches

__all__ = ["PACKED", "observe_packed", "threads_for"]


def threads_for(readings: int) -> int:
    """The ``threads`` argument of :func:`observe_packed` for a plan of ``readings`` range
    readings: numba's thread count (``NUMBA_NUM_THREADS``, ``numba.set_num_threads``) when
    the casts are split, else 1."""
    return numba.get_num_threads() if readings >= _broadphase.THREADS_MIN else 1


#: the arrays :func:`observe_packed` finds in its two buffers, in this order: the geometry's
#: (:class:`ethogram_world2d.geometry.Geometry`), then the sensor plan's
#: (:class:`ethogram_world2d.raycast.SensorPlan`)
PACKED = (
    "poly_body", "poly_start", "poly_local", "wverts", "edges", "pbound", "circ_body",
    "circ_local", "wcirc", "trig", "box",
    "ray_robot", "ray_local", "ray_range", "out_dist", "out_hit", "rd_first", "rd_count",
    "rd_cone", "rd_sensor", "rd_index", "s_model", "s_params", "s_key",
    "cam_robot", "cam_mount", "cam_fov", "cam_range", "cam_noise", "cam_dnoise", "cam_key",
    "cam_miss", "cam_row", "cam_off", "tgt_body", "tgt_xy", "tgt_r", "tgt_cls",
    "fl_robot", "fl_mount", "fl_noise", "fl_key", "reg_kind", "reg_geom", "reg_dark",
    "reg_start", "reg_pts", "ct_robot", "ct_arc", "_readings", "_cams", "_contact", "grid",
)


@numba.njit(cache=True, error_model="numpy")
def observe_packed(pose, contact_ints, touch_pt, fbuf, ibuf, layout, step, threads):
    """Every batched reading of a step in one call: :func:`prepare`, :func:`cast_beams` and
    :func:`respond` (range readings into ``out[:len(rd_first)]``), :func:`camera` (``cams``),
    :func:`floor` (``out`` after the range readings) and :func:`touches` (``contact``).

    The per-reset arrays, the output buffers ``out``, ``cams`` and ``contact`` included, come
    packed into ``fbuf`` (float64) and ``ibuf`` (int64), laid out by ``layout`` in
    :data:`PACKED` order; ``contact_ints`` holds the robots' ``touch_n`` then ``bump`` (the
    world's contact buffer, ``touch_pt.shape[0]`` robots). Why: a numba call costs about 0.1 us per argument
    to type-check and unbox, which at 58 arguments was more than the floor sensors and the
    contact sensors together; unpacking views inside the compiled code is cheap. The stages
    are called from here, and the arrays of the cameras and of the floor sensors unpacked
    only when there are some: passing all 58 arrays down through an intermediate function
    cost more than the ray casts of a Khepera's eight sensors (6.8 -> 4.7 us a call).

    ``threads`` (numba's thread count, :func:`threads_for`): from
    :data:`._broadphase.THREADS_MIN` readings up, the rays are cast by that many threads
    (:func:`._broadphase.cast_beams_threads`; the same readings). It is an argument rather
    than ``numba.get_num_threads()`` here: that call would keep numba from caching this
    function.
    """
    # one line per PACKED entry, in its order: ``layout[k] = (start, stop, rows, columns)``
    poly_body = ibuf[layout[0, 0]:layout[0, 1]]
    poly_start = ibuf[layout[1, 0]:layout[1, 1]]
    poly_local = fbuf[layout[2, 0]:layout[2, 1]].reshape(layout[2, 2], layout[2, 3])
    wverts = fbuf[layout[3, 0]:layout[3, 1]].reshape(layout[3, 2], layout[3, 3])
    edges = fbuf[layout[4, 0]:layout[4, 1]].reshape(layout[4, 2], layout[4, 3])
    pbound = fbuf[layout[5, 0]:layout[5, 1]].reshape(layout[5, 2], layout[5, 3])
    circ_body = ibuf[layout[6, 0]:layout[6, 1]]
    circ_local = fbuf[layout[7, 0]:layout[7, 1]].reshape(layout[7, 2], layout[7, 3])
    wcirc = fbuf[layout[8, 0]:layout[8, 1]].reshape(layout[8, 2], layout[8, 3])
    trig = fbuf[layout[9, 0]:layout[9, 1]].reshape(layout[9, 2], layout[9, 3])
    box = fbuf[layout[10, 0]:layout[10, 1]]
    ray_robot = ibuf[layout[11, 0]:layout[11, 1]]
    ray_local = fbuf[layout[12, 0]:layout[12, 1]].reshape(layout[12, 2], layout[12, 3])
    ray_range = fbuf[layout[13, 0]:layout[13, 1]]
    out_dist = fbuf[layout[14, 0]:layout[14, 1]]
    out_hit = ibuf[layout[15, 0]:layout[15, 1]]
    rd_first = ibuf[layout[16, 0]:layout[16, 1]]
    rd_count = ibuf[layout[17, 0]:layout[17, 1]]
    rd_cone = fbuf[layout[18, 0]:layout[18, 1]].reshape(layout[18, 2], layout[18, 3])
    rd_sensor = ibuf[layout[19, 0]:layout[19, 1]]
    rd_index = ibuf[layout[20, 0]:layout[20, 1]]
    s_model = ibuf[layout[21, 0]:layout[21, 1]]
    s_params = fbuf[layout[22, 0]:layout[22, 1]].reshape(layout[22, 2], layout[22, 3])
    s_key = ibuf[layout[23, 0]:layout[23, 1]]
    out = fbuf[layout[49, 0]:layout[49, 1]]
    n_robots = touch_pt.shape[0]
    touch_n = contact_ints[:n_robots]
    bump = contact_ints[n_robots:2 * n_robots]
    prepare(pose, poly_body, poly_start, poly_local, wverts, edges, pbound, circ_body,
            circ_local, wcirc, trig)
    grid = fbuf[layout[52, 0]:layout[52, 1]]
    gridded = grid[5] > 0.0
    if gridded:  # the broad phase: shapes binned once, each sensor looks at its cells
        start, items = _broadphase.build(grid, poly_start, wverts, poly_body.shape[0], wcirc,
                                         circ_local, circ_body.shape[0])
        if threads > 1 and rd_first.shape[0] >= _broadphase.THREADS_MIN:  # both cores
            _broadphase.cast_beams_threads(pose, trig, ray_robot, ray_local, ray_range,
                                           rd_first, rd_count, rd_cone, poly_body, poly_start,
                                           edges, pbound, circ_body, circ_local, wcirc, box,
                                           grid, start, items, out_dist, out_hit, threads)
        else:
            _broadphase.cast_beams(pose, trig, ray_robot, ray_local, ray_range, rd_first,
                                   rd_count, rd_cone, poly_body, poly_start, edges, pbound,
                                   circ_body, circ_local, wcirc, box, grid, start, items,
                                   out_dist, out_hit)
    else:
        start = items = np.zeros(0, dtype=np.int64)
        cast_beams(pose, trig, ray_robot, ray_local, ray_range, rd_first, rd_count, rd_cone,
                   poly_body, poly_start, edges, pbound, circ_body, circ_local, wcirc, box,
                   out_dist, out_hit)
    respond(out_dist, out_hit, rd_first, rd_count, rd_sensor, rd_index, s_model, s_params,
            s_key, step, out)
    if layout[24, 1] > layout[24, 0]:  # cameras (cam_robot is not empty)
        cams = fbuf[layout[50, 0]:layout[50, 1]].reshape(layout[50, 2], layout[50, 3])
        cam_robot = ibuf[layout[24, 0]:layout[24, 1]]
        cam_mount = fbuf[layout[25, 0]:layout[25, 1]].reshape(layout[25, 2], layout[25, 3])
        cam_fov = fbuf[layout[26, 0]:layout[26, 1]]
        cam_range = fbuf[layout[27, 0]:layout[27, 1]]
        cam_noise = fbuf[layout[28, 0]:layout[28, 1]]
        cam_dnoise = fbuf[layout[29, 0]:layout[29, 1]]
        cam_key = ibuf[layout[30, 0]:layout[30, 1]]
        cam_miss = fbuf[layout[31, 0]:layout[31, 1]].reshape(layout[31, 2], layout[31, 3])
        cam_row = ibuf[layout[32, 0]:layout[32, 1]].reshape(layout[32, 2], layout[32, 3])
        cam_off = ibuf[layout[33, 0]:layout[33, 1]]
        tgt_body = ibuf[layout[34, 0]:layout[34, 1]]
        tgt_xy = fbuf[layout[35, 0]:layout[35, 1]].reshape(layout[35, 2], layout[35, 3])
        tgt_r = fbuf[layout[36, 0]:layout[36, 1]]
        tgt_cls = ibuf[layout[37, 0]:layout[37, 1]]
        if gridded:
            _broadphase.camera(pose, cam_robot, cam_mount, cam_fov, cam_range, cam_noise,
                               cam_dnoise, cam_key, cam_miss, cam_row, cam_off, tgt_body,
                               tgt_xy, tgt_r, tgt_cls, poly_body, poly_start, edges, pbound,
                               circ_body, circ_local, wcirc, trig, box, step, grid, start,
                               items, cams)
        else:
            camera(pose, cam_robot, cam_mount, cam_fov, cam_range, cam_noise, cam_dnoise,
                   cam_key, cam_miss, cam_row, cam_off, tgt_body, tgt_xy, tgt_r, tgt_cls,
                   poly_body, poly_start, edges, pbound, circ_body, circ_local, wcirc, trig,
                   box, step, cams)
    if layout[38, 1] > layout[38, 0]:  # floor sensors (fl_robot is not empty)
        fl_robot = ibuf[layout[38, 0]:layout[38, 1]]
        fl_mount = fbuf[layout[39, 0]:layout[39, 1]].reshape(layout[39, 2], layout[39, 3])
        fl_noise = fbuf[layout[40, 0]:layout[40, 1]]
        fl_key = ibuf[layout[41, 0]:layout[41, 1]]
        reg_kind = ibuf[layout[42, 0]:layout[42, 1]]
        reg_geom = fbuf[layout[43, 0]:layout[43, 1]].reshape(layout[43, 2], layout[43, 3])
        reg_dark = fbuf[layout[44, 0]:layout[44, 1]]
        reg_start = ibuf[layout[45, 0]:layout[45, 1]]
        reg_pts = fbuf[layout[46, 0]:layout[46, 1]].reshape(layout[46, 2], layout[46, 3])
        floor(pose, trig, fl_robot, fl_mount, fl_noise, fl_key, reg_kind, reg_geom, reg_dark,
              reg_start, reg_pts, step, out, rd_first.shape[0])
    ct_robot = ibuf[layout[47, 0]:layout[47, 1]]
    ct_arc = fbuf[layout[48, 0]:layout[48, 1]].reshape(layout[48, 2], layout[48, 3])
    contact = ibuf[layout[51, 0]:layout[51, 1]]
    touches(pose, ct_robot, ct_arc, touch_n, touch_pt, bump, contact)


# one process at a time compiles or loads these kernels' cache entries (see _jitcache)
_jitcache.guard(globals())
