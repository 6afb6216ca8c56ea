"""``ethogram replay``: a recorded trial re-rendered from its log, as a GIF, MP4 or PNG frame.

Replay does not re-simulate: it rebuilds the scene with the recorded parameters and asks it to
draw each recorded snapshot (``render_snapshot(snapshot, labels)``, see :mod:`ethogram.scene`),
the label of each robot being the behavior that had control in that cycle. So a replay is
exact even if the scene's physics changed since, and costs only the drawing.

Record trials with ``[record] snapshots = [0, 59]`` (or ``"all"``) in the experiment spec.
GIFs are written with imageio (``pip install 'ethogram[replay]'``); MP4 needs an ffmpeg
plugin for imageio (``imageio-ffmpeg`` or ``av``) and says so when it is missing.
"""

from __future__ import annotations

import importlib.util
import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ethogram.errors import UnknownComponentError, UserError
from ethogram.runner import rundir
from ethogram.runner.experiment import make_scene

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["snapshot_file", "render_frames", "replay", "FORMATS"]

FORMATS = (".gif", ".mp4", ".png")
MAX_FPS = 50.0
#: colours a GIF frame can have
GIF_COLOURS = 256


def snapshot_file(run_dir: Path, seed: int, trial: int) -> Path:
    """Where the snapshots of ``trial`` of the run of ``seed`` are."""
    return run_dir / "snapshots" / f"seed-{seed}" / f"trial-{trial}.jsonl"


def _recorded(run_dir: Path, seed: int) -> list[int]:
    folder = run_dir / "snapshots" / f"seed-{seed}"
    return sorted(int(p.stem.split("-")[1]) for p in folder.glob("trial-*.jsonl"))


def render_frames(run_dir: str | Path, trial: int, *, seed: int | None = None,
                  pm: PluginManager | None = None,
                  progress: Callable[[int, int], None] | None = None
                  ) -> tuple[list[np.ndarray], float]:
    """The frames of a recorded trial and the simulated seconds between two frames
    (``progress(frames drawn, frames)`` is called as they are drawn)."""
    run_dir = Path(run_dir)
    metadata = rundir.read_metadata(run_dir)
    with rundir.damaged(run_dir / rundir.METADATA):
        seeds = [int(s) for s in metadata["seeds"]]
        period = min(float(g["control_period"])
                     for g in metadata["resolved"]["robots"].values())
    if seed is None:
        seed = seeds[0]
    elif seed not in seeds:
        raise UserError(f"--seed {seed}: the run has seeds {seeds}")
    path = snapshot_file(run_dir, seed, trial)
    if not path.is_file():
        recorded = _recorded(run_dir, seed)
        which = f"recorded trials of seed {seed}: {recorded}" if recorded else \
            "no trial was recorded"
        raise UserError(f"--trial {trial}: no snapshots of trial {trial} in {run_dir} ({which}); "
                        f"add [record] snapshots = [{trial}] (or \"all\") to the spec and run "
                        f"again")
    with open(path, encoding="utf-8", errors="replace") as f, rundir.damaged(path):
        header = json.loads(f.readline())
        lines = [json.loads(line) for line in f if line.strip()]
        scene, kwargs, ts = str(header["scene"]), dict(header["kwargs"]), header["trial_seed"]
        steps = [(int(line["cycle"]), line["snapshot"], line["labels"]) for line in lines]
    if pm is None:
        from ethogram.plugins import get_plugin_manager

        pm = get_plugin_manager()
    try:
        factory = pm.scenes.get(scene)
    except UnknownComponentError as exc:
        raise UserError(f"replay needs the scene that recorded the run: {exc}") from None
    try:
        env = make_scene(scene, factory, kwargs, render_mode="rgb_array", pm=pm)
    except UserError:
        env = make_scene(scene, factory, kwargs, pm=pm)
    frames = []
    with rundir.damaged(path):  # a snapshot the scene cannot draw was edited or is foreign
        env.reset(seed=ts)
        for _cycle, snapshot, labels in steps:
            frame = np.asarray(env.render_snapshot(snapshot, labels=labels or None))
            if frame.ndim != 3 or frame.shape[2] not in (3, 4):
                raise UserError(f"scene {scene!r}: render_snapshot returned an array of "
                                f"shape {frame.shape}, not an RGB image")
            frames.append(frame.astype(np.uint8, copy=False))
            if progress is not None and (len(frames) % 10 == 0 or len(frames) == len(steps)):
                progress(len(frames), len(steps))
    env.close()
    if not frames:
        raise UserError(f"{path}: no snapshot recorded")
    step = (steps[1][0] - steps[0][0]) if len(steps) > 1 else 1
    return frames, period * step


