"""docs/rl.md: every command and code block runs (a few hundred steps each), SB3 takes the
scenes as they are, and the learning benchmark's smoke mode prints its lines."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "rl.md").read_text()
#: the documented commands with arguments that keep them to a few hundred steps
SHORT = {"--steps": "128", "--iterations": "1"}
EXTRA = {"rllib_foraging.py": ["--batch", "100", "--max-cycles", "40"],
         "rl_benchmark.py": ["--quick", "--run", "foraging-behavior", "navigation-wheels"]}


def _commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", PAGE, flags=re.S)
    return [line for block in blocks for line in block.splitlines() if line.startswith("python ")]


def _short(command: str, tmp_path: Path) -> list[str]:
    words = shlex.split(command)
    out = [sys.executable]
    skip = False
    for i, word in enumerate(words[1:], 1):
        if skip:
            skip = False
            continue
        if word in SHORT:
            out += [word, SHORT[word]]
            skip = True
        elif word == "--minutes":
            skip = True
        else:
            out.append(word)
    script = Path(words[1]).name
    if "--replay" in words:  # replays the policy a quick run saved in tmp_path
        return out + ["--gif-every", "100", "--out", str(tmp_path)]
    out += EXTRA.get(script, [])
    if script == "rl_benchmark.py":
        out += ["--out", str(tmp_path)]
    return out


def _needs(module: str) -> None:
    pytest.importorskip(module, reason=f"{module} is in the rl dependency group (make test "
                                       f"installs it)")


COMMANDS = _commands()


def test_the_page_documents_every_example():
    scripts = {Path(shlex.split(c)[1]).name for c in COMMANDS}
    assert scripts == {"sb3_navigation.py", "sb3_foraging.py", "rllib_foraging.py",
                       "cleanrl_ppo_navigation.py", "rl_benchmark.py"}


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS, ids=[shlex.split(c)[1].split("/")[-1] + (
    "-" + shlex.split(c)[-1] if "--action-type" in c else "")
    + ("-replay" if "--replay" in c else "") for c in COMMANDS])
def test_documented_command_runs(command, tmp_path):
    _needs("stable_baselines3" if "rllib" not in command else "ray")
    if "rllib" in command:
        _needs("ray.rllib")
    env = dict(os.environ, PYTHONHASHSEED="0")
    if "--replay" in command:  # the run whose saved policy it replays, a few hundred steps
        run = shlex.split(command)[shlex.split(command).index("--replay") + 1]
        subprocess.run([sys.executable, "docs/examples/rl_benchmark.py", "--quick", "--run",
                        run, "--no-plot", "--out", str(tmp_path)], cwd=ROOT, check=True,
                       capture_output=True, timeout=900, env=env)
    proc = subprocess.run(_short(command, tmp_path), cwd=ROOT, capture_output=True, text=True,
                          timeout=900, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    if "--replay" in command:
        assert "deliveries in 300 s" in proc.stdout
        assert (tmp_path / f"{run}.gif").stat().st_size > 0
    elif "rl_benchmark" in command:
        lines = [x for x in proc.stdout.splitlines() if x.startswith("learning ")]
        assert len(lines) == 2 and "hand-written" in lines[0]
        assert (tmp_path / "learning.png").is_file()
    else:
        assert proc.stdout.strip()


@pytest.mark.slow
@pytest.mark.parametrize("index", range(2), ids=["sb3-navigation", "sb3-foraging"])
def test_documented_python_block_runs(index):
    _needs("stable_baselines3")
    _needs("supersuit")
    blocks = [b for b in re.findall(r"```python\n(.*?)```", PAGE, flags=re.S)
              if "model.learn" in b]
    exec(compile(blocks[index], f"docs/rl.md block {index}", "exec"), {})


def test_documented_rllib_config_builds():
    _needs("ray.rllib")
    block = next(b for b in re.findall(r"```python\n(.*?)```", PAGE, flags=re.S)
                 if "PPOConfig()" in b)
    from ray.rllib.algorithms.ppo import PPOConfig

    scope = {"PPOConfig": PPOConfig}
    exec(compile(block, "docs/rl.md rllib block", "exec"), scope)
    config = scope["config"]
    assert config.policies.keys() == {"pioneer", "r1"}
    assert config.policy_mapping_fn("r1_2") == "r1"


def test_sb3_env_checker_passes_on_the_vector_navigation():
    _needs("stable_baselines3")
    import gymnasium
    from stable_baselines3.common.env_checker import check_env

    env = gymnasium.make("ethogram_navigation:ethogram/Navigation-v0", observation="vector",
                         action_scale="unit", reward="shaped")
    check_env(env.unwrapped, warn=True)
