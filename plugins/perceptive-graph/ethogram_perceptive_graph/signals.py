"""The feedback signals of P1's experiment that need memory: FWL, FWR and BLK (§3.1, §3.3).

BUMP is a plain event of the scene. The other three depend on what happened over many
learning steps, so they are small stateful objects the runner applies to each observation
before the controller sees it (``signals(observation, context)`` adds the keys ``fwl``,
``fwr`` and ``blk`` that the hierarchy's constraints read). They live here, not in the scene:
FWL and FWR are only meaningful for the wall-following agents and BLK watches the master
agent's perceptive states, which no scene knows.

**FWL / FWR** (P1 §3.1): 0 when ``d_left`` (``d_right``) stayed below 10 for more than 30
learning steps - the wall on that side was lost - else 1. The count restarts once the loss is
signalled: when the run does not end the trial (stage 2), a wall still missing is signalled
again after another 31 steps rather than at every step.

**BLK** (P1 §3.3: "this situation always leads to a cyclic sequence of perceptual states in
A0"). In the paper a human sends it; here :class:`ConflictDetector` does, as follows:

* it follows A0's perceptive state (through A0's own learner, so the boxes are A0's) and the
  context in control (the child A0 chose);
* a *cycle* is a re-entry into an A0 perceptive state already entered since the last
  progress, with a change of context in between (conflicting sub-tasks) or at least
  ``loop_states`` distinct states visited in between (the robot going round in circles); a
  state re-entered by sensor noise alone - flicker between two neighbouring boxes under one
  context - is not a cycle;
* progress - getting ``progress`` metres closer to the goal than ever before in the trial -
  forgets every cycle seen so far: circling that brings the robot closer is not a conflict;
* ``repeats`` cycles make a conflict, once the robot has gone ``window`` learning steps
  without progress (the human of P1 waits to see the robot trapped; measured: with no wait,
  A0's detours round the cul-de-sac, which must move away from the goal for several hundred
  steps, were punished as conflicts and A0 never reached the goal in 150 trials, see the
  README); The culprit follows P1 §3.3: "go to the goal" if it took
  part in the cycle; otherwise, in a conflict between the two wall followers, the left
  follower if the right side is nearer an obstacle (``d_right > d_left``), else the right
  one; a cycle under a single context blames that context;
* BLK is raised on the first step the culprit is in control (now, or when the cycle brings it
  back), so that the hierarchy's blame rule punishes exactly the culprit's choice; a pending
  punishment whose culprit does not run within ``patience`` steps is dropped.
"""

from __future__ import annotations

from collections.abc import Mapping, MutableMapping
from typing import Any

import attrs

from ethogram_perceptive_graph.learner import PerceptiveGraphLearner

__all__ = [
    "WallKept",
    "ConflictDetector",
    "P1Signals",
    "context_of",
    "WALL_LOST_DISTANCE",
    "WALL_LOST_STEPS",
    "TRAPPED_STEPS",
]

#: learning steps (100 s of simulated time) without progress toward the goal before BLK can
#: be sent: P1 §3.3 leaves when to the human who sends it
TRAPPED_STEPS = 1000
#: P1 §3.1: FWL = 0 when d_left "has remained smaller 10 ...
WALL_LOST_DISTANCE = 10.0
#: ... for more than 30 learning steps"
WALL_LOST_STEPS = 30


def context_of(decision: Any) -> str | None:
    """The child the root task chose in a hierarchy's decision (``None`` if no decision)."""
    if decision is None:
        return None
    path = decision.path
    return path[1] if len(path) > 1 else decision.winner


@attrs.define
class WallKept:
    """FWL (``key = "d_left"``) or FWR (``key = "d_right"``): is the wall still there?

    Args:
        key: the observation key of the side's distance.
        distance: below this reading the side sees no wall (P1: 10).
        steps: more than this many steps in a row without the wall loses it (P1: 30).
    """

    key: str = "d_left"
    distance: float = WALL_LOST_DISTANCE
    steps: int = WALL_LOST_STEPS
    _run: int = attrs.field(init=False, default=0)

    def reset(self) -> None:
        self._run = 0

    def update(self, observation: Mapping[str, Any]) -> bool:
        """Advance one learning step; True while the wall is kept (the signal is 1)."""
        if float(observation[self.key]) < self.distance:
            self._run += 1
        else:
            self._run = 0
        if self._run > self.steps:
            self._run = 0  # signalled once; a run that goes on is lost again 31 steps later
            return False
        return True


