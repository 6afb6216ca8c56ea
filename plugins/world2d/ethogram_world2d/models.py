"""Sensor response models as plain scalar functions.

They are written once, in plain Python, and used twice: by the per-sensor reference path
(:meth:`ethogram.Sensor.read`) as they are, and by the batched path compiled with numba
(:mod:`ethogram_world2d._kernels` wraps them in ``numba.njit``). One source of truth means the
two paths cannot drift apart. Keep them scalar, branchy and free of Python objects.
"""

from __future__ import annotations

import math

__all__ = ["ir_response", "sonar_response", "wrap_angle"]


def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def ir_response(d: float, d_min: float, d_max: float, v_max: float, noise_rel: float,
                noise_abs: float, z: float) -> float:
    """An infrared proximity reading from the distance ``d`` (metres) to the nearest surface.

    Saturates at ``v_max`` closer than ``d_min``, reads 0 beyond ``d_max``, and in between
    follows the inverse-distance law of reflected light intensity, normalised so that the two
    ends meet (Davesne & Barret 1999, sec. 3.1: "from about 1 cm to 5 cm", 0 .. 1023 for the
    Khepera). Noise is Gaussian with a standard deviation of ``noise_rel * value + noise_abs``
    (``z`` is the standard normal draw); the result is rounded to the integer counts the
    robot's A/D converter returns and clipped to ``0 .. v_max``.
    """
    if d <= d_min:
        v = v_max
    elif d >= d_max:
        v = 0.0
    else:
        v = v_max * (1.0 / d - 1.0 / d_max) / (1.0 / d_min - 1.0 / d_max)
    v = v + z * (noise_rel * v + noise_abs)
    if v < 0.0:
        v = 0.0
    elif v > v_max:
        v = v_max
    return math.floor(v + 0.5)


def sonar_response(d: float, hit: bool, r_min: float, r_max: float, noise_sd: float,
                   miss_prob: float, z: float, u: float) -> float:
    """A sonar range (metres) from the distance ``d`` to the nearest echo in the beam.

    No surface within range, or a missed echo (probability ``miss_prob``, drawn with the
    uniform ``u``), reads ``r_max``: the sensor waited for an echo that never came. Otherwise
    the range gets Gaussian noise of standard deviation ``noise_sd`` (``z``) and is clipped to
    ``r_min .. r_max`` (the transducer's blanking distance and timeout).
    """
    if not hit or u < miss_prob:
        return r_max
    r = d + noise_sd * z
    if r < r_min:
        r = r_min
    elif r > r_max:
        r = r_max
    return r
