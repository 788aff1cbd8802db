"""Stable-Baselines3 for ``sttw/NarrowTerrain-v0``: the paper's actor network as a
features extractor, and the export of a trained TD3 actor to the ONNX contract
that ``sttw eval`` and the playground accept.

The network is the one of crate/train/src/net_spec.rs (§3.4)::

    s_A [1,41,41] -> Conv 1->4, 5x5, stride 3 -> ReLU -> LRN -> flatten 676 -> FC1 128 -+
    s_B [10] / STATE_SCALE -> FC2 64 --------------------------------------------------+- concat 192 -> ReLU
    -> FC3 128 -> ReLU -> FC4 1 -> tanh (x 10 N m in the exported graph)

``PaperFeatures`` is everything up to the concatenation's ReLU; SB3's actor adds
FC3/FC4/tanh with ``net_arch=dict(pi=[128], qf=[128])``. The critics are the
paper's too (``PaperTD3Policy``): each of the two has its own convolution trunk,
and the action joins s_B before FC2 (11 -> 64). Stock SB3 critics share one
features extractor between the two Q-networks and append the action after it:
less work per update than the paper's (and the Rust trainer's) network.

Requires ``torch`` and ``stable-baselines3`` (``pip install sttw[sb3]``).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.td3.policies import MultiInputPolicy
from torch import nn

from sttw._sttw import GRID_COLS, GRID_ROWS, MAX_STEER_TORQUE_NM, STATE_NAMES

# Divisors that bring each raw s_B entry to order one inside the network, the same
# as the Rust trainer's (net_spec::STATE_SCALE, models/td3_actor.json "state_scale"):
# previous action / 10 N m, speed / 7 m/s, steer, yaw, roll / 0.5 rad, rates / 2 rad/s,
# accelerations / 10 rad/s^2.
STATE_SCALE = (10.0, 7.0, 0.5, 2.0, 0.5, 0.5, 2.0, 2.0, 10.0, 10.0)

# The ONNX contract (docs/python.md): input names and shapes, output name and shape.
ONNX_INPUTS = {"grid": (1, 1, GRID_ROWS, GRID_COLS), "state": (1, len(STATE_NAMES))}
ONNX_OUTPUT = ("torque_nm", (1, 1))


class _GridTrunk(nn.Module):
    """s_A -> Conv 1->4, 5x5, stride 3 -> ReLU -> LRN -> flatten -> FC1.

    The local response normalisation (eq. 3, MATLAB's constants alpha = 1e-4,
    beta = 0.75, K = 2, a 3-channel window) is written as a fixed 1x1 convolution
    of the squares, so the exported graph is Conv/Mul/Pow/Div only: ops the ONNX
    guard and tract take on every platform.
    """

    def __init__(self, conv_channels=4, conv_kernel=5, conv_stride=3, fc1=128, lrn_size=3, lrn_alpha=1e-4, lrn_beta=0.75, lrn_k=2.0):
        super().__init__()
        side = (GRID_ROWS - conv_kernel) // conv_stride + 1
        self.conv = nn.Conv2d(1, conv_channels, conv_kernel, stride=conv_stride)
        self.fc1 = nn.Linear(conv_channels * side * side, fc1)
        window = torch.zeros(conv_channels, conv_channels, 1, 1)
        for c in range(conv_channels):
            for d in range(max(0, c - lrn_size // 2), min(conv_channels, c + lrn_size // 2 + 1)):
                window[c, d] = lrn_alpha / lrn_size
        self.register_buffer("lrn_window", window)
        self.lrn_beta, self.lrn_k = lrn_beta, lrn_k

    def forward(self, grid: torch.Tensor) -> torch.Tensor:
        a = torch.relu(self.conv(grid.reshape(-1, 1, GRID_ROWS, GRID_COLS)))
        a = a / (self.lrn_k + nn.functional.conv2d(a * a, self.lrn_window)) ** self.lrn_beta
        return self.fc1(torch.flatten(a, 1))


class PaperFeatures(BaseFeaturesExtractor):
    """The paper's actor up to the concatenation (see the module doc): the grid
    trunk's FC1 and s_B / STATE_SCALE -> FC2, concatenated, ReLU."""

    def __init__(self, observation_space: spaces.Dict, fc1: int = 128, fc2: int = 64):
        super().__init__(observation_space, features_dim=fc1 + fc2)
        self.trunk = _GridTrunk(fc1=fc1)
        self.fc2 = nn.Linear(len(STATE_NAMES), fc2)
        self.register_buffer("state_scale", torch.tensor(STATE_SCALE, dtype=torch.float32))

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        b = self.fc2(observations["state"] / self.state_scale)
        return torch.relu(torch.cat([self.trunk(observations["grid"]), b], dim=1))


