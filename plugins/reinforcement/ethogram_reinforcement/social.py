"""Social learning: Learning with an External Critic and Learning By Watching (P3 §5).

Both are Q-learners with one more source of experience, read from the observation so that
they run at an ordinary decision point:

* :class:`ExternalCriticQ` (LEC): a mentor "watches the learner and generates immediate
  rewards in response to its most recent actions. This reward is then used temporarily to bias
  the learner's control strategy." The critic's verdict on the last action is
  ``observation[critic_key]``; it trains a separate bias table B(s, a) (rate ``critic_rate``),
  the policy is greedy on Q + B, and B fades by ``bias_decay`` per decision since it was last
  set (1.0: it never fades). Q itself learns from the task's reward only, so the critic's
  opinion never becomes part of the value function.
* :class:`WatchingQ` (LBW): "an agent can gain experience vicariously by relating the observed
  behavior of others to its own": ``observation[watched_key]`` lists transitions of other
  agents seen since the last decision, ``(observation before, option, reward, observation
  after, terminal)``, each applied as a 1-step Q update as if it were the learner's own; an
  observed option is misread as a random one with probability ``interpretation_noise``.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ethogram.errors import UserError

from ethogram_reinforcement.discretise import from_plain, to_plain
from ethogram_reinforcement.qlearning import QLearner, greedy, table_from_plain, table_to_plain

__all__ = ["ExternalCriticQ", "WatchingQ"]


@attrs.define(eq=False)
class ExternalCriticQ(QLearner):
    """Learning with an External Critic (P3 §5)."""

    name: ClassVar[str] = "lec_q"

    #: observation key of the critic's verdict on the last action (missing: no verdict)
    critic_key: str = "critic"
    #: learning rate of the bias table toward the critic's verdict
    critic_rate: float = 1.0
    #: factor the bias of a state fades by per decision since it was last set
    bias_decay: float = 1.0

    #: the critic-trained bias B(s, a)
    bias: dict[Hashable, list[float]] = attrs.field(init=False, factory=dict)
    _stamp: dict[Hashable, int] = attrs.field(init=False, factory=dict)

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if not 0.0 < self.critic_rate <= 1.0:
            raise ValueError(f"critic_rate must be in (0, 1], got {self.critic_rate}")
        if not 0.0 < self.bias_decay <= 1.0:
            raise ValueError(f"bias_decay must be in (0, 1], got {self.bias_decay}")

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.bias = {}
        self._stamp = {}

    def _bias_row(self, state: Hashable) -> list[float] | None:
        row = self.bias.get(state)
        if row is not None and self.bias_decay < 1.0:
            age = self.decisions - self._stamp[state]
            if age:
                factor = self.bias_decay ** age
                for i in range(len(row)):
                    row[i] *= factor
                self._stamp[state] = self.decisions
        return row

    def choose(self, observation: Mapping[str, Any]) -> str:
        s = self._disc(observation)
        verdict = observation.get(self.critic_key)
        if self._prev_state is not None:
            self._update(self._prev_state, self._prev_action, self._reward, s)
            if verdict is not None:
                prev = self._prev_state
                row = self._bias_row(prev)
                if row is None:
                    row = self.bias[prev] = [0.0] * self._n
                row[self._prev_action] += self.critic_rate * (float(verdict)
                                                              - row[self._prev_action])
                self._stamp[prev] = self.decisions
        q = self.row(s)
        b = self._bias_row(s)
        rng = self._rng
        if rng.random() < self.p:
            values = q if b is None else [x + y for x, y in zip(q, b)]
            a = greedy(values, rng)
            self.last_criterion = "greedy" if b is None else "greedy+critic"
        else:
            a = int(rng.random() * self._n)
            self.last_criterion = "random"
        self.last_values = (("Q", q[a]), ("B", 0.0 if b is None else b[a]))
        self._prev_state, self._prev_action, self._reward = s, a, 0.0
        self.decisions += 1
        return self.options[a]

    def state_dict(self) -> dict[str, Any]:
        state = super().state_dict()
        state["bias"] = table_to_plain(self.bias)
        state["stamp"] = [[to_plain(s), t] for s, t in self._stamp.items()]
        return state

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        super().load_state_dict(state)
        self.bias = table_from_plain(state["bias"])
        self._stamp = {from_plain(s): int(t) for s, t in state["stamp"]}

    def describe(self) -> str:
        return f"LEC {super().describe()}; critic bias on {len(self.bias)} states"

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        return [{"x": float(rng.random()), "flag": bool(rng.random() < 0.5),
                 "critic": float(rng.choice([-1.0, 1.0]))} for _ in range(6)]


@attrs.define(eq=False)
class WatchingQ(QLearner):
    """Learning By Watching (P3 §5)."""

    name: ClassVar[str] = "lbw_q"

    #: observation key of the list of transitions watched since the last decision
    watched_key: str = "watched"
    #: probability an observed option is misinterpreted as a uniformly random one
    interpretation_noise: float = 0.0

    #: transitions learned from by watching, over the run
    watched: int = attrs.field(init=False, default=0)

    def __attrs_post_init__(self) -> None:
        super().__attrs_post_init__()
        if not 0.0 <= self.interpretation_noise <= 1.0:
            raise ValueError(f"interpretation_noise must be in [0, 1], got "
                             f"{self.interpretation_noise}")

    def bind(self, options):
        super().bind(options)
        self._index = {o: i for i, o in enumerate(self.options)}

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self.watched = 0

    def choose(self, observation: Mapping[str, Any]) -> str:
        for item in observation.get(self.watched_key, ()):
            self.watch(*item)
        return super().choose(observation)

    def watch(self, before: Mapping[str, Any], option: str, reward: float,
              after: Mapping[str, Any], terminal: bool = False) -> None:
        """Learn from another agent's transition as if it were one's own."""
        try:
            a = self._index[option]
        except KeyError:
            raise UserError(f"learner {self.name}: watched option {option!r} is not one of its "
                            f"options {self.options}") from None
        if self.interpretation_noise and self._rng.random() < self.interpretation_noise:
            a = int(self._rng.random() * self._n)
        self._update(self._disc(before), a, float(reward),
                     None if terminal else self._disc(after))
        self.watched += 1

    def state_dict(self) -> dict[str, Any]:
        state = super().state_dict()
        state["watched"] = self.watched
        return state

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        super().load_state_dict(state)
        self.watched = int(state["watched"])

    def describe(self) -> str:
        return f"LBW {super().describe()}; {self.watched} watched transitions"

    @classmethod
    def conformance_options(cls) -> tuple[str, ...]:
        return ("observe", "a", "b")

    @classmethod
    def example_observations(cls, rng: np.random.Generator) -> list[Mapping[str, Any]]:
        out = []
        for _ in range(6):
            before = {"x": float(rng.random()), "flag": bool(rng.random() < 0.5)}
            after = {"x": float(rng.random()), "flag": bool(rng.random() < 0.5)}
            out.append({**before, "watched": [(before, str(rng.choice(["a", "b"])),
                                               float(rng.random()), after, False)]})
        return out
