"""A trial's control cycles on a scene's swarm path: observations and commands as arrays.

Why: a PettingZoo step moves a dict per robot each way, and the trial loop asks each
controller in turn; at a thousand robots that Python work costs several times the world's
step and sensing (measured on the foraging scene, 1,000 robots: 75 ms a cycle one robot at a
time, 13 ms on the swarm path). A scene that offers the swarm path -- ``observe_arrays()``,
``step_arrays(commands)`` and ``arrays_ready`` true (``ethogram_foraging.foraging_v0``, see
docs/scenes/foraging.md) -- is stepped here instead, every controller in one
:class:`ethogram.batch.ControllerBatch`.

Nothing changes but the speed: the batch gives each robot the command and the random draws
its controller gives alone, the scene's two paths make the same trajectory for the same
commands, and the rewards, events, feedback and conclusions reach each controller as in
:meth:`ethogram.runner.experiment.Experiment._trial`'s loop (tested: the same metrics and
learner states either way). The loop takes this path only for trials that record no
snapshots (a recording reads each controller's trace every cycle), whose
controllers the batch steps as groups (:func:`batch_for`), from :data:`MIN_ROBOTS` robots up
(below, arrays cost more than they save).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ethogram.arbiter import Arbiter
from ethogram.batch import MIN_GROUP, ControllerBatch, row_view
from ethogram.controller import Controller

__all__ = ["MIN_ROBOTS", "batch_for", "run_cycles"]

#: the fewest robots a trial runs on the swarm path (a batch's smallest group)
MIN_ROBOTS = MIN_GROUP


def batch_for(env: Any, controllers: Mapping[str, Controller]) -> ControllerBatch | None:
    """The batch of a trial's controllers when the trial can run on ``env``'s swarm path (a
    reset parallel scene, every robot live), else ``None``: the scene offers the path now,
    there are :data:`MIN_ROBOTS` robots or more, and the batch steps every controller as part
    of a group -- a controller stepped alone (a learner, a lifecycle method) reads its robot's
    row of every array, NaN under the keys its robot lacks, where its dict would have no
    such key, so such trials keep the dicts."""
    agents = list(getattr(env, "agents", ()))
    if (len(agents) < MIN_ROBOTS or not getattr(env, "arrays_ready", False)
            or not callable(getattr(env, "step_arrays", None))
            or list(getattr(env, "possible_agents", ())) != agents
            or set(agents) != set(controllers)):
        return None
    batch = ControllerBatch([controllers[a] for a in agents])
    return None if batch.alone else batch


def _needs_feedback(controller: Controller) -> bool:
    """Whether :meth:`Controller.feedback` does anything for a grouped ``controller`` (a batch
    group has no decision point and no learning arbiter): its arbiter's own ``feedback``."""
    return type(controller.arbiter).feedback is not Arbiter.feedback


def run_cycles(env: Any, batch: ControllerBatch, limit: int | None, rewards: dict[str, float],
               events: dict[str, dict[str, int]], ended: dict[str, tuple[int, int]],
               log: list[dict[str, Any]] | None, seed: int, trial: int) -> int:
    """Run the trial's cycles on the swarm path with ``batch`` (:func:`batch_for`).

    ``rewards``, ``events``, ``ended`` and ``log`` (``None``: events not logged) are the trial
    loop's, filled as it fills them (a grouped controller makes no learner choice to log); at
    the end every controller has been synchronised and told
    :meth:`~ethogram.Controller.conclude`, as the trial loop tells them.

    Returns:
        the cycles run.
    """
    agents = list(env.possible_agents)
    ordered = batch.controllers
    told = [(r, c) for r, c in enumerate(ordered) if _needs_feedback(c)]
    total = np.zeros(len(agents))
    arrays = env.observe_arrays()
    cycle = 0
    try:
        while limit is None or cycle < limit:
            arrays, reward, terminated, truncated, happened = env.step_arrays(batch.act(arrays))
            total += reward
            failed = set()
            for r, names in enumerate(happened):
                if names:
                    agent = agents[r]
                    counts = events[agent]
                    for name in names:
                        counts[name] = counts.get(name, 0) + 1
                        if log is not None:
                            log.append({"seed": seed, "trial": trial, "cycle": cycle,
                                        "agent": agent, "event": name})
                    if "failure" in names:
                        failed.add(r)
            for r, controller in told:
                controller.feedback(float(reward[r]), failure=r in failed)
            cycle += 1
            if terminated or truncated:
                for agent in agents:
                    ended[agent] = (int(bool(terminated)), int(bool(truncated)))
                break
    finally:
        batch.sync()
    for r, agent in enumerate(agents):
        rewards[agent] += float(total[r])
    for r, controller in enumerate(ordered):
        controller.conclude(row_view(arrays, r))
    return cycle
