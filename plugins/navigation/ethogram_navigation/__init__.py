"""The goal-seeking navigation scene, as a Gymnasium env.

Importing the package registers the Gymnasium id ``ethogram/Navigation-v0``::

    import gymnasium
    import ethogram_navigation  # noqa: F401

    env = gymnasium.make("ethogram/Navigation-v0", arena="khepera-goal")

The documentation page is the docstring of :mod:`ethogram_navigation.navigation_v0`.
"""

from __future__ import annotations

import gymnasium

from ethogram_navigation.navigation_v0 import (
    KHEPERA_BEHAVIORS,
    KHEPERA_SIDES,
    NavigationEnv,
    env,
)

__all__ = ["GYMNASIUM_ID", "HORIZON", "KHEPERA_BEHAVIORS", "KHEPERA_SIDES", "NavigationEnv",
           "env", "register"]

#: the Gymnasium id of the scene
GYMNASIUM_ID = "ethogram/Navigation-v0"
#: ``spec.max_episode_steps``: four times the steps the shortest collision-free way from
#: khepera-goal's start to its goal (1.32 m) takes at P1's forward speed (B1: 1.2 mm a step, a
#: third of the Khepera's top speed; P1's goal seeker and the behavior actions go no faster),
#: rounded: time to go round the walls, not to wander for ever
#: (``ethogram_navigation._rl.horizon`` computes it; a test holds the two together)
HORIZON = 4400


def register() -> None:
    """Register ``ethogram/Navigation-v0`` with Gymnasium (idempotent)."""
    if GYMNASIUM_ID not in gymnasium.registry:
        gymnasium.register(GYMNASIUM_ID,
                           entry_point="ethogram_navigation.navigation_v0:NavigationEnv",
                           max_episode_steps=HORIZON)


register()
