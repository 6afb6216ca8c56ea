"""ethogram-arenas — arena layouts as TOML data files.

The files live in ``ethogram_arenas/data``; :data:`ARENAS` maps each registered name to its
path. Load one with ``ethogram_world2d.Arena.named("pen-multi")``. The schema is in
``docs/arenas.md``.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["ARENAS", "DATA", "path"]

#: the directory of the arena files
DATA = Path(str(files("ethogram_arenas") / "data"))

#: registered name -> file
ARENAS: dict[str, Path] = {p.stem: p for p in sorted(DATA.glob("*.toml"))}


def path(name: str) -> Path:
    """The file of arena ``name``."""
    try:
        return ARENAS[name]
    except KeyError:
        raise KeyError(f"no arena {name!r} in ethogram-arenas; "
                       f"arenas: {', '.join(ARENAS)}") from None
