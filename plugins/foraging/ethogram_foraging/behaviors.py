"""The Pioneer's foraging repertoire of Michaud & Mataric (1998, sec. 3, Fig. 3).

Eight behaviors in three kinds (P2 sec. 2 and 3):

* task-behaviors, triggered by pre-programmed conditions:
  :class:`SearchingBlock` (S; "activated when no block was being pushed by the robot and 10
  seconds after dropping a block at home"), :class:`Homing` (H; "activated when a block was
  being pushed"), :class:`DropBlock` (D; "activated when the robot got close enough to the home
  region") and :class:`VelocityControl` (V; "activated in both of these tasks to make the robot
  move");
* the maintenance-behavior :class:`Avoidance` (A; "normally activated except near home when
  the robot was carrying a block");
* alternative-behaviors, activated by a learner for a preset time: :class:`FollowSide`
  (F, 10 s), :class:`Rest` (R, 5 s) and :class:`TurnRandomly` (T, 10 s).

They read the Pioneer's observation as the ``foraging_v0`` scene gives it: ``sonar``
(``float32[7]``, metres, left side, the five front transducers left to right, right side),
``camera`` (``float32[2, 4]``: rows *block* and *home*, each ``(seen, bearing, distance,
width)``, bearing counter-clockwise positive), ``bump``, and the robot's internal state
variables ``block_in_front`` (0/1) and ``since_drop`` (``float32[1]``, seconds since the last
drop at home). P2's Pioneer had no gripper and "had to use an internal state variable to
maintain the presence or absence of the block in front of the robot" (sec. 3); the scene keeps
that variable from the robot's own camera readings and commands (see
:mod:`ethogram_foraging._memory`), so the behaviors stay pure functions of their observation
plus their own small manoeuvre state.

The subsumption wiring of Fig. 3 is the robot spec ``pioneer-forager`` (layers, highest first:
``drop_block, rest, avoidance, follow_side, searching_block, homing, turn_randomly,
velocity_control``): Follow-side may subsume Homing and Searching-block, Turn-randomly may not
(sec. 3), Avoidance subsumes the task-behaviors. P2's behaviors set velocity and rotation on
separate channels ("the behaviors control the velocity and the rotation of the robot"); the
kernel gives one behavior the whole wheel command, so a behavior that in P2 owns only one
channel carries the other channel's rule with it — Rest stops the translation but still turns
away from a close obstacle, which is what makes "Rest in front of a wall" rotate the robot
more than Avoidance alone (sec. 4.1). Every such choice is listed in the plugin README.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram import Behavior, BehaviorKind, Command
from ethogram.batch import BehaviorBatch, same_parameters
from ethogram.params import quantity

__all__ = [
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
    "example_pioneer_observations",
]

#: seconds after a drop before Searching-block is activated again (P2 sec. 3)
SEARCH_DELAY = 10.0
#: preset activation times of the alternative-behaviors, seconds (P2 sec. 3)
REST_DURATION = 5.0
FOLLOW_SIDE_DURATION = 10.0
TURN_RANDOMLY_DURATION = 10.0
#: the Pioneer's wheel base, metres (``ethogram_pioneer.PioneerBody.wheel_base``)
WHEEL_BASE = 0.33

#: sonar indices (``ethogram_pioneer.PIONEER_SONAR_ANGLES``)
LEFT, LEFT_DIAG, LEFT_FRONT, FRONT, RIGHT_FRONT, RIGHT_DIAG, RIGHT = range(7)
#: camera rows
BLOCK, HOME = 0, 1
#: metres: a diagonal sonar echo this near while pushing comes from the block on the nose
NOSE_ECHO = 0.22


def _drive(v: float, w: float, base: float = WHEEL_BASE) -> Command:
    """Wheel speeds for forward speed ``v`` (m/s) and turn rate ``w`` (rad/s, CCW positive)."""
    half = w * base / 2.0
    return Command(v - half, v + half)


def _clip(x: float, limit: float) -> float:
    return limit if x > limit else -limit if x < -limit else x


def _batched(name: str, behaviors: Sequence[Behavior]) -> BehaviorBatch | None:
    """:mod:`ethogram_foraging._batched`'s ``name`` over ``behaviors`` of equal parameters."""
    from ethogram_foraging import _batched

    return getattr(_batched, name)(behaviors) if same_parameters(behaviors) else None


