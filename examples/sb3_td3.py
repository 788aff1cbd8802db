"""Train the paper's actor with Stable-Baselines3's TD3 on the narrow-terrain env,
then export it so `sttw eval` and the playground can drive with it:

    python examples/sb3_td3.py --steps 20000 --out sb3_actor.onnx
    sttw eval --policy sb3_actor.onnx --terrain training,test1

A sketch, not the committed model's recipe (that is `sttw train --config
experiments/generalist.toml`; docs/training.md).
"""

import argparse

import gymnasium as gym
import numpy as np
from stable_baselines3 import TD3
from stable_baselines3.common.noise import NormalActionNoise

import sttw
from sttw.sb3 import PaperTD3Policy, export_actor_onnx, td3_policy_kwargs

p = argparse.ArgumentParser()
p.add_argument("--steps", type=int, default=20_000)
p.add_argument("--terrain", default="training")
p.add_argument("--out", default="sb3_actor.onnx")
p.add_argument("--seed", type=int, default=0)
a = p.parse_args()

env = gym.make("sttw/NarrowTerrain-v0", terrain=a.terrain)
model = TD3(PaperTD3Policy, env, policy_kwargs=td3_policy_kwargs(), batch_size=250, gamma=0.998, tau=1e-3,
            learning_rate=1e-4, buffer_size=min(a.steps, 200_000), learning_starts=min(5000, a.steps // 4),
            action_noise=NormalActionNoise(np.zeros(1), np.full(1, 0.035)), seed=a.seed, device="cpu", verbose=1)
model.learn(total_timesteps=a.steps)
export_actor_onnx(model, a.out)
print(f"actor written to {a.out}; check it with: sttw eval --policy {a.out} --terrain {a.terrain}")
