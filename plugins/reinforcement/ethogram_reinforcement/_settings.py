"""The configuration each learner of this plugin ships per scene (``scenes.toml``).

A tabular learner swapped in at a decision point with its defaults sees one state (an empty
discretiser) and a modular one has no goals: they cannot learn there, and a comparison of them
says nothing. :meth:`ethogram.Learner.settings_for` lets a learner say under which parameters it
can learn in a scene; this plugin keeps them as data beside its robot specs, one table per scene
type, so that a user can read (and copy) what a comparison ran with.
"""

from __future__ import annotations

import functools
import tomllib
from collections.abc import Mapping
from importlib.resources import files
from typing import Any, ClassVar

__all__ = ["SceneSettings", "scene_settings"]


@functools.cache
def _table() -> dict[str, Any]:
    return tomllib.loads((files("ethogram_reinforcement") / "scenes.toml").read_text("utf-8"))


def scene_settings(learner: str, scene: str, observation: Mapping[str, Any]
                   ) -> dict[str, Any] | None:
    """The parameters ``learner`` ships for ``scene`` when the robot's ``observation`` has the
    keys they read; ``None`` if none are shipped.

    Raises:
        ValueError: the learner cannot learn in that scene (the message says why).
    """
    table = _table().get(scene)
    if table is None or any(k not in observation for k in table.get("observes", ())):
        return None
    params = table.get(learner)
    if params is None:
        return None
    if "cannot" in params:
        raise ValueError(params["cannot"])
    return dict(params)


class SceneSettings:
    """Mixin for this plugin's learners: :meth:`ethogram.Learner.settings_for` from
    ``scenes.toml``."""

    name: ClassVar[str]

    @classmethod
    def settings_for(cls, scene: str, observation: Mapping[str, Any]
                     ) -> Mapping[str, Any] | None:
        """The parameters this learner ships for ``scene`` (see :func:`scene_settings`)."""
        return scene_settings(cls.name, scene, observation)
