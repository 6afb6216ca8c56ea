"""Multi-robot foraging in a pen: Pioneers push blocks home among wandering R1s.

This environment is the foraging scene of Michaud & Mataric (1998), "Learning from History
for Behavior-Based Mobile Robots in Non-Stationary Conditions" (Machine Learning 31), sec. 3
and 4: a 12 ft x 11 ft pen, pink blocks, a home region in a corner marked by a green
cylinder, Pioneer I robots with seven sonars and a colour-blob camera and no gripper (they
push the block), and IS Robotics R1s that wander, avoid obstacles and stay out of dark tiles
and "generated interference in the environment" (sec. 4.2). Physics, sensors and noise come
from ``ethogram-world2d``.

| Import | `from ethogram_foraging import foraging_v0` |
|---|---|
| Actions | Continuous (wheel speeds) or Discrete (`action_type="behavior"`) |
| Parallel API | Yes |
| Manual control | No |
| Agents | `agents = ['pioneer_0', 'pioneer_1', 'r1_0', 'r1_1', 'r1_2']` (default) |
| Agents | 5 (default) |
| Action shape | `(2,)`, or `Discrete(len(repertoire))` |
| Action values | `[-max_wheel_speed, max_wheel_speed]` m/s (Pioneer 0.6, R1 0.25) |
| Observation shape | Dict (below) |

## Description

Each Pioneer searches for a block, pushes it into the home region and drops it there. A block
whose centre enters a home region (any of them, in an arena with several, such as the swarm
arenas) is *delivered*: the robot that pushed it last (within
3 s) gets the delivery reward, and the block is put back after `respawn_delay` seconds at its
start place (P2's experimenters put it back) or at a random free place (`respawn="random"`).
The R1s move forward, and back up and turn away from obstacles and dark (forbidden) floor:
around the block, around home and in one corner of `pen-multi` (sec. 4.2, Fig. 13).

Drive every robot yourself (wheel commands, or one behavior per step with
`action_type="behavior"`), or let ethogram's controllers drive them: the robot specs
`pioneer-forager` (P2's subsumption wiring, Fig. 3) and `r1-wanderer`, and the experiment spec
`forage` (`ethogram run`).

## Agents

Agents are named `<prefix>_<i>` from the `robots` argument (a mapping prefix -> robot group,
in order). Every body comes from the body registry: a third party's body works as the shipped
ones do. A robot takes the arena's start pose named after it (`mine_0`) if there is one, else
the next unused `<body>_<k>` (counted over the arena, across groups: two robots never share a
start pose); robots past those start at random free places drawn from the reset seed. A start
pose that puts a robot in an obstacle, a block or another robot is an error.

## Observation space

A `Dict` per agent: the body's sensor readings (attached sensors included), plus, for a
forager (a robot with the role `"forager"` — the Pioneer's body declares it; its `camera` must
report `block` and `home`), the robot's internal state variables.

Pioneer:

| key | space | meaning |
|---|---|---|
| `sonar` | `Box(0.15, 5.0, (7,))` | metres; left side, the front five left to right (30, 15, 0, -15, -30 deg), right side; a missed echo reads 5.0 |
| `camera` | `Box((2, 4))` | rows `block`, `home`: `(seen, bearing, distance, width)` of the nearest blob, bearing in radians counter-clockwise from the optical axis (60 deg field of view; blocks missed 20 %, home 10 % of the time) |
| `bump` | `Discrete(2)` | 1 while the body touches something |
| `block_in_front` | `Discrete(2)` | the robot's belief that it pushes a block (P2's internal state variable, kept from its own camera readings and commands, never from ground truth) |
| `since_drop` | `Box(0, inf, (1,))` | seconds since the robot last dropped a block near home (10^4 before any drop) |

R1:

| key | space | meaning |
|---|---|---|
| `ir` | `Box(0, 1023, (3,))` | front infra-red, left / centre / right |
| `contact` | `Discrete(2)` | front contact switches |
| `floor` | `Box(0, 1, (1,))` | floor darkness under the gripper |

## Action space

| `action_type` | space | meaning |
|---|---|---|
| `"wheels"` (default) | `Box(-v, v, (2,), float32)` | left and right wheel speeds, m/s (clipped; the Pioneer's commands act 0.2 s late, sec. 3) |
| `"behavior"` | `Discrete(n)` | index into the robot's repertoire; the scene runs that behavior for one control period (stop if it is not applicable or has no output) |

Repertoires come from the robot group (`repertoire`), else the body (`Body.repertoire`);
the `repertoires` argument overrides them. Pioneer `searching_block, homing, drop_block,
velocity_control, avoidance, follow_side, rest, turn_randomly`; R1 `r1_forward, r1_escape`.
A behavior that takes a `period` is given the scene's `control_period`.

## Rewards

`reward_delivery` (default +1) to the deliverer, at the step its block enters home; 0
otherwise.

## Infos

`infos[agent]["events"]`: a tuple of what happened to the agent during the step:

| event | when |
|---|---|
| `bump` | a contact began (world2d) |
| `block_contact` | a contact with a block began (world2d) |
| `block_acquired` / `block_lost` | the robot started / stopped pushing a block (ground truth; lost after 1 s without contact) |
| `delivered` | a block this robot pushed entered home |
| `task_home` / `task_search` | a forager's task switched (its `block_in_front` belief rose / fell) |
| `dropped` | a forager's belief fell near home: it left its block there |

A forager's info also has `task` (`"search"` or `"home"`); with `action_type="behavior"`,
`behavior` (the behavior run this step) and, on the last step, `behavior_time` (seconds each
behavior had an output). On the step that truncates the episode, every agent's info has
`"TimeLimit.truncated": True`: Stable-Baselines3 then values the last state as the time limit's
and not as an end (SuperSuit 3.11's SB3 vector env passes infos on but reports truncation as a
plain `done`).

## Episode end

* Termination: with `end_on_delivery="<agent>"` every agent terminates at the step that agent
  delivers a block (one P2 trial: a search, a homing and a drop); `"any"`: at the first delivery
  of anyone; `""` (default): never.
* Truncation: every agent after `max_cycles` steps.

## Arguments

```python
foraging_v0.parallel_env(arena="pen-multi", robots=None, max_cycles=3000, render_mode=None,
                         control_period=0.1, substeps=2, action_type="wheels",
                         reward_delivery=1.0, respawn="start", respawn_delay=5.0,
                         rescue_after=30.0, end_on_delivery="", repertoires=None,
                         render_width=480, block_places=None, observation="dict",
                         action_scale="native", reward="sparse", shaping_scale=1.0,
                         shaping_gamma=0.99, action_repeat=1)
```

* `arena`: a registered arena name (`pen-corners`, `pen-center`, `pen-divided`, `pen-multi`)
  or the path of an arena TOML file; it needs a region of kind `home`.
* `robots`: `{prefix: (body, count)}`, `{body: count}`, or `{prefix: {"body": ..., "count":
  ..., "params": {...}, "sensors": {...}, "repertoire": [...], "roles": [...]}}` (see
  `ethogram.scene`); default `{"pioneer": ("pioneer", 2), "r1": ("r1", 3)}`.
* `max_cycles`: steps before truncation.
* `render_mode`: `None`, `"rgb_array"` or `"human"`.
* `control_period`: simulated seconds per step; `substeps`: physics steps per step.
* `action_type`: `"wheels"` or `"behavior"`.
* `reward_delivery`: reward per delivery.
* `respawn`: `"start"` or `"random"`; `respawn_delay`: seconds a delivered block stays home.
* `rescue_after`: seconds after which a block wedged against a wall or an obstacle (centre
  within 0.2 m), away from its place, that has not moved 0.3 m is put back (0: never).
* `end_on_delivery`: `""`, `"any"` or an agent name.
* `repertoires`: `{prefix or body: [behavior names]}` for `action_type="behavior"`.
* `render_width`: frame width in pixels.
* `block_places`: `[[x, y], ...]` (or `[x, y, theta]`), one per arena block: start places
  overriding the arena's.
* `action_repeat`: control periods each `step` lasts (default 1). A wheel command is held that
  long; a chosen behavior runs that long, its command computed afresh every period from the
  latest readings (a policy choosing behaviors then decides at `1 / (action_repeat *
  control_period)` Hz, which suits behaviors made to run for a while). Rewards are summed over
  the periods, `events` concatenated; `max_cycles` still counts control periods, so an
  episode has `max_cycles / action_repeat` steps. With `reward="shaped"` the shaping term
  is taken once per step, from the potential before it to the potential after it.

`reset(seed=None, options=None)`: the seed determines everything (sensor and wheel noise,
random places); `options={"poses": {agent: (x, y, theta)}}` overrides start poses for the
episode.

## Options for RL libraries

The spaces above serve ethogram's controllers and stay the default. Three options give what
Stable-Baselines3 (through SuperSuit) and RLlib take as they are (see `docs/rl.md`):

* `observation="vector"`: every agent's observation a `Box(0, 1, (n,), float32)`: the entries
  of its `Dict`, in the `Dict`'s (sorted) order, each mapped linearly from its bounds to
  `[0, 1]`, padded with zeros to the longest agent's length, so that **every agent of the
  scene has the same space** (18 with Pioneers, whatever the team; SuperSuit's
  `pettingzoo_env_to_vec_env_v1` requires one space). Camera distances read 1 at the arena's
  diagonal, `since_drop` at 60 s.
* `action_scale="unit"`: wheel actions in `Box(-1, 1, (2,), float32)` for every agent, times
  each body's top speed (Pioneer 0.6, R1 0.25 m/s).
* `reward="shaped"`: the delivery reward plus, for each forager, `gamma * phi(s') - phi(s)`
  with `phi = shaping_scale * (1.5 D k - min_j (0.5 |robot - block_j| + 1.0 d(block_j, home)))`
  over the blocks in play (ground truth; `d(block, home)` is the distance to the nearest home,
  0 inside one; `k` the robot's deliveries in the episode, `D` the arena's diagonal): going to
  a block and then pushing it home both raise the potential, the push twice as much per metre,
  and a delivery raises it by `1.5 D`, more than any next block can cost (without that term
  the step of a delivery paid about -3.5 in `pen-corners`, the cost of the next block far
  away). Potential-based shaping (Ng, Harada & Russell 1999) leaves the optimal policies
  unchanged for a learner whose discount is `shaping_gamma` (default 0.99); `shaping_scale` default 1
  per metre. While no block is in play the potential is held. Give `shaping_gamma` the
  learner's discount, near 1: the term is `(phi(s') - phi(s)) - (1 - gamma) * phi(s)`, and with
  0.99 at ten steps a second its second part, paid for every step spent far from a block
  (about 0.035 a step at the start), is as large as the first (at most 0.03 a step going to a block): 0.999 for
  both (see `docs/rl.md`). Default `reward="sparse"`: P2's delivery reward alone.

### Vector observation

A Pioneer's (a forager's) vector, then an R1's:

| index | Pioneer | R1 |
|---|---|---|
| 0 | `block_in_front` | `contact` |
| 1 | `bump` | `floor` |
| 2 | `camera[0]` (block seen) | `ir[0]` `/ 1023` |
| 3 | `camera[1]` (block bearing, `(b + pi) / (2 pi)`) | `ir[1]` |
| 4 | `camera[2]` (block distance / diagonal) | `ir[2]` |
| 5 | `camera[3]` (block width / pi) | `pad[0]` (0) |
| 6 | `camera[4]` (home seen) | `pad[1]` |
| 7 | `camera[5]` (home bearing) | `pad[2]` |
| 8 | `camera[6]` (home distance) | `pad[3]` |
| 9 | `camera[7]` (home width) | `pad[4]` |
| 10 | `since_drop` (seconds / 60) | `pad[5]` |
| 11 | `sonar[0]` (`(m - 0.15) / 4.85`) | `pad[6]` |
| 12 | `sonar[1]` | `pad[7]` |
| 13 | `sonar[2]` | `pad[8]` |
| 14 | `sonar[3]` | `pad[9]` |
| 15 | `sonar[4]` | `pad[10]` |
| 16 | `sonar[5]` | `pad[11]` |
| 17 | `sonar[6]` | `pad[12]` |

## The swarm path

At thousands of robots a dict per robot each way costs more than the robots' controllers.
`observe_arrays()` returns the current observations as one array per key, a row per robot in
`possible_agents` order: row `i` holds what `obs[agent_i][key]` holds, with its dtype and, where
all robots with the key agree, its shape (a camera row `(2, 4)`, a 0/1 reading a scalar); a
robot without the key reads NaN there. `step_arrays(commands)` takes the wheel commands as one
`(robots, 2)` array and returns `(observations, rewards, terminated, truncated, events)`: those
arrays, each robot's reward as a `(robots,)` array, whether the episode ended (every robot at
once) or was truncated, and each robot's events (the infos' `"events"` tuples). It is the
same control period as `step` (the same world step, block memories, pushing, deliveries,
respawns and rescues): the two may be mixed in one episode and give the same trajectory. It
needs `action_type="wheels"` and the native observation, action scale and reward. With
`ethogram.batch.ControllerBatch` (see the component contracts) the controllers run as arrays
too, with the commands each would give alone:

```python
from ethogram.batch import ControllerBatch
from ethogram_foraging import foraging_v0
from ethogram_foraging.drive import build_controllers

env = foraging_v0.parallel_env(arena="swarm-10",
                               robots={"pioneer": ("pioneer", 10), "r1": ("r1", 90)})
controllers = build_controllers(env, seed=0)  # one per robot, from its robot spec
env.reset(seed=0)
batch = ControllerBatch([controllers[a] for a in env.possible_agents])
arrays = env.observe_arrays()
for _ in range(20):
    arrays, rewards, terminated, truncated, events = env.step_arrays(batch.act(arrays))
batch.sync()  # every controller is now as if it had run these 20 cycles itself
assert controllers["r1_0"].cycle == 20 and arrays["ir"].shape == (100, 3)
```

The 90 R1 wanderers are stepped as one group; the 10 Pioneers, fewer than
`ethogram.batch.MIN_GROUP` (32), one by one on their rows. Swarm-scale timings:
`python -m ethogram_foraging.bench` (see [swarm scale](../world2d.md#swarm-scale) on the
world's page). `arrays_ready` says whether `step_arrays` can step the scene as configured.

**`ethogram run` takes this path by itself** for a trial that records no snapshots, when the
scene is ready for it, there are 32 robots or more and every controller falls in a group of
32 or more (a controller stepped alone would read its row of every array, NaN under keys its
robot lacks, where its dict has none): the same metrics, events, learner states and
checkpoints, byte for byte (tested), in less time: 300 cycles of 1,000 robots (100 Pioneer
foragers, 900 R1 wanderers) in `swarm-32` took 11.0 s of CPU time one robot at a time and
3.7 s on the arrays (37 and 12 ms a cycle; the difference of a 320- and a 20-cycle run, load
average 1). A swarm with a learner, or a recorded trial, runs as before.

## Version history

* v0: initial release (ethogram 0.1).
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import wrappers
from pettingzoo.utils.conversions import parallel_to_aec

from ethogram_foraging._env import ForagingEnv

__all__ = ["parallel_env", "env", "raw_env", "ForagingEnv"]


def parallel_env(**kwargs: Any) -> ForagingEnv:
    """The ParallelEnv (keyword arguments: see the module documentation)."""
    return ForagingEnv(**kwargs)


def raw_env(**kwargs: Any):
    """The AEC form without the bounds-checking wrapper."""
    return parallel_to_aec(parallel_env(**kwargs))


def env(**kwargs: Any):
    """The AEC form, through PettingZoo's standard conversion and wrappers."""
    aec = raw_env(**kwargs)
    if kwargs.get("action_type", "wheels") == "behavior":
        aec = wrappers.AssertOutOfBoundsWrapper(aec)
    else:
        aec = wrappers.ClipOutOfBoundsWrapper(aec)
    return wrappers.OrderEnforcingWrapper(aec)