def _block_ahead(camera: Any, distance: float, bearing: float) -> bool:
    """Whether the camera sees a block nearer than ``distance`` within ``bearing`` of the axis
    (the front sonars then echo off the block, not off an obstacle)."""
    row = camera[BLOCK]
    return row[0] > 0.5 and row[2] < distance and -bearing < row[1] < bearing


def _home_near(camera: Any, distance: float) -> bool:
    row = camera[HOME]
    return row[0] > 0.5 and row[2] < distance


@attrs.define(slots=True)
class _Clearance:
    """Sonar thresholds shared by the behaviors that keep the robot off obstacles."""

    #: metres below which a front transducer (0, +-15 degrees) reports an obstacle
    front: float = quantity(0.45, "m")
    #: metres below which a diagonal transducer (+-30 degrees) reports an obstacle
    diagonal: float = quantity(0.35, "m")
    #: metres below which a side transducer (+-90 degrees) reports an obstacle
    side: float = quantity(0.18, "m")
    #: the diagonal threshold while a block is on (or right before) the nose: lower, so that
    #: the robot may take a block from beside a wall
    masked_diagonal: float = quantity(0.26, "m")

    def sides(self, s: list[float], mask_front: bool) -> tuple[bool, bool, bool]:
        """``(front, left, right)``: which way obstacles are close. With ``mask_front`` (a block
        on the nose) the front transducers are ignored, and so is a diagonal echo nearer than
        :data:`NOSE_ECHO` (the pushed block drifting to a corner of the nose)."""
        if mask_front:
            near = NOSE_ECHO
            diagonal = self.masked_diagonal
            left = s[LEFT] < self.side or near < s[LEFT_DIAG] < diagonal
            right = s[RIGHT] < self.side or near < s[RIGHT_DIAG] < diagonal
            return False, left, right
        front = s[LEFT_FRONT] < self.front or s[FRONT] < self.front or s[RIGHT_FRONT] < self.front
        left = s[LEFT] < self.side or s[LEFT_DIAG] < self.diagonal
        right = s[RIGHT] < self.side or s[RIGHT_DIAG] < self.diagonal
        return front, left, right


def _away(s: list[float], mask_front: bool, rng: np.random.Generator | None = None,
          tie: float = 0.0) -> float:
    """+1 to turn left (counter-clockwise), -1 to turn right: towards the more open side; a
    random side when the two differ by less than ``tie`` metres."""
    if mask_front:
        left = min(s[LEFT], s[LEFT_DIAG])
        right = min(s[RIGHT], s[RIGHT_DIAG])
    else:
        left = min(s[LEFT], s[LEFT_DIAG], s[LEFT_FRONT])
        right = min(s[RIGHT], s[RIGHT_DIAG], s[RIGHT_FRONT])
    if rng is not None and abs(left - right) < tie:
        return 1.0 if rng.random() < 0.5 else -1.0
    return 1.0 if left >= right else -1.0


# --- task-behaviors ---------------------------------------------------------------------------


@attrs.define
class SearchingBlock(Behavior):
    """Go to a block the camera sees (the Searching task, P2 sec. 3).

    Active when no block is pushed and at least :data:`SEARCH_DELAY` seconds after the last
    drop; has an output only while a block is in view (otherwise Velocity-control moves the
    robot and the trace shows ``V``). Steering is proportional to the block's bearing; the robot
    slows down when the block is near so as to meet it square.
    """

    name: ClassVar[str] = "searching_block"
    symbol: ClassVar[str] = "S"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "since_drop", "camera")

    #: seconds after a drop before searching resumes (P2 sec. 3)
    delay: float = quantity(SEARCH_DELAY, "s")
    #: forward speed while the block is far, and when it is nearer than ``near``, m/s
    speed: float = quantity(0.3, "m/s")
    approach_speed: float = quantity(0.15, "m/s")
    near: float = quantity(0.8, "m")
    #: turn rate per radian of bearing (1/s) and its cap (rad/s)
    gain: float = 1.8
    max_turn: float = quantity(1.2, "rad/s")

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        return not observation["block_in_front"] and float(observation["since_drop"][0]) >= self.delay

    def command(self, observation: Mapping[str, Any]) -> Command | None:
        row = observation["camera"][BLOCK]
        if row[0] < 0.5:
            return None
        bearing = float(row[1])
        v = self.speed if row[2] > self.near else self.approach_speed
        if abs(bearing) > 0.4:  # face it first, then drive
            v *= 0.3
        return _drive(v, _clip(self.gain * bearing, self.max_turn))

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[SearchingBlock]) -> BehaviorBatch | None:
        return _batched("SearchingBatch", behaviors)


