"""The single env: Gymnasium's checker, the spaces of the issue, and bad input
raising an exception that names it (never a crash)."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sttw
from sttw.env import NarrowTerrainEnv


def test_check_env_passes_with_rgb_array_render():
    env = gym.make("sttw/NarrowTerrain-v0", terrain="test2", render_mode="rgb_array")
    check_env(env.unwrapped)


@pytest.mark.parametrize("scenario", ["actuator", "force", "perception"])
def test_check_env_passes_under_each_scenario(scenario):
    check_env(NarrowTerrainEnv(terrain="training", scenario=scenario), skip_render_check=True)


def test_spaces_are_the_papers():
    env = gym.make("sttw/NarrowTerrain-v0")
    obs_space = env.observation_space
    assert obs_space["grid"].shape == (41, 41) and obs_space["grid"].low.min() == -1 and obs_space["grid"].high.max() == 1
    assert obs_space["state"].shape == (10,)
    assert env.action_space.shape == (1,)
    assert env.action_space.low[0] == -10 and env.action_space.high[0] == 10
    assert sttw.STATE_NAMES[0] == "prev_action_nm" and sttw.STATE_NAMES[5] == "roll_rad"


def test_make_without_importing_sttw_first_via_module_prefix():
    env = gym.make("sttw:sttw/NarrowTerrain-v0", terrain="straight")
    obs, info = env.reset(seed=1)
    assert obs["state"][1] == pytest.approx(25 / 3.6)
    assert info["seed"] == 1


def test_episode_ends_are_terminated_or_truncated_with_the_reason_in_info():
    env = gym.make("sttw/NarrowTerrain-v0", terrain="training")
    env.reset(seed=0)
    for _ in range(1000):
        obs, reward, terminated, truncated, info = env.step(np.array([0.0], np.float32))
        if terminated or truncated:
            break
    # Straight ahead on the training terrain falls off at its first offset (23.6 m).
    assert terminated and not truncated
    assert info["termination"] == "fell_off"
    assert info["distance_m"] == pytest.approx(23.6, abs=0.2)
    assert reward == pytest.approx(info["c1"] - 3.0)


def test_time_limit_is_truncation_not_termination():
    terrain = json.loads(sttw.Terrain.builtin("straight").to_json())
    terrain["time_limit_s"] = 1.0
    env = NarrowTerrainEnv(terrain=terrain)
    env.reset(seed=0)
    for step in range(100):
        _, _, terminated, truncated, info = env.step([0.0])
        if terminated or truncated:
            break
    assert truncated and not terminated and info["termination"] == "time_limit"
    assert step + 1 == 25  # 1 s at 25 Hz


def test_same_seed_same_episode_and_seed_matters_under_noise():
    def run(seed):
        env = NarrowTerrainEnv(terrain="straight", scenario="force")
        env.reset(seed=seed)
        return [env.step([0.1])[0]["state"].copy() for _ in range(30)]

    a, b, c = run(7), run(7), run(8)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises_action_error(bad):
    env = NarrowTerrainEnv()
    env.reset(seed=0)
    with pytest.raises(sttw.ActionError, match="not a finite steering torque"):
        env.step(np.array([bad]))
    env.step([0.0])  # the env is still usable


@pytest.mark.parametrize("bad", [np.zeros(2), np.zeros((1, 2)), [], "left", None])
def test_wrong_action_shape_or_type_raises_action_error(bad):
    env = NarrowTerrainEnv()
    env.reset(seed=0)
    with pytest.raises(sttw.ActionError, match="shape|not a number"):
        env.step(bad)


def test_step_after_the_end_raises_episode_over():
    env = NarrowTerrainEnv(terrain="training")
    env.reset(seed=0)
    while not any(env.step([0.0])[2:4]):
        pass
    with pytest.raises(sttw.EpisodeOverError, match="call reset"):
        env.step([0.0])
    env.reset()
    env.step([0.0])


def test_terrain_that_fails_validation_names_the_field_and_rule():
    straight = sttw.Terrain.builtin("straight").to_json()
    terrain = json.loads(straight)
    terrain["pieces"][0]["width_m"] = -1.0
    with pytest.raises(sttw.TerrainError, match=r"pieces\[0\]\.width_m.*must be"):
        NarrowTerrainEnv(terrain=terrain)
    terrain = json.loads(straight)
    terrain["finish_x_m"] = 500.0
    with pytest.raises(sttw.TerrainError, match="finish_x_m.*unreachable"):
        NarrowTerrainEnv(terrain=terrain)
    terrain = json.loads(straight)
    terrain["finish_x_m"] = math.nan
    with pytest.raises(sttw.TerrainError, match="not JSON"):
        NarrowTerrainEnv(terrain=terrain)
    terrain = json.loads(straight)
    terrain["version"] = 999
    with pytest.raises(sttw.TerrainError, match="version"):
        NarrowTerrainEnv(terrain=terrain)


def test_bad_terrain_names_files_and_types(tmp_path):
    with pytest.raises(sttw.TerrainError, match="neither a built-in"):
        NarrowTerrainEnv(terrain="trainingg")
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    with pytest.raises(sttw.TerrainError, match="does not parse"):
        NarrowTerrainEnv(terrain=str(broken))
    with pytest.raises(sttw.TerrainError, match="not a regular file"):
        NarrowTerrainEnv(terrain=tmp_path)
    with pytest.raises(sttw.TerrainError, match="generated:SEED"):
        NarrowTerrainEnv(terrain="generated:x")
    with pytest.raises(sttw.TerrainError, match="difficulty"):
        NarrowTerrainEnv(terrain="generated:3:1.5")
    with pytest.raises(sttw.TerrainError, match="not int"):
        NarrowTerrainEnv(terrain=42)


def test_terrain_file_and_generated_terrain_load(tmp_path):
    path = tmp_path / "t.json"
    path.write_text(sttw.Terrain.builtin("test3").to_json())
    assert NarrowTerrainEnv(terrain=path).terrain.name == sttw.Terrain.builtin("test3").name
    a = NarrowTerrainEnv(terrain="generated:5:0.7").terrain.to_json()
    assert a == NarrowTerrainEnv(terrain="generated:5:0.7").terrain.to_json()
    assert a != NarrowTerrainEnv(terrain="generated:6:0.7").terrain.to_json()


def test_unknown_reward_scenario_and_options_are_named():
    with pytest.raises(sttw.EnvConfigError, match="unknown reward `r9`; expected one of: r0, r1, r2"):
        NarrowTerrainEnv(reward="r9")
    with pytest.raises(sttw.EnvConfigError, match="unknown scenario `wind`"):
        NarrowTerrainEnv(scenario="wind")
    with pytest.raises(ValueError, match="render_mode"):
        NarrowTerrainEnv(render_mode="human")
    with pytest.raises(ValueError, match="unknown reset options"):
        NarrowTerrainEnv().reset(options={"start": 3})
    with pytest.raises(ValueError, match="seed"):
        NarrowTerrainEnv().reset(seed=-1)


def test_rgb_array_shows_the_bike_runway_and_obstacle():
    env = NarrowTerrainEnv(terrain="test2", render_mode="rgb_array", render_size_px=(300, 120))
    env.reset(seed=0)
    for _ in range(20):
        env.step([0.0])
    img = env.render()
    assert img.shape == (120, 300, 3) and img.dtype == np.uint8
    colours = {tuple(c) for c in img.reshape(-1, 3)}
    assert (40, 130, 255) in colours  # the bike
    assert (200, 64, 52) in colours  # test 2's obstacle is in view 5 m on
    assert NarrowTerrainEnv().render() is None
    with pytest.raises(sttw.EnvConfigError, match="each side"):
        NarrowTerrainEnv(render_mode="rgb_array", render_size_px=(0, 10)).render()


def test_policy_loader_refuses_what_is_not_an_actor(tmp_path):
    with pytest.raises(sttw.PolicyError):
        sttw.OnnxPolicy(b"not an onnx file")
    with pytest.raises(sttw.PolicyError, match="not a regular file"):
        sttw.load_policy(tmp_path)
