"""Same seed, same trajectory: an episode driven from Python equals `sttw run`'s
trace number for number (the trace prints shortest round-trip floats)."""

import csv
import subprocess

import numpy as np
import pytest

import sttw
from sttw.env import NarrowTerrainEnv

COLUMNS = ["t_s", "x_m", "y_m", "front_x_m", "front_y_m", "heading_rad", "speed_mps", "steer_rad", "roll_rad", "yaw_rad", "steer_torque_nm"]


@pytest.mark.parametrize("scenario,seed", [("none", 0), ("actuator", 3), ("force", 3), ("perception", 5)])
def test_python_episode_equals_sttw_run_trace(repo, sttw_bin, tmp_path, scenario, seed):
    policy = repo / "models" / "td3_actor.onnx"
    trace = tmp_path / "run.csv"
    subprocess.run(
        [str(sttw_bin), "run", "--terrain", "training", "--controller", "td3", "--policy", str(policy),
         "--scenario", scenario, "--seed", str(seed), "--trace", str(trace)],
        check=True, capture_output=True,
    )
    with open(trace) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]

    actor = sttw.load_policy(policy)
    env = NarrowTerrainEnv(terrain="training", scenario=scenario)
    obs, info = env.reset(seed=seed)
    ours = [dict(info, reward=0.0)]
    while True:
        torque = actor.torque_nm(obs["grid"], obs["state"])
        obs, reward, terminated, truncated, info = env.step(np.array([torque], np.float32))
        ours.append(dict(info, reward=reward))
        if terminated or truncated:
            break
    assert len(ours) == len(rows) > 100
    for i, (a, b) in enumerate(zip(ours, rows)):
        for k in COLUMNS + ["reward"]:
            assert a[k] == b[k], f"step {i}, {k}: python {a[k]!r} != sttw run {b[k]!r}"
