"""Registration only: the scene factory, imported when the scene registry is first built."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_scenes(registry):
    from ethogram_navigation.navigation_v0 import env

    registry.add(env, name="navigation")
