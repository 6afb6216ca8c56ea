"""The sensor plan: every robot's sensors laid out for one compiled call, and the two ray paths.

Sensing sits above the simulation (:mod:`ethogram_world2d.simulation`) and reads it: the
shapes as kernel arrays (:mod:`.geometry`), the poses, the contact state and the arena's
regions. :class:`SensorPlan` lays out, once per reset, every ray of every robot's range sensors and
every camera, floor sensor and contact sensor, so that
:meth:`World.observe <ethogram_world2d.World.observe>` is one compiled call and a loop that
slices the results into per-robot dicts.

:func:`batched_sweep` and :func:`reference_sweep` cast the same rays through the kernel and
through one pymunk ``segment_query_first`` per ray; the benchmark and the tests compare them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import attrs
import numpy as np

from ethogram_world2d import models
from ethogram_world2d.geometry import pack
from ethogram_world2d.sensors import (
    RAW_MODEL,
    BlobCamera,
    ContactSensor,
    FloorSensor,
    GoalBearingSensor,
    RangeSensor,
)

if TYPE_CHECKING:  # for annotations only: the world imports this module, not the reverse
    from ethogram_world2d.simulation import Simulation
    from ethogram_world2d.world import World

__all__ = ["SensorPlan", "batched_sweep", "reference_sweep"]


def _observe_kernel() -> Any:
    """:mod:`._observe`, imported at the first use (importing numba takes a while)."""
    from ethogram_world2d import _observe

    return _observe


# observation entry kinds
_RAYS, _CAMERA, _RAW, _READ, _TOUCH, _FLOOR, _GOAL = 0, 1, 2, 3, 4, 5, 6
#: floor region shapes, as the kernel codes them
_REGION_KINDS = {"circle": 0, "box": 1, "polygon": 2}


def _regions(world: Simulation) -> dict[str, np.ndarray]:
    """The arena's floor regions as :func:`._kernels.darkness` reads them."""
    kind, geom, dark, start, pts = [], [], [], [0], []
    for region in world.arena.regions:
        sd = region.shape
        kind.append(_REGION_KINDS[sd.kind])
        # cos and sin computed here as Shape.contains computes them, so that both paths agree
        geom.append((sd.x, sd.y, math.cos(sd.theta), math.sin(sd.theta),
                     sd.radius if sd.kind == "circle" else sd.w / 2, sd.h / 2))
        dark.append(region.darkness)
        if sd.kind == "polygon":
            pts.extend(sd.points)
        start.append(len(pts))
    f = np.float64
    return dict(reg_kind=np.array(kind, dtype=np.int64),
                reg_geom=np.array(geom, dtype=f).reshape(-1, 6),
                reg_dark=np.array(dark, dtype=f),
                reg_start=np.array(start, dtype=np.int64),
                reg_pts=np.array(pts, dtype=f).reshape(-1, 2))


