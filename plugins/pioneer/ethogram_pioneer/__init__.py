"""pioneer — the Pioneer I body of Michaud & Mataric (1998): 7 sonars, colour camera, latency."""

from __future__ import annotations

from ethogram_pioneer.body import (
    FREEZE_DURATION,
    PIONEER_CRADLE,
    PIONEER_FOOTPRINT,
    PIONEER_SONAR_ANGLES,
    PIONEER_SONAR_MOUNTS,
    SENSE_ACT_DELAY,
    PioneerBody,
)

__all__ = [
    "FREEZE_DURATION",
    "PIONEER_CRADLE",
    "PIONEER_FOOTPRINT",
    "PIONEER_SONAR_ANGLES",
    "PIONEER_SONAR_MOUNTS",
    "SENSE_ACT_DELAY",
    "PioneerBody",
]
