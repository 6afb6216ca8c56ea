"""Stable-Baselines3 PPO on Navigation-v0: the scene as it is, no wrapper of your own.

``observation="vector"`` gives a ``Box(0, 1, (14,))`` observation, ``action_scale="unit"``
wheel speeds in ``[-1, 1]``, ``reward="shaped"`` progress along the shortest way to the goal on
top of +1 goal / -1 bump. The episode horizon comes with the registration
(``spec.max_episode_steps``).

Run: ``python docs/examples/rl/sb3_navigation.py --steps 100000 --save nav_ppo.zip``
"""

from __future__ import annotations

import argparse

import gymnasium
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

#: PPO's discount and the scene's shaping_gamma, equal (what keeps the shaping potential-based)
#: and near 1: with 0.99 the shaping pays more for staying far from the goal than for going
#: there (docs/rl.md, "Why the discount")
GAMMA = 0.999


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=100_000, help="environment steps")
    parser.add_argument("--envs", type=int, default=4, help="environments stepped together")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--save", default=None, help="write the trained policy here (.zip)")
    args = parser.parse_args(argv)

    # "module:id": gymnasium imports the plugin, which registers the id
    kwargs = {"observation": "vector", "action_scale": "unit", "reward": "shaped",
              "shaping_gamma": GAMMA}
    venv = make_vec_env("ethogram_navigation:ethogram/Navigation-v0", n_envs=args.envs,
                        seed=args.seed, env_kwargs=kwargs)
    model = PPO("MlpPolicy", venv, n_steps=max(64, min(1024, args.steps // args.envs)),
                batch_size=64, gamma=GAMMA, seed=args.seed, verbose=0)
    model.learn(total_timesteps=args.steps)

    env = gymnasium.make("ethogram_navigation:ethogram/Navigation-v0", **kwargs)
    obs, _ = env.reset(seed=args.seed + 1000)
    done, ret, steps, events = False, 0.0, 0, []
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        steps += 1
        events += info["events"]
        done = terminated or truncated
    print(f"one greedy episode after {args.steps} steps: {steps} steps, return {ret:.2f}, "
          f"goal reached: {'goal' in events}")
    if args.save:
        model.save(args.save)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
