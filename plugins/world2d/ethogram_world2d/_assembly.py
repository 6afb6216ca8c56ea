"""Building a simulation's pymunk space from its arena and robots, one kind of part at a time.

A reset builds the space from scratch (so no solver cache survives from one episode to the
next): the enclosing walls and the obstacles on the static body, then one dynamic body per
robot and per block, and, for the reference physics profile, the joints that drive the robots
and hold the blocks on the floor (:mod:`ethogram_world2d.physics`). Every shape is recorded
twice, in pymunk and in a :class:`~ethogram_world2d.geometry.GeometryBuilder`, so that the
compiled kernels see the same shapes as pymunk's reference queries. Split out of the
simulation, step by named step as PettingZoo's pistonball builds its scene with ``add_*``
methods, because the builder was the longest method of the world.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import pymunk

from ethogram_world2d.arena import Arena, Shape
from ethogram_world2d.geometry import Geometry, GeometryBuilder, counter_clockwise
from ethogram_world2d.physics import HASH_CELL_ROBOTS, HASH_CELLS_PER_SHAPE, Physics

if TYPE_CHECKING:  # annotations only
    from ethogram import Pose

__all__ = ["SpaceBuilder", "GRAVITY", "STATIC", "ROBOT", "BLOCK", "LOW_PART_CATEGORY"]

#: m/s^2, for Coulomb floor friction of blocks
GRAVITY = 9.81
#: pymunk collision types
STATIC, ROBOT, BLOCK = 1, 2, 3
#: pymunk shape category of a body's low parts (:attr:`DriveBody.low_parts`): they collide
#: with everything, but sensor rays (the reference queries) leave them out
LOW_PART_CATEGORY = 0b10


class SpaceBuilder:
    """Builds one reset's space; :meth:`build` runs the steps and returns it.

    Robots take body slots ``0 .. R-1`` and blocks ``R .. R+B-1``, in the order the kernels and
    the batched reads use. After :meth:`build`, each robot record (the simulation's
    ``_Robot``) has its ``pm_body``, ``control`` (``None`` under the force drive) and
    ``shape``, and :attr:`blocks`, :attr:`caps` and :attr:`geometry` are filled.

    Args:
        arena: the layout.
        robots: the simulation's robot records (their ``params`` are read, their pymunk
            fields written).
        starts: each robot's start pose this episode.
        physics: the physics profile.
    """

    def __init__(self, arena: Arena, robots: Sequence[Any], starts: Sequence[Pose],
                 physics: Physics) -> None:
        self.arena = arena
        self.robots = robots
        self.starts = starts
        self.physics = physics
        self.joints = physics.drive == "joints"
        self.space = pymunk.Space()
        self.geom = GeometryBuilder()
        #: the blocks' pymunk bodies, in arena order
        self.blocks: list[pymunk.Body] = []
        #: per body slot: (mass, moment, force cap, torque cap) -- the force drive's
        self.caps: list[tuple[float, float, float, float]] = []
        self.geometry: Geometry | None = None

    def build(self) -> pymunk.Space:
        """The space with every part added (:attr:`geometry` then holds the kernel arrays)."""
        space = self.space
        space.gravity = (0.0, 0.0)
        space.collision_slop = 0.0005  # metres: pymunk's default (0.1) is meant for pixels
        space.iterations = self.physics.iterations
        if self.physics.index == "hash":
            self.use_hash()
        self.add_walls()
        self.add_obstacles()
        for i in range(len(self.robots)):
            self.add_robot(i)
        for j in range(len(self.arena.blocks)):
            self.add_block(j)
        arena = self.arena
        self.geometry = self.geom.build(len(self.robots) + len(arena.blocks),
                                        (arena.width, arena.height, arena.walls))
        return space

    def use_hash(self) -> None:
        """Index the shapes by a spatial hash sized for the robots (physics.py)."""
        radii = [r.params.radius for r in self.robots]
        cell = HASH_CELL_ROBOTS * 2.0 * (sum(radii) / len(radii) if radii else 0.2)
        arena = self.arena
        shapes = len(self.robots) + len(arena.blocks) + len(arena.obstacles) + 4
        self.space.use_spatial_hash(cell, HASH_CELLS_PER_SHAPE * shapes)

    def add_static(self, shape_def: Shape, wall: bool) -> None:
        """A wall or obstacle on the static body (the kernels code a wall's owner -3)."""
        static = self.space.static_body
        if shape_def.kind == "circle":
            shp = pymunk.Circle(static, shape_def.radius, (shape_def.x, shape_def.y))
            self.geom.circle(-1, (shape_def.x, shape_def.y, shape_def.radius))
        else:
            verts = shape_def.vertices()
            shp = pymunk.Poly(static, verts)
            self.geom.polygon(-3 if wall else -1, verts)
        shp.friction = 0.5
        shp.elasticity = 0.0
        shp.collision_type = STATIC
        self.space.add(shp)

    def add_walls(self) -> None:
        """The four walls around ``0..width x 0..height``, when the arena has walls."""
        arena = self.arena
        if not arena.walls:
            return
        t, w, h = arena.wall_thickness, arena.width, arena.height
        for x, y, bw, bh in ((w / 2, -t / 2, w + 2 * t, t), (w / 2, h + t / 2, w + 2 * t, t),
                             (-t / 2, h / 2, t, h), (w + t / 2, h / 2, t, h)):
            self.add_static(Shape("box", x, y, w=bw, h=bh), wall=True)

    def add_obstacles(self) -> None:
        """The arena's static obstacles."""
        for ob in self.arena.obstacles:
            self.add_static(ob.shape, wall=False)

    def add_robot(self, i: int) -> None:
        """Robot ``i``'s body, its shape and low parts and, with joints, its control body."""
        space = self.space
        r = self.robots[i]
        p = r.params
        if p.footprint:
            verts = counter_clockwise(p.footprint)
            moment = pymunk.moment_for_poly(p.mass, verts)
        else:
            verts = ()
            moment = pymunk.moment_for_circle(p.mass, 0.0, p.radius)
        start = self.starts[i]
        b = pymunk.Body(p.mass, moment)
        b.position = (start.x, start.y)
        b.angle = start.theta
        shp = pymunk.Poly(b, verts) if verts else pymunk.Circle(b, p.radius)
        if verts:
            self.geom.polygon(i, verts)
        else:
            self.geom.circle(i, (0.0, 0.0, p.radius))
        shp.friction = 0.3
        shp.elasticity = 0.0
        shp.collision_type = ROBOT
        shp.filter = pymunk.ShapeFilter(group=i + 1)
        space.add(b, shp)
        control = None
        if self.joints:  # the reference drive (else the force drive: physics.py)
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = b.position
            pivot = pymunk.PivotJoint(control, b, (0, 0), (0, 0))
            pivot.max_bias = 0.0
            pivot.max_force = p.motor_force
            gear = pymunk.GearJoint(control, b, 0.0, 1.0)
            gear.max_bias = 0.0
            gear.max_force = p.motor_torque
            space.add(control, pivot, gear)
        self.caps.append((p.mass, b.moment, p.motor_force, p.motor_torque))
        for part in p.low_parts:
            low = pymunk.Poly(b, counter_clockwise(part))
            low.friction = shp.friction
            low.elasticity = 0.0
            low.collision_type = ROBOT
            low.filter = pymunk.ShapeFilter(group=i + 1, categories=LOW_PART_CATEGORY)
            space.add(low)
        r.pm_body, r.control, r.shape = b, control, shp

    def add_block(self, j: int) -> None:
        """Block ``j``'s body and shape and, with joints, its floor friction joints."""
        space = self.space
        blk = self.arena.blocks[j]
        owner = len(self.robots) + j
        sd = blk.shape
        if sd.kind == "circle":
            moment = pymunk.moment_for_circle(blk.mass, 0.0, sd.radius)
            b = pymunk.Body(blk.mass, moment)
            shp = pymunk.Circle(b, sd.radius)
            self.geom.circle(owner, (0.0, 0.0, sd.radius))
            grip = sd.radius
        else:
            verts = counter_clockwise(sd.local_vertices())
            b = pymunk.Body(blk.mass, pymunk.moment_for_poly(blk.mass, verts))
            shp = pymunk.Poly(b, verts)
            self.geom.polygon(owner, verts)
            grip = math.sqrt(sd.area / math.pi)
        b.position = (sd.x, sd.y)
        b.angle = sd.theta
        shp.friction = 0.5
        shp.elasticity = 0.0
        shp.collision_type = BLOCK
        friction = blk.friction * blk.mass * GRAVITY
        torque = friction * grip * 2.0 / 3.0  # a uniform disc's friction torque
        space.add(b, shp)
        if self.joints:
            static = space.static_body
            pivot = pymunk.PivotJoint(static, b, (0, 0), (0, 0))
            pivot.max_bias = 0.0
            pivot.max_force = friction
            gear = pymunk.GearJoint(static, b, 0.0, 1.0)
            gear.max_bias = 0.0
            gear.max_force = torque
            space.add(pivot, gear)
        self.caps.append((blk.mass, b.moment, friction, torque))
        self.blocks.append(b)
