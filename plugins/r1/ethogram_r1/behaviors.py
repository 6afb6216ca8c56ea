"""The R1 controller of P2 as two behaviors under subsumption.

Michaud & Mataric (1998, sec. 4.3): "The R1 controller was simple: when detecting an obstacle
or a forbidden area, the robots moved backward and turned away from the obstacle, then moved
forward again; otherwise, they moved forward freely."

* :class:`R1Forward` (task): move forward freely.
* :class:`R1Escape` (maintenance): on an obstacle (front IR above ``ir_threshold`` or the
  contact switches) or forbidden floor (darkness above ``dark_threshold``), back up for
  ``back_time`` seconds, then turn away for ``turn_time`` seconds — away from the side whose IR
  reads higher; for a centred obstacle, a contact or dark floor, a random side. It subsumes
  :class:`R1Forward` while the manoeuvre runs. The robot spec ``r1-wanderer`` wires them.

Both offer a batched implementation (:meth:`ethogram.Behavior.batched`), so that a swarm of
R1 wanderers steps its controllers as arrays (:class:`ethogram.batch.ControllerBatch`): the
same rules on every robot's row at once, the same commands, the random side drawn from each
robot's own generator.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram import Behavior, BehaviorKind, Command
from ethogram.batch import BehaviorBatch, same_parameters, take
from ethogram.params import quantity

__all__ = ["R1Forward", "R1Escape", "example_r1_observations"]


def example_r1_observations(rng: np.random.Generator) -> list[Mapping[str, Any]]:
    """Realistic R1 observations: free floor, wall ahead-left, contact, dark floor, free again."""
    def obs(ir, contact, floor):
        noisy = np.clip(np.round(np.array(ir) * (1 + 0.1 * rng.standard_normal(3))), 0, 1023)
        dark = np.clip(floor + 0.1 * rng.standard_normal(), 0, 1)
        return {"ir": noisy.astype(np.float32), "contact": contact,
                "floor": np.array([dark], np.float32)}

    return [obs((0, 0, 0), 0, 0.0), obs((700, 200, 0), 0, 0.0), obs((0, 0, 0), 0, 0.0),
            obs((0, 50, 0), 1, 0.0), obs((0, 0, 0), 0, 1.0)] + [obs((0, 0, 0), 0, 0.0)] * 25


@attrs.define
class R1Forward(Behavior):
    """Move forward freely (the R1's default)."""

    name: ClassVar[str] = "r1_forward"
    symbol: ClassVar[str] = "W"
    kind: ClassVar[BehaviorKind] = BehaviorKind.TASK

    #: m/s
    speed: float = quantity(0.15, "m/s")
    _command: Command = attrs.field(init=False)

    def __attrs_post_init__(self) -> None:
        self._command = Command(self.speed, self.speed)

    def command(self, observation: Mapping[str, Any]) -> Command:
        return self._command

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_r1_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[R1Forward]) -> BehaviorBatch:
        return _ForwardBatch(behaviors)


