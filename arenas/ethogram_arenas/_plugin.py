"""ethogram-arenas' hook: every TOML file in ``data/`` registered under its file stem."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_arenas(registry):
    from ethogram_arenas import ARENAS

    for name, path in ARENAS.items():
        registry.add(path, name=name)