@attrs.define
class Homing(Behavior):
    """Push the block towards home (the Homing task, P2 sec. 3).

    Active while a block is pushed. The Pioneer has no gripper: the block rides in its low
    front cradle (``ethogram_pioneer.PIONEER_CRADLE``), which holds it through turns of radius
    down to about 0.3 m (a flat nose loses it from about 0.2 rad/s). The turn rate has two
    terms: one towards the home cylinder (or, with home out of view, towards the side it was
    last seen on) and one that keeps the block centred, from the block's bearing in the camera.
    The second wins when the block drifts, so the robot turns home as fast as the block allows.

    A robot that has pushed for ``patience`` seconds without seeing home is pushing the block
    into a wall or a corner: it backs off for ``back_time`` seconds, which leaves the block
    (its internal state sees it recede) so that Searching-block approaches it again from
    another side.
    """

    name: ClassVar[str] = "homing"
    symbol: ClassVar[str] = "H"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "camera")

    #: pushing speed, m/s
    speed: float = quantity(0.25, "m/s")
    #: turn rate per radian of home bearing (1/s) and its cap (rad/s)
    gain: float = 1.0
    max_turn: float = quantity(0.5, "rad/s")
    #: turn rate while home is out of view, rad/s
    search_turn: float = quantity(0.2, "rad/s")
    #: turn rate per radian of block bearing (1/s): keeps the block on the nose
    block_gain: float = 2.5
    #: seconds of pushing without seeing home before backing off, seconds backing off, and
    #: seconds then turning in place (0: none; the direction is random)
    patience: float = quantity(20.0, "s")
    back_time: float = quantity(1.5, "s")
    back_speed: float = quantity(0.2, "m/s")
    turn_time: float = quantity(0.0, "s")
    turn_speed: float = quantity(0.25, "m/s")
    #: the robot's control period, seconds
    period: float = quantity(0.1, "s")
    _side: float = attrs.field(init=False, default=1.0)
    _block: float = attrs.field(init=False, default=0.0)
    _blind: int = attrs.field(init=False, default=0)
    _back: int = attrs.field(init=False, default=0)
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))

    # set up by __attrs_post_init__ from the parameters (fields, so that copies keep them)
    _patience: int = attrs.field(init=False, default=1, repr=False)
    _back_cycles: int = attrs.field(init=False, default=1, repr=False)
    _turn_cycles: int = attrs.field(init=False, default=0, repr=False)
    _reverse: Command = attrs.field(init=False, default=None, repr=False)
    _turns: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)
    _direction: float = attrs.field(init=False, default=1.0, repr=False)

    def __attrs_post_init__(self) -> None:
        if not self.period > 0:
            raise ValueError(f"period: must be positive, got {self.period}")
        self._patience = max(1, round(self.patience / self.period))
        self._back_cycles = max(1, round(self.back_time / self.period))
        self._turn_cycles = max(0, round(self.turn_time / self.period))
        self._reverse = Command(-self.back_speed, -self.back_speed)
        self._turns = {1.0: Command(-self.turn_speed, self.turn_speed),
                       -1.0: Command(self.turn_speed, -self.turn_speed)}
        self._direction = 1.0

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._side = 1.0
        self._block = 0.0
        self._blind = 0
        self._back = 0

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        if self._back > 0 and self._back <= self._turn_cycles:
            return True  # the turn after backing off runs to its end
        if not observation["block_in_front"]:
            self._blind = 0
            self._back = 0
            return False
        return True

    def command(self, observation: Mapping[str, Any]) -> Command:
        if self._back > 0:
            self._back -= 1
            if self._back < self._turn_cycles:
                return self._turns[self._direction]
            return self._reverse
        camera = observation["camera"]
        block = camera[BLOCK]
        if block[0] > 0.5:
            self._block = float(block[1])
        home = camera[HOME]
        if home[0] > 0.5:
            self._blind = 0
            bearing = float(home[1])
            self._side = 1.0 if bearing >= 0 else -1.0
            turn = _clip(self.gain * bearing, self.max_turn)
        else:
            self._blind += 1
            if self._blind >= self._patience:
                self._blind = 0
                self._back = self._back_cycles + self._turn_cycles - 1
                if self._turn_cycles:
                    self._direction = 1.0 if self._rng.random() < 0.5 else -1.0
                return self._reverse
            turn = self._side * self.search_turn
        return _drive(self.speed, _clip(turn + self.block_gain * self._block, 0.8))

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[Homing]) -> BehaviorBatch | None:
        return _batched("HomingBatch", behaviors)


