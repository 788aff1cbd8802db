"""Scale-out on Ray RLlib: PPO (RLlib's new API stack) on ``sttw/NarrowTerrain-v0``
with two env runners on a local Ray cluster, the env made by RLlib through
Gymnasium's registry (the id ``sttw:sttw/NarrowTerrain-v0`` makes each env runner
process import ``sttw``, which registers it).

    python examples/rllib_ppo.py --iterations 3                # local: ray.init() starts a cluster
    RAY_ADDRESS=auto python examples/rllib_ppo.py --env-runners 32 --iterations 200   # an existing cluster

RLlib has no TD3 any more (it left the library in Ray 2.x); PPO is its default
on-policy learner, SAC (``--algo sac``) its continuous off-policy one. The dict
observation is flattened (grid 1681 + state 10) by RLlib's FlattenObservations
connector: RLlib's default encoders are MLPs and take no Dict spaces. On a
multi-node cluster nothing changes but the address: ``ray start --head`` on one
machine, ``ray start --address=HEAD:6379`` on the others, with this package
installed on every node (``pip install ./crate/py``), then run the script with
``RAY_ADDRESS=auto`` on any of them.
"""

import argparse
import json
import os
import time

import ray
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.algorithms.sac import SACConfig
from ray.rllib.connectors.env_to_module import FlattenObservations

ENV_ID = "sttw:sttw/NarrowTerrain-v0"

p = argparse.ArgumentParser()
p.add_argument("--algo", choices=["ppo", "sac"], default="ppo")
p.add_argument("--iterations", type=int, default=3)
p.add_argument("--env-runners", type=int, default=2)
p.add_argument("--terrain", default="training")
p.add_argument("--batch", type=int, default=1000, help="env steps per training iteration")
a = p.parse_args()

ray.init(address=os.environ.get("RAY_ADDRESS"), include_dashboard=False)
config = (PPOConfig() if a.algo == "ppo" else SACConfig())
config = (
    config.environment(ENV_ID, env_config={"terrain": a.terrain})
    .env_runners(num_env_runners=a.env_runners, num_envs_per_env_runner=1,
                 env_to_module_connector=lambda env, spaces=None, device=None: FlattenObservations())
    .learners(num_learners=0)
)
if a.algo == "ppo":
    config = config.training(train_batch_size_per_learner=a.batch, minibatch_size=250, num_epochs=2, lr=1e-4, gamma=0.998)
else:
    config = config.training(train_batch_size_per_learner=250, gamma=0.998, num_steps_sampled_before_learning_starts=a.batch)
algo = config.build_algo()
for i in range(a.iterations):
    t0 = time.perf_counter()
    r = algo.train()
    er = r.get("env_runners", {})
    print(json.dumps({"iteration": i + 1, "wall_s": round(time.perf_counter() - t0, 2),
                      "env_steps": er.get("num_env_steps_sampled_lifetime"),
                      "episode_return_mean": er.get("episode_return_mean"),
                      "episode_len_mean": er.get("episode_len_mean")}))
algo.stop()
ray.shutdown()
