"""The paper's comparisons (§5.4–5.6) as Ray Tune experiments: every arm × seed of a
study is one trial, on one CPU, trained by ``sttw.train`` (the session ``sttw train``
runs) into the run folder ``sttw study`` uses, so ``sttw study --report`` draws the
figure from it:

    python -m sttw.study --name algorithms --seeds 3 --episodes 3000 --out runs/studies
    python -m sttw.study --name gamma --seeds 2 --address ray://HEAD:10001 --out /shared/studies
    sttw study --name algorithms --seeds 3 --out runs/studies --report

Without ``--address`` a local Ray cluster is started on this machine (one trial per
CPU). The study is planned by the Rust side (``sttw._sttw.plan_study``: the arms of
``experiments/study-NAME``, the run folders ``OUT/ALGO-REWARD-gGAMMA/seed-S``, the
study record ``OUT/study-NAME.json``), exactly as ``sttw study`` plans it.

Resuming: each trial continues its run folder from its checkpoint, and a finished
run is not trained again, so running the same command again after a Ctrl-C, a lost
node or a larger ``--episodes`` continues where the runs stopped. On a cluster of
several machines ``--out`` must be a folder every node sees at the same path.

Ray is optional for the package: ``import sttw`` never imports it, and this command
without it says how to install it (``pip install "ray[tune]"``).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from typing import Any, Optional, Sequence

from sttw import _sttw
from sttw.training import episodes_done, train

INSTALL_RAY = 'pip install "ray[tune]"'
# The command line's defaults (sttw study's).
DEFAULT_EPISODES = 400
DEFAULT_SEEDS = 3
# How often a trial reports to Tune, episodes (and at its end).
REPORT_EVERY_EPISODES = 10


class RayMissing(ImportError):
    """Ray (with Tune) is not installed."""


def _import_tune():
    try:
        import ray
        from ray import tune
    except ImportError as e:
        raise RayMissing(
            f"python -m sttw.study runs its trials on Ray Tune, which is not installed: {INSTALL_RAY} "
            "(or train the same grid without Ray: sttw study --name NAME --seeds K --out DIR)"
        ) from e
    return ray, tune


def _first_pass(value: Optional[int]) -> int:
    """Tune's metrics are numbers: no pass yet is -1."""
    return -1 if value is None else int(value)


def run_trial(config: dict) -> None:
    """One arm × seed (a Ray Tune function trainable): trains ``spec["dir"]`` to
    ``spec["episodes"]``, resuming its checkpoint if it has one, and reports to Tune
    every ``REPORT_EVERY_EPISODES`` episodes and at the end (a function trainable
    reports; it returns nothing)."""
    from ray import tune

    spec = config["trial"]  # the grid's point: param_space={"trial": grid_search(specs)}
    # Tune starts a trial in its own folder; the recipes' relative names (a
    # terrain file) are the study's.
    if os.path.isdir(spec["cwd"]):
        os.chdir(spec["cwd"])
    done = episodes_done(spec["dir"])
    if done >= spec["episodes"]:
        tune.report({"episodes": done, "trained_episodes": 0, "done": True})
        return

    def report(info: dict) -> None:
        if info["episode"] % REPORT_EVERY_EPISODES == 0 and info["episode"] < spec["episodes"]:
            tune.report(
                {
                    "episodes": info["episode"],
                    "avg_return": info["avg_return"],
                    "avg_max_distance_m": info["avg_max_distance_m"],
                    "first_pass_episode": _first_pass(info["first_pass_episode"]),
                    "done": False,
                }
            )

    state = train(
        spec["config"],
        spec["dir"],
        seed=spec["seed"],
        sets=spec["sets"],
        resume=done > 0,
        threads=1,
        on_episode=report,
        verbose=False,
    )
    final = {
        "episodes": state["episodes"],
        "trained_episodes": state["episodes"] - done,
        "avg_return": state["avg_return"],
        "avg_max_distance_m": state["avg_max_distance_m"],
        "first_pass_episode": _first_pass(state["first_pass_episode"]),
        "wall_time_s": state["wall_time_s"],
        "done": True,
    }
    tune.report(final)


def plan(name: str, out: str, *, episodes: int, seeds: int, sets: Sequence[str] = (), arms: Optional[str] = None,
         write_record: bool = False) -> dict:
    """The study as ``sttw study`` plans it (see ``sttw._sttw.plan_study``); paths
    absolute, so trials find them from any folder or node."""
    p = _sttw.plan_study(name, os.path.abspath(out), episodes=episodes, seeds=seeds, sets=list(sets),
                         arms=None if arms is None else os.path.abspath(arms), write_record=write_record)
    for t in p["trials"]:
        t["config"] = os.path.abspath(t["config"])
    return p


