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


SCENES_FILE = "scenes.toml"


@functools.cache
def _table() -> dict[str, Any]:
    try:
        return tomllib.loads((files("ethogram_reinforcement") / SCENES_FILE).read_text("utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"ethogram-reinforcement's {SCENES_FILE} is not valid TOML ({exc}); "
                         f"reinstall the plugin") from None


def _damaged(where: str, what: str) -> ValueError:
    return ValueError(f"ethogram-reinforcement's {SCENES_FILE}: [{where}] {what}; reinstall "
                      f"the plugin (or fix the file if you edited it)")


def scene_settings(learner: str, scene: str, observation: Mapping[str, Any]
                   ) -> dict[str, Any] | None:
    """The parameters ``learner`` ships for ``scene`` when the robot's ``observation`` has the
    keys they read; ``None`` if none are shipped.

    Raises:
        ValueError: the learner cannot learn in that scene (the message says why).
    """
    table = _table().get(scene)
    if table is None:
        return None
    observes = table.get("observes", []) if isinstance(table, dict) else None
    if not (isinstance(observes, list) and all(isinstance(k, str) for k in observes)):
        raise _damaged(scene, "must be a table whose 'observes' is a list of observation keys")
    if any(k not in observation for k in observes):
        return None
    params = table.get(learner)
    if params is None:
        return None
    if not isinstance(params, dict):
        raise _damaged(f"{scene}.{learner}", "must be a table of the learner's parameters")
    if "cannot" in params:
        raise ValueError(str(params["cannot"]))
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