@attrs.define
class DropBlock(Behavior):
    """Leave the block at home: push it in, back off, turn round (P2 sec. 3).

    Triggered when a block is pushed and home is seen nearer than ``distance``; the manoeuvre
    then runs to its end (``push_time`` forward, ``back_time`` backing up, ``turn_time`` turning
    in place), like the R1's escape. Backing off is what makes the robot's internal state lose
    the block (the camera sees it recede) and starts the 10 s before Searching-block resumes.
    """

    name: ClassVar[str] = "drop_block"
    symbol: ClassVar[str] = "D"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "camera")
    #: dropping the block ends the Homing task (P2 sec. 3): its use is Homing's
    task: ClassVar[str] = "H"

    #: home-cylinder distance (camera, metres) below which the block is dropped
    distance: float = quantity(0.75, "m")
    #: seconds pushing the block in, backing up, turning
    push_time: float = quantity(1.5, "s")
    back_time: float = quantity(2.0, "s")
    turn_time: float = quantity(2.0, "s")
    #: m/s: pushing, backing-up and turning wheel speeds
    push_speed: float = quantity(0.15, "m/s")
    back_speed: float = quantity(0.2, "m/s")
    turn_speed: float = quantity(0.25, "m/s")
    #: the robot's control period, seconds (the durations are counted in cycles of it)
    period: float = quantity(0.1, "s")
    _left: int = attrs.field(init=False, default=0)
    _direction: float = attrs.field(init=False, default=1.0)
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))

    # set up by __attrs_post_init__ from the parameters (fields, so that copies keep them)
    _turn_cycles: int = attrs.field(init=False, default=0, repr=False)
    _back_cycles: int = attrs.field(init=False, default=0, repr=False)
    _total: int = attrs.field(init=False, default=0, repr=False)
    _push: Command = attrs.field(init=False, default=None, repr=False)
    _back: Command = attrs.field(init=False, default=None, repr=False)
    _turns: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)

    def __attrs_post_init__(self) -> None:
        if not self.period > 0:
            raise ValueError(f"period: must be positive, got {self.period}")
        if min(self.push_time, self.back_time, self.turn_time) < 0:
            raise ValueError("push_time, back_time, turn_time: must not be negative")
        self._turn_cycles = round(self.turn_time / self.period)
        self._back_cycles = round(self.back_time / self.period)
        self._total = round(self.push_time / self.period) + self._back_cycles + self._turn_cycles
        self._push = Command(self.push_speed, self.push_speed)
        self._back = Command(-self.back_speed, -self.back_speed)
        self._turns = {1.0: Command(-self.turn_speed, self.turn_speed),
                       -1.0: Command(self.turn_speed, -self.turn_speed)}

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._left = 0

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        """Whether the manoeuvre runs this cycle (it advances one cycle per call)."""
        if self._left > 0:
            self._left -= 1
            return True
        if observation["block_in_front"] and _home_near(observation["camera"], self.distance):
            self._direction = 1.0 if self._rng.random() < 0.5 else -1.0
            self._left = max(self._total - 1, 0)
            return True
        return False

    def command(self, observation: Mapping[str, Any]) -> Command:
        left = self._left
        if left < self._turn_cycles:
            return self._turns[self._direction]
        if left < self._turn_cycles + self._back_cycles:
            return self._back
        return self._push

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[DropBlock]) -> BehaviorBatch | None:
        return _batched("DropBatch", behaviors)


