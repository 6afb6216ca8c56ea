"""The swarm path: observation arrays, one command array, batched controllers — and that it is
the same simulation as the dict per robot and the controller per robot."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram.batch import ControllerBatch
from ethogram_foraging import foraging_v0
from ethogram_foraging._env import ForagingEnv
from ethogram_foraging.drive import build_controllers


def test_step_arrays_is_step_with_arrays():
    envs = [foraging_v0.parallel_env(max_cycles=60) for _ in range(2)]
    obs = envs[0].reset(seed=4)[0]
    envs[1].reset(seed=4)
    agents = envs[0].possible_agents
    rng = np.random.default_rng(0)
    for t in range(60):
        arrays = envs[1].observe_arrays()
        for i, agent in enumerate(agents):
            for key, value in obs[agent].items():
                assert np.array_equal(arrays[key][i], value), (t, agent, key)
                assert np.asarray(arrays[key][i]).shape == np.shape(value)
        commands = rng.uniform(-0.3, 0.5, (len(agents), 2))
        obs, rewards, term, trunc, infos = envs[0].step(dict(zip(agents, commands,
                                                                 strict=True)))
        if t % 7 == 3:  # mixing the two APIs in one episode is allowed
            got = envs[1].step(dict(zip(agents, commands, strict=True)))
            rewards2 = np.array([got[1][a] for a in agents])
            events = [got[4][a]["events"] for a in agents]
            end, truncated = got[2][agents[0]], got[3][agents[0]]
        else:
            _arrays, rewards2, end, truncated, events = envs[1].step_arrays(commands)
        assert np.array_equal(rewards2, [rewards[a] for a in agents])
        assert events == [infos[a]["events"] for a in agents]
        assert all(type(e) is tuple for e in events)
        assert (end, truncated) == (term[agents[0]], trunc[agents[0]])
        assert np.array_equal(envs[0].world.pose_array, envs[1].world.pose_array)
        if t % 5 == 1:  # the memories written back from the swarm path's arrays
            assert envs[1].snapshot()["block_in_front"] == envs[0].snapshot()["block_in_front"]
    assert not envs[1].agents  # truncated at max_cycles, as step() ends it
    with pytest.raises(RuntimeError, match="finished episode"):
        envs[1].step_arrays(commands)


def test_step_arrays_says_what_it_needs():
    env = foraging_v0.parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(5, 2\)"):
        env.step_arrays(np.zeros((4, 2)))
    env = foraging_v0.parallel_env(action_type="behavior")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action_type = 'wheels'"):
        env.step_arrays(np.zeros((5, 2)))


def test_batched_foragers_and_wanderers_act_exactly_as_one_by_one():
    """Pioneer foragers and R1 wanderers through ControllerBatch (their batched behaviors) on
    the observation arrays, against each controller on its dict: the same commands every
    cycle, through a search, a push home, a delivery and a drop."""
    def make():
        env = foraging_v0.parallel_env(max_cycles=10**6,
                                       robots={"pioneer": ("pioneer", 3), "r1": ("r1", 2)})
        return env, build_controllers(env, seed=1)

    (e1, c1), (e2, c2) = make(), make()
    obs = e1.reset(seed=1)[0]
    e2.reset(seed=1)
    agents = e1.possible_agents
    batch = ControllerBatch([c2[a] for a in agents], min_group=2)
    assert [type(b).__name__ for b in batch.groups[0].batches] == [
        "DropBatch", "_OneByOne", "AvoidanceBatch", "_OneByOne", "SearchingBatch",
        "HomingBatch", "_OneByOne", "VelocityBatch"]
    arrays = e2.observe_arrays()
    used, delivered = set(), 0
    for _ in range(300):
        actions = {a: c1[a].act(obs[a]) for a in agents}
        commands = batch.act(arrays)
        assert np.array_equal(commands, [actions[a] for a in agents])
        assert batch.winners() == [c1[a].trace.behavior for a in agents]
        used.update(batch.winners())
        obs, rewards, *_ = e1.step(actions)
        arrays, rewards2, *_ = e2.step_arrays(commands)
        delivered += sum(rewards.values())
    assert {"searching_block", "homing", "drop_block", "avoidance"} <= used
    assert delivered >= 1 and np.array_equal(e1.world.pose_array, e2.world.pose_array)
    batch.sync()
    for a in agents:
        assert (c1[a].trace.behavior, c1[a].trace.active, c1[a].cycle) == (
            c2[a].trace.behavior, c2[a].trace.active, c2[a].cycle)
        for name, behavior in c1[a].behaviors.items():
            mine = {k: v for k, v in behavior.__getstate__().items() if k != "_rng"}
            theirs = {k: v for k, v in c2[a].behaviors[name].__getstate__().items()
                      if k != "_rng"}
            assert repr(mine) == repr(theirs), (a, name)


def test_the_many_block_bookkeeping_is_the_loops(monkeypatch):
    """A swarm arena's blocks are tracked as arrays (pushing, rescues, free places): the
    same deliveries, rescues and trajectories as the loops over every block."""
    def run(many_blocks):
        monkeypatch.setattr(ForagingEnv, "MANY_BLOCKS", many_blocks)
        env = foraging_v0.parallel_env(arena="swarm-32", max_cycles=10**6, rescue_after=3.0,
                                       respawn="random",
                                       robots={"pioneer": ("pioneer", 40), "r1": ("r1", 8)})
        assert env._many_blocks is (many_blocks == 32)
        controllers = build_controllers(env, seed=1)
        env.reset(seed=1)
        batch = ControllerBatch([controllers[a] for a in env.possible_agents])
        arrays, events = env.observe_arrays(), []
        for _ in range(250):
            arrays, _r, _e, _t, happened = env.step_arrays(batch.act(arrays))
            events.append(happened)
        return env.world.pose_array.copy(), events, list(env.deliveries), env.rescues

    arrays, loops = run(32), run(10**9)
    assert np.array_equal(arrays[0], loops[0])
    assert arrays[1:] == loops[1:]
    assert sum(arrays[2]) >= 1 and arrays[3] >= 1


def test_the_documented_swarm_loop_runs():
    import re
    from pathlib import Path

    page = Path(__file__).resolve().parents[3] / "docs" / "scenes" / "foraging.md"
    if not page.is_file():
        pytest.skip("not in the repository checkout")
    section = page.read_text(encoding="utf-8").split("## The swarm path", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    exec(compile(block, "docs/scenes/foraging.md", "exec"), {})


def test_the_swarm_bench_lines_run():
    """A smoke run of the swarm closed-loop benchmark's code path (no timing asserted)."""
    from ethogram_foraging.bench import swarm_lines

    lines, met = swarm_lines(100, 1.0, 0.0, arena="swarm-10", steps=2)
    assert lines[0].startswith("swarm closed loop (100 robots in swarm-10: 10 pioneer-foragers")
    assert "x real time by CPU time" in lines[0] and ("met" in lines[0])
    assert "controllers" in lines[1] and "sensing" in lines[1] and "scene" in lines[1]
    assert "baseline one controller at a time" in lines[2] and "ratio" in lines[2]


