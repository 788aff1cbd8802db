"""One evaluation path: ``sttw.evaluate`` and ``sttw.eval_suite`` give the numbers
``sttw eval --json`` prints on the same runways and seeds (the CLI's half of the
three-way check, CLI against the core, is crate/cli/tests/eval_parity.rs), and a
loaded policy speaks Stable-Baselines3's ``predict``."""

import json
import shutil
import subprocess

import numpy as np
import pytest

import sttw
from sttw.env import NarrowTerrainEnv
from sttw.vector import NarrowTerrainVectorEnv


def cli_json(sttw_bin, repo, *args):
    out = subprocess.run([str(sttw_bin), "eval", *args, "--json"], cwd=repo, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def without_wall_time(report):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in report["runs"]]


@pytest.mark.parametrize("controller,scenario", [("td3", "actuator"), ("ryou", "force")])
def test_eval_suite_equals_sttw_eval_suite(repo, sttw_bin, monkeypatch, controller, scenario):
    monkeypatch.chdir(repo)
    args = ["--suite", "suites/paper", "--controller", controller, "--scenario", scenario, "--runs", "2", "--seed", "3"]
    policy = "models/td3_actor.onnx" if controller == "td3" else None
    cli = cli_json(sttw_bin, repo, *args, *(["--policy", policy] if policy else []), "--threads", "2")
    ours = sttw.eval_suite("suites/paper", policy=policy, controller=controller, scenario=scenario, runs=2, seed=3, threads=3)
    assert ours == cli
    assert ours["groups"][0]["group"] == "all" and len(ours["runs"]) == 10


def test_evaluate_equals_sttw_eval_but_for_the_wall_clock(repo, sttw_bin):
    policy = repo / "models" / "td3_actor.onnx"
    cli = cli_json(sttw_bin, repo, "--policy", str(policy), "--terrain", "test1,test4", "--scenario", "force", "--runs", "2", "--seed", "5")
    for driver in (str(policy), sttw.load_policy(policy)):
        ours = sttw.evaluate(driver, ["test1", "test4"], runs=2, seed=5, scenario="force")
        assert without_wall_time(ours) == without_wall_time(cli)
        assert all(r["wall_time_s"] > 0 for r in ours["runs"])
    # The defaults are sttw eval's: the paper's five terrains, one run from seed 0, no noise.
    ryou = sttw.evaluate("ryou")
    assert [r["terrain"] for r in ryou["runs"]] == ["training", "test1", "test2", "test3", "test4"]


def test_a_missing_actor_and_a_broken_suite_are_named(tmp_path, repo):
    with pytest.raises(sttw.PolicyError, match="needs an exported actor"):
        sttw.eval_suite(repo / "suites" / "paper")
    with pytest.raises(sttw.PolicyError, match="takes no actor"):
        sttw.eval_suite(repo / "suites" / "paper", policy=repo / "models" / "td3_actor.onnx", controller="ryou")
    with pytest.raises(sttw.SuiteError, match="suite.json"):
        sttw.eval_suite(tmp_path, controller="ryou")
    split = tmp_path / "split"
    shutil.copytree(repo / "suites" / "paper", split)
    (split / "test2.json").write_text("{}")
    with pytest.raises(sttw.SuiteError, match=r"test2.json: runway 2"):
        sttw.eval_suite(split, controller="ryou")
    with pytest.raises(ValueError, match="at least 1"):
        sttw.evaluate("pid", ["straight"], runs=0)
    with pytest.raises(sttw.EnvConfigError, match="unknown controller"):
        sttw.eval_suite(repo / "suites" / "paper", controller="mpc")


def test_predict_on_one_observation_and_on_a_vector_batch_is_torque_nm(repo):
    policy = sttw.load_policy(repo / "models" / "td3_actor.onnx")
    env = NarrowTerrainEnv(terrain="test1")
    obs, _ = env.reset(seed=1)
    action, state = policy.predict(obs, deterministic=True)
    assert state is None and action.shape == (1,) and action.dtype == np.float32
    assert env.action_space.contains(action)
    assert action[0] == np.float32(policy.torque_nm(obs["grid"], obs["state"]))
    venv = NarrowTerrainVectorEnv(3, terrain=["training", "test2", "generated:4"])
    batch, _ = venv.reset(seed=9)
    actions, state = policy.predict(batch, state=None, episode_start=np.ones(3, bool))
    assert state is None and actions.shape == (3, 1)
    assert venv.action_space.contains(actions)
    for i in range(3):
        assert actions[i, 0] == np.float32(policy.torque_nm(batch["grid"][i], batch["state"][i]))
    venv.step(actions)
    with pytest.raises(sttw.ActionError, match="one observation is"):
        policy.predict({"grid": batch["grid"], "state": batch["state"][:2]})


def test_stable_baselines3_evaluate_policy_drives_a_loaded_policy(repo):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    policy = sttw.load_policy(repo / "models" / "td3_actor.onnx")
    venv = make_vec_env(lambda: NarrowTerrainEnv(terrain="test1"), n_envs=2, seed=0)
    rewards, lengths = evaluate_policy(policy, venv, n_eval_episodes=2, return_episode_rewards=True)
    assert len(rewards) == len(lengths) == 2 and all(n > 0 for n in lengths)
    # The single env, which evaluate_policy wraps itself.
    mean, _ = evaluate_policy(policy, NarrowTerrainEnv(terrain="straight"), n_eval_episodes=2)
    assert np.isfinite(mean)