def replay(run_dir: str | Path, trial: int, out: str | Path, *, seed: int | None = None,
           fps: float | None = None, frame: int | None = None,
           pm: PluginManager | None = None,
           progress: Callable[[int, int], None] | None = None) -> Path:
    """Write a recorded trial to ``out`` (``.gif``, ``.mp4``, or one ``.png`` frame);
    ``progress(frames drawn, frames)`` is called while drawing."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise UserError(f"--out {out}: cannot write {suffix or 'files without a suffix'}; "
                        f"give a file ending in {', '.join(FORMATS)}")
    if fps is not None and not fps > 0:
        raise UserError(f"--fps: expected a positive number, got {fps}")
    try:
        import imageio.v3 as iio
    except ImportError:
        raise UserError("replay needs imageio, which is not installed; "
                        "pip install 'ethogram[replay]'") from None
    if suffix == ".mp4" and not (_has("imageio_ffmpeg") or _has("av")):
        raise UserError("writing .mp4 needs an ffmpeg plugin for imageio, and none is installed; "
                        "pip install imageio-ffmpeg, or write a .gif")
    frames, seconds = render_frames(run_dir, trial, seed=seed, pm=pm, progress=progress)
    if fps is None:
        fps = min(MAX_FPS, 1.0 / seconds) if seconds > 0 else 10.0
    with rundir.writing(out):
        out.open("wb").close()  # fails here, cleanly, rather than inside imageio's writer
        if suffix == ".png":
            index = len(frames) // 2 if frame is None else frame
            if not -len(frames) <= index < len(frames):
                raise UserError(f"--frame {index}: the trial has {len(frames)} frames")
            iio.imwrite(out, frames[index])
        elif suffix == ".gif":
            shapes = {f.shape for f in frames}
            if len(shapes) > 1:
                raise UserError(f"the scene drew frames of different sizes {sorted(shapes)}")
            _write_gif(out, frames, fps)
        else:
            _write_mp4(out, frames, fps)
    return out


def _has(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def gif_palette(images: list[Any]) -> Any:
    """One palette image for every frame of a GIF: the frames' own colours when they have at
    most 256 between them (then the GIF is exact), else a median cut of a sample of frames.

    Why one palette: Pillow otherwise quantizes each frame anew (a median cut per frame), which
    was four fifths of the demo's replay time; a scene drawn in flat colours has a few dozen.
    """
    from PIL import Image

    colours: set[tuple[int, ...]] = set()
    for im in images:
        found = im.getcolors(maxcolors=GIF_COLOURS + 1)
        if found is None:
            break
        colours.update(c for _n, c in found)
        if len(colours) > GIF_COLOURS:
            break
    else:
        flat = [v for c in sorted(colours) for v in c]
        palette = Image.new("P", (1, 1))
        palette.putpalette(flat + flat[:3] * (GIF_COLOURS - len(colours)))
        return palette
    sample = images[:: max(1, len(images) // 8)]
    width, height = sample[0].size
    montage = Image.new("RGB", (width, height * len(sample)))
    for i, im in enumerate(sample):
        montage.paste(im, (0, i * height))
    return montage.quantize(GIF_COLOURS, method=Image.Quantize.MEDIANCUT)


def _write_gif(out: Path, frames: list[np.ndarray], fps: float) -> None:
    from PIL import Image

    images = [Image.fromarray(np.ascontiguousarray(f[..., :3])) for f in frames]
    palette = gif_palette(images)
    indexed = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    indexed[0].save(out, format="GIF", save_all=True, append_images=indexed[1:],
                    duration=1000.0 / fps, loop=0)


def _write_mp4(out: Path, frames: list[np.ndarray], fps: float) -> None:
    stack: Any = np.stack([f[..., :3] for f in frames])
    # even sizes: the usual H.264 pixel format needs them
    stack = stack[:, : stack.shape[1] // 2 * 2, : stack.shape[2] // 2 * 2]
    if _has("av"):
        import imageio.v3 as iio

        iio.imwrite(out, stack, fps=fps, codec="libx264", plugin="pyav")
    else:
        import imageio.v2 as iio2

        iio2.mimwrite(out, list(stack), fps=fps)