@attrs.define
class R1Escape(Behavior):
    """Back up and turn away from an obstacle or forbidden (dark) floor."""

    name: ClassVar[str] = "r1_escape"
    symbol: ClassVar[str] = "A"
    kind: ClassVar[BehaviorKind] = BehaviorKind.MAINTENANCE
    observes: ClassVar[tuple[str, ...]] = ("ir", "floor")

    #: IR counts (0..1023) above which something is in front
    ir_threshold: float = 200.0
    #: floor darkness (0..1) above which the floor is forbidden
    dark_threshold: float = 0.5
    #: seconds backing up, then seconds turning
    back_time: float = quantity(1.0, "s")
    turn_time: float = quantity(1.0, "s")
    #: backing-up speed and turning wheel speed, m/s
    back_speed: float = quantity(0.1, "m/s")
    turn_speed: float = quantity(0.1, "m/s")
    #: the robot's control period, seconds (the durations are counted in cycles of it)
    period: float = quantity(0.1, "s")
    _left: int = attrs.field(init=False, default=0)
    _direction: float = attrs.field(init=False, default=1.0)
    _rng: np.random.Generator = attrs.field(init=False, factory=lambda: np.random.default_rng(0))
    _back: Command = attrs.field(init=False)
    _turn_cycles: int = attrs.field(init=False)
    _total: int = attrs.field(init=False)
    _turns: dict[float, Command] = attrs.field(init=False, factory=dict, repr=False)

    def __attrs_post_init__(self) -> None:
        if not self.period > 0:
            raise ValueError(f"period: must be positive, got {self.period}")
        if self.back_time < 0 or self.turn_time < 0:
            raise ValueError("back_time, turn_time: must not be negative")
        self._back = Command(-self.back_speed, -self.back_speed)
        self._turn_cycles = round(self.turn_time / self.period)
        self._total = round(self.back_time / self.period) + self._turn_cycles
        self._turns = {1.0: Command(-self.turn_speed, self.turn_speed),
                       -1.0: Command(self.turn_speed, -self.turn_speed)}

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._left = 0
        self._direction = 1.0

    def applicable(self, observation: Mapping[str, Any]) -> bool:
        """Whether the manoeuvre runs this cycle (it advances one cycle per call)."""
        if self._left > 0:
            self._left -= 1
            return True
        ir = observation["ir"]
        # one tolist() instead of three numpy scalar reads: the same float64 values
        left, centre, right = (ir.tolist() if isinstance(ir, np.ndarray)
                               else (float(ir[0]), float(ir[1]), float(ir[2])))
        threshold = self.ir_threshold
        obstacle = left > threshold or centre > threshold or right > threshold
        touched = bool(observation.get("contact", 0))
        dark = float(observation["floor"][0]) > self.dark_threshold
        if not (obstacle or touched or dark):
            return False
        if obstacle and left > right and left > threshold:
            self._direction = -1.0  # obstacle on the left: turn right (clockwise)
        elif obstacle and right > left and right > threshold:
            self._direction = 1.0
        else:
            self._direction = 1.0 if self._rng.random() < 0.5 else -1.0
        self._left = max(self._total - 1, 0)
        return True

    def command(self, observation: Mapping[str, Any]) -> Command:
        return self._turns[self._direction] if self._left < self._turn_cycles else self._back

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return example_r1_observations(rng)

    @classmethod
    def batched(cls, behaviors: Sequence[R1Escape]) -> BehaviorBatch | None:
        return _EscapeBatch(behaviors) if same_parameters(behaviors) else None


class _ForwardBatch(BehaviorBatch):
    """:class:`R1Forward` on many robots: each its own speed."""

    def load(self) -> None:
        speeds = np.array([b.speed for b in self.behaviors], dtype=np.float64)
        self._wheels = np.stack((speeds, speeds), axis=1)

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        return take(self._wheels, rows), np.ones(len(rows), dtype=bool)


#: what the escape kernel reads as ``contact`` when the robots have none
_NO_CONTACT = np.zeros(0)


class _EscapeBatch(BehaviorBatch):
    """:class:`R1Escape` on many robots of equal parameters: the manoeuvre's cycles left and
    its direction as arrays, the rules of :meth:`R1Escape.applicable` row by row in one
    compiled call (:mod:`ethogram_r1._kernels`; in float64, as the instance compares)."""

    def load(self) -> None:
        first = self.behaviors[0]
        self._p = first
        self._left = np.array([b._left for b in self.behaviors], dtype=np.int64)
        self._direction = np.array([b._direction for b in self.behaviors], dtype=np.float64)
        self._turn = np.array([[first._turns[1.0], first._turns[-1.0]]], dtype=np.float64)[0]
        self._back = np.array(first._back, dtype=np.float64)

    def store(self) -> None:
        for b, left, direction in zip(self.behaviors, self._left.tolist(),
                                      self._direction.tolist(), strict=True):
            b._left, b._direction = left, direction

    def applicable(self, observations: Mapping[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
        from ethogram_r1._kernels import escape_applicable

        p = self._p
        on = np.empty(len(rows), dtype=bool)
        draws = np.empty(len(rows), dtype=np.intp)
        contact = observations.get("contact")
        if contact is not None:
            contact = np.asarray(contact, dtype=np.float64).reshape(len(contact))
        count = escape_applicable(rows, self._left, self._direction, observations["ir"],
                                  observations["floor"],
                                  _NO_CONTACT if contact is None else contact,
                                  contact is not None, float(p.ir_threshold),
                                  float(p.dark_threshold), max(p._total - 1, 0), on, draws)
        for r in draws[:count].tolist():  # each from its own robot's generator, as alone
            self._direction[r] = 1.0 if self.behaviors[r]._rng.random() < 0.5 else -1.0
        return on

    def command(self, observations: Mapping[str, np.ndarray], rows: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        turning = self._left[rows] < self._p._turn_cycles
        turn = np.where((self._direction[rows] > 0)[:, None], self._turn[0], self._turn[1])
        return np.where(turning[:, None], turn, self._back), np.ones(len(rows), dtype=bool)