@attrs.define
class ConflictDetector:
    """BLK: automatic detection of conflicting sub-tasks (see the module docstring).

    Args:
        agent: the master agent's learner (A0), whose perceptive states are watched.
        goal_context: the name of A0's "go to the goal" choice.
        left_context: the left wall follower (A1).
        right_context: the right wall follower (A1').
        repeats: cycles that make a conflict.
        progress: metres closer to the goal than ever before that count as progress.
        patience: steps a pending punishment waits for its culprit to be in control.
        loop_states: distinct states between two entries that make a cycle without a switch.
        goal_key: observation key of the distance to the goal (metres).
        window: learning steps without progress before cycles can make a conflict.
    """

    agent: PerceptiveGraphLearner
    goal_context: str = "go_to_goal"
    left_context: str = "a1"
    right_context: str = "a1_prime"
    repeats: int = 2
    progress: float = 0.02
    patience: int = 500
    loop_states: int = 3
    goal_key: str = "goal_distance"
    window: int = TRAPPED_STEPS
    #: conflicts detected and BLK signals raised since the last reset
    conflicts: int = attrs.field(init=False, default=0)
    raised: int = attrs.field(init=False, default=0)
    _best: float = attrs.field(init=False, default=float("inf"))
    _entered: dict[int, tuple[int, int]] = attrs.field(init=False, factory=dict)
    _trail: list[int] = attrs.field(init=False, factory=list)
    _switches: list[str | None] = attrs.field(init=False, factory=list)
    _cycles: int = attrs.field(init=False, default=0)
    _key: int = attrs.field(init=False, default=-1)
    _context: str | None = attrs.field(init=False, default=None)
    _pending: str | None = attrs.field(init=False, default=None)
    _waited: int = attrs.field(init=False, default=0)
    _since: int = attrs.field(init=False, default=0)

    def reset(self) -> None:
        """A new trial."""
        self._best = float("inf")
        self._forget()
        self._key = -1
        self._context = None
        self._pending = None
        self._waited = 0

    def _forget(self) -> None:
        self._entered = {}
        self._trail = []
        self._switches = []
        self._cycles = 0
        self._since = 0

    @property
    def pending(self) -> str | None:
        """The context that will be punished when it next has control, if any."""
        return self._pending

    def update(self, observation: Mapping[str, Any], context: str | None) -> bool:
        """Advance one learning step.

        Args:
            observation: the observation A0 is about to see.
            context: the child A0 had chosen during the step that led to it.

        Returns:
            True when BLK is raised (the step's context is the culprit of a conflict).
        """
        distance = float(observation[self.goal_key])
        if distance < self._best - self.progress or self._best == float("inf"):
            self._best = distance
            self._forget()
        self._since += 1
        if context != self._context:
            self._switches.append(context)
            self._context = context
        key = self.agent.state_key(observation)
        if key != self._key:
            self._key = key
            entry = self._entered.get(key)
            if entry is not None:
                mark, at = entry
                # the contexts of the cycle: the one in control at the first entry, and later ones
                taking_part = set(self._switches[max(mark - 1, 0):])
                if (mark < len(self._switches)
                        or len(set(self._trail[at:])) >= self.loop_states):
                    self._cycles += 1
                    if (self._cycles >= self.repeats and self._pending is None
                            and self._since >= self.window):
                        self._pending = self._culprit(taking_part, observation)
                        self._waited = 0
                        self.conflicts += 1
                        self._forget()
            self._entered[key] = (len(self._switches), len(self._trail))
            self._trail.append(key)
        if self._pending is None:
            return False
        if context == self._pending:
            self._pending = None
            self.raised += 1
            return True
        self._waited += 1
        if self._waited > self.patience:
            self._pending = None
        return False

    def _culprit(self, contexts: set[str | None], observation: Mapping[str, Any]) -> str | None:
        if self.goal_context in contexts:  # P1 §3.3: "while context 1 is running ..."
            return self.goal_context
        if len(contexts) == 1:
            return next(iter(contexts))
        # P1 §3.3: "punish the left wall-following if the right side is nearer an obstacle"
        if float(observation["d_right"]) > float(observation["d_left"]):
            return self.left_context
        return self.right_context


@attrs.define
class P1Signals:
    """FWL, FWR and (optionally) BLK added to each observation, in place.

    Args:
        fwl: the left wall signal.
        fwr: the right wall signal.
        blk: the conflict detector (stage 2 only); without it ``blk`` is always False.
    """

    fwl: WallKept = attrs.field(factory=lambda: WallKept("d_left"))
    fwr: WallKept = attrs.field(factory=lambda: WallKept("d_right"))
    blk: ConflictDetector | None = None

    def reset(self) -> None:
        """A new trial: counters start again."""
        self.fwl.reset()
        self.fwr.reset()
        if self.blk is not None:
            self.blk.reset()

    def __call__(self, observation: MutableMapping[str, Any], context: str | None = None
                 ) -> MutableMapping[str, Any]:
        """Add ``fwl``, ``fwr``, ``blk`` to ``observation`` (one learning step) and return it."""
        observation["fwl"] = self.fwl.update(observation)
        observation["fwr"] = self.fwr.update(observation)
        observation["blk"] = (self.blk.update(observation, context) if self.blk is not None
                              else False)
        return observation
