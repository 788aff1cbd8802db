"""Bring your own Python-trained policy: an SB3 TD3 with the paper's actor learns
a few hundred steps without error, exports to the ONNX contract, computes the
same torques in tract as in torch, and drives `sttw eval`."""

import json
import subprocess

import numpy as np
import onnx
import pytest
import torch
from stable_baselines3 import TD3

import sttw
from sttw.env import NarrowTerrainEnv
from sttw.sb3 import ONNX_INPUTS, ONNX_OUTPUT, STATE_SCALE, PaperTD3Policy, export_actor_onnx, td3_policy_kwargs, torch_torque_nm


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    torch.manual_seed(0)
    torch.set_num_threads(1)
    env = NarrowTerrainEnv(terrain="training")
    model = TD3(PaperTD3Policy, env, policy_kwargs=td3_policy_kwargs(), batch_size=64, learning_starts=100,
                train_freq=1, gradient_steps=1, policy_delay=2, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=300)
    path = tmp_path_factory.mktemp("sb3") / "sb3_actor.onnx"
    export_actor_onnx(model, path)
    return model, path


def test_td3_learns_and_its_networks_are_the_papers_shape(trained):
    model, _ = trained
    assert model.num_timesteps == 300 and model.replay_buffer.size() == 300
    ext = model.actor.features_extractor
    assert ext.trunk.conv.weight.shape == (4, 1, 5, 5) and ext.trunk.fc1.in_features == 676 and ext.features_dim == 192
    assert [m.out_features for m in model.actor.mu if isinstance(m, torch.nn.Linear)] == [128, 1]
    q0, q1 = model.critic.q_networks
    assert q0.trunk.conv is not q1.trunk.conv and q0.fc2.in_features == 11  # own trunks; action joins s_B
    assert sum(p.numel() for p in q0.parameters()) == sum(p.numel() for p in model.actor.parameters()) + 64
    # The critics learnt: their weights moved from the target copies' start.
    assert not torch.equal(q0.fc4.weight, model.critic_target.q_networks[0].fc4.weight)


def test_state_scale_is_the_rust_trainers(repo):
    meta = json.loads((repo / "models" / "td3_actor.json").read_text())
    assert list(STATE_SCALE) == meta["state_scale"]


def test_export_has_the_contracts_names_and_shapes(trained):
    _, path = trained
    m = onnx.load(path)
    dims = lambda v: tuple(d.dim_value for d in v.type.tensor_type.shape.dim)
    assert {i.name: dims(i) for i in m.graph.input} == ONNX_INPUTS
    assert [(o.name, dims(o)) for o in m.graph.output] == [ONNX_OUTPUT]
    assert all(i.type.tensor_type.elem_type == onnx.TensorProto.FLOAT for i in m.graph.input)


def test_tract_torque_equals_torch_torque(trained):
    """The core's loader (the one sttw eval and, as WASM, the page run) gives the
    torch actor's torque: scaling and the ±10 N m bound are inside the graph."""
    model, path = trained
    policy = sttw.load_policy(path)
    env = NarrowTerrainEnv(terrain="test1", scenario="perception")
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(40):
        ours, theirs = policy.torque_nm(obs["grid"], obs["state"]), torch_torque_nm(model, obs["grid"], obs["state"])
        assert ours == pytest.approx(theirs, abs=1e-4)
        obs, _, terminated, truncated, _ = env.step([rng.uniform(-2, 2)])
        if terminated or truncated:
            obs, _ = env.reset()


def test_fresh_actor_is_not_saturated_and_still_matches(tmp_path):
    """An untrained actor's torques sit inside (-10, 10), where a missing scale or
    tanh would show (a trained one may saturate)."""
    env = NarrowTerrainEnv(terrain="training")
    model = TD3(PaperTD3Policy, env, policy_kwargs=td3_policy_kwargs(), seed=1, device="cpu")
    export_actor_onnx(model, tmp_path / "fresh.onnx")
    policy = sttw.load_policy(tmp_path / "fresh.onnx")
    obs, _ = env.reset(seed=0)
    t = policy.torque_nm(obs["grid"], obs["state"])
    assert 0 < abs(t) < 9.9
    assert t == pytest.approx(torch_torque_nm(model, obs["grid"], obs["state"]), abs=1e-4)
    with pytest.raises(sttw.ActionError, match="1681"):
        policy.torque_nm(obs["grid"][:20], obs["state"])


def test_exported_actor_drives_sttw_eval(trained, sttw_bin):
    _, path = trained
    out = subprocess.run([str(sttw_bin), "eval", "--policy", str(path), "--terrain", "straight,test1", "--json"],
                         check=True, capture_output=True, text=True)
    runs = json.loads(out.stdout)["runs"]
    assert [r["terrain"] for r in runs] == ["straight", "test1"]
    assert all(r["termination"] in {"fell_off", "collided", "capsized", "finished", "time_limit", "hit_step"} for r in runs)
