"""``docs/examples/swarm.toml`` runs with ``ethogram run`` and replays to a GIF, as its header
says: 100 robots placed at free places in the swarm-10 arena (shortened here to 15 cycles)."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from ethogram.cli import main

SPEC = Path(__file__).resolve().parents[1] / "docs" / "examples" / "swarm.toml"


def test_swarm_example_runs_and_replays_to_a_gif(tmp_path, capsys):
    out = tmp_path / "swarm"
    assert main(["run", str(SPEC), "--out", str(out), "--trials", "1", "--quiet",
                 "--set", "experiment.max_cycles=15"]) == 0
    assert "1 of 1 trials" in capsys.readouterr().out
    gif = out / "trial-0.gif"
    assert main(["replay", str(out), "--trial", "0", "--out", str(gif)]) == 0
    with Image.open(gif) as image:
        assert image.n_frames >= 15
    header = SPEC.read_text()
    assert "ethogram run docs/examples/swarm.toml --out runs/swarm" in header
    assert "ethogram replay runs/swarm --trial 0 --out runs/swarm/trial-0.gif" in header