@attrs.define
class SensorPlan:
    """Where each robot's batched readings live in the kernels' output arrays."""

    ray_robot: np.ndarray
    ray_local: np.ndarray
    ray_range: np.ndarray
    rd_first: np.ndarray
    rd_count: np.ndarray
    rd_cone: np.ndarray
    rd_sensor: np.ndarray
    rd_index: np.ndarray
    s_model: np.ndarray
    s_params: np.ndarray
    s_key: np.ndarray
    cam_robot: np.ndarray
    cam_mount: np.ndarray
    cam_fov: np.ndarray
    cam_range: np.ndarray
    cam_noise: np.ndarray
    cam_dnoise: np.ndarray
    cam_key: np.ndarray
    cam_miss: np.ndarray
    cam_row: np.ndarray
    cam_off: np.ndarray
    tgt_body: np.ndarray
    tgt_xy: np.ndarray
    tgt_r: np.ndarray
    tgt_cls: np.ndarray
    #: floor-darkness sensors: robot, mount ``(x, y)``, noise sd, noise key
    fl_robot: np.ndarray
    fl_mount: np.ndarray
    fl_noise: np.ndarray
    fl_key: np.ndarray
    #: the arena's floor regions (:func:`_regions`)
    reg_kind: np.ndarray
    reg_geom: np.ndarray
    reg_dark: np.ndarray
    reg_start: np.ndarray
    reg_pts: np.ndarray
    #: contact sensors: robot, ``(bearing, arc)``
    ct_robot: np.ndarray
    ct_arc: np.ndarray
    classes: tuple[str, ...]
    #: per robot: (name, [(key, kind, start, stop, sensor, handle, noise key), ...]); floor
    #: readings are at ``start`` among the range readings, contacts at ``start`` of theirs,
    #: goal bearings at ``start`` (2 values) after the range and floor readings
    entries: list[tuple[str, list[tuple[Any, ...]]]]
    out_dist: np.ndarray
    out_hit: np.ndarray
    #: goal-bearing sensors computed in :meth:`observe` (not read one by one): ``(start in
    #: the readings, robot, goal x, goal y)``, the goal found once per reset (``None`` when
    #: the arena has none: the reading is then the constant ``(0, inf)``)
    goals: list[tuple[int, int, float, float] | None] = attrs.field(factory=list)
    #: per robot, the entries split by kind for :meth:`observe`:
    #: (name, [(key, start, stop)] of range and floor readings, [(key, start, stop)] of
    #: cameras, [(key, index)] of contact sensors, [entry] others, goal bearings included:
    #: the readings' keys keep the order they had when goal bearings were read one by one)
    rows: list[tuple[str, list, list, list, list]] = attrs.field(init=False)
    #: the per-reset arrays of the geometry and the plan packed for the kernel (:func:`pack`)
    _packed: tuple[np.ndarray, np.ndarray, np.ndarray] | None = attrs.field(init=False,
                                                                            default=None)
    #: the kernel's output buffers (each observation gets float32 copies); packed with the
    #: rest (:func:`pack`), so that the kernel finds them in its two buffers
    _readings: np.ndarray = attrs.field(init=False, default=None)
    _cams: np.ndarray = attrs.field(init=False, default=None)
    _contact: np.ndarray = attrs.field(init=False, default=None)
    #: :meth:`arrays`' layout, made at its first call (:meth:`_column_plan`)
    _columns: list[tuple[Any, ...]] | None = attrs.field(init=False, default=None)

    def __attrs_post_init__(self) -> None:
        self.rows = [
            (name, [(e[0], e[2], e[3]) for e in mine if e[1] in (_RAYS, _FLOOR)],
             [(e[0], e[2], e[3]) for e in mine if e[1] == _CAMERA],
             [(e[0], e[2]) for e in mine if e[1] == _TOUCH],
             [e for e in mine if e[1] in (_RAW, _READ, _GOAL)])
            for name, mine in self.entries]
        self._readings = np.zeros(len(self.rd_first) + len(self.fl_robot) + 2 * len(self.goals))
        for k, goal in enumerate(self.goals):
            if goal is None:  # GoalBearingSensor.read without a goal; the kernel never
                first = len(self.rd_first) + len(self.fl_robot) + 2 * k  # writes here
                self._readings[first:first + 2] = (0.0, math.inf)
        self.goals = [g for g in self.goals if g is not None]
        self._cams = np.zeros((int(self.cam_off[-1]), 4))
        self._contact = np.zeros(len(self.ct_robot), dtype=np.int64)

    @classmethod
    def build(cls, world: Simulation) -> SensorPlan:
        robots = world._robot_list()
        n_robots = len(robots)
        targets = world.camera_targets()  # blocks, landmarks, robots
        classes = sorted({t[4] for t in targets} | {
            c for rob in robots for s in rob.body.sensors().values()
            if isinstance(s, BlobCamera) for c in s.classes})
        cindex = {c: k for k, c in enumerate(classes)}

        ray_robot, ray_local, ray_range = [], [], []
        rd_first, rd_count, rd_sensor, rd_index, rd_cone = [], [], [], [], []
        s_model, s_params, s_key = [], [], []
        cams: list[tuple[int, BlobCamera, int]] = []
        floors: list[tuple[int, FloorSensor, int, Any]] = []
        contacts: list[tuple[int, ContactSensor]] = []
        goals: list[tuple[int, Any, list[Any]]] = []
        entries = []
        n_rows = 0
        for i, rob in enumerate(robots):
            mine = []
            for key, sensor in rob.body.sensors().items():
                nkey = rob.keys[id(sensor)]
                if isinstance(sensor, RangeSensor):
                    s = len(s_model)
                    s_model.append(sensor.model)
                    s_params.append(sensor.params())
                    s_key.append(nkey)
                    rays = sensor.rays()
                    bad = [length for *_, length, _ in rays
                           if not (math.isfinite(length) and length >= 0.0)]
                    if bad:
                        raise ValueError(f"{key}: a ray's length must be a finite distance "
                                         f"of 0 or more metres, got {bad[0]} (sensor "
                                         f"{type(sensor).__name__}: give it a finite range)")
                    first = len(rd_first)
                    for reading in range(len(sensor.mounts)):
                        mine_rays = [ray for ray in rays if ray[4] == reading]
                        if len({(x, y) for x, y, *_ in mine_rays}) > 1:
                            raise ValueError(f"{key}: the rays of a reading must share their "
                                             f"origin (sensor {type(sensor).__name__})")
                        angles = [a for _, _, a, _, _ in mine_rays]
                        axis = (max(angles) + min(angles)) / 2 if angles else 0.0
                        half = (max(angles) - min(angles)) / 2 + 1e-9 if angles else 0.0
                        wide = half > 1.4  # no useful cone: every shape is a candidate
                        rd_cone.append((math.cos(axis), math.sin(axis),
                                        1e12 if wide else math.tan(half),
                                        1e12 if wide else 1.0 / math.cos(half)))
                        rd_first.append(len(ray_robot))
                        rd_count.append(len(mine_rays))
                        rd_sensor.append(s)
                        rd_index.append(reading)
                        for x, y, a, length, _ in mine_rays:
                            ray_robot.append(i)
                            ray_local.append((x, y, a, math.cos(a), math.sin(a)))
                            ray_range.append(length)
                    kind = _RAW if sensor.model == RAW_MODEL else _RAYS
                    mine.append((key, kind, first, len(rd_first), sensor, rob.handle, nkey))
                elif isinstance(sensor, BlobCamera):
                    cams.append((i, sensor, nkey))
                    mine.append((key, _CAMERA, n_rows, n_rows + len(sensor.classes), sensor,
                                 rob.handle, nkey))
                    n_rows += len(sensor.classes)
                elif isinstance(sensor, ContactSensor) and type(sensor).read is ContactSensor.read:
                    mine.append((key, _TOUCH, len(contacts), 0, sensor, rob.handle, nkey))
                    contacts.append((i, sensor))
                elif isinstance(sensor, FloorSensor) and type(sensor).read is FloorSensor.read:
                    entry = [key, _FLOOR, len(floors), 0, sensor, rob.handle, nkey]
                    mine.append(entry)  # start and stop: once the range readings are counted
                    floors.append((i, sensor, nkey, entry))
                elif (isinstance(sensor, GoalBearingSensor)
                      and type(sensor).read is GoalBearingSensor.read):
                    entry = [key, _GOAL, 0, 0, sensor, rob.handle, nkey]
                    mine.append(entry)  # start and stop: after the floor readings
                    goals.append((i, world.goal_point(sensor.goal), entry))
                else:
                    mine.append((key, _READ, 0, 0, sensor, rob.handle, nkey))
            entries.append((rob.name, mine))
        nc = len(classes)
        cam_row = np.full((len(cams), max(nc, 1)), -1, dtype=np.int64)
        cam_miss = np.zeros((len(cams), max(nc, 1)))
        offs = [0]
        for k, (_i, cam, _key) in enumerate(cams):
            for row, c in enumerate(cam.classes):
                cam_row[k, cindex[c]] = row
                cam_miss[k, cindex[c]] = cam.miss.get(c, 0.0)
            offs.append(offs[-1] + len(cam.classes))
        for k, (_i, _sensor, _key, entry) in enumerate(floors):
            entry[2] = len(rd_first) + k
            entry[3] = len(rd_first) + k + 1
        goal_rows: list[tuple[int, int, float, float] | None] = []
        for k, (i, point, entry) in enumerate(goals):
            entry[2] = len(rd_first) + len(floors) + 2 * k
            entry[3] = entry[2] + 2
            goal_rows.append(None if point is None else (entry[2], i, *point))
        for _name, mine in entries:
            mine[:] = [tuple(e) for e in mine]
        f = np.float64
        plan = cls(
            ray_robot=np.array(ray_robot, dtype=np.int64),
            ray_local=np.array(ray_local, dtype=f).reshape(-1, 5),
            ray_range=np.array(ray_range, dtype=f),
            rd_first=np.array(rd_first, dtype=np.int64),
            rd_count=np.array(rd_count, dtype=np.int64),
            rd_cone=np.array(rd_cone, dtype=f).reshape(-1, 4),
            rd_sensor=np.array(rd_sensor, dtype=np.int64),
            rd_index=np.array(rd_index, dtype=np.int64),
            s_model=np.array(s_model, dtype=np.int64),
            s_params=np.array(s_params, dtype=f).reshape(-1, 6),
            s_key=np.array(s_key, dtype=np.int64),
            cam_robot=np.array([c[0] for c in cams], dtype=np.int64),
            cam_mount=np.array([c[1].mount for c in cams], dtype=f).reshape(-1, 3),
            cam_fov=np.array([c[1].fov for c in cams], dtype=f),
            cam_range=np.array([c[1].range for c in cams], dtype=f),
            cam_noise=np.array([c[1].bearing_noise for c in cams], dtype=f),
            cam_dnoise=np.array([c[1].distance_noise for c in cams], dtype=f),
            cam_key=np.array([c[2] for c in cams], dtype=np.int64),
            cam_miss=cam_miss,
            cam_row=cam_row,
            cam_off=np.array(offs, dtype=np.int64),
            tgt_body=np.array([t[0] for t in targets], dtype=np.int64),
            tgt_xy=np.array([(t[1], t[2]) for t in targets], dtype=f).reshape(-1, 2),
            tgt_r=np.array([t[3] for t in targets], dtype=f),
            tgt_cls=np.array([cindex[t[4]] for t in targets], dtype=np.int64),
            fl_robot=np.array([fl[0] for fl in floors], dtype=np.int64),
            fl_mount=np.array([tuple(fl[1].mount) for fl in floors], dtype=f).reshape(-1, 2),
            fl_noise=np.array([fl[1].noise_sd for fl in floors], dtype=f),
            fl_key=np.array([fl[2] for fl in floors], dtype=np.int64),
            **_regions(world),
            ct_robot=np.array([c[0] for c in contacts], dtype=np.int64),
            ct_arc=np.array([(c[1].bearing, c[1].arc) for c in contacts],
                            dtype=f).reshape(-1, 2),
            classes=tuple(classes),
            entries=entries,
            out_dist=np.zeros(len(ray_robot)),
            out_hit=np.zeros(len(ray_robot), dtype=np.int64),
            goals=goal_rows,
        )
        plan._packed = pack((world._geometry, plan), _observe_kernel().PACKED)
        return plan

    def _compute(self, world: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Run the kernel and the goal bearings: the readings, cameras and contacts buffers."""
        fbuf, ibuf, layout = self._packed
        pose = world.pose_array
        kernel = _observe_kernel()
        kernel.observe_packed(pose, world._contact_ints, world._touch_pt, fbuf, ibuf, layout,
                              world.steps, kernel.threads_for(len(self.rd_first)))
        readings = self._readings  # views of fbuf / ibuf, rebound by pack()
        for a, i, gx, gy in self.goals:  # GoalBearingSensor.read's arithmetic, in its order
            x, y, th = pose[i].tolist()
            readings[a] = models.wrap_angle(math.atan2(gy - y, gx - x) - th)
            readings[a + 1] = math.hypot(gx - x, gy - y)
        return readings, self._cams, self._contact

    def observe(self, world: Simulation) -> dict[str, dict[str, Any]]:
        step = world.steps
        readings, cams, contact = self._compute(world)
        r32 = readings.astype(np.float32)
        c32 = cams.astype(np.float32) if cams.size else cams  # no camera: nothing to copy
        touching = contact.tolist()
        out = {}
        for name, rays, cameras, touches, others in self.rows:
            d = {}
            for key, a, b in rays:
                d[key] = r32[a:b]
            for key, a, b in cameras:
                d[key] = c32[a:b]
            for key, k in touches:
                d[key] = touching[k]
            for key, kind, a, b, sensor, handle, nkey in others:
                if kind == _GOAL:
                    d[key] = r32[a:b]
                elif kind == _RAW:
                    d[key] = sensor.respond(
                        [None if math.isinf(v) else float(v) for v in readings[a:b]], nkey, step)
                else:
                    d[key] = sensor.read(handle)
            out[name] = d
        return out

    def arrays(self, world: Simulation) -> dict[str, np.ndarray]:
        """Every reading as one ``float32`` array per sensor key, a row per robot
        (:meth:`World.observe_arrays <ethogram_world2d.World.observe_arrays>`)."""
        readings, cams, contact = self._compute(world)
        if self._columns is None:
            self._columns = self._column_plan()
        # the three kernel buffers end to end, then a NaN for the robots without a reading
        flat = np.concatenate((readings, cams.ravel(), contact, (np.nan,))).astype(np.float32)
        out = {}
        for key, index, others in self._columns:
            arr = flat[index]
            for row, kind, a, b, sensor, handle, nkey in others:
                if kind == _RAW:
                    value = sensor.respond([None if math.isinf(v) else float(v)
                                            for v in readings[a:b]], nkey, world.steps)
                else:
                    value = sensor.read(handle)
                values = np.asarray(value, dtype=np.float32).ravel()[:arr.shape[1]]
                arr[row, :len(values)] = values
            out[key] = arr
        return out

    def _column_plan(self) -> list[tuple[Any, np.ndarray, list[tuple[Any, ...]]]]:
        """Per sensor key, in order of first appearance: the ``(robots, width)`` index of
        each robot's batched reading into :meth:`arrays`' joined buffer (its last element,
        NaN, where the robot has no such reading or reads it in Python), and the readings
        computed in Python, ``(row, kind, start, stop, sensor, handle, noise key)``."""
        n_readings = len(self._readings)
        n_cams = self._cams.size
        nan = n_readings + n_cams + len(self._contact)
        cols: dict[Any, tuple[dict[int, list[int]], list[tuple[Any, ...]]]] = {}
        for i, (_name, mine) in enumerate(self.entries):
            for key, kind, a, b, sensor, handle, nkey in mine:
                rows, others = cols.setdefault(key, ({}, []))
                if kind in (_RAYS, _FLOOR, _GOAL):
                    rows[i] = list(range(a, b))
                elif kind == _CAMERA:
                    rows[i] = list(range(n_readings + 4 * a, n_readings + 4 * b))
                elif kind == _TOUCH:
                    rows[i] = [n_readings + n_cams + a]
                else:
                    shape = getattr(sensor.space, "shape", None) or (1,)
                    rows[i] = [nan] * max(1, int(np.prod(shape)))
                    others.append((i, kind, a, b, sensor, handle, nkey))
        plan = []
        for key, (rows, others) in cols.items():
            index = np.full((len(self.entries), max(len(v) for v in rows.values())), nan,
                            dtype=np.int64)
            for i, idx in rows.items():
                index[i, :len(idx)] = idx
            plan.append((key, index, others))
        return plan

    def sweep(self, world: Simulation) -> np.ndarray:
        """Distances along every ray (kernel path), in plan order."""
        _kernels = world._k
        g = world._geometry
        pose = world.pose_array
        _kernels.prepare(pose, g.poly_body, g.poly_start, g.poly_local, g.wverts, g.edges,
                         g.pbound, g.circ_body, g.circ_local, g.wcirc, g.trig)
        _kernels.cast(pose, g.trig, self.ray_robot, self.ray_local, self.ray_range,
                      g.poly_body, g.poly_start, g.edges, g.pbound, g.circ_body, g.circ_local,
                      g.wcirc, g.box, self.out_dist, self.out_hit)
        return self.out_dist


def batched_sweep(world: World) -> np.ndarray:
    """Distance along every ray of every robot's range sensors, one compiled call.

    A ray that hits nothing reads its full length.
    """
    return world._plan_data.sweep(world).copy()


def reference_sweep(world: World) -> np.ndarray:
    """The same rays as :func:`batched_sweep`, one pymunk ``segment_query_first`` each."""
    plan = world._plan_data
    out = np.empty(len(plan.ray_robot))
    for k in range(len(plan.ray_robot)):
        x, y, a = plan.ray_local[k, :3]
        length = float(plan.ray_range[k])
        d = world.reference_ray(int(plan.ray_robot[k]), float(x), float(y), float(a), length)
        out[k] = length if d is None else d
    return out
