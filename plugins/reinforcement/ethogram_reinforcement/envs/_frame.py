"""RGB frames of the grid domains, drawn from their text rendering.

Why: Gymnasium's ``RecordVideo`` (and any notebook showing an episode) wants
``render_mode="rgb_array"``. The grid domains already draw themselves as text, one character
per cell; a frame is that text with each character painted as a square, so the two renderings
cannot disagree about what is where.
"""

from __future__ import annotations

import numpy as np

__all__ = ["grid_frame", "CELL", "PALETTE"]

#: pixels per grid cell
CELL = 16
#: colour of each character of the text rendering
PALETTE: dict[str, tuple[int, int, int]] = {
    ".": (235, 235, 235),  # floor
    "#": (90, 90, 90),     # wall
    "@": (40, 90, 220),    # the agent
    "G": (60, 180, 75),    # the goal
}
#: goal letters not in the palette: an active goal (upper case) and an inactive one
ACTIVE, INACTIVE = (230, 150, 30), (245, 215, 170)


def grid_frame(text: str, cell: int = CELL) -> np.ndarray:
    """An ``(h * cell, w * cell, 3)`` uint8 frame of a text grid (rows top to bottom)."""
    rows = text.splitlines()
    width = max(len(r) for r in rows)
    frame = np.empty((len(rows), width, 3), np.uint8)
    for i, row in enumerate(rows):
        for j in range(width):
            ch = row[j] if j < len(row) else "."
            frame[i, j] = PALETTE.get(ch, ACTIVE if ch.isupper() else INACTIVE)
    frame = frame.repeat(cell, axis=0).repeat(cell, axis=1)
    frame[::cell, :] = frame[:, ::cell] = 200  # grid lines
    return frame
