"""Physics profiles: how a world's pymunk space drives its robots and finds its contacts.

Two profiles, chosen per world (``World(arena, physics=...)``) or per arena (the ``physics``
key of the ``[arena]`` table; the swarm arenas name ``"swarm"``):

* ``"reference"`` (the default; the papers' scale) — each robot is dragged by a kinematic
  *control body* through a pivot joint and a gear joint whose forces are capped at the motors'
  force and torque, each block rests on the floor through the same kind of joints to the
  static body, capped at Coulomb friction; shapes are indexed by Chipmunk's bounding-box tree.
* ``"swarm"`` — the same caps applied as **forces**: before each sub-step every robot gets the
  force, capped at its motor force (and torque), that brings it to its commanded velocity in
  that sub-step, and every block the friction force, capped at ``mu m g``, that stops it; no
  control bodies, no joints. Shapes are indexed by a spatial hash.

**Why a second profile.** Profiled at 10,000 R1 robots (one per m²), three quarters of
Chipmunk's step was the solver applying the 20,000 drive joints 15 times per sub-step
(``applyImpulse`` and its loop); the broad phase was a few per cent. The joints are needed
only while a robot touches something — a free robot's joints reach their target in the first
iteration and apply nothing after — so the force drive gives the same motion to a robot that
touches nothing (bit for bit: the force is ``m (v_target - v) / dt`` with ``v`` already at
the target, that is zero) and leaves the solver only the contacts. Where they differ: joints
and contacts are solved together, iteratively, inside a sub-step; forces act before the
contacts are solved, so the contacts always have the last word (a robot still cannot push
into a wall; a pushed block's friction acts on its velocity of the sub-step before, so it
slides a little further) — measured in ``tests/test_physics.py``.

**Why a spatial hash there.** pymunk's documentation: the hash "can be much faster when you
have a very large number (1000s) of objects that are all the same size" and needs its cell
size tuned, the average shape size being a good start, and about ten cells per object. A swarm
is that case; measured at 10,000 R1s, the hash with 1 m cells halved the step against the
tree (:data:`HASH_CELL_ROBOTS` below), while at ten robots the tree is as fast and needs no
tuning — so the reference profile keeps it.

**What was measured and left out.** Fewer solver iterations (with joints, each of the 15
costs about 3 ms per sub-step at 10,000 robots; with forces, the solver has only the contacts
and the 15 iterations cost little), and sleeping of idle blocks: Chipmunk moves a sleeping
body out of its body array, which changes the native order every batched read and write
relies on, and pymunk's batched setters wake every body they touch — so sleeping would need
per-body calls, which cost more than they save.
"""

from __future__ import annotations

import attrs

__all__ = ["Physics", "PROFILES", "resolve", "DRIVES", "INDEXES"]

#: how the robots are driven and the blocks held: force-capped joints or capped forces
DRIVES = ("joints", "forces")
#: Chipmunk's spatial index of the shapes: the bounding-box tree or a spatial hash
INDEXES = ("tree", "hash")
#: hash cell side in robot diameters (the mean over the world's robots); measured at 10,000
#: R1s (diameter 0.36 m): 2.8 diameters (1.0 m) against 1.7 (0.6 m) and 4.2 (1.5 m)
HASH_CELL_ROBOTS = 2.8
#: hash cells per shape (pymunk's advice: about ten per object)
HASH_CELLS_PER_SHAPE = 10


@attrs.frozen
class Physics:
    """How a world's space is built and stepped (see the module docstring)."""

    #: profile name, as written in an arena file
    name: str = "reference"
    #: ``"joints"`` or ``"forces"`` (:data:`DRIVES`)
    drive: str = attrs.field(default="joints", validator=attrs.validators.in_(DRIVES))
    #: ``"tree"`` or ``"hash"`` (:data:`INDEXES`)
    index: str = attrs.field(default="tree", validator=attrs.validators.in_(INDEXES))
    #: solver iterations per sub-step (Chipmunk's default is 10)
    iterations: int = 15


#: the named profiles
PROFILES: dict[str, Physics] = {
    "reference": Physics(),
    "swarm": Physics(name="swarm", drive="forces", index="hash"),
}


def resolve(physics: str | Physics | None, arena_default: str = "reference") -> Physics:
    """The profile a world uses: ``physics`` (a name or a :class:`Physics`), else the arena's.

    Raises:
        ValueError: for an unknown profile name.
    """
    if isinstance(physics, Physics):
        return physics
    name = arena_default if physics is None else physics
    try:
        return PROFILES[name]
    except KeyError:
        raise ValueError(f"physics: unknown profile {name!r}; use one of: "
                         f"{', '.join(PROFILES)}") from None
