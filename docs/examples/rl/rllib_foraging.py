"""RLlib multi-agent PPO on foraging_v0: one policy for the Pioneers, one for the R1s.

RLlib is the engine that takes a training run past one machine: the same config runs on a
Ray cluster with more env runners (``--runners``) and learners. The scene goes in through
RLlib's own PettingZoo wrapper; ``observation="vector"`` and ``action_scale="unit"`` give
every agent a ``Box`` observation and action, ``reward="shaped"`` a denser reward.

Run: ``python docs/examples/rl/rllib_foraging.py --iterations 20``
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

#: the scene as the policies see it: P2's default team (two Pioneers, three R1s), pen-multi
#: PPO's discount and the scene's shaping_gamma, equal and near 1 (docs/rl.md, "Why the discount")
GAMMA = 0.999
ENV_CONFIG = {"observation": "vector", "action_scale": "unit", "reward": "shaped",
              "shaping_gamma": GAMMA, "max_cycles": 500}
#: how many times to start Ray's node before giving up (see :func:`start_ray`)
START_ATTEMPTS = 4


def env_creator(config: dict[str, Any]):
    """The RLlib env: foraging_v0 in RLlib's ParallelPettingZooEnv (runs on every runner)."""
    from ethogram_foraging import foraging_v0
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    return ParallelPettingZooEnv(foraging_v0.parallel_env(**config))


def policy_of(agent_id: str, *args: Any, **kwargs: Any) -> str:
    """``pioneer_1`` -> ``pioneer``: one policy per agent group."""
    return agent_id.rsplit("_", 1)[0]


def build(runners: int = 0, batch: int = 4000, config: dict[str, Any] | None = None):
    """The PPO algorithm, built."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    register_env("ethogram_foraging", env_creator)
    cfg = (PPOConfig()
           .environment("ethogram_foraging", env_config=dict(ENV_CONFIG | (config or {})))
           .multi_agent(policies={"pioneer", "r1"}, policy_mapping_fn=policy_of)
           .env_runners(num_env_runners=runners, rollout_fragment_length="auto")
           .training(gamma=GAMMA, train_batch_size_per_learner=batch,
                     minibatch_size=min(batch, 128), num_epochs=2))
    return cfg.build_algo()


def start_ray(num_cpus: int, attempts: int = START_ATTEMPTS) -> None:
    """``ray.init``, tried again when the node does not come up in time.

    Ray 2.x waits a fixed 30 s for the new node to register (``ray/_private/node.py``; no
    setting changes it), which a loaded machine can exceed: a failed start is shut down and
    tried again, up to ``attempts`` times, before its error goes to the caller.
    """
    import ray

    for attempt in range(1, attempts + 1):
        try:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False,
                     configure_logging=False)
            return
        except Exception as error:  # Ray raises a bare Exception for the start time-out
            ray.shutdown()
            if attempt == attempts or "timed out during startup" not in str(error):
                raise
            print(f"Ray's node did not start in 30 s (attempt {attempt} of {attempts}); "
                  f"trying again", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--batch", type=int, default=4000, help="agent steps per iteration")
    parser.add_argument("--runners", type=int, default=0,
                        help="remote env runners (0: sample in the driver)")
    parser.add_argument("--max-cycles", type=int, default=ENV_CONFIG["max_cycles"])
    args = parser.parse_args(argv)
    import ray

    start_ray(max(1, args.runners + 1))
    try:
        algo = build(args.runners, args.batch, {"max_cycles": args.max_cycles})
        for i in range(args.iterations):
            result = algo.train()
            runners = result.get("env_runners", {})
            ret = runners.get("agent_episode_returns_mean", {})
            steps = result.get("num_env_steps_sampled_lifetime",
                               runners.get("num_env_steps_sampled_lifetime", 0))
            print(f"iteration {i + 1}: {steps} env steps; mean episode return per agent "
                  f"{ {k: round(float(v), 3) for k, v in ret.items()} }", flush=True)
        algo.stop()
    finally:
        ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
