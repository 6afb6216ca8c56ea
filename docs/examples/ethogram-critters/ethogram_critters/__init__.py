"""ethogram-critters: a small third-party plugin, written from ethogram's docs alone.

It adds one of each component kind and runs in the foraging scene beside the shipped robots:

* body ``critter`` — a round 24 cm robot with a ring of five infrared sensors (``ir``) and a
  bumper (``bump``);
* sensor ``whisker`` — touch whiskers: 1 while something is within ``length`` of a whisker;
  a robot spec attaches it to any body with ``[sensors.<key>]``;
* behaviors ``critter_wander`` (task: forward, a new heading now and then) and
  ``critter_avoid`` (maintenance: turn away from what the IR ring or a whisker feels);
* arbiter ``first_active`` — fixed priority in the robot spec's ``priority``, recording who it
  suppressed;
* arena ``critter-pen`` and robot spec ``critter-wanderer``.
"""

from pathlib import Path

from ethogram_critters.arbiter import FirstActive
from ethogram_critters.behaviors import CritterAvoid, CritterWander
from ethogram_critters.body import CritterBody
from ethogram_critters.sensor import Whisker

__all__ = ["CritterBody", "Whisker", "CritterWander", "CritterAvoid", "FirstActive",
           "DATA"]

#: the arena and robot spec files this plugin registers
DATA = Path(__file__).parent / "data"