@attrs.define
class VelocityControl(Behavior):
    """Make the robot move (P2 sec. 3: active in both tasks): cruise forward, slower as the
    front sonars close in, at pushing speed while a block is in front."""

    name: ClassVar[str] = "velocity_control"
    symbol: ClassVar[str] = "V"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "sonar")

    #: m/s in free space, the lowest speed near an obstacle, and while pushing a block
    cruise: float = quantity(0.45, "m/s")
    slow: float = quantity(0.12, "m/s")
    carry: float = quantity(0.2, "m/s")
    #: metres of front clearance below which the robot slows down
    slow_distance: float = quantity(1.0, "m")
    _carry: Command = attrs.field(init=False)

    def __attrs_post_init__(self) -> None:
        self._carry = Command(self.carry, self.carry)

    def command(self, observation: Mapping[str, Any]) -> Command:
        if observation["block_in_front"]:
            return self._carry
        s = observation["sonar"]
        front = min(float(s[LEFT_FRONT]), float(s[FRONT]), float(s[RIGHT_FRONT]))
        if front >= self.slow_distance:
            v = self.cruise
        else:
            v = self.slow + (self.cruise - self.slow) * front / self.slow_distance
        return Command(v, v)

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[VelocityControl]) -> BehaviorBatch | None:
        return _batched("VelocityBatch", behaviors)


# --- maintenance ------------------------------------------------------------------------------


@attrs.define
class Avoidance(Behavior):
    """Keep off obstacles seen by the sonars (P2 sec. 3: "used for handling harmful situations
    and interference (detected using the sonars)").

    Active except near home while a block is pushed ("allowing close approach of the home
    region"); has an output only when an obstacle is close: it turns in place away from an
    obstacle ahead, veers away (slowly moving on) from one on a side, and keeps turning the way
    it started until the way is clear. While a block is pushed it turns away on a wider arc
    instead (``carry_speed``, ``carry_turn``), one the cradle holds the block through: the
    robot keeps its block and slides it along the wall rather than leaving it there. The front
    transducers are ignored while they echo off the block being pushed or approached.
    """

    name: ClassVar[str] = "avoidance"
    symbol: ClassVar[str] = "A"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "camera", "sonar")

    front: float = quantity(0.45, "m")
    diagonal: float = quantity(0.35, "m")
    side: float = quantity(0.18, "m")
    #: diagonal threshold while a block is on or right before the nose
    masked_diagonal: float = quantity(0.26, "m")
    #: home-cylinder distance (camera, metres) within which a robot pushing a block is
    #: "near home"; the last sighting is remembered ``home_memory`` seconds
    home_distance: float = quantity(1.3, "m")
    home_memory: float = quantity(1.0, "s")
    #: a block seen nearer than this within +-``block_bearing`` masks the front sonars
    block_distance: float = quantity(0.9, "m")
    block_bearing: float = quantity(0.35, "rad")
    #: once avoiding, the thresholds are multiplied by this until the way is clear (hysteresis:
    #: the robot turns well away instead of grazing along the obstacle)
    clear_factor: float = 1.8
    #: metres: when both sides are this close to equally open, the turn direction is random
    #: (a deterministic choice makes the robot circle the pen forever, P2 sec. 4.1's "loop
    #: around the block", without the noise that broke such loops on the real robot)
    tie: float = quantity(0.5, "m")
    #: turning wheel speed (m/s) and forward speed while veering (m/s)
    turn_speed: float = quantity(0.25, "m/s")
    veer_speed: float = quantity(0.08, "m/s")
    #: while a block is pushed: forward speed (m/s) and turn rate (rad/s) of the arc it turns
    #: away on instead, one the Pioneer's cradle holds the block through (a 0.36 m radius;
    #: turning in place or veering at 1.5 rad/s would leave the block behind)
    carry_speed: float = quantity(0.2, "m/s")
    carry_turn: float = quantity(0.55, "rad/s")
    #: the robot's control period, seconds
    period: float = quantity(0.1, "s")
    _direction: float = attrs.field(init=False, default=0.0)
    _home_left: int = attrs.field(init=False, default=0)
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))
    _block_left: int = attrs.field(init=False, default=0)

    # set up by __attrs_post_init__ from the parameters (fields, so that copies keep them)
    _clearance: _Clearance = attrs.field(init=False, default=None, repr=False)
    _clearing: _Clearance = attrs.field(init=False, default=None, repr=False)
    _memory: int = attrs.field(init=False, default=1, repr=False)
    _turns: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)
    _veers: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)
    _carries: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)

    def __attrs_post_init__(self) -> None:
        self._clearance = _Clearance(self.front, self.diagonal, self.side, self.masked_diagonal)
        k = self.clear_factor
        self._clearing = _Clearance(self.front * k, self.diagonal * k, self.side * k,
                                    self.masked_diagonal * k)
        self._memory = max(1, round(self.home_memory / self.period))
        self._turns = {1.0: Command(-self.turn_speed, self.turn_speed),
                       -1.0: Command(self.turn_speed, -self.turn_speed)}
        w = 2 * self.turn_speed / WHEEL_BASE
        self._veers = {1.0: _drive(self.veer_speed, w), -1.0: _drive(self.veer_speed, -w)}
        self._carries = {1.0: _drive(self.carry_speed, self.carry_turn),
                         -1.0: _drive(self.carry_speed, -self.carry_turn)}

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._direction = 0.0
        self._home_left = 0
        self._block_left = 0

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        # the sightings are remembered for a moment: the camera misses a block up to 20 % and
        # home up to 10 % of the time (P2 sec. 3)
        camera = observation["camera"]
        if _home_near(camera, self.home_distance):
            self._home_left = self._memory
        elif self._home_left > 0:
            self._home_left -= 1
        if _block_ahead(camera, self.block_distance, self.block_bearing):
            self._block_left = self._memory
        elif self._block_left > 0:
            self._block_left -= 1
        return not (observation["block_in_front"] and self._home_left > 0)

    def command(self, observation: Mapping[str, Any]) -> Command | None:
        s = observation["sonar"].tolist()
        mask = bool(observation["block_in_front"]) or self._block_left > 0
        clearance = self._clearing if self._direction else self._clearance
        front, left, right = clearance.sides(s, mask)
        if not (front or left or right):
            self._direction = 0.0
            return None
        if self._direction == 0.0:
            if left and not right:
                self._direction = -1.0
            elif right and not left:
                self._direction = 1.0
            else:
                self._direction = _away(s, mask, self._rng, self.tie)
        if observation["block_in_front"]:
            return self._carries[self._direction]
        if front or (left and right):
            return self._turns[self._direction]
        return self._veers[self._direction]

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[Avoidance]) -> BehaviorBatch | None:
        return _batched("AvoidanceBatch", behaviors)