class _PaperQ(nn.Module):
    """One critic (§3.4): the grid trunk; [s_B / scale, action / 1] -> FC2 (11 -> 64);
    concat 192 -> ReLU -> FC3 128 -> ReLU -> FC4 1. SB3 hands the action already
    normalised to [-1, 1]."""

    def __init__(self, fc1: int = 128, fc2: int = 64, fc3: int = 128):
        super().__init__()
        self.trunk = _GridTrunk(fc1=fc1)
        self.fc2 = nn.Linear(len(STATE_NAMES) + 1, fc2)
        self.fc3 = nn.Linear(fc1 + fc2, fc3)
        self.fc4 = nn.Linear(fc3, 1)
        self.register_buffer("state_scale", torch.tensor(STATE_SCALE, dtype=torch.float32))

    def forward(self, obs: dict[str, torch.Tensor], action: torch.Tensor) -> torch.Tensor:
        b = self.fc2(torch.cat([obs["state"] / self.state_scale, action], dim=1))
        h = torch.relu(torch.cat([self.trunk(obs["grid"]), b], dim=1))
        return self.fc4(torch.relu(self.fc3(h)))


class PaperCritic(ContinuousCritic):
    """TD3's twin critics in the paper's shape, each with its own trunk (no features
    extractor shared between them, none shared with the actor)."""

    def __init__(self, observation_space, action_space, *args, n_critics: int = 2, **kwargs):
        super().__init__(observation_space, action_space, *args, n_critics=n_critics, **kwargs)
        for idx in range(n_critics):
            delattr(self, f"qf{idx}")
        # SB3 made a features extractor for this critic; the paper's has none.
        self.features_extractor = nn.Identity()
        self.q_networks = []
        for idx in range(n_critics):
            q = _PaperQ()
            self.add_module(f"qf{idx}", q)
            self.q_networks.append(q)

    def _obs(self, obs):
        return preprocess_obs(obs, self.observation_space, normalize_images=False)

    def forward(self, obs, actions):
        obs = self._obs(obs)
        return tuple(q(obs, actions) for q in self.q_networks)

    def q1_forward(self, obs, actions):
        return self.q_networks[0](self._obs(obs), actions)


class PaperTD3Policy(MultiInputPolicy):
    """SB3's TD3 policy with the paper's actor and critics:
    ``TD3(PaperTD3Policy, env, policy_kwargs=td3_policy_kwargs())``."""

    def make_critic(self, features_extractor=None) -> ContinuousCritic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return PaperCritic(**critic_kwargs).to(self.device)


def td3_policy_kwargs() -> dict[str, Any]:
    """``policy_kwargs`` for ``TD3(PaperTD3Policy, ...)`` (or ``"MultiInputPolicy"``,
    with SB3's own critics) with the paper's actor."""
    return dict(features_extractor_class=PaperFeatures, net_arch=dict(pi=[128], qf=[128]), share_features_extractor=False)


class _ExportedActor(nn.Module):
    """grid [1,1,41,41], state [1,10] (raw SI) -> torque_nm [1,1], N m."""

    def __init__(self, actor: nn.Module, max_torque_nm: float):
        super().__init__()
        self.features = actor.features_extractor
        self.mu = actor.mu
        self.max_torque_nm = max_torque_nm

    def forward(self, grid: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        return self.mu(self.features({"grid": grid, "state": state})) * self.max_torque_nm


def export_actor_onnx(model, path: "str | os.PathLike[str]", opset: int = 17) -> None:
    """Writes ``model``'s actor (an SB3 TD3/DDPG with ``PaperFeatures`` on this env's
    action space, ±10 N m) as an ONNX file under the contract: inputs ``grid``
    [1, 1, 41, 41] and ``state`` [1, 10] float32 (raw observations), output
    ``torque_nm`` [1, 1] float32 in N m. SB3's actor ends in tanh and SB3 scales
    its [-1, 1] to the action space; the graph does that scaling itself."""
    low, high = model.action_space.low, model.action_space.high
    if not (np.allclose(low, -MAX_STEER_TORQUE_NM) and np.allclose(high, MAX_STEER_TORQUE_NM)):
        raise ValueError(f"the model's action space is [{low}, {high}]; the contract's is ±{MAX_STEER_TORQUE_NM} N m")
    actor = _ExportedActor(model.actor, MAX_STEER_TORQUE_NM).to("cpu").eval()
    grid = torch.zeros(ONNX_INPUTS["grid"], dtype=torch.float32)
    state = torch.zeros(ONNX_INPUTS["state"], dtype=torch.float32)
    state[0, 1] = 25.0 / 3.6
    with torch.no_grad():
        torch.onnx.export(
            actor,
            (grid, state),
            os.fspath(path),
            input_names=list(ONNX_INPUTS),
            output_names=[ONNX_OUTPUT[0]],
            opset_version=opset,
            dynamo=False,
        )


def torch_torque_nm(model, grid: np.ndarray, state: np.ndarray) -> float:
    """The torque the SB3 model's actor gives (deterministic), N m: what the exported
    graph must reproduce."""
    obs = {"grid": np.asarray(grid, np.float32).reshape(1, GRID_ROWS, GRID_COLS), "state": np.asarray(state, np.float32).reshape(1, -1)}
    action, _ = model.predict(obs, deterministic=True)
    return float(np.asarray(action).reshape(-1)[0])
