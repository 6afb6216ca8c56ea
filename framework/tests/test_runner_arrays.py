"""ethogram.runner.arrays: a swarm trial on a scene's arrays gives what the per-robot loop gives."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram import Controller, Subsumption
from ethogram.batch import row_view
from ethogram.runner.arrays import MIN_ROBOTS, batch_for, run_cycles

from .test_kernel_batch import robot


class TellingSubsumption(Subsumption):
    """Subsumption that keeps every reward it is given (a grouped arbiter with feedback)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.told = []

    def feedback(self, reward=0.0, *, failure=False):
        self.told.append((reward, failure))


def telling(seed):
    c = robot(seed)
    c2 = Controller(c.behaviors, TellingSubsumption(layers=list(c.behaviors)), [])
    c2.reset(seed)
    return c2


class Swarm:
    """A scripted parallel scene with the swarm path: random observations, rewards and
    events, every robot ending at ``end``; it keeps the commands it was given."""

    arrays_ready = True

    def __init__(self, n, end, seed=0):
        self.possible_agents = [f"r_{i}" for i in range(n)]
        self.agents = list(self.possible_agents)
        self.rng = np.random.default_rng(seed)
        self.end, self.cycle, self.commands = end, 0, []
        self.arrays = self._draw()

    def _draw(self):
        n = len(self.possible_agents)
        return {"near": self.rng.uniform(0, 1, n).astype(np.float32),
                "seen": (self.rng.random(n) < 0.3).astype(np.int64)}

    def observe_arrays(self):
        return self.arrays

    def step_arrays(self, commands):
        self.commands.append(np.array(commands))
        self.cycle += 1
        n = len(self.possible_agents)
        self.arrays = self._draw()
        reward = self.rng.normal(0, 1, n)
        kinds = self.rng.integers(0, 6, n)
        events = [("bump",) if k == 1 else ("failure", "bump") if k == 2 else () for k in kinds]
        done = self.cycle >= self.end
        if done:
            self.agents = []
        return self.arrays, reward, done, False, events


def per_robot(env, controllers, limit):
    """The trial loop's way (experiment.Experiment._trial), on the scene's arrays as rows."""
    agents = env.possible_agents
    rewards = dict.fromkeys(agents, 0.0)
    events = {a: {} for a in agents}
    log, ended, cycle = [], {a: (0, 0) for a in agents}, 0
    arrays = env.observe_arrays()
    live = list(agents)
    while live and cycle < limit:
        commands = np.array([tuple(controllers[a].act(row_view(arrays, r)))
                             for r, a in enumerate(agents)])
        arrays, reward, term, trunc, happened = env.step_arrays(commands)
        for r, a in enumerate(agents):
            rewards[a] += float(reward[r])
            for name in happened[r]:
                events[a][name] = events[a].get(name, 0) + 1
                log.append({"seed": 3, "trial": 1, "cycle": cycle, "agent": a, "event": name})
            controllers[a].feedback(float(reward[r]), failure="failure" in happened[r])
            if term or trunc:
                ended[a] = (int(term), int(trunc))
        cycle += 1
        live = list(env.agents)
    return rewards, events, ended, log, cycle


@pytest.mark.parametrize(("end", "limit"), [(7, 20), (50, 9)])
def test_a_batch_on_the_arrays_gives_the_per_robot_loop_s_trial(end, limit):
    n = 2 * MIN_ROBOTS
    make = [robot] * MIN_ROBOTS + [telling] * MIN_ROBOTS
    results = []
    for way in ("arrays", "rows"):
        env = Swarm(n, end)
        controllers = {a: f(s) for s, (a, f) in enumerate(zip(env.possible_agents, make))}
        if way == "arrays":
            batch = batch_for(env, controllers)
            assert batch is not None and not batch.alone and len(batch.groups) == 2
            rewards = dict.fromkeys(env.possible_agents, 0.0)
            events = {a: {} for a in env.possible_agents}
            ended, log = {a: (0, 0) for a in env.possible_agents}, []
            cycle = run_cycles(env, batch, limit, rewards, events, ended, log, 3, 1)
            got = (rewards, events, ended, log, cycle)
        else:
            got = per_robot(env, controllers, limit)
        told = [controllers[a].arbiter.told for a in env.possible_agents[MIN_ROBOTS:]]
        states = [c.state_dict() for c in controllers.values()]
        results.append((got, np.array(env.commands), told, states))
    (fast, cmd_fast, told_fast, st_fast), (slow, cmd_slow, told_slow, st_slow) = results
    assert fast[4] == slow[4] == min(end, limit)
    assert np.array_equal(cmd_fast, cmd_slow)
    assert fast[:4] == slow[:4]  # rewards (the same float sums), events, ends, the event log
    assert told_fast == told_slow and all(told_fast)  # every reward, every failure
    assert any(failure for told in told_fast for _, failure in told)
    assert st_fast == st_slow


def test_the_arrays_are_not_taken_for_few_robots_or_a_controller_alone():
    few = Swarm(MIN_ROBOTS - 1, 5)
    assert batch_for(few, {a: robot(s) for s, a in enumerate(few.possible_agents)}) is None
    env = Swarm(MIN_ROBOTS + 1, 5)
    controllers = {a: robot(s, learner=s == 0) for s, a in enumerate(env.possible_agents)}
    assert batch_for(env, controllers) is None  # a learner is stepped alone
    env.arrays_ready = False
    assert batch_for(env, {a: robot(s) for s, a in enumerate(env.possible_agents)}) is None