def test_the_bench_command_parses_the_swarm_option(capsys):
    """``python -m ethogram_foraging.bench --swarm-max 10000`` (docs/world2d.md), as a quick
    run: the small-scale lines only (``--quick`` leaves the swarm lines out)."""
    from ethogram_foraging.bench import main

    assert main(["--quick", "--swarm-max", "10000"]) in (0, 1)
    out = capsys.readouterr().out
    assert "foraging env step" in out and "foraging closed loop" in out


def test_the_homes_raster_finds_every_block_in_a_home():
    """The many-block delivery test looks only at blocks in a raster cell near a home: it
    finds what testing every block against every home finds, blocks on a home's edge, on
    its bounding box's corners and outside the walls included."""
    env = foraging_v0.parallel_env(arena="swarm-32", robots={"r1": ("r1", 4)})
    env.reset(seed=0)
    n, blocks = env._n, env.world.pose_array[env._n:]
    rng = np.random.default_rng(0)
    edges = []
    for home, (x0, y0, x1, y1) in zip(env._homes, env._home_boxes, strict=True):
        a = rng.uniform(-np.pi, np.pi, 20)
        edges += [(home.x + home.radius * np.cos(a), home.y + home.radius * np.sin(a)),
                  (np.array([x0, x1, x0, x1]), np.array([y0, y1, y1, y0]))]
    xs, ys = (np.concatenate([e[k] for e in edges]) for k in (0, 1))
    found = 0
    for _ in range(4):
        places = rng.uniform(-2.0, env.arena.width + 2.0, (len(blocks), 2))
        k = min(len(xs), len(blocks) // 2)
        places[:k] = np.stack((xs, ys), axis=1)[rng.permutation(len(xs))[:k]]
        blocks[:, :2] = places
        want = [j for j, (x, y, _) in enumerate(env.world.pose_array[n:])
                if any(x0 <= x <= x1 and y0 <= y <= y1 and home.contains(x, y)
                       for home, (x0, y0, x1, y1) in zip(env._homes, env._home_boxes,
                                                         strict=True))]
        assert env._blocks_in_homes() == want
        found += len(want)
    assert found > 40
