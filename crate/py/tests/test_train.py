"""sttw.train is sttw train: the same session, the same run folder (byte for byte
but the clocks), the same resume; Ctrl-C stops at an episode with a checkpoint, and
bad input raises a Python exception that names it."""

import os
import signal
import subprocess
import threading
import time

import pytest

import sttw
from run_folders import assert_same_run, run_files

# A small run with every file a run writes: evaluations, off-schedule and
# on-schedule checkpoints, actor snapshots, a learner that updates.
RECIPE = """episodes = 4
[run]
terrain = "straight"
[learner]
warmup_steps = 40
batch_size = 16
[schedule]
eval_every_episodes = 2
checkpoint_every_episodes = 3
actor_snapshot_every_episodes = 2
"""


@pytest.fixture
def recipe(tmp_path):
    path = tmp_path / "recipe.toml"
    path.write_text(RECIPE)
    return path


def test_a_python_run_equals_sttw_train_of_the_same_recipe_and_seed(sttw_bin, tmp_path, recipe):
    cli, py = tmp_path / "cli", tmp_path / "py"
    subprocess.run(
        [str(sttw_bin), "train", "--config", str(recipe), "--out", str(cli), "--seed", "5", "--episodes", "3",
         "--set", "tuning.tau=0.004"],
        check=True, capture_output=True,
    )
    state = sttw.train(recipe, py, seed=5, episodes=3, sets=["tuning.tau=0.004"], verbose=False)
    assert (state["episodes"], state["seed"], state["finished"], state["terrain"]) == (3, 5, True, "straight")
    assert state["updates"] > 0, "the learner updated"
    files = run_files(py)
    for name in ["episodes.csv", "eval.csv", "config.toml", "checkpoint/state.json", "checkpoint/replay.bin",
                 "actors/actor-000002.onnx"]:
        assert name in files, sorted(files)
    assert_same_run(cli, py)
    # And the other way round: a Python run resumed by sttw train.
    subprocess.run([str(sttw_bin), "train", "--out", str(py), "--resume", "--episodes", "4"], check=True,
                   capture_output=True)
    sttw.train(out=cli, resume=True, episodes=4, verbose=False)
    assert_same_run(cli, py)


def test_ctrl_c_stops_at_an_episode_with_a_checkpoint_and_a_resume_equals_an_unbroken_run(tmp_path, recipe):
    whole, broken = tmp_path / "whole", tmp_path / "broken"
    sttw.train(recipe, whole, seed=2, episodes=6, verbose=False)

    # SIGINT from another thread once the first episode is done: it arrives
    # while Rust trains (the GIL released) or in the callback; either way the
    # run stops at the next episode boundary.
    first = threading.Event()
    killer = threading.Thread(target=lambda: first.wait(60) and os.kill(os.getpid(), signal.SIGINT))
    killer.start()
    seen = []
    with pytest.raises(KeyboardInterrupt):
        sttw.train(recipe, broken, seed=2, episodes=6, verbose=False,
                   on_episode=lambda info: (seen.append(info["episode"]), first.set()))
    killer.join()
    stopped = sttw.episodes_done(broken)
    # Stopped at the episode whose callback saw the signal (the interrupt may
    # land inside the callback, before it recorded that episode).
    assert 1 <= stopped < 6 and stopped - seen[-1] in (0, 1), (stopped, seen)
    rows = (broken / "episodes.csv").read_text().splitlines()
    assert len(rows) == 1 + stopped, "the log holds the episodes the checkpoint holds"

    state = sttw.train(out=broken, resume=True, verbose=False)
    assert state["episodes"] == 6
    assert_same_run(whole, broken)


def test_an_exception_in_on_episode_stops_the_run_checkpointed_and_is_raised(tmp_path, recipe):
    def stop(info):
        if info["episode"] == 2:
            raise ValueError("enough")

    with pytest.raises(ValueError, match="enough"):
        sttw.train(recipe, tmp_path / "run", seed=1, verbose=False, on_episode=stop)
    assert sttw.episodes_done(tmp_path / "run") == 2


def test_training_releases_the_gil(tmp_path, recipe):
    # Another Python thread runs while an episode trains: with the GIL held
    # through an episode it could not run between two callbacks.
    stop = threading.Event()
    ticks = []

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    spans = []
    last_end = [None]

    def on_episode(info):
        now = time.monotonic()
        if last_end[0] is not None:
            spans.append((last_end[0], now))
        last_end[0] = time.monotonic()

    t = threading.Thread(target=tick)
    t.start()
    try:
        sttw.train(recipe, tmp_path / "run", seed=0, verbose=False, on_episode=on_episode)
    finally:
        stop.set()
        t.join()
    inside = [sum(a < x < b for x in ticks) for a, b in spans]
    assert max(inside) >= 3, f"ticks between callbacks: {inside}"


def test_bad_input_raises_a_python_exception_that_names_it(tmp_path, recipe):
    with pytest.raises(FileNotFoundError) as e:
        sttw.train(tmp_path / "nowhere.toml", tmp_path / "a")
    assert e.value.filename == str(tmp_path / "nowhere.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(RECIPE.replace("batch_size = 16", "batch_size = 16\nbatch_sise = 3"))
    with pytest.raises(sttw.TrainConfigError, match="batch_sise"):
        sttw.train(bad, tmp_path / "b")
    with pytest.raises(sttw.TrainConfigError, match="learner.nope"):
        sttw.train(recipe, tmp_path / "c", sets=["learner.nope=1"])
    with pytest.raises(ValueError, match="episodes is 0"):
        sttw.train(recipe, tmp_path / "d", episodes=0)
    with pytest.raises(ValueError, match="threads is 3"):
        sttw.train(recipe, tmp_path / "d", threads=3)
    with pytest.raises(TypeError, match="seed must be an integer"):
        sttw.train(recipe, tmp_path / "d", seed="1")
    with pytest.raises(TypeError, match="needs out"):
        sttw.train(recipe)
    terrain = tmp_path / "t.toml"
    terrain.write_text(RECIPE.replace('"straight"', '"no-such-terrain"'))
    with pytest.raises(sttw.TrainConfigError, match="no-such-terrain"):
        sttw.train(terrain, tmp_path / "e")
    sttw.train(recipe, tmp_path / "f", episodes=1, verbose=False)
    with pytest.raises(sttw.RunError, match="already holds a run"):
        sttw.train(recipe, tmp_path / "f", episodes=1)
    with pytest.raises(sttw.TrainConfigError, match="learner.gamma differs"):
        sttw.train(recipe, tmp_path / "f", episodes=2, resume=True, sets=["learner.gamma=0.99"])