# --- alternative-behaviors --------------------------------------------------------------------


@attrs.define
class FollowSide(Behavior):
    """Follow the wall on the nearer side at ``distance`` (P2 sec. 3, activated for 10 s).

    Has an output only while a wall is within ``range`` on a side, so that with no wall near,
    the task-behaviors it subsumes act: "Follow-side and Homing can issue commands
    consecutively, creating the emerging functionality of going home by following a wall".
    """

    name: ClassVar[str] = "follow_side"
    symbol: ClassVar[str] = "F"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "sonar")

    duration: float | None = quantity(FOLLOW_SIDE_DURATION, "s")
    #: metres kept from the wall, and how far a wall may be to be followed
    distance: float = quantity(0.4, "m")
    range: float = quantity(0.9, "m")
    #: m/s forward; turn rate per metre of error (1/s) and its cap (rad/s)
    speed: float = quantity(0.25, "m/s")
    gain: float = 2.5
    max_turn: float = quantity(0.9, "rad/s")
    #: front clearance (metres) below which it turns away from the wall in place
    front: float = quantity(0.5, "m")
    turn_speed: float = quantity(0.25, "m/s")
    _side: float = attrs.field(init=False, default=0.0)

    def reset(self, rng: np.random.Generator) -> None:
        self._side = 0.0

    def command(self, observation: Mapping[str, Any]) -> Command | None:
        s = observation["sonar"].tolist()
        left = min(s[LEFT], s[LEFT_DIAG] * 0.87)  # the 30-degree echo, projected on the side
        right = min(s[RIGHT], s[RIGHT_DIAG] * 0.87)
        if self._side == 0.0 or (self._side > 0 and right < left - 0.3) or (
                self._side < 0 and left < right - 0.3):
            self._side = 1.0 if left <= right else -1.0
        wall = left if self._side > 0 else right
        if wall > self.range:
            return None
        mask = bool(observation["block_in_front"])
        if not mask and min(s[LEFT_FRONT], s[FRONT], s[RIGHT_FRONT]) < self.front:
            t = self.turn_speed * self._side  # turn away from the wall
            return Command(t, -t)
        turn = _clip(self.gain * (wall - self.distance), self.max_turn) * self._side
        speed = 0.2 if mask else self.speed
        return _drive(speed, turn)

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)