def run_study(
    name: str,
    out: str,
    *,
    seeds: int = DEFAULT_SEEDS,
    episodes: int = DEFAULT_EPISODES,
    address: Optional[str] = None,
    arms: Optional[str] = None,
    sets: Sequence[str] = (),
    cpus: Optional[int] = None,
) -> list:
    """Runs every arm × seed of study ``name`` as a Ray Tune trial (one CPU each);
    returns each trial's last report (``arm``, ``seed``, ``dir`` added). ``address``:
    a running cluster (``ray://HEAD:10001`` or ``auto``); without it a local cluster
    of ``cpus`` CPUs (default: all) is started (Ray 2.61 has no local mode any more:
    ``ray.init(local_mode=True)`` raises). Raises ``RayMissing`` without Ray."""
    ray, tune = _import_tune()
    study = plan(name, out, episodes=episodes, seeds=seeds, sets=sets, arms=arms, write_record=True)
    cwd = os.getcwd()
    specs = [dict(t, sets=study["sets"], episodes=episodes, cwd=cwd) for t in study["trials"]]
    init: dict[str, Any] = {"include_dashboard": False, "log_to_driver": True}
    if address is not None:
        init["address"] = address
    elif cpus is not None:
        init["num_cpus"] = cpus
    started = not ray.is_initialized()
    # Tune installs a SIGINT handler of its own and leaves it behind: put back
    # afterwards, so a Ctrl-C in the same process (a notebook, sttw.train after
    # the study) is Python's KeyboardInterrupt again.
    sigint = signal.getsignal(signal.SIGINT)
    if started:
        ray.init(**init)
    try:
        tuner = tune.Tuner(
            tune.with_resources(run_trial, {"cpu": 1}),
            param_space={"trial": tune.grid_search(specs)},
            tune_config=tune.TuneConfig(num_samples=1),
            run_config=tune.RunConfig(
                name=f"study-{name}-{time.strftime('%Y%m%d-%H%M%S')}",
                storage_path=os.path.join(os.path.abspath(out), "ray-tune"),
                verbose=1,
            ),
        )
        grid = tuner.fit()
    finally:
        if started:
            ray.shutdown()
        if sigint is not None and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, sigint)
    results = []
    failed = []
    for r in grid:
        spec = r.config["trial"]
        row = dict(r.metrics or {}, arm=spec["arm"], seed=spec["seed"], dir=spec["dir"])
        results.append(row)
        if r.error is not None:
            failed.append(f"{spec['arm']} seed {spec['seed']}: {r.error}")
    if failed:
        raise RuntimeError("trials failed (their run folders keep their last checkpoints):\n  " + "\n  ".join(failed))
    results.sort(key=lambda row: (row["seed"], study["arms"].index(row["arm"])))
    return results


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m sttw.study",
        description="A study of the paper (Figs. 16-18) as Ray Tune trials, one per arm and seed, "
        "into the run folders `sttw study --report` reads.",
    )
    p.add_argument("--name", required=True, choices=list(_sttw.STUDY_NAMES))
    p.add_argument("--seeds", type=int, default=DEFAULT_SEEDS, help="seeds per arm (0, 1, ...), 1 to 100")
    p.add_argument("--episodes", type=int, default=DEFAULT_EPISODES,
                   help=f"episodes per run (default {DEFAULT_EPISODES}; the paper trained ~3000)")
    p.add_argument("--out", default="runs/studies", help="the study folder (default runs/studies)")
    p.add_argument("--address", help="a running Ray cluster (ray://HEAD:10001, or auto); default: start a local one")
    p.add_argument("--cpus", type=int, help="CPUs of the local cluster (default: all); trials run one per CPU")
    p.add_argument("--arms", help="a folder of arm recipes (default experiments/study-NAME)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="replace a key in every arm's recipe (repeatable)")
    a = p.parse_args(argv)
    if not 1 <= a.seeds <= 100:
        p.error(f"--seeds is {a.seeds}; it must be 1 to 100")
    if not 1 <= a.episodes <= _sttw.MAX_EPISODES:
        p.error(f"--episodes is {a.episodes}; it must be 1 to {_sttw.MAX_EPISODES}")
    if a.cpus is not None and a.cpus < 1:
        p.error(f"--cpus is {a.cpus}; it must be at least 1")
    try:
        results = run_study(a.name, a.out, seeds=a.seeds, episodes=a.episodes, address=a.address, arms=a.arms,
                            sets=a.sets, cpus=a.cpus)
    except RayMissing as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except (ValueError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for r in results:
        print(f"{r['arm']} seed {r['seed']}: {r.get('episodes')} episodes, avg30 max distance "
              f"{r.get('avg_max_distance_m', float('nan')):.1f} m, first pass {r.get('first_pass_episode')} ({r['dir']})")
    print(f"`sttw study --name {a.name} --seeds {a.seeds} --out {a.out} --report` draws it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
