"""Stable-Baselines3 PPO on foraging_v0 through SuperSuit: one policy shared by the Pioneers.

SuperSuit's standard conversion turns the ParallelEnv into a vector env whose every agent is
one environment of the batch (parameter sharing); ``observation="vector"`` gives every agent
the same ``Box(0, 1, (n,))`` observation, as that conversion requires. Both action types:
``--action-type wheels`` (with ``action_scale="unit"``: wheel speeds in ``[-1, 1]``) and
``--action-type behavior`` (``Discrete(8)``: which of the Pioneer's behaviors runs this step,
the bridge to the papers' learners). ``reward="shaped"`` adds progress toward a block and of
that block toward home to P2's delivery reward.

Run: ``python docs/examples/rl/sb3_foraging.py --steps 200000 --action-type behavior``
"""

from __future__ import annotations

import argparse

import supersuit as ss
from ethogram_foraging import foraging_v0
from stable_baselines3 import PPO
from stable_baselines3.common.utils import set_random_seed

#: PPO's discount and the scene's shaping_gamma (docs/rl.md, "Why the discount")
GAMMA = 0.999


def make_env(action_type: str, max_cycles: int = 1000):
    """The scene as the policy sees it: two Pioneers in pen-corners, vector observations."""
    kwargs = {"arena": "pen-corners", "robots": {"pioneer": ("pioneer", 2)},
              "max_cycles": max_cycles, "action_type": action_type,
              "observation": "vector", "reward": "shaped", "shaping_gamma": GAMMA}
    if action_type == "wheels":
        kwargs["action_scale"] = "unit"
    return foraging_v0.parallel_env(**kwargs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=200_000, help="agent steps")
    parser.add_argument("--action-type", choices=("wheels", "behavior"), default="behavior")
    parser.add_argument("--copies", type=int, default=2, help="scenes stepped together")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--save", default=None, help="write the trained policy here (.zip)")
    args = parser.parse_args(argv)

    env = make_env(args.action_type)
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, args.copies, num_cpus=0,
                                 base_class="stable_baselines3")
    # SuperSuit's SB3 wrapper cannot seed (3.11); its inner vector env can: every copy of the
    # scene then draws its own reproducible episode seeds
    venv.venv.reset(seed=args.seed)
    per_rollout = max(64, min(1024, args.steps // venv.num_envs))
    # the seed goes to torch and numpy here: PPO(seed=) would seed the vector env, which
    # SuperSuit's cannot do
    set_random_seed(args.seed)
    model = PPO("MlpPolicy", venv, n_steps=per_rollout, batch_size=64, gamma=GAMMA, verbose=0)
    model.learn(total_timesteps=args.steps)
    venv.close()

    test = make_env(args.action_type)
    obs, _ = test.reset(seed=args.seed + 1000)
    while test.agents:
        actions = {a: model.predict(obs[a], deterministic=True)[0] for a in test.agents}
        obs, _r, _term, _trunc, _info = test.step(actions)
    print(f"one greedy episode ({test.max_cycles} steps) after {args.steps} steps, "
          f"{args.action_type}: deliveries {dict(zip(test.possible_agents, test.deliveries))}")
    if args.save:
        model.save(args.save)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
