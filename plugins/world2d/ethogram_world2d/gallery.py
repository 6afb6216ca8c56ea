"""Pictures of arenas: ``python -m ethogram_world2d.gallery OUT_DIR [NAME ...]``.

Renders every registered arena (or the ones named) with its start poses marked, one PNG per
arena, as in ``docs/images/arenas/``. No display is needed.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main", "render_arena"]


def render_arena(name: str, out_dir: Path, width: int = 640, pm=None) -> Path:
    """Write ``<out_dir>/<name>.png`` and return its path."""
    from ethogram_world2d import Arena, World
    from ethogram_world2d.render import save_png

    world = World(Arena.named(name, pm), render_width=width)
    world.reset(0)
    path = out_dir / f"{name}.png"
    save_png(world.render_snapshot(world.snapshot(), starts=True), path)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(allow_abbrev=False, prog="python -m ethogram_world2d.gallery")
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("names", nargs="*", help="arena names (default: all registered)")
    parser.add_argument("--width", type=int, default=640)
    args = parser.parse_args(argv)
    from ethogram import get_plugin_manager

    pm = get_plugin_manager()
    args.out_dir.mkdir(parents=True, exist_ok=True)
    for name in args.names or pm.arenas.names():
        print(render_arena(name, args.out_dir, args.width, pm))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
