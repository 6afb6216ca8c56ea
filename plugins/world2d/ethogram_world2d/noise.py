"""Counter-based sensor noise: the same draw whichever path computes a reading.

Sensor noise is a pure function of ``(key, step, slot)``: a per-robot, per-sensor key derived
from the world's seed, the world's step counter and a slot number inside the sensor. The
batched numba path (:mod:`ethogram_world2d._kernels`) and the plain per-sensor reference path
(``Sensor.read``) therefore draw *the same* noise for the same reading, in any order and
without sharing a generator — which is what lets the tests hold the fast path to the
reference even with noise switched on, and makes a reading reproducible on its own.

Rejected: one ``numpy.random.Generator`` per sensor (every sensor would cost a numpy call per
step, more than the arithmetic — see DESIGN.md performance notes — and the two paths would
consume it differently), and one world generator for all rays (reference and fast paths would
draw in different orders).

The mixer is SplitMix64 (Steele, Lea & Flood 2014), uniform floats take its top 53 bits,
normals are Box-Muller pairs.
"""

from __future__ import annotations

import math
import zlib

__all__ = ["mix64", "uniform", "normal", "derive_key", "GAUSS_BASE", "UNIFORM_BASE"]

MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
M1 = 0xBF58476D1CE4E5B9
M2 = 0x94D049BB133111EB
#: slots ``2g`` and ``2g + 1`` feed normal number ``g``; uniform number ``u`` uses
#: ``UNIFORM_BASE + u``, so the two families never share a slot
GAUSS_BASE = 0
UNIFORM_BASE = 1 << 19
_SCALE = 2.0**-53


def mix64(z: int) -> int:
    """SplitMix64's finaliser: a bijective scramble of 64-bit integers."""
    z = (z + GOLDEN) & MASK
    z = ((z ^ (z >> 30)) * M1) & MASK
    z = ((z ^ (z >> 27)) * M2) & MASK
    return z ^ (z >> 31)


def _raw(key: int, step: int, slot: int) -> float:
    return (mix64(key ^ mix64(((step << 20) + slot) & MASK)) >> 11) * _SCALE


def uniform(key: int, step: int, u: int) -> float:
    """Uniform number ``u`` in [0, 1) of sensor ``key`` at ``step``."""
    return _raw(key, step, UNIFORM_BASE + u)


def normal(key: int, step: int, g: int) -> float:
    """Standard normal number ``g`` of sensor ``key`` at ``step`` (Box-Muller)."""
    u1 = _raw(key, step, 2 * g)
    u2 = _raw(key, step, 2 * g + 1)
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


def derive_key(seed: int, robot: int, sensor_key: str) -> int:
    """The noise key of sensor ``sensor_key`` on robot number ``robot`` for a world seed.

    A 63-bit key, so that it fits numba's signed integers as well as unsigned ones.
    """
    z = mix64((seed & MASK) ^ mix64(robot + 1))
    return mix64(z ^ zlib.crc32(sensor_key.encode())) >> 1
