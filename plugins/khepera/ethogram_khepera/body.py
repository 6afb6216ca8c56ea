"""The Khepera robot (K-Team, EPFL) as P1 simulates it.

Davesne & Barret (1999, sec. 3.1): "a circular shape featuring 55 mm in diameter", eight
infrared sensors s1..s8 "allowing the measurement of distances in a short range from about
1 cm to 5 cm" with values "from 0 (no obstacle found) to 1024 (an obstacle is very near)",
and wheel commands ls1, ls2 "from -10 to 10, corresponding to a maximal speed of about
40 mm/s". Wheel base and mass are the real Khepera's (K-Team user manual: 53 mm between the
wheels, about 70 g). Sensor angles follow the K-Team layout of the Khepera's IR ring with P1's
numbering (Fig. 5): s1..s6 from the left side round the front to the right side, s7 / s8 at
the back.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import ClassVar

import attrs

from ethogram import Command, Sensor
from ethogram_world2d import ContactSensor, DriveBody, GoalBearingSensor, InfraredSensor

__all__ = [
    "KheperaBody",
    "KHEPERA_RADIUS",
    "KHEPERA_SPEED_UNIT",
    "KHEPERA_MAX_UNITS",
    "KHEPERA_IR_ANGLES",
    "KHEPERA_IR_MOUNTS",
    "units_to_command",
]

#: metres: 55 mm diameter (Davesne & Barret 1999, sec. 3.1)
KHEPERA_RADIUS = 0.0275
#: metres between the wheels (K-Team Khepera user manual)
KHEPERA_WHEEL_BASE = 0.053
#: wheel commands run from -10 to 10 (Davesne & Barret 1999, sec. 3.1)
KHEPERA_MAX_UNITS = 10
#: m/s per command unit: 10 units is "a maximal speed of about 40 mm/s" (sec. 3.1)
KHEPERA_SPEED_UNIT = 0.040 / KHEPERA_MAX_UNITS
#: kilograms (K-Team: about 70 g)
KHEPERA_MASS = 0.07

#: (position on the rim, axis) of s1..s8, degrees counter-clockwise from the heading:
#: s1 left side, s2 front-left diagonal, s3 / s4 the two front sensors (10 degrees either side
#: of the nose, both looking straight ahead), s5 front-right diagonal, s6 right side,
#: s7 / s8 rear right / rear left, looking backwards.
KHEPERA_IR_ANGLES = (
    (90.0, 90.0), (45.0, 45.0), (10.0, 0.0), (-10.0, 0.0),
    (-45.0, -45.0), (-90.0, -90.0), (-160.0, 180.0), (160.0, 180.0),
)
#: ``(x, y, axis)`` of s1..s8 in the body frame, metres and radians
KHEPERA_IR_MOUNTS = tuple(
    (KHEPERA_RADIUS * math.cos(math.radians(p)), KHEPERA_RADIUS * math.sin(math.radians(p)),
     math.radians(a))
    for p, a in KHEPERA_IR_ANGLES)


def units_to_command(ls1: float, ls2: float) -> Command:
    """P1's wheel units (ls1 = left, ls2 = right, -10..10) as a kernel command in m/s."""
    return Command(ls1 * KHEPERA_SPEED_UNIT, ls2 * KHEPERA_SPEED_UNIT)


@attrs.define(kw_only=True)
class KheperaBody(DriveBody):
    """Khepera: 55 mm, 8 IR sensors (``ir``), a bumper (``bump``), the goal bearing (``goal``).

    Observation keys:
        ir: ``float32[8]``, s1..s8 in 0..1023 (see :class:`~ethogram_world2d.InfraredSensor`).
        bump: 1 when the robot touches something (P1's BUMP signal).
        goal: ``(alpha, distance)`` to the arena's goal region (``(0, inf)`` without one).
    """

    name: ClassVar[str] = "khepera"
    #: P1's basic behaviors B1..B5 (Table 1), offered as actions with ``action_type="behavior"``
    repertoire: ClassVar[tuple[str, ...]] = (
        "khepera_move_forward", "khepera_move_right", "khepera_move_left",
        "khepera_turn_right", "khepera_turn_left")

    radius: float = KHEPERA_RADIUS
    wheel_base: float = KHEPERA_WHEEL_BASE
    max_wheel_speed: float = KHEPERA_MAX_UNITS * KHEPERA_SPEED_UNIT
    mass: float = KHEPERA_MASS
    wheel_noise: float = 0.05
    color: tuple[int, int, int] = (60, 120, 60)
    #: IR noise, relative to the reading (Michel's simulator reproduces noisy sensors, sec. 3.1)
    ir_noise: float = 0.1
    #: IR noise added to every reading, counts
    ir_noise_abs: float = 2.0
    #: the region whose bearing ``goal`` reads
    goal: str = "goal"

    def make_sensors(self) -> Mapping[str, Sensor]:
        return {
            "ir": InfraredSensor(mounts=KHEPERA_IR_MOUNTS, noise_rel=self.ir_noise,
                                 noise_abs=self.ir_noise_abs),
            "bump": ContactSensor(),
            "goal": GoalBearingSensor(goal=self.goal),
        }
