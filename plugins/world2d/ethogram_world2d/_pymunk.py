"""pymunk's space stepped and read in bulk: the two adapters every world step goes through.

A world crosses from Python into pymunk a few times per control period -- set every body's
velocity (or drive force), step, read every arbiter, read every pose -- and each crossing
through pymunk's public API costs more than the physics it moves at the papers' scale
(``docs/world2d.md``, performance notes). :class:`Stepper` calls Chipmunk's ``cpSpaceStep``
directly once pymunk has validated the space; :class:`Batch` keeps pymunk's batch API
(``pymunk.batch``) structs alive between calls, writing straight into numpy arrays. Both fall
back to pymunk's public API where its internals differ. Kept apart from the simulation
(:mod:`ethogram_world2d.simulation`) because they know pymunk's private ``_chipmunk`` module
and nothing of robots.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pymunk
import pymunk.batch

__all__ = ["Stepper", "Batch", "BODY_FIELDS", "VEL_FIELDS", "FORCE_FIELDS", "DRIVE_FIELDS",
           "ARB_FIELDS"]

#: what a world reads of every body, sets of it, and reads of every arbiter
BODY_FIELDS = (pymunk.batch.BodyFields.ANGLE | pymunk.batch.BodyFields.POSITION
               | pymunk.batch.BodyFields.VELOCITY | pymunk.batch.BodyFields.ANGULAR_VELOCITY)
VEL_FIELDS = pymunk.batch.BodyFields.VELOCITY | pymunk.batch.BodyFields.ANGULAR_VELOCITY
FORCE_FIELDS = pymunk.batch.BodyFields.FORCE | pymunk.batch.BodyFields.TORQUE
DRIVE_FIELDS = VEL_FIELDS | FORCE_FIELDS
ARB_FIELDS = (pymunk.batch.ArbiterFields.BODY_A_ID | pymunk.batch.ArbiterFields.BODY_B_ID
              | pymunk.batch.ArbiterFields.IS_FIRST_CONTACT
              | pymunk.batch.ArbiterFields.CONTACT_COUNT
              | pymunk.batch.ArbiterFields.POINT_A_1 | pymunk.batch.ArbiterFields.POINT_B_1)


class Stepper:
    """``space.step`` without pymunk's Python bookkeeping, after the first call.

    ``Space.step`` validates newly added bodies, flushes shapes added or removed during
    callbacks and runs post-step callbacks; a world adds nothing after building its space and
    registers no callbacks, so once the first step has validated the bodies, calling
    Chipmunk's ``cpSpaceStep`` directly is equivalent and saves a few microseconds per
    sub-step. Falls back to ``space.step`` where pymunk's internals differ.
    """

    def __init__(self, space: pymunk.Space) -> None:
        self.space = space
        self.fast = None

    def __call__(self, dt: float) -> None:
        if self.fast is not None:
            self.fast(self.space._space, dt)
            return
        self.space.step(dt)
        try:
            from pymunk._chipmunk import lib

            if not getattr(self.space, "threaded", False) and self.space._space is not None:
                self.fast = lib.cpSpaceStep
        except (ImportError, AttributeError):
            pass


class Batch:
    """pymunk's batch API (``pymunk.batch``) without its per-call Python overhead.

    ``pymunk.batch``'s functions allocate a ``pmBatchedData`` per call, and reading its
    buffers back costs two ``np.frombuffer`` views more; over the two body transfers and two
    arbiter reads of a step that measured about 20 us, as much as the physics itself. Here
    the batched-data structs are made once per reset and their arrays point at numpy arrays
    of this class, sized for the most records a call can produce (one
    per body; one per pair of shapes that may touch, for the arbiters) so that pymunk never
    grows them, and each call is one C call into the same iterator functions pymunk uses.
    Falls back to ``pymunk.batch`` where pymunk's internals differ (``fast`` is then False).

    The arbiters have one buffer per sub-step of a control period (rows of :attr:`arb_ints`
    and :attr:`arb_floats`, flat, each with its own slack), so that a period's contacts can be
    read after each sub-step and folded in one kernel call at its end
    (:func:`._kernels.contacts_period`); :meth:`get_arbiters` reads into buffer 0.
    """

    #: spare elements past the most a call writes: pymunk grows an array (``realloc``, fatal
    #: on numpy's memory) as soon as fewer than three elements are free
    SLACK = 16
    #: the most shape pairs for which the arbiter buffers are sized to hold every pair
    #: (about 40 MB at 2 sub-steps; about 270 robots and blocks)
    MAX_PAIRS = 40_000

    def __init__(self, space: pymunk.Space, n_bodies: int, substeps: int = 1) -> None:
        self.space = space
        self.bodies = self._array(n_bodies, 6, np.float64)
        self.velocities = self._array(n_bodies, 3, np.float64)
        #: every body's ``(vx, vy, w, fx, fy, torque)``, native order, for the force drive
        #: (:mod:`ethogram_world2d.physics`): one write sets velocities and forces
        self.drive = self._array(n_bodies, 6, np.float64)
        #: every body's ``(fx, fy, torque)`` and ``(vx, vy, w)``, native order: a later
        #: sub-step of the force drive reads only the velocities and sets only the forces
        #: (the velocities it would write back are the ones it read), half the fields of
        #: :meth:`get_bodies` and :meth:`set_drive` (at 10,000 bodies about 1.5 ms a period)
        self.forces = self._array(n_bodies, 3, np.float64)
        self.body_velocities = self._array(n_bodies, 3, np.float64)
        dynamic = sum(1 for s in space.shapes if s.body.body_type != pymunk.Body.STATIC)
        # one cached arbiter per pair of shapes, and never two static shapes
        pairs = dynamic * (dynamic - 1) // 2 + dynamic * (len(space.shapes) - dynamic)
        #: whether the arbiters fit in fixed buffers sized for every pair (else, past
        #: MAX_PAIRS -- 10,000 robots would need gigabytes -- they are read into one
        #: pymunk-allocated buffer that pymunk may grow, after each sub-step)
        self.periodic = pairs <= self.MAX_PAIRS
        if not self.periodic:
            pairs = 0
            substeps = 1
        self.pairs = pairs
        self.arb_ints = np.zeros((substeps, 4 * pairs + self.SLACK), dtype=np.int64)
        self.arb_floats = np.zeros((substeps, 4 * pairs + self.SLACK))
        #: elements pymunk wrote into each sub-step's buffers (4 per arbiter)
        self.arb_counts = np.zeros(substeps, dtype=np.int64)
        self._growable: Any = None
        self.fast = False
        try:
            self._setup()
            self.fast = True
        except Exception:  # noqa: BLE001 -- any change in pymunk's private API: the public one
            self.fast = False
            self._get_buf = pymunk.batch.Buffer()
            self._arb_buf = pymunk.batch.Buffer()
            self._set_buf = pymunk.batch.Buffer()
            self._set_buf.set_float_buf(self.velocities)
            self._drive_buf = pymunk.batch.Buffer()
            self._drive_buf.set_float_buf(self.drive)
            self._force_buf = pymunk.batch.Buffer()
            self._vel_buf = pymunk.batch.Buffer()

    @classmethod
    def _array(cls, rows: int, width: int, dtype: Any) -> np.ndarray:
        """A ``(rows, width)`` view at the start of a buffer with :attr:`SLACK` spare
        elements (its ``base``, which pymunk is given)."""
        return np.zeros(rows * width + cls.SLACK, dtype=dtype)[:rows * width].reshape(rows,
                                                                                     width)

    def _setup(self) -> None:
        from pymunk._chipmunk import ffi, lib

        keep = []

        def batched(fields: Any, floats: np.ndarray, ints: np.ndarray | None) -> Any:
            """A batched-data struct writing into the 1-D buffers ``floats`` and ``ints``."""
            fa = ffi.new("pmFloatArray *")
            fa.arr = ffi.from_buffer("cpFloat[]", floats)
            fa.max = floats.size
            ia = ffi.new("pmIntArray *")
            if ints is not None:
                ia.arr = ffi.from_buffer("uintptr_t[]", ints)
                ia.max = ints.size
            data = ffi.new("pmBatchedData *")
            data.fields = fields.value
            data.floatArray = fa
            data.intArray = ia
            keep.extend((fa, fa.arr, ia, ia.arr, data))
            return data, fa, ia

        if ffi.sizeof("uintptr_t") != 8 or ffi.sizeof("cpFloat") != 8:
            raise TypeError("unexpected pymunk buffer types")
        self._get, self._get_f, _ = batched(BODY_FIELDS, self.bodies.base, None)
        self._set, self._set_f, _ = batched(VEL_FIELDS, self.velocities.base, None)
        self._drv, self._drv_f, _ = batched(DRIVE_FIELDS, self.drive.base, None)
        self._frc, self._frc_f, _ = batched(FORCE_FIELDS, self.forces.base, None)
        self._vel, self._vel_f, _ = batched(VEL_FIELDS, self.body_velocities.base, None)
        if not self.periodic:  # pymunk's own arrays, which it may grow (realloc) at will
            fa = ffi.gc(lib.pmFloatArrayNew(4 * 1024), lib.pmFloatArrayFree)
            ia = ffi.gc(lib.pmIntArrayNew(4 * 1024), lib.pmIntArrayFree)
            data = ffi.new("pmBatchedData *")
            data.fields = ARB_FIELDS.value
            data.floatArray = fa
            data.intArray = ia
            keep.extend((fa, ia, data))
            self._growable = (ffi, data, fa, ia)
        #: per sub-step: (batched data, its float array, its int array)
        self.arb_structs = [batched(ARB_FIELDS, self.arb_floats[k], self.arb_ints[k])
                            for k in range(self.arb_ints.shape[0])]
        self._arb, self._arb_f, self._arb_i = self.arb_structs[0]
        self._keep = keep
        self.each_body = self._each_body = lib.cpSpaceEachBody
        self.each_arbiter = self._each_arbiter = lib.cpSpaceEachCachedArbiter
        self.get_fn = self._get_fn = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
        self.set_fn = self._set_fn = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
        self.get_data, self.get_f = self._get, self._get_f
        self.set_data, self.set_f = self._set, self._set_f
        self.arb_fn = self._arb_fn = ffi.addressof(lib, "pmSpaceArbiterIteratorFuncBatched")
        self.ptr = self._ptr = self.space._space

    def get_bodies(self) -> np.ndarray:
        """Every body's ``(angle, x, y, vx, vy, w)``, pymunk's native order."""
        return self._read("_get", BODY_FIELDS, self.bodies)

    def _read(self, name: str, fields: Any, out: np.ndarray) -> np.ndarray:
        """Every body's ``fields`` into ``out`` through the struct ``name`` (``_get``,
        ``_vel``) and its float array (``name + "_f"``), or through ``pymunk.batch``."""
        if self.fast:
            getattr(self, name + "_f").num = 0
            self._each_body(self._ptr, self._get_fn, getattr(self, name))
            return out
        buf = getattr(self, name + "_buf")
        buf.clear()
        pymunk.batch.get_space_bodies(self.space, fields, buf)
        return np.frombuffer(buf.float_buf()).reshape(out.shape)

    def set_velocities(self) -> None:
        """Every body's velocity from :attr:`velocities` ``(vx, vy, w)``, native order."""
        if self.fast:
            self._set_f.num = 0
            self._each_body(self._ptr, self._set_fn, self._set)
        else:
            pymunk.batch.set_space_bodies(self.space, VEL_FIELDS, self._set_buf)

    def set_drive(self) -> None:
        """Every body's velocity and force from :attr:`drive`, native order."""
        if self.fast:
            self._drv_f.num = 0
            self._each_body(self._ptr, self._set_fn, self._drv)
        else:
            self._drive_buf.set_float_buf(self.drive)
            pymunk.batch.set_space_bodies(self.space, DRIVE_FIELDS, self._drive_buf)

    def get_velocities(self) -> np.ndarray:
        """Every body's ``(vx, vy, w)``, native order."""
        return self._read("_vel", VEL_FIELDS, self.body_velocities)

    def set_forces(self) -> None:
        """Every body's force and torque from :attr:`forces` ``(fx, fy, torque)``, native
        order."""
        if self.fast:
            self._frc_f.num = 0
            self._each_body(self._ptr, self._set_fn, self._frc)
        else:
            self._force_buf.set_float_buf(self.forces)
            pymunk.batch.set_space_bodies(self.space, FORCE_FIELDS, self._force_buf)

    def get_arbiters(self) -> tuple[np.ndarray, np.ndarray, int]:
        """The space's arbiters: int rows ``(body A id, body B id, first contact, contact
        count)``, float rows ``(point A x, y, point B x, y)`` and how many rows are valid."""
        if self._growable is not None:
            ffi, data, fa, ia = self._growable
            fa.num = 0
            ia.num = 0
            self._each_arbiter(self._ptr, self._arb_fn, data)
            rows = ia.num >> 2
            ints = np.frombuffer(ffi.buffer(ia.arr, 8 * 4 * rows), dtype=np.int64)
            floats = np.frombuffer(ffi.buffer(fa.arr, 8 * 4 * rows), dtype=np.float64)
            return ints.reshape(rows, 4), floats.reshape(rows, 4), rows
        if self.fast:
            self._arb_f.num = 0
            self._arb_i.num = 0
            self._each_arbiter(self._ptr, self._arb_fn, self._arb)
            rows = self._arb_i.num >> 2
            self._arb_f.num = 0  # every read of buffer 0 starts empty (see Simulation.step)
            self._arb_i.num = 0
            pairs = self.pairs
            return (self.arb_ints[0, :4 * pairs].reshape(pairs, 4),
                    self.arb_floats[0, :4 * pairs].reshape(pairs, 4), rows)
        buf = self._arb_buf
        buf.clear()
        pymunk.batch.get_space_arbiters(self.space, ARB_FIELDS, buf)
        ints = np.frombuffer(buf.int_buf(), dtype=np.int64).reshape(-1, 4)
        return ints, np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, 4), len(ints)
