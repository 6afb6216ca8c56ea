"""Flat observation vectors and unit action boxes: the spaces RL libraries take as they are.

A scene's native observation is a ``Dict`` of sensor readings in their own units, some with
infinite bounds (a distance to a goal that may not exist, seconds since an event), some 0-d,
differing in length between bodies. Stable-Baselines3's ``MlpPolicy``, SuperSuit's
``normalize_obs_v0`` / ``concat_vec_envs_v1`` and RLlib's default models all want one thing:
a ``Box`` of shape ``(n,)`` with finite bounds, the same for every agent that shares a policy.

:class:`VectorLayout` turns a ``Dict`` space into such a vector once, at build time: every
entry, in the order of the ``Dict``, flattened and mapped linearly from its bounds to
``[0, 1]`` (a ``Discrete(k)`` entry to ``value / (k - 1)``); an entry with an infinite bound
needs a cap, given by the scene (values beyond it read 1); the vector may be padded with
zeros to a common length, so that agents of different bodies share one shape.
:meth:`VectorLayout.names` names every element (``"sonar[3]"``), which is what a scene's
documentation tabulates and what its tests compare that table against.

Rejected: ``gymnasium.spaces.flatten`` (it keeps infinite bounds and one-hot encodes
``Discrete``, so lengths and scales depend on the body in ways a user cannot read off), and
normalising by running statistics (that is the learner's business, ``VecNormalize``, not the
scene's).

:func:`unit_box` / :func:`from_unit`: an action ``Box`` rescaled to ``[-1, 1]``, which is
what PPO's Gaussian policies assume (SB3 warns on anything else).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs
import gymnasium
import numpy as np

__all__ = ["VectorLayout", "unit_box", "from_unit", "check_rl_options", "RLOptions",
           "OBSERVATIONS", "ACTION_SCALES", "REWARDS"]

#: a scene's ``observation`` option: its native ``Dict`` or a :class:`VectorLayout` vector
OBSERVATIONS = ("dict", "vector")
#: a scene's ``action_scale`` option: wheel speeds in m/s or in ``[-1, 1]``
ACTION_SCALES = ("native", "unit")
#: a scene's ``reward`` option: the task's own reward or it plus potential-based shaping
REWARDS = ("sparse", "shaped")


def check_rl_options(observation: str, action_scale: str, reward: str) -> bool:
    """Raise ``ValueError`` naming the option for a value not allowed; return whether any
    option differs from the default (the scene then goes through its adapter)."""
    for key, value, allowed in (("observation", observation, OBSERVATIONS),
                                ("action_scale", action_scale, ACTION_SCALES),
                                ("reward", reward, REWARDS)):
        if value not in allowed:
            raise ValueError(f"{key}: {value!r}; use one of {', '.join(map(repr, allowed))}")
    return (observation, action_scale, reward) != ("dict", "native", "sparse")


@attrs.define(eq=False)
class RLOptions:
    """A scene's RL options, checked once: the base of each scene's adapter.

    A scene subclasses it with what the options change there (its vector layouts, the native
    action spaces behind the unit ones, its potential) and builds one per env from its own
    keyword arguments, so that each plugin keeps its own defaults and documentation.
    """

    observation: str = "dict"
    action_scale: str = "native"
    reward: str = "sparse"
    #: reward per unit of potential (``reward="shaped"``)
    shaping_scale: float = 1.0
    #: the discount of the shaping term: the learner's discount for exact policy invariance
    shaping_gamma: float = 0.99
    #: whether any option differs from the default (the scene then calls its adapter)
    active: bool = attrs.field(default=False, init=False)

    def __attrs_post_init__(self) -> None:
        self.active = check_rl_options(self.observation, self.action_scale, self.reward)

    def shaping(self, old: float, new: float) -> float:
        """``F = gamma * phi(s') - phi(s)``, the potential-based shaping term (Ng, Harada &
        Russell 1999, Theorem 1) of a step from potential ``old`` to ``new``."""
        return self.shaping_gamma * new - old


class VectorLayout:
    """A ``Dict`` observation space laid out as one ``Box(0, 1, (n,), float32)``.

    Args:
        space: the ``Dict`` observation space (``Box``, ``Discrete`` and ``MultiBinary``
            entries).
        caps: ``{key: (low, high)}`` bounds replacing an entry's own (needed where those are
            infinite; scalars broadcast over the entry).
        size: pad the vector with zeros to this length (``None``: no padding).
        skip: keys left out of the vector.

    Raises:
        ValueError: an entry has an infinite bound and no cap, an entry is of another space
            type, or ``size`` is shorter than the entries.
    """

    def __init__(self, space: gymnasium.spaces.Dict,
                 caps: Mapping[str, tuple[Any, Any]] | None = None, size: int | None = None,
                 skip: tuple[str, ...] = ()) -> None:
        caps = dict(caps or {})
        self._slots: list[tuple[str, int, int, np.ndarray, np.ndarray]] = []
        names: list[str] = []
        start = 0
        for key, sub in space.spaces.items():
            if key in skip:
                continue
            low, high, shape = _bounds(key, sub)
            if key in caps:
                low = np.broadcast_to(np.asarray(caps[key][0], np.float64), shape).ravel()
                high = np.broadcast_to(np.asarray(caps[key][1], np.float64), shape).ravel()
            if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
                raise ValueError(f"observation key {key!r}: infinite bounds; give a cap "
                                 f"(caps={{{key!r}: (low, high)}})")
            span = np.where(high > low, high - low, 1.0)
            n = max(1, math.prod(shape))
            self._slots.append((key, start, start + n, low, 1.0 / span))
            names += [key] if shape in ((), (1,)) else [f"{key}[{i}]" for i in range(n)]
            start += n
        if size is not None and size < start:
            raise ValueError(f"size: {size} is shorter than the {start} entries of the layout")
        self.size = start if size is None else int(size)
        names += [f"pad[{i}]" for i in range(self.size - start)]
        self._names = tuple(names)
        self.space = gymnasium.spaces.Box(0.0, 1.0, (self.size,), np.float32)

    @property
    def length(self) -> int:
        """Elements that carry readings (the rest is padding)."""
        return self._slots[-1][2] if self._slots else 0

    def names(self) -> tuple[str, ...]:
        """One name per element: ``key`` for a scalar entry, ``key[i]`` (flattened, C order)
        otherwise, ``pad[i]`` for padding."""
        return self._names

    def encode(self, observation: Mapping[str, Any]) -> np.ndarray:
        """The observation as a float32 vector in ``[0, 1]`` (values beyond a cap clipped)."""
        out = np.zeros(self.size, np.float64)
        for key, a, b, low, scale in self._slots:
            out[a:b] = (np.asarray(observation[key], np.float64).ravel() - low) * scale
        np.clip(out, 0.0, 1.0, out=out)
        return out.astype(np.float32)


def _bounds(key: str, space: gymnasium.Space) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    if isinstance(space, gymnasium.spaces.Box):
        return (space.low.astype(np.float64).ravel(), space.high.astype(np.float64).ravel(),
                space.shape)
    if isinstance(space, gymnasium.spaces.Discrete):
        start = float(space.start)
        return np.array([start]), np.array([start + space.n - 1.0]), ()
    if isinstance(space, gymnasium.spaces.MultiBinary):
        shape = tuple(np.atleast_1d(space.n))
        n = math.prod(shape)
        return np.zeros(n), np.ones(n), shape
    raise ValueError(f"observation key {key!r}: {type(space).__name__} spaces cannot be laid "
                     f"out as a vector (Box, Discrete and MultiBinary can)")


def unit_box(space: gymnasium.spaces.Box) -> gymnasium.spaces.Box:
    """``Box(-1, 1)`` of ``space``'s shape, float32."""
    if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
        raise ValueError(f"action space {space} has infinite bounds: it cannot be scaled")
    return gymnasium.spaces.Box(-1.0, 1.0, space.shape, np.float32)


def from_unit(action: Any, space: gymnasium.spaces.Box) -> np.ndarray:
    """An action of :func:`unit_box` mapped linearly back to ``space`` (clipped to it)."""
    a = np.clip(np.asarray(action, np.float64), -1.0, 1.0)
    low = space.low.astype(np.float64)
    high = space.high.astype(np.float64)
    return low + (a + 1.0) * 0.5 * (high - low)
