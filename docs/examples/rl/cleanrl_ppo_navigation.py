"""PPO in one file, CleanRL style (Huang et al. 2022, ``ppo_continuous_action.py``), on
Navigation-v0: every line of the algorithm in sight, the scene taken as it is.

Gymnasium's own vector env steps ``--envs`` copies of ``ethogram/Navigation-v0`` with
``observation="vector"`` (a ``Box(0, 1, (14,))``), ``action_scale="unit"`` (wheel speeds in
``[-1, 1]``) and ``reward="shaped"``; a Gaussian policy and a value network, both two layers
of 64 tanh units, learn from clipped-surrogate updates on GAE advantages.

Run: ``python docs/examples/rl/cleanrl_ppo_navigation.py --steps 200000``
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np
import torch
from torch import nn
from torch.distributions.normal import Normal

ENV_ID = "ethogram_navigation:ethogram/Navigation-v0"
#: PPO's discount and the scene's shaping_gamma (docs/rl.md, "Why the discount")
GAMMA = 0.999
ENV_KWARGS = {"observation": "vector", "action_scale": "unit", "reward": "shaped",
              "shaping_gamma": GAMMA}


def layer(n_in: int, n_out: int, std: float = np.sqrt(2)) -> nn.Linear:
    """A linear layer with orthogonal weights and zero bias (CleanRL's ``layer_init``)."""
    out = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(out.weight, std)
    nn.init.constant_(out.bias, 0.0)
    return out


class Agent(nn.Module):
    """The critic and the Gaussian actor (state-independent log standard deviation)."""

    def __init__(self, n_obs: int, n_act: int) -> None:
        super().__init__()
        self.critic = nn.Sequential(layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(),
                                    layer(64, 1, 1.0))
        self.actor_mean = nn.Sequential(layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(),
                                        layer(64, n_act, 0.01))
        self.actor_logstd = nn.Parameter(torch.zeros(1, n_act))

    def value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def act(self, x: torch.Tensor, action: torch.Tensor | None = None):
        mean = self.actor_mean(x)
        dist = Normal(mean, self.actor_logstd.expand_as(mean).exp())
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action).sum(1), dist.entropy().sum(1), self.critic(x)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=200_000, help="environment steps in all")
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--rollout", type=int, default=256, help="steps per env per update")
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--gamma", type=float, default=GAMMA,
                   help="the discount, and the scene's shaping_gamma")
    p.add_argument("--gae-lambda", type=float, default=0.95)
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--minibatches", type=int, default=8)
    p.add_argument("--clip", type=float, default=0.2)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(args.seed)

    envs = gymnasium.vector.SyncVectorEnv(
        [lambda: gymnasium.make(ENV_ID, **ENV_KWARGS | {"shaping_gamma": args.gamma})
         for _ in range(args.envs)],
        autoreset_mode=gymnasium.vector.AutoresetMode.SAME_STEP)
    n_obs = envs.single_observation_space.shape[0]
    n_act = envs.single_action_space.shape[0]
    agent = Agent(n_obs, n_act)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.lr, eps=1e-5)

    T, N = args.rollout, args.envs
    obs_buf = torch.zeros((T, N, n_obs))
    act_buf = torch.zeros((T, N, n_act))
    logp_buf, rew_buf, done_buf, val_buf = (torch.zeros((T, N)) for _ in range(4))
    obs, _ = envs.reset(seed=[int(s) for s in rng.integers(2**31, size=N)])
    obs = torch.as_tensor(obs)
    done = torch.zeros(N)
    episodes, reached, t0 = 0, 0, time.perf_counter()
    updates = max(1, args.steps // (T * N))
    for update in range(updates):
        for t in range(T):  # --- rollout
            obs_buf[t], done_buf[t] = obs, done
            with torch.no_grad():
                action, logp, _, value = agent.act(obs)
            act_buf[t], logp_buf[t], val_buf[t] = action, logp, value.flatten()
            # the scene clips to [-1, 1] itself; the Gaussian's sample is kept for the ratio
            nxt, reward, terminated, truncated, info = envs.step(action.numpy())
            rew_buf[t] = torch.as_tensor(reward, dtype=torch.float32)
            done = torch.as_tensor(np.logical_or(terminated, truncated), dtype=torch.float32)
            obs = torch.as_tensor(nxt)
            for k in np.nonzero(terminated | truncated)[0]:
                episodes += 1
                reached += "goal" in info["events"][k]
        with torch.no_grad():  # --- GAE
            next_value = agent.value(obs).flatten()
            adv = torch.zeros((T, N))
            last = torch.zeros(N)
            for t in reversed(range(T)):
                nonterminal = 1.0 - (done if t == T - 1 else done_buf[t + 1])
                following = next_value if t == T - 1 else val_buf[t + 1]
                delta = rew_buf[t] + args.gamma * following * nonterminal - val_buf[t]
                last = delta + args.gamma * args.gae_lambda * nonterminal * last
                adv[t] = last
            ret = adv + val_buf
        b_obs, b_act = obs_buf.reshape(-1, n_obs), act_buf.reshape(-1, n_act)
        b_logp, b_adv, b_ret = logp_buf.flatten(), adv.flatten(), ret.flatten()
        size = T * N
        mb = max(1, size // args.minibatches)
        for _ in range(args.epochs):  # --- clipped-surrogate updates
            order = torch.as_tensor(rng.permutation(size))
            for start in range(0, size, mb):
                i = order[start:start + mb]
                _, logp, entropy, value = agent.act(b_obs[i], b_act[i])
                ratio = (logp - b_logp[i]).exp()
                a = b_adv[i]
                a = (a - a.mean()) / (a.std() + 1e-8)
                pg = torch.max(-a * ratio, -a * ratio.clamp(1 - args.clip, 1 + args.clip)).mean()
                v = 0.5 * ((value.flatten() - b_ret[i]) ** 2).mean()
                loss = pg + 0.5 * v
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
                optimizer.step()
        print(f"update {update + 1}/{updates}: {(update + 1) * size} steps, {episodes} "
              f"episodes, {reached} reached the goal, {time.perf_counter() - t0:.0f} s",
              flush=True)
    envs.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
