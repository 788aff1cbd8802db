"""The Rust vector env: the same numbers as Gymnasium's SyncVectorEnv of single
envs (every one of which passes check_env), autoreset included; threads change
nothing; bad input raises before any env moves."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import sttw
from sttw.env import NarrowTerrainEnv
from sttw.vector import NarrowTerrainVectorEnv

TERRAINS = ["training", "test2", "generated:11:0.8"]


def sync_of(terrains, scenario):
    return SyncVectorEnv([lambda t=t: NarrowTerrainEnv(terrain=t, scenario=scenario) for t in terrains])


def assert_same(a, b):
    for key in ("grid", "state"):
        np.testing.assert_array_equal(a[key], b[key])


@pytest.mark.parametrize("num_threads", [1, 3])
def test_matches_sync_vector_env_through_autoresets(num_threads):
    """Random torques end episodes (falls at ~3 s) so every env autoresets, some twice."""
    for t in TERRAINS:
        check_env(NarrowTerrainEnv(terrain=t, scenario="force"), skip_render_check=True)
    ours = NarrowTerrainVectorEnv(3, terrain=TERRAINS, scenario="force", num_threads=num_threads)
    theirs = sync_of(TERRAINS, "force")
    assert ours.metadata["autoreset_mode"] == theirs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space
    o1, i1 = ours.reset(seed=42)
    o2, _ = theirs.reset(seed=42)
    assert_same(o1, o2)
    np.testing.assert_array_equal(i1["seed"], [42, 43, 44])
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(250):
        actions = rng.uniform(-3, 3, size=(3, 1)).astype(np.float32)
        r1 = ours.step(actions)
        r2 = theirs.step(actions)
        assert_same(r1[0], r2[0])
        for k in (1, 2, 3):
            np.testing.assert_array_equal(r1[k], r2[k])
        np.testing.assert_array_equal(r1[4]["distance_m"], r2[4]["distance_m"])
        ended = r1[2] | r1[3]
        np.testing.assert_array_equal(r1[4]["_termination"], ended)
        assert all(r1[4]["termination"][i] == r2[4]["termination"][i] for i in np.flatnonzero(ended))
        resets += int(ended.sum())
    assert resets >= 6


def test_make_vec_uses_the_rust_vector_env():
    envs = gym.make_vec("sttw/NarrowTerrain-v0", num_envs=4, vectorization_mode="vector_entry_point", terrain="generated")
    assert isinstance(envs.unwrapped, NarrowTerrainVectorEnv)
    obs, _ = envs.reset(seed=0)
    assert obs["grid"].shape == (4, 41, 41) and obs["state"].shape == (4, 10)
    assert obs in envs.observation_space
    obs, rewards, terminated, truncated, _ = envs.step(envs.action_space.sample())
    assert rewards.shape == (4,) and terminated.dtype == np.bool_


def test_observations_are_written_in_place_without_copy():
    envs = NarrowTerrainVectorEnv(2, copy=False)
    obs, _ = envs.reset(seed=0)
    obs2, *_ = envs.step(np.zeros((2, 1)))
    assert obs2["grid"] is obs["grid"] and obs2["state"] is obs["state"]
    copied = NarrowTerrainVectorEnv(2)
    a, _ = copied.reset(seed=0)
    b, *_ = copied.step(np.full((2, 1), 0.5))
    assert a["state"] is not b["state"] and not np.array_equal(a["state"], b["state"])


def test_reset_mask_resets_only_those_envs():
    envs = NarrowTerrainVectorEnv(2)
    envs.reset(seed=0)
    for _ in range(10):
        obs, *_ = envs.step(np.full((2, 1), 0.5))
    before = obs["state"].copy()
    obs, info = envs.reset(seed=5, options={"reset_mask": np.array([False, True])})
    np.testing.assert_array_equal(obs["state"][0], before[0])
    assert obs["state"][1][0] == 0.0 and info["t_s"][1] == 0.0 and info["t_s"][0] > 0


def test_bad_actions_raise_before_any_env_moves():
    envs = NarrowTerrainVectorEnv(3)
    obs, _ = envs.reset(seed=0)
    with pytest.raises(sttw.ActionError, match=r"actions\[1\] = NaN"):
        envs.step(np.array([[0.0], [np.nan], [0.0]]))
    with pytest.raises(sttw.ActionError, match=r"shape \(2, 1\)"):
        envs.step(np.zeros((2, 1)))
    with pytest.raises(sttw.ActionError, match="not numbers"):
        envs.step([["a"], ["b"], ["c"]])
    obs2, *_ = envs.step(np.zeros((3, 1)))
    assert (obs2["state"][:, 0] == 0).all() and np.isclose(envs._info[:, 2], 0.04).all()


def test_bad_construction_is_named():
    with pytest.raises(sttw.EnvConfigError, match="num_envs"):
        NarrowTerrainVectorEnv(0)
    with pytest.raises(sttw.TerrainError, match="2 entries; num_envs is 3"):
        NarrowTerrainVectorEnv(3, terrain=["training", "test1"])
    with pytest.raises(sttw.EnvConfigError, match="num_threads"):
        NarrowTerrainVectorEnv(2, num_threads=0)
    with pytest.raises(sttw.EnvConfigError, match="unknown scenario"):
        NarrowTerrainVectorEnv(2, scenario="rain")


def test_terrains_differ_per_env_with_the_generator():
    envs = NarrowTerrainVectorEnv(3, terrain="generated:100")
    names = [NarrowTerrainEnv(terrain=f"generated:{100 + i}").terrain.to_json() for i in range(3)]
    assert len(set(names)) == 3
    obs, _ = envs.reset(seed=0)
    for i in range(3):
        single, _ = NarrowTerrainEnv(terrain=f"generated:{100 + i}").reset(seed=i)
        np.testing.assert_array_equal(obs["grid"][i], single["grid"])


def test_steps_from_two_threads_overlap_because_the_gil_is_released():
    """Two Python threads step their own vector envs; the Rust side counts how many
    steps run at once. Holding the GIL, that could never exceed 1."""
    import threading

    from sttw._sttw import max_concurrent_steps

    def run(envs):
        for _ in range(15):
            envs.step(np.full((envs.num_envs, 1), 0.2))

    pair = [NarrowTerrainVectorEnv(128, terrain="straight", num_threads=1) for _ in range(2)]
    for envs in pair:
        envs.reset(seed=0)
    max_concurrent_steps()
    threads = [threading.Thread(target=run, args=(envs,)) for envs in pair]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert max_concurrent_steps() == 2