@attrs.define
class Rest(Behavior):
    """Stop for 5 s (P2 sec. 3). P2's Rest sets the velocity channel only, so the robot still
    turns away from an obstacle closer than the avoidance thresholds, in place — "Using Rest in
    front of a wall made the robot rotate more than when Avoidance was exploited right away,
    helping it see the block" (sec. 4.1)."""

    name: ClassVar[str] = "rest"
    symbol: ClassVar[str] = "R"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE
    observes: ClassVar[tuple[str, ...]] = ("block_in_front", "sonar")

    duration: float | None = quantity(REST_DURATION, "s")
    front: float = quantity(0.45, "m")
    diagonal: float = quantity(0.35, "m")
    side: float = quantity(0.18, "m")
    turn_speed: float = quantity(0.25, "m/s")
    _direction: float = attrs.field(init=False, default=0.0)

    # set up by __attrs_post_init__ from the parameters (fields, so that copies keep them)
    _clearance: _Clearance = attrs.field(init=False, default=None, repr=False)
    _turns: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)
    _stop: Command = attrs.field(init=False, default=None, repr=False)

    def __attrs_post_init__(self) -> None:
        self._clearance = _Clearance(self.front, self.diagonal, self.side)
        self._turns = {1.0: Command(-self.turn_speed, self.turn_speed),
                       -1.0: Command(self.turn_speed, -self.turn_speed)}
        self._stop = Command(0.0, 0.0)

    def reset(self, rng: np.random.Generator) -> None:
        self._direction = 0.0

    def command(self, observation: Mapping[str, Any]) -> Command:
        s = observation["sonar"].tolist()
        mask = bool(observation["block_in_front"])
        front, left, right = self._clearance.sides(s, mask)
        if not (front or left or right):
            self._direction = 0.0
            return self._stop
        if self._direction == 0.0:
            self._direction = _away(s, mask)
        return self._turns[self._direction]

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)


@attrs.define
class TurnRandomly(Behavior):
    """Rotate by a random angle at random intervals, for 10 s (P2 sec. 3, sec. 4.1: "this
    behavior makes the robot rotate by a random angle at a random interval").

    Between turns it has no output, so the behaviors below it drive. It sits below
    Searching-block and Homing: "Turn-randomly is, by design, not allowed to subsume these
    task-behaviors because its purpose is to help the robot see its target".
    """

    name: ClassVar[str] = "turn_randomly"
    symbol: ClassVar[str] = "T"
    kind: ClassVar[BehaviorKind] = BehaviorKind.ALTERNATIVE

    duration: float | None = quantity(TURN_RANDOMLY_DURATION, "s")
    #: seconds between turns, drawn uniformly
    min_interval: float = quantity(0.3, "s")
    max_interval: float = quantity(2.0, "s")
    #: radians of a turn, drawn uniformly
    min_angle: float = quantity(math.radians(45.0), "rad")
    max_angle: float = quantity(math.radians(180.0), "rad")
    #: wheel speed while turning, m/s
    turn_speed: float = quantity(0.25, "m/s")
    #: the robot's control period, seconds
    period: float = quantity(0.1, "s")
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))
    _wait: int = attrs.field(init=False, default=0)
    _turn: int = attrs.field(init=False, default=0)
    _direction: float = attrs.field(init=False, default=1.0)

    # set up by __attrs_post_init__ from the parameters (fields, so that copies keep them)
    _rate: float = attrs.field(init=False, default=0.0, repr=False)
    _turns: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)

    def __attrs_post_init__(self) -> None:
        if not self.period > 0:
            raise ValueError(f"period: must be positive, got {self.period}")
        if not 0 <= self.min_interval <= self.max_interval:
            raise ValueError("min_interval, max_interval: need 0 <= min_interval <= max_interval")
        if not 0 < self.min_angle <= self.max_angle:
            raise ValueError("min_angle, max_angle: need 0 < min_angle <= max_angle")
        self._rate = 2 * self.turn_speed / WHEEL_BASE
        self._turns = {1.0: Command(-self.turn_speed, self.turn_speed),
                       -1.0: Command(self.turn_speed, -self.turn_speed)}

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._wait = self._draw_wait()
        self._turn = 0

    def _draw_wait(self) -> int:
        return round(self._rng.uniform(self.min_interval, self.max_interval) / self.period)

    def command(self, observation: Mapping[str, Any]) -> Command | None:
        if self._turn > 0:
            self._turn -= 1
            return self._turns[self._direction]
        if self._wait > 0:
            self._wait -= 1
            return None
        angle = self._rng.uniform(self.min_angle, self.max_angle)
        self._direction = 1.0 if self._rng.random() < 0.5 else -1.0
        self._turn = max(1, round(angle / self._rate / self.period)) - 1
        self._wait = self._draw_wait()
        return self._turns[self._direction]

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_pioneer_observations(rng)


