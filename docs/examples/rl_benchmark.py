"""Learning benchmark: does PPO learn the scenes, against a random policy and the hand-written
controller measured in the same run?

Runs (each its own process with ``--run NAME``, or all of them one after the other):

* ``foraging-wheels`` / ``foraging-behavior``: Stable-Baselines3 PPO through SuperSuit on
  ``foraging_v0``, one Pioneer in ``pen-corners``, ``observation="vector"``,
  ``reward="shaped"``; wheel actions (``action_scale="unit"``) or behaviors as actions
  (``Discrete(8)``, the Pioneer's repertoire, each choice held ``--repeat`` control periods,
  ``action_repeat``). Measured: deliveries per simulated hour of the trained policy (its
  actions sampled, as in training; the greedy policy's rate is printed beside it), against uniformly random actions of the same type, the hand-written forager
  (``pioneer-forager``: P2's subsumption wiring) and the behavior-history learner
  (``pioneer-history``: P2's learner, learning while it is measured), all on the same seeds.
  Target: PPO at least a quarter of the hand-written forager's rate.
* ``navigation-wheels`` / ``navigation-behavior``: PPO on ``ethogram/Navigation-v0``
  (``khepera-goal``, ``observation="vector"``, ``reward="shaped"``, the registration's
  horizon); wheel actions in ``[-1, 1]`` or P1's basic behaviors B1..B5 as actions. Measured:
  the share of episodes that reach the goal, against random actions and the shipped goal
  seeker, ``khepera-goal-seeker`` (P1 Fig. 6: a hierarchy of wall followers and avoiders over
  "go to the goal"), as learned by P1's two-stage protocol in the committed reproduction
  (``python -m ethogram_perceptive_graph.reproduce``; episode ``k`` starts from attempt ``k``
  mod 10), with ``go_to_goal`` alone (its context 1) beside it. Target: at least half.

PPO's discount and the scenes' ``shaping_gamma`` are both ``--gamma`` (0.999; 0.9999 for
navigation-behavior, whose shortest way to the goal is longer than 0.999's horizon: see docs/rl.md,
"Why the discount"). Training stops after ``--minutes`` of wall-clock time (or ``--steps``). Every run writes
``<out>/<run>.json`` (the curve: training episodes' outcomes against environment steps and
minutes; the evaluation); ``--plot`` draws ``<out>/learning.png`` from whatever runs are
there. ``--quick`` is the smoke mode of the test suite (a few hundred steps, one short
evaluation episode each): its numbers mean nothing.

Run: ``python docs/examples/rl_benchmark.py --minutes 30`` (``make bench`` does).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

RUNS = ("foraging-wheels", "foraging-behavior", "navigation-wheels", "navigation-behavior")
#: the issue's targets
FORAGING_TARGET = 0.25   # of the hand-written forager's deliveries per simulated hour
NAVIGATION_TARGET = 0.5  # share of episodes reaching the goal
#: foraging evaluation episodes: 300 simulated seconds (the scene's default episode)
FORAGING_CYCLES = 3000
#: evaluation episodes per policy
FORAGING_EPISODES = 10
NAVIGATION_EPISODES = 20
#: foraging training episodes: 100 simulated seconds (more start states per step of training)
TRAIN_CYCLES = 1000
NAV_ID = "ethogram_navigation:ethogram/Navigation-v0"  # gymnasium imports the plugin
#: both scenes' simulated seconds per step (their default control period)
CONTROL_PERIOD = 0.1
#: PPO's discount, and the scenes' ``shaping_gamma``: potential-based shaping leaves the optimal
#: policies unchanged only for a learner with the shaping's discount. With 0.99 the shaping
#: term ``gamma * phi(s') - phi(s) = (phi(s') - phi(s)) - (1 - gamma) phi(s)`` pays for
#: standing still far away (``phi < 0``) more than moving closer earns (see docs/rl.md)
GAMMA = 0.999
#: ... but 0.9999 for Navigation with B1..B5 as actions: they move the Khepera at most 1.2 mm a
#: step, so the shortest way takes 1,100 steps, longer than 0.999's horizon (1 / (1 - gamma)
#: = 1,000 steps): the goal would be worth 0.999^1100 = 0.33 from the start, and the term
#: ``(1 - gamma) phi`` (0.0013 a step there) would outweigh going forward (at most 0.0012 a
#: step), so that a bump, which ends that cost, would pay. Wheel actions go 4 mm a step.
RUN_GAMMA = {"navigation-behavior": 0.9999}
#: foraging-behavior's action_repeat: a chosen behavior runs 0.3 s, a decision at 3.3 Hz. The
#: hand-written forager's own choices given as the actions deliver 16 per simulated hour held
#: 0.1 s, 12 held 0.2 s or 0.3 s, and none held 0.5 s (3 episodes each): a behavior without an
#: output stops the robot for the rest of its hold, and the drop and the avoidance need quick
#: switches
REPEAT = 3


# --- scenes ---------------------------------------------------------------------------------

def foraging_env(action_type: str, rl: bool = True, max_cycles: int = FORAGING_CYCLES,
                 gamma: float = GAMMA, repeat: int = 1) -> Any:
    from ethogram_foraging import foraging_v0

    kwargs: dict[str, Any] = {"arena": "pen-corners", "robots": {"pioneer": ("pioneer", 1)},
                              "max_cycles": max_cycles, "action_type": action_type}
    if rl:
        kwargs |= {"observation": "vector", "reward": "shaped", "shaping_gamma": gamma,
                   "action_repeat": repeat}
        if action_type == "wheels":
            kwargs["action_scale"] = "unit"
    return foraging_v0.parallel_env(**kwargs)


def navigation_kwargs(action_type: str, gamma: float = GAMMA) -> dict[str, Any]:
    kwargs: dict[str, Any] = {"observation": "vector", "reward": "shaped",
                              "shaping_gamma": gamma, "action_type": action_type}
    if action_type == "wheels":
        kwargs["action_scale"] = "unit"
    return kwargs


# --- training -------------------------------------------------------------------------------

def _callback(minutes: float, curve: list[dict[str, Any]], task: str, period: float):
    from stable_baselines3.common.callbacks import BaseCallback

    class Clock(BaseCallback):
        """Stops training after ``minutes``; records training episodes for the curve."""

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()
            n = self.training_env.num_envs
            self.delivered = [0] * n
            self.length = [0] * n

        def _on_step(self) -> bool:
            infos = self.locals["infos"]
            dones = self.locals["dones"]
            for k, info in enumerate(infos):
                self.length[k] += 1
                events = info.get("events", ())
                if task == "foraging":
                    self.delivered[k] += events.count("delivered")
                if dones[k]:
                    point = {"steps": int(self.num_timesteps),
                             "minutes": (time.perf_counter() - self.t0) / 60}
                    if task == "foraging":
                        point["per_hour"] = self.delivered[k] / (self.length[k] * period) * 3600
                    else:
                        point["goal"] = "goal" in events
                    curve.append(point)
                    self.delivered[k] = 0
                    self.length[k] = 0
            return (time.perf_counter() - self.t0) < minutes * 60

    return Clock()


def gamma_of(run: str, args: argparse.Namespace) -> float:
    """PPO's discount and the scene's ``shaping_gamma`` for ``run`` (``--gamma`` if given)."""
    return args.gamma if args.gamma is not None else RUN_GAMMA.get(run, GAMMA)


def repeat_of(run: str, args: argparse.Namespace) -> int:
    """Control periods per action of ``run`` (``action_repeat`` of foraging's behavior runs)."""
    return args.repeat if run == "foraging-behavior" else 1


def train(run: str, args: argparse.Namespace, curve: list[dict[str, Any]]) -> Any:
    """A PPO model trained on ``run``'s scene for ``args.minutes`` (or ``args.steps``)."""
    from stable_baselines3 import PPO
    import torch
    from stable_baselines3.common.utils import set_random_seed

    task, action_type = run.split("-")
    if task == "foraging":
        import supersuit as ss

        venv = ss.pettingzoo_env_to_vec_env_v1(
            foraging_env(action_type, max_cycles=TRAIN_CYCLES, gamma=gamma_of(run, args),
                         repeat=repeat_of(run, args)))
        venv = ss.concat_vec_envs_v1(venv, args.envs, num_cpus=0,
                                     base_class="stable_baselines3")
        # SuperSuit's SB3 wrapper cannot seed (3.11); its inner vector env can: every copy of
        # the scene then draws its own reproducible episode seeds
        venv.venv.reset(seed=args.seed)
    else:
        from stable_baselines3.common.env_util import make_vec_env

        venv = make_vec_env(NAV_ID, n_envs=args.envs, seed=args.seed,
                            env_kwargs=navigation_kwargs(action_type, gamma_of(run, args)))
    n_steps = args.n_steps if args.steps > 10_000 else 64
    # the seed goes to torch and numpy here, not through PPO(seed=): that seeds the vector env,
    # which SuperSuit's cannot do
    set_random_seed(args.seed)
    torch.set_num_threads(1)  # small networks: threads only fight the simulation for cores
    ent_coef = args.ent_coef if action_type == "behavior" else 0.0
    model = PPO("MlpPolicy", venv, n_steps=n_steps,
                batch_size=min(args.batch, n_steps * args.envs), gamma=gamma_of(run, args),
                gae_lambda=args.gae_lambda, ent_coef=ent_coef, verbose=0)
    model.learn(total_timesteps=args.steps,
                callback=_callback(args.minutes, curve, task,
                                   CONTROL_PERIOD * repeat_of(run, args)))
    venv.close()
    return model


# --- evaluation -----------------------------------------------------------------------------

def _rate(deliveries: int, cycles: int, period: float = 0.1) -> float:
    return deliveries / (cycles * period) * 3600


def eval_foraging_policy(action_type: str, act, seeds: list[int], cycles: int,
                         repeat: int = 1) -> float:
    """Deliveries per simulated hour of ``act(obs) -> action`` on the RL form of the scene."""
    deliveries = total = 0
    env = foraging_env(action_type, max_cycles=cycles, repeat=repeat)
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        while env.agents:
            obs, _r, _t, _tr, _i = env.step({a: act(obs[a]) for a in env.agents})
        deliveries += sum(env.deliveries)
        total += env._cycles
    return _rate(deliveries, total)


def eval_foraging_controller(spec: str, seeds: list[int], cycles: int) -> float:
    """Deliveries per simulated hour of ethogram controllers from robot spec ``spec``; a
    learner in the spec keeps learning from one episode to the next."""
    from ethogram_foraging.drive import build_controllers

    env = foraging_env("wheels", rl=False, max_cycles=cycles)
    controllers = build_controllers(env, {"pioneer": spec}, seed=0)
    deliveries = total = 0
    for trial, seed in enumerate(seeds):
        obs, _ = env.reset(seed=seed)
        for c in controllers.values():
            c.begin_trial(trial)
        while env.agents:
            actions = {a: controllers[a].act(obs[a]) for a in env.agents}
            obs, rewards, _t, _tr, _i = env.step(actions)
            for a, r in rewards.items():
                if r:
                    controllers[a].feedback(r)
        for a, c in controllers.items():
            c.end_trial({"deliveries": float(env.deliveries[env.possible_agents.index(a)])})
        deliveries += sum(env.deliveries)
        total += env._cycles
    return _rate(deliveries, total)


def eval_navigation_policy(action_type: str, act, seeds: list[int]) -> float:
    """Share of episodes of ``act(obs) -> action`` that reach the goal."""
    import gymnasium

    env = gymnasium.make(NAV_ID, **navigation_kwargs(action_type))
    reached = 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            obs, _r, terminated, truncated, info = env.step(act(obs))
            done = terminated or truncated
        reached += "goal" in info["events"]
    return reached / len(seeds)


#: the shipped goal seeker's learned states: P1's two-stage protocol at P1's criterion, ten
#: attempts (``python -m ethogram_perceptive_graph.reproduce``, committed with its results)
SEEKER_STATES = (Path(__file__).resolve().parents[1] / "reproductions" / "perceptive-graph"
                 / "paper-criterion" / "states")


def eval_navigation_goal_seeker(seeds: list[int]) -> float:
    """Share of episodes the shipped goal seeker reaches the goal: ``khepera-goal-seeker``
    (P1 Fig. 6, the hierarchy of wall followers and avoiders over "go to the goal"), episode
    ``k`` starting from the hierarchy learned by attempt ``k`` (mod 10) of P1's reproduction,
    and learning on from there as P1's agents do; FWL / FWR as in P1 (no BLK: a human sent it
    during training)."""
    import gymnasium
    from ethogram import get_plugin_manager
    from ethogram_perceptive_graph.reproduce import build_controller
    from ethogram_perceptive_graph.signals import P1Signals

    pm = get_plugin_manager()
    states = sorted(SEEKER_STATES.glob("seed*-a0.json"),
                    key=lambda p: int(p.name[4:].split("-")[0]))
    if not states:
        raise SystemExit(f"error: no learned goal seeker states in {SEEKER_STATES}")
    env = gymnasium.make(NAV_ID)
    reached = 0
    for k, seed in enumerate(seeds):
        controller = build_controller(pm, "a0")
        controller.reset(np.random.default_rng(seed))
        controller.load_state_dict(json.loads(states[k % len(states)].read_text()))
        controller.begin_trial(0)
        signals = P1Signals()
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            obs, _r, terminated, truncated, info = env.step(controller.act(signals(obs)))
            done = terminated or truncated
        reached += "goal" in info["events"]
    return reached / len(seeds)


def eval_navigation_go_to_goal(seeds: list[int]) -> float:
    """Share of episodes the hand-written ``go_to_goal`` behavior reaches the goal."""
    import gymnasium
    from ethogram.plugins import get_plugin_manager

    behavior = get_plugin_manager().registry("behavior").get("go_to_goal")()
    env = gymnasium.make(NAV_ID)
    reached = 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        behavior.reset(np.random.default_rng(seed))
        done = False
        while not done:
            obs, _r, terminated, truncated, info = env.step(behavior.command(obs))
            done = terminated or truncated
        reached += "goal" in info["events"]
    return reached / len(seeds)


def evaluate(run: str, model: Any, quick: bool, seed: int, repeat: int = 1,
             episodes: int = 0) -> dict[str, Any]:
    task, action_type = run.split("-")
    greedy = (lambda obs: model.predict(obs, deterministic=True)[0])
    # the policy PPO trains and is measured by: its actions sampled (torch's generator, seeded)
    sampled = (lambda obs: model.predict(obs, deterministic=False)[0])
    if task == "foraging":
        cycles = 200 if quick else FORAGING_CYCLES
        seeds = [10_000 + seed * 100 + k
                 for k in range(1 if quick else episodes or FORAGING_EPISODES)]
        space = foraging_env(action_type).action_space("pioneer_0")
        space.seed(seed)
        out = {"unit": "deliveries per simulated hour",
               "ppo": eval_foraging_policy(action_type, sampled, seeds, cycles, repeat),
               "ppo_greedy": eval_foraging_policy(action_type, greedy, seeds, cycles, repeat),
               "random": eval_foraging_policy(action_type, lambda _o: space.sample(), seeds,
                                              cycles, repeat),
               "hand_written": eval_foraging_controller("pioneer-forager", seeds, cycles),
               "behavior_history": eval_foraging_controller("pioneer-history", seeds, cycles),
               "episodes": len(seeds), "episode_seconds": cycles * 0.1}
        out["ratio"] = out["ppo"] / out["hand_written"] if out["hand_written"] else math.nan
        out["target"] = f">= {FORAGING_TARGET:g} x hand-written"
        out["met"] = bool(out["ratio"] >= FORAGING_TARGET)
        return out
    import gymnasium

    seeds = [20_000 + seed * 100 + k
             for k in range(2 if quick else episodes or NAVIGATION_EPISODES)]
    space = gymnasium.make(NAV_ID, **navigation_kwargs(action_type)).action_space
    space.seed(seed)
    out = {"unit": "share of episodes reaching the goal",
           "ppo": eval_navigation_policy(action_type, sampled, seeds),
           "ppo_greedy": eval_navigation_policy(action_type, greedy, seeds),
           "random": eval_navigation_policy(action_type, lambda _o: space.sample(), seeds),
           "hand_written": eval_navigation_goal_seeker(seeds),
           "go_to_goal": eval_navigation_go_to_goal(seeds),
           "episodes": len(seeds)}
    out["target"] = f">= {NAVIGATION_TARGET:g}"
    out["met"] = bool(out["ppo"] >= NAVIGATION_TARGET)
    return out


# --- the trained policy: saved as plain arrays, replayed -----------------------------------

def save_policy(policy: Any, path: Path) -> None:
    """The trained policy's parameters as an ``.npz`` of plain arrays (no pickle)."""
    np.savez_compressed(path, **{k: v.detach().cpu().numpy()
                                 for k, v in policy.state_dict().items()})


def load_policy(run: str, path: Path) -> Any:
    """The PPO policy of ``run`` (SB3's default MLP) with the parameters saved in ``path``."""
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy

    task, action_type = run.split("-")
    if task == "foraging":
        env = foraging_env(action_type)
        spaces = env.observation_space("pioneer_0"), env.action_space("pioneer_0")
    else:
        import gymnasium

        env = gymnasium.make(NAV_ID, **navigation_kwargs(action_type))
        spaces = env.observation_space, env.action_space
    policy = ActorCriticPolicy(*spaces, lr_schedule=lambda _progress: 0.0)
    with np.load(path) as saved:
        policy.load_state_dict({k: torch.from_numpy(saved[k]) for k in saved.files})
    policy.set_training_mode(False)
    return policy


def replay(run: str, args: argparse.Namespace, out: Path) -> int:
    """Play the first foraging evaluation episode of ``run``'s saved policy (sampled, as
    measured), print where every delivered block came from, and write ``<out>/<run>.gif``."""
    import imageio.v2 as imageio
    import torch

    task, action_type = run.split("-")
    if task != "foraging":
        raise SystemExit("error: --replay: only the foraging runs (their deliveries) are "
                         "replayed; use foraging-wheels or foraging-behavior")
    path = out / f"{run}-policy.npz"
    if not path.is_file():
        raise SystemExit(f"error: --replay: no saved policy {path}; run --run {run} first")
    policy = load_policy(run, path)
    torch.manual_seed(args.seed)
    env = foraging_env(action_type, repeat=repeat_of(run, args), max_cycles=FORAGING_CYCLES)
    env.render_mode = "rgb_array"
    homes = [h.shape for h in env.arena.regions_of("home")]
    obs, _ = env.reset(seed=10_000 + args.seed * 100)
    n = len(env.possible_agents)
    frames = []
    before = env.world.pose_array[n:, :2].tolist()
    # per block: where it was put (the start, or where it was put back) and the way since
    placed = {j: (p, 0.0) for j, p in enumerate(before)}
    while env.agents:
        obs, _r, _t, _tr, infos = env.step(
            {a: policy.predict(obs[a], deterministic=False)[0] for a in env.agents})
        if env._cycles % args.gif_every == 0:
            frames.append(env.render())
        now = env.world.pose_array[n:, :2].tolist()
        for j, (p, q) in enumerate(zip(before, now, strict=True)):
            step = math.dist(p, q)
            if step > 0.3:  # a jump: the scene put the block back
                placed[j] = (q, 0.0)
            else:
                placed[j] = (placed[j][0], placed[j][1] + step)
        before = now
        for a, info in infos.items():
            if "delivered" in info.get("events", ()):
                j = max((j for j, (x, y) in enumerate(now)
                         if any(h.contains(x, y) for h in homes)),
                        key=lambda j: placed[j][1])
                (x0, y0), way = placed[j]
                placed[j] = (now[j], 0.0)
                print(f"t = {env._cycles * CONTROL_PERIOD:6.1f} s: {a} delivered block {j}, "
                      f"pushed {way:.2f} m from ({x0:.2f}, {y0:.2f}) to "
                      f"({now[j][0]:.2f}, {now[j][1]:.2f}) in home")
    gif = out / f"{run}.gif"
    imageio.mimsave(gif, frames, duration=args.gif_every * CONTROL_PERIOD / 4, loop=0)
    print(f"{sum(env.deliveries)} deliveries in {env._cycles * CONTROL_PERIOD:.0f} s; "
          f"{gif} (every {args.gif_every}th control period, 4 x real time)")
    return 0


# --- report ---------------------------------------------------------------------------------

def line(run: str, result: dict[str, Any]) -> str:
    """The benchmark line of one run."""
    ev = result["eval"]
    repeat = result.get("action_repeat", 1)
    held = f" held {repeat * CONTROL_PERIOD:g} s" if repeat > 1 else ""
    head = (f"learning {run} (PPO, {result['action']}{held}, shaped reward with gamma "
            f"{result['ppo']['gamma']:g}, "
            f"{result['minutes']:.1f} min wall, {result.get('cpu_minutes', 0):.1f} min CPU, "
            f"load average {result['load_average'][0]:.1f} -> {result['load_average'][1]:.1f}, "
            f"{result['steps']:,} steps of training): ")
    if run.startswith("foraging"):
        return (head + f"{ev['ppo']:.1f} deliveries/simulated h (greedy: "
                f"{ev['ppo_greedy']:.1f}); random {ev['random']:.1f}, "
                f"hand-written pioneer-forager {ev['hand_written']:.1f}, behavior-history "
                f"learner {ev['behavior_history']:.1f}; ratio to hand-written "
                f"{ev['ratio']:.2f} (target >= {FORAGING_TARGET:g}) "
                f"{'MET' if ev['met'] else 'NOT MET'}")
    return (head + f"{ev['ppo']:.0%} of {ev['episodes']} episodes reach the goal (greedy: "
            f"{ev['ppo_greedy']:.0%}); random "
            f"{ev['random']:.0%}, hand-written: the shipped goal seeker "
            f"khepera-goal-seeker {ev['hand_written']:.0%}, go_to_goal alone "
            f"{ev.get('go_to_goal', math.nan):.0%} "
            f"(target >= {NAVIGATION_TARGET:.0%}) {'MET' if ev['met'] else 'NOT MET'}")


def plot(out: Path) -> Path | None:
    """``learning.png``: the training curves of every run found in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    results = {r: json.loads((out / f"{r}.json").read_text()) for r in RUNS
               if (out / f"{r}.json").exists()}
    if not results:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for run, result in results.items():
        task, action_type = run.split("-")
        ax = axes[0 if task == "foraging" else 1]
        curve = result["curve"]
        if not curve:
            continue
        key = "per_hour" if task == "foraging" else "goal"
        values = np.array([float(p[key]) for p in curve])
        steps = np.array([p["steps"] for p in curve])
        k = max(1, len(values) // 20)
        smooth = np.convolve(values, np.ones(k) / k, mode="valid")
        gamma = result.get("ppo", {}).get("gamma", 0.99)
        ax.plot(steps[k - 1:], smooth, label=f"PPO, {action_type} actions, shaped reward, "
                                             f"gamma {gamma:g} (eval {result['eval']['ppo']:.2g}"
                                             f", greedy {result['eval']['ppo_greedy']:.2g})")
        ev = result["eval"]
        ax.axhline(ev["hand_written"], ls="--", color="grey")
        ax.axhline(ev["random"], ls=":", color="black")
        if "behavior_history" in ev:
            ax.axhline(ev["behavior_history"], ls="-.", color="tab:brown")
    axes[0].plot([], [], ls="-.", color="tab:brown", label="behavior-history learner")
    axes[0].set_title("foraging_v0, 1 Pioneer, pen-corners")
    axes[0].set_ylabel("deliveries per simulated hour (training episodes)")
    axes[1].set_title("Navigation-v0, khepera-goal")
    axes[1].set_ylabel("share of training episodes reaching the goal")
    for ax in axes:
        ax.set_xlabel("environment steps")
        ax.plot([], [], ls="--", color="grey",
                label="hand-written (pioneer-forager / khepera-goal-seeker)")
        ax.plot([], [], ls=":", color="black", label="random actions")
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "learning.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_one(run: str, args: argparse.Namespace, out: Path) -> dict[str, Any]:
    curve: list[dict[str, Any]] = []
    t0, c0 = time.perf_counter(), time.process_time()
    load = os.getloadavg()[0]
    model = train(run, args, curve)
    minutes = (time.perf_counter() - t0) / 60
    cpu_minutes = (time.process_time() - c0) / 60
    steps = int(model.num_timesteps)
    ppo = {"gamma": gamma_of(run, args), "envs": args.envs, "n_steps": args.n_steps,
           "batch": args.batch, "gae_lambda": args.gae_lambda,
           "ent_coef": args.ent_coef if run.endswith("behavior") else 0.0}
    save_policy(model.policy, out / f"{run}-policy.npz")
    result = {"run": run, "action": run.split("-")[1] + " actions", "reward": "shaped",
              "ppo": ppo, "action_repeat": repeat_of(run, args), "minutes": minutes,
              "cpu_minutes": cpu_minutes, "load_average": [load, os.getloadavg()[0]], "steps": steps,
              "seed": args.seed, "curve": curve,
              "eval": evaluate(run, model, args.quick, args.seed, repeat_of(run, args),
                               args.eval_episodes)}
    (out / f"{run}.json").write_text(json.dumps(result, indent=1))
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--run", nargs="*", choices=RUNS, default=list(RUNS))
    parser.add_argument("--minutes", type=float, default=30.0,
                        help="wall-clock minutes of training per run (default 30)")
    parser.add_argument("--steps", type=int, default=10_000_000,
                        help="at most this many environment steps per run")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--gamma", type=float, default=None,
                        help=f"PPO's discount and the scenes' shaping_gamma (default {GAMMA}; "
                             f"navigation-behavior {RUN_GAMMA['navigation-behavior']})")
    parser.add_argument("--envs", type=int, default=4, help="vector envs (default 4)")
    parser.add_argument("--n-steps", type=int, default=512,
                        help="PPO steps per env per update (default 512)")
    parser.add_argument("--batch", type=int, default=256, help="PPO minibatch (default 256)")
    parser.add_argument("--gae-lambda", type=float, default=0.95)
    parser.add_argument("--eval-episodes", type=int, default=0,
                        help=f"evaluation episodes per policy (default {FORAGING_EPISODES} "
                             f"foraging, {NAVIGATION_EPISODES} navigation)")
    parser.add_argument("--repeat", type=int, default=REPEAT,
                        help=f"foraging-behavior: control periods per chosen behavior "
                             f"(action_repeat, default {REPEAT})")
    parser.add_argument("--ent-coef", type=float, default=0.01,
                        help="entropy bonus of the behavior-action runs (default 0.01)")
    parser.add_argument("--out", default="runs/rl-benchmark", help="results directory")
    parser.add_argument("--plot", action="store_true", help="only draw learning.png")
    parser.add_argument("--replay", choices=("foraging-wheels", "foraging-behavior"),
                        help="play one evaluation episode of this run's saved policy "
                             "(<out>/<run>-policy.npz): its deliveries, <out>/<run>.gif")
    parser.add_argument("--gif-every", type=int, default=5,
                        help="--replay: one GIF frame every this many control periods")
    parser.add_argument("--quick", action="store_true", help="smoke run (numbers mean nothing)")
    parser.add_argument("--no-plot", action="store_true",
                        help="do not draw learning.png (runs in parallel: draw it once after)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.quick:
        args.steps = min(args.steps, 256)
    if args.replay:
        return replay(args.replay, args, out)
    status = 0
    if not args.plot:
        for run in args.run:
            result = run_one(run, args, out)
            print(line(run, result), flush=True)
            status |= not result["eval"]["met"]
    path = None if args.no_plot else plot(out)
    if path is not None:
        print(f"curves: {path}", file=sys.stderr)
    return 0 if args.quick else int(status)


if __name__ == "__main__":
    raise SystemExit(main())
