"""Stable-Baselines3 for ``sttw/NarrowTerrain-v0``: the paper's actor network as a
features extractor, and the export of a trained TD3 actor to the ONNX contract
that ``sttw eval`` and the playground accept.

The network is the one of crate/train/src/net_spec.rs (§3.4)::

    s_A [1,41,41] -> Conv 1->4, 5x5, stride 3 -> ReLU -> LRN -> flatten 676 -> FC1 128 -+
    s_B [10] / STATE_SCALE -> FC2 64 --------------------------------------------------+- concat 192 -> ReLU
    -> FC3 128 -> ReLU -> FC4 1 -> tanh (x 10 N m in the exported graph)

``PaperFeatures`` is everything up to the concatenation's ReLU; SB3's actor adds
FC3/FC4/tanh with ``net_arch=dict(pi=[128], qf=[128])``. (SB3's critic appends
the action after the features, where the paper's appends it to s_B.)

Requires ``torch`` and ``stable-baselines3`` (``pip install sttw[sb3]``).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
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


class PaperFeatures(BaseFeaturesExtractor):
    """The paper's actor up to the concatenation (see the module doc).

    The local response normalisation (eq. 3, MATLAB's constants alpha = 1e-4,
    beta = 0.75, K = 2, a 3-channel window) is written as a fixed 1x1 convolution
    of the squares, so the exported graph is Conv/Mul/Pow/Div only: ops the ONNX
    guard and tract take on every platform.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        conv_channels: int = 4,
        conv_kernel: int = 5,
        conv_stride: int = 3,
        fc1: int = 128,
        fc2: int = 64,
        lrn_size: int = 3,
        lrn_alpha: float = 1e-4,
        lrn_beta: float = 0.75,
        lrn_k: float = 2.0,
    ):
        super().__init__(observation_space, features_dim=fc1 + fc2)
        side = (GRID_ROWS - conv_kernel) // conv_stride + 1
        self.conv = nn.Conv2d(1, conv_channels, conv_kernel, stride=conv_stride)
        self.fc1 = nn.Linear(conv_channels * side * side, fc1)
        self.fc2 = nn.Linear(len(STATE_NAMES), fc2)
        window = torch.zeros(conv_channels, conv_channels, 1, 1)
        for c in range(conv_channels):
            for d in range(max(0, c - lrn_size // 2), min(conv_channels, c + lrn_size // 2 + 1)):
                window[c, d] = lrn_alpha / lrn_size
        self.register_buffer("lrn_window", window)
        self.lrn_beta, self.lrn_k = lrn_beta, lrn_k
        self.register_buffer("state_scale", torch.tensor(STATE_SCALE, dtype=torch.float32))

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        grid = observations["grid"].reshape(-1, 1, GRID_ROWS, GRID_COLS)
        a = torch.relu(self.conv(grid))
        a = a / (self.lrn_k + nn.functional.conv2d(a * a, self.lrn_window)) ** self.lrn_beta
        a = self.fc1(torch.flatten(a, 1))
        b = self.fc2(observations["state"] / self.state_scale)
        return torch.relu(torch.cat([a, b], dim=1))


def td3_policy_kwargs() -> dict[str, Any]:
    """``policy_kwargs`` for ``TD3("MultiInputPolicy", ...)`` with the paper's actor."""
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