#: the repertoire, by name, in the subsumption order of the ``pioneer-forager`` spec
FORAGER_LAYERS = ("drop_block", "rest", "avoidance", "follow_side", "searching_block", "homing",
                  "turn_randomly", "velocity_control")
FORAGER_BEHAVIORS: dict[str, type[Behavior]] = {
    cls.name: cls for cls in (DropBlock, Rest, Avoidance, FollowSide, SearchingBlock, Homing,
                              TurnRandomly, VelocityControl)
}


def example_pioneer_observations(rng: np.random.Generator) -> list[Mapping[str, Any]]:
    """Realistic Pioneer observations, as ``foraging_v0`` gives them, in a plausible order:
    open pen with the block far ahead, a wall ahead, a wall along the left, the block close
    ahead, pushing it with home far to the right, home out of view, home near (drop), just
    after the drop, and an R1 cutting in on the right."""
    far = 5.0

    def obs(sonar, block=None, home=None, carrying=0, since=1e4, bump=0):
        s = np.clip(np.array(sonar, np.float64) + 0.01 * rng.standard_normal(7), 0.15, far)
        cam = np.zeros((2, 4), np.float32)
        for row, seen in ((BLOCK, block), (HOME, home)):
            if seen is not None:
                bearing, distance = seen
                b = bearing + 0.02 * rng.standard_normal()
                d = distance * (1 + 0.05 * rng.standard_normal())
                cam[row] = (1.0, b, d, min(math.pi, 2 * math.atan(0.08 / max(d, 0.1))))
        return {"sonar": s.astype(np.float32), "camera": cam, "bump": bump,
                "block_in_front": carrying, "since_drop": np.array([since], np.float32)}

    free = [far] * 7
    return [
        obs(free, block=(0.2, 2.0), home=(0.5, 2.5)),
        obs([far, 0.6, 0.4, 0.35, 0.4, 0.6, far]),
        obs([0.3, 0.5, far, far, far, far, far]),
        obs([far, far, 0.3, 0.2, 0.3, far, far], block=(0.05, 0.35)),
        obs([far, far, 0.15, 0.15, 0.15, far, far], block=(0.0, 0.16), home=(-0.6, 2.0),
            carrying=1),
        obs([0.4, 0.3, 0.15, 0.15, 0.15, 1.2, far], block=(0.0, 0.16), carrying=1),
        obs([1.0, 0.9, 0.15, 0.15, 0.15, 0.8, 0.9], block=(0.02, 0.16), home=(0.1, 0.6),
            carrying=1),
        obs([1.0, 0.9, 0.5, 0.45, 0.5, 0.8, 0.9], block=(0.0, 0.5), home=(0.1, 0.7), since=0.3),
        obs(free, since=4.0),
        obs([far, far, far, 1.5, 0.5, 0.3, 0.15], block=(0.5, 1.5), bump=1),
        obs(free, block=(-0.3, 1.2), since=12.0),
    ] + [obs(free)] * 30
