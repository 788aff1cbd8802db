"""python -m sttw.study: a study's arms x seeds as Ray Tune trials, trained into the
run folders `sttw study` uses and `sttw study --report` reads, resumable; and the
package without Ray."""

import signal
import subprocess
import sys

import pytest

import sttw
from run_folders import assert_same_run

ARM = """episodes = 2
[run]
terrain = "straight"
algo = "{algo}"
[learner]
warmup_steps = 40
batch_size = 16
[schedule]
eval_every_episodes = 2
checkpoint_every_episodes = 2
"""


def test_import_sttw_needs_no_ray_and_the_study_says_how_to_install_it(tmp_path):
    # `sys.modules["ray"] = None` makes `import ray` fail as if it were not installed.
    code = (
        "import sys, runpy; sys.modules['ray'] = None; import sttw; "
        "assert 'ray' not in [m for m in sys.modules if sys.modules[m] is not None]; "
        "sys.argv = ['sttw.study', '--name', 'gamma', '--seeds', '1', '--out', sys.argv[1]]; "
        "runpy.run_module('sttw.study', run_name='__main__')"
    )
    p = subprocess.run([sys.executable, "-c", code, str(tmp_path / "study")], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert 'pip install "ray[tune]"' in p.stderr and "sttw study" in p.stderr, p.stderr
    assert not (tmp_path / "study").exists(), "nothing was planned or written without Ray"


def test_a_bad_study_is_refused_by_name(tmp_path):
    from sttw import study

    with pytest.raises(sttw.TrainConfigError, match="study `nope` is not one of algorithms, rewards, gamma"):
        study.plan("nope", str(tmp_path), episodes=1, seeds=1)
    with pytest.raises(sttw.TrainConfigError, match="no .toml arm configs"):
        study.plan("gamma", str(tmp_path), episodes=1, seeds=1, arms=str(tmp_path))


def test_the_plan_is_sttw_studys(repo, tmp_path):
    from sttw import study

    p = study.plan("algorithms", str(tmp_path), episodes=5, seeds=2, arms=str(repo / "experiments/study-algorithms"))
    assert p["arms"] == ["td3", "ddpg", "sac", "ddqn"]
    assert [(t["arm"], t["seed"]) for t in p["trials"][:5]] == [
        ("td3", 0), ("ddpg", 0), ("sac", 0), ("ddqn", 0), ("td3", 1)]
    assert p["trials"][0]["dir"] == str(tmp_path / "td3-r0-g0.998" / "seed-0")
    assert p["sets"][-1] == "episodes=5"


def test_a_two_arm_study_runs_as_ray_trials_resumes_and_sttw_study_reports_it(sttw_bin, tmp_path):
    # A local Ray cluster of two CPUs: Ray 2.61 removed local mode.
    pytest.importorskip("ray.tune", reason='Ray Tune is not installed (pip install "ray[tune]")')
    from sttw import study

    arms = tmp_path / "arms"
    arms.mkdir()
    (arms / "01-td3.toml").write_text(ARM.format(algo="td3"))
    (arms / "02-ddpg.toml").write_text(ARM.format(algo="ddpg"))
    out = tmp_path / "study"
    args = ["--name", "algorithms", "--arms", str(arms), "--seeds", "1", "--out", str(out), "--cpus", "2"]
    sigint = signal.getsignal(signal.SIGINT)
    assert study.main(args + ["--episodes", "2"]) == 0
    # Tune's own SIGINT handler does not outlive the study (a later Ctrl-C
    # in this process, e.g. in test_train, is a KeyboardInterrupt again).
    assert signal.getsignal(signal.SIGINT) is sigint
    td3, ddpg = out / "td3-r0-g0.998" / "seed-0", out / "ddpg-r0-g0.998" / "seed-0"
    assert sttw.episodes_done(td3) == sttw.episodes_done(ddpg) == 2

    # The trial's run folder is `sttw train`'s of the same recipe and seed.
    alone = tmp_path / "alone"
    subprocess.run([str(sttw_bin), "train", "--config", str(arms / "01-td3.toml"), "--out", str(alone),
                    "--seed", "0", "--set", "episodes=2"], check=True, capture_output=True)
    assert_same_run(alone, td3)

    # Again with a larger budget: each trial goes on from its checkpoint.
    before = (ddpg / "episodes.csv").read_text().splitlines()
    assert study.main(args + ["--episodes", "3"]) == 0
    after = (ddpg / "episodes.csv").read_text().splitlines()
    assert len(before) == 3 and len(after) == 4 and after[:3] == before, "resumed, not restarted"
    subprocess.run([str(sttw_bin), "train", "--out", str(alone), "--resume", "--episodes", "3"], check=True,
                   capture_output=True)
    assert_same_run(alone, td3)

    report = subprocess.run([str(sttw_bin), "study", "--name", "algorithms", "--seeds", "1", "--out", str(out),
                             "--report"], capture_output=True, text=True)
    assert report.returncode == 0, report.stderr
    table = (out / "algorithms.csv").read_text().splitlines()
    assert [row.split(",")[:3] for row in table[1:]] == [["td3", "1", "3"], ["ddpg", "1", "3"]]
    assert (out / "algorithms.png").is_file()
