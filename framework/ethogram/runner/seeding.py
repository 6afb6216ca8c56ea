"""How one seed determines a whole run.

Every seed of ``experiment.seeds`` is one independent *run* of ``trials`` trials: fresh
learners, trial 0 to trials - 1. Inside it, randomness is derived with
:class:`numpy.random.SeedSequence`, never from global state:

* the scene of trial *t* is reset with ``trial_seed(seed, t)``, the first 32-bit word of
  ``SeedSequence(seed, spawn_key=(0, t))``;
* the controller of agent *a* (``pioneer_0``...) is reset once per run with a generator on
  ``SeedSequence(seed, spawn_key=(1, crc32(a)))``; the controller spawns its learners' and,
  each trial, its behaviors' generators from it.

Keying robots by the CRC-32 of their agent name (not by their position) means that adding or
removing a group on a schedule does not change the randomness of the other robots. Trial seeds
depend only on (seed, trial), so a resumed run needs no scene state.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np

from ethogram.errors import UserError

__all__ = ["trial_seed", "robot_generator", "generator_state", "restore_generator"]

SCENE_STREAM = 0
ROBOT_STREAM = 1


def _entropy(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"seed {seed!r} is not a non-negative integer; give seeds like 0:10")
    return seed


def trial_seed(seed: int, trial: int) -> int:
    """The seed the scene is reset with for ``trial`` of the run of ``seed``."""
    sequence = np.random.SeedSequence(_entropy(seed), spawn_key=(SCENE_STREAM, trial))
    return int(sequence.generate_state(1, np.uint32)[0])


def robot_generator(seed: int, agent: str) -> np.random.Generator:
    """The generator agent ``agent``'s controller is reset with in the run of ``seed``."""
    key = zlib.crc32(agent.encode("utf-8"))
    return np.random.default_rng(
        np.random.SeedSequence(_entropy(seed), spawn_key=(ROBOT_STREAM, key)))


def generator_state(generator: np.random.Generator) -> dict[str, Any]:
    """Plain data that :func:`restore_generator` brings back: bit state and children spawned."""
    return {"bit_generator": generator.bit_generator.state,
            "spawned": generator.bit_generator.seed_seq.n_children_spawned}


def restore_generator(generator: np.random.Generator, state: Mapping[str, Any]) -> None:
    """Bring a generator made by :func:`robot_generator` to a saved state, in place.

    A controller draws its per-trial generators with ``spawn``, which advances the seed
    sequence's child counter rather than the bit generator; the counter cannot be set, so the
    missing children are spawned and dropped (cheap: a few objects per trial).
    """
    generator.bit_generator.state = dict(state["bit_generator"])
    missing = int(state["spawned"]) - generator.bit_generator.seed_seq.n_children_spawned
    if missing < 0:
        raise UserError("the resume point is older than the controller it restores; "
                        "the run directory is damaged, start a new run")
    if missing:
        generator.bit_generator.seed_seq.spawn(missing)
