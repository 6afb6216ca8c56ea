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

__all__ = ["GYMNASIUM_ID", "KHEPERA_BEHAVIORS", "KHEPERA_SIDES", "NavigationEnv", "env"]

#: the Gymnasium id of the scene
GYMNASIUM_ID = "ethogram/Navigation-v0"

if GYMNASIUM_ID not in gymnasium.registry:
    gymnasium.register(GYMNASIUM_ID, entry_point="ethogram_navigation.navigation_v0:NavigationEnv")
