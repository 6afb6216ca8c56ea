"""foraging — P2's multi-robot foraging scene (``foraging_v0``) and the Pioneer's repertoire.

``from ethogram_foraging import foraging_v0`` gives the PettingZoo env; the behaviors are
kernel components registered by name; ``pioneer-forager`` is the robot spec wiring them as
Michaud & Mataric (1998, Fig. 3) did.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from ethogram_foraging import foraging_v0
from ethogram_foraging._memory import SINCE_DROP_MAX, BlockMemory
from ethogram_foraging.behaviors import (
    FOLLOW_SIDE_DURATION,
    FORAGER_BEHAVIORS,
    FORAGER_LAYERS,
    REST_DURATION,
    SEARCH_DELAY,
    TURN_RANDOMLY_DURATION,
    Avoidance,
    DropBlock,
    FollowSide,
    Homing,
    Rest,
    SearchingBlock,
    TurnRandomly,
    VelocityControl,
    example_pioneer_observations,
)

__all__ = [
    "foraging_v0",
    "BlockMemory",
    "SINCE_DROP_MAX",
    "SearchingBlock",
    "Homing",
    "DropBlock",
    "VelocityControl",
    "Avoidance",
    "FollowSide",
    "Rest",
    "TurnRandomly",
    "FORAGER_BEHAVIORS",
    "FORAGER_LAYERS",
    "SEARCH_DELAY",
    "REST_DURATION",
    "FOLLOW_SIDE_DURATION",
    "TURN_RANDOMLY_DURATION",
    "FORAGER_SPEC",
    "FORAGE_EXPERIMENT",
    "example_pioneer_observations",
]

_DATA = files("ethogram_foraging")
#: the robot spec ``pioneer-forager`` (registered through ``ethogram_register_robots``)
FORAGER_SPEC = Path(str(_DATA / "robots" / "pioneer-forager.toml"))
#: the experiment spec ``forage``: scene foraging, one Pioneer forager and three R1s
FORAGE_EXPERIMENT = Path(str(_DATA / "experiments" / "forage.toml"))
