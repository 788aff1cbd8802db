"""``python -m sttw.bench``: steps per second side by side, in one run.

- the core env stepped in a Rust loop (no Python), the reference;
- the single env through Python (``NarrowTerrainEnv``, and through ``gym.make``'s
  checker wrappers) with Gymnasium's own ``benchmark_step``;
- the Rust vector env at 1, 2, 8, 32 envs, and SyncVectorEnv of single envs, with
  ``benchmark_vector_step`` (env steps per second, all envs counted);
- Gymnasium's Pendulum-v1 through the same two functions, as a reference point.

Every loop draws actions with ``action_space.sample()`` (uniform over ±10 N m) and
resets at every end; the terrain is ``training``. ``--td3`` adds SB3's TD3 on this
env (ms per update, env steps per wall second); docs/python.md has how that is set
against ``sttw train``.

``--learner`` times learner updates instead (and only those): sttw-nn's native update
of each learner (TD3, DDPG, SAC, DDQN) against PyTorch's update of the same networks
(``sttw.torch_reference``, built from the native weights), at batch 250 on one thread,
with the GFLOP/s of each against this thread's 250x676x128 matrix product rate in
PyTorch, measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import gymnasium as gym
import numpy as np
from gymnasium.utils.performance import benchmark_step, benchmark_vector_step
from gymnasium.vector import SyncVectorEnv

import sttw
from sttw._sttw import native_steps
from sttw.env import NarrowTerrainEnv
from sttw.vector import NarrowTerrainVectorEnv


def bench_env_steps(seconds: float) -> list[dict]:
    rows = []
    terrain = sttw.Terrain.builtin("training")
    steps = max(1000, int(5000 * seconds))
    wall = native_steps(terrain, steps, 0)
    rows.append(dict(what="core env, Rust loop (no Python)", envs=1, steps_per_s=steps / wall))
    rows.append(dict(what="NarrowTerrainEnv through Python (benchmark_step)", envs=1,
                     steps_per_s=benchmark_step(NarrowTerrainEnv(terrain="training"), seconds, seed=0)))
    rows.append(dict(what="gym.make('sttw/NarrowTerrain-v0') (checker wrappers)", envs=1,
                     steps_per_s=benchmark_step(gym.make(sttw.ENV_ID, terrain="training"), seconds, seed=0)))
    for n in (1, 2, 8, 32):
        envs = NarrowTerrainVectorEnv(n, terrain="training")
        rows.append(dict(what=f"NarrowTerrainVectorEnv, {envs.num_threads} thread(s) (benchmark_vector_step)", envs=n,
                         steps_per_s=benchmark_vector_step(envs, seconds, seed=0)))
    for n in (8,):
        envs = SyncVectorEnv([lambda: NarrowTerrainEnv(terrain="training") for _ in range(n)])
        rows.append(dict(what="SyncVectorEnv of NarrowTerrainEnv (benchmark_vector_step)", envs=n,
                         steps_per_s=benchmark_vector_step(envs, seconds, seed=0)))
    rows.append(dict(what="Pendulum-v1 (benchmark_step), reference", envs=1,
                     steps_per_s=benchmark_step(gym.make("Pendulum-v1"), seconds, seed=0)))
    rows.append(dict(what="Pendulum-v1 SyncVectorEnv (benchmark_vector_step), reference", envs=8,
                     steps_per_s=benchmark_vector_step(gym.make_vec("Pendulum-v1", num_envs=8, vectorization_mode="sync"), seconds, seed=0)))
    return rows


def bench_td3(total_steps: int, warmup_steps: int, update_batches: int, policy: str = "paper") -> dict:
    """SB3 TD3 with the paper's actor and critics (``policy="paper"``,
    ``PaperTD3Policy``; ``"stock"``: SB3's MultiInputPolicy critics, which share one
    trunk) and the paper's learner settings where SB3 has them
    (experiments/paper.toml: batch 250, one update per env step, policy delay 2,
    gamma 0.998, tau 1e-3, target noise 0.2 clipped at 0.5 N m scaled to SB3's [-1, 1]
    actions), on the training terrain."""
    import torch
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise

    from sttw.sb3 import PaperTD3Policy, td3_policy_kwargs

    torch.set_num_threads(1)
    env = NarrowTerrainEnv(terrain="training")
    model = TD3(
        PaperTD3Policy if policy == "paper" else "MultiInputPolicy", env, policy_kwargs=td3_policy_kwargs(), learning_rate=1e-4, buffer_size=total_steps,
        learning_starts=warmup_steps, batch_size=250, tau=1e-3, gamma=0.998, train_freq=1, gradient_steps=1,
        policy_delay=2, target_policy_noise=0.2 / 10, target_noise_clip=0.5 / 10,
        action_noise=NormalActionNoise(np.zeros(1), np.full(1, 0.035)), seed=0, device="cpu",  # 0.35 N m in SB3's [-1, 1] units
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=total_steps)
    wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    model.train(gradient_steps=update_batches, batch_size=250)
    update_ms = (time.perf_counter() - t0) / update_batches * 1e3
    return dict(policy=policy, total_steps=total_steps, warmup_steps=warmup_steps, updates=total_steps - warmup_steps,
                wall_s=wall, env_steps_per_wall_s=total_steps / wall, ms_per_update=update_ms,
                torch_threads=torch.get_num_threads())


def bench_learners(algos: list[str], cycles: int, warmup: int, batch: int = 250) -> dict:
    """Median (and fastest) wall ms per update of sttw-nn's learner and of PyTorch's
    twin on the same networks and mini-batch, one thread each, ``warmup`` untimed then
    ``cycles`` timed cycles of one policy delay (TD3: a critics-only update and an
    actor update); GFLOP per update counted from the layer shapes."""
    import torch

    from sttw import torch_reference as tr
    from sttw._sttw import native_update_ms, reference_updates

    torch.set_num_threads(1)
    gemm = tr.gemm_gflops()
    rows = []
    for algo in algos:
        # The same seed gives native_update_ms the same networks and batch.
        doc = reference_updates(algo, seed=0, batch_size=batch, updates=0, fc4_scale=1.0)
        native = native_update_ms(algo, batch_size=batch, cycles=cycles, warmup=warmup, seed=0)
        learner = tr.from_reference(doc)
        torch_ms, _ = tr.time_update_ms(learner, tr.Batch(doc["batch"], doc["noise"]), cycles, warmup)
        flops = tr.update_flops(algo, doc["shape"], batch, actions=len(doc["params"].get("actions", [])) or 11,
                                policy_delay=doc["params"]["policy_delay"])
        nat, ref = float(np.median(native)), float(np.median(torch_ms))
        rows.append(dict(algo=algo, gflop_per_update=flops / 1e9, native_ms=nat, native_min_ms=min(native),
                         torch_ms=ref, torch_min_ms=min(torch_ms), ratio=ref / nat,
                         native_gflops=flops / nat / 1e6, torch_gflops=flops / ref / 1e6))
    return dict(batch=batch, cycles=cycles, warmup=warmup, torch=torch.__version__,
                torch_threads=torch.get_num_threads(), gemm_250x676x128_gflops=gemm, learners=rows)


def print_learners(out: dict) -> None:
    g = out["gemm_250x676x128_gflops"]
    print(f"# learner updates, batch {out['batch']}, one thread (PyTorch {out['torch']}, "
          f"torch threads {out['torch_threads']}); median of {out['cycles']} cycles after {out['warmup']} warm-up; "
          f"GEMM 250x676x128 in PyTorch: {g:.1f} GFLOP/s")
    print("| learner | GFLOP/update | sttw-nn ms (min) | PyTorch ms (min) | PyTorch / sttw-nn | sttw-nn GFLOP/s (of GEMM) "
          "| PyTorch GFLOP/s (of GEMM) |\n|---|---|---|---|---|---|---|")
    for r in out["learners"]:
        print(f"| {r['algo']} | {r['gflop_per_update']:.3f} | {r['native_ms']:.2f} ({r['native_min_ms']:.2f}) "
              f"| {r['torch_ms']:.2f} ({r['torch_min_ms']:.2f}) | {r['ratio']:.2f} "
              f"| {r['native_gflops']:.1f} ({r['native_gflops'] / g:.0%}) | {r['torch_gflops']:.1f} ({r['torch_gflops'] / g:.0%}) |")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m sttw.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=3.0, help="per measurement (default 3)")
    p.add_argument("--td3", action="store_true", help="also time SB3's TD3 on this env")
    p.add_argument("--td3-steps", type=int, default=2000)
    p.add_argument("--td3-warmup", type=int, default=500)
    p.add_argument("--learner", action="store_true",
                   help="time learner updates only: sttw-nn's against PyTorch's, batch 250, one thread")
    p.add_argument("--learners", default="td3,ddpg,sac,ddqn", help="with --learner: which (default all four)")
    p.add_argument("--learner-cycles", type=int, default=20, help="with --learner: timed cycles (default 20)")
    p.add_argument("--learner-warmup", type=int, default=2, help="with --learner: untimed cycles first (default 2)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.learner:
        from sttw._sttw import LEARNERS

        algos = [x for x in a.learners.split(",") if x]
        unknown = [x for x in algos if x not in LEARNERS]
        if unknown or not algos:
            p.error(f"--learners {a.learners!r}: a comma-separated list of {', '.join(LEARNERS)}")
        out = bench_learners(algos, max(a.learner_cycles, 1), max(a.learner_warmup, 0))
        out["machine"] = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
        if a.json:
            print(json.dumps(out, indent=1))
        else:
            print(f"# {out['machine']}")
            print_learners(out)
        return
    out = dict(machine=f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
               steps=bench_env_steps(a.seconds))
    if a.td3:
        out["td3"] = [bench_td3(a.td3_steps, a.td3_warmup, 100, policy) for policy in ("paper", "stock")]
    if a.json:
        print(json.dumps(out, indent=1))
        return
    print(f"# {out['machine']}")
    print("| what | envs | steps/s |\n|---|---|---|")
    for r in out["steps"]:
        print(f"| {r['what']} | {r['envs']} | {r['steps_per_s']:,.0f} |")
    for t in out.get("td3", []):
        print(f"\nSB3 TD3 ({t['policy']} critics): {t['total_steps']} env steps ({t['updates']} updates after {t['warmup_steps']} warm-up) in "
              f"{t['wall_s']:.1f} s = {t['env_steps_per_wall_s']:.1f} env steps/s; {t['ms_per_update']:.1f} ms per update (batch 250)")


if __name__ == "__main__":
    main()
