"""sttw-nn's learners against PyTorch: the reference check of the native learner.

For each learner (TD3, TD3+BC, DDPG, SAC with its learned temperature, DDQN),
``sttw._sttw.reference_updates`` builds sttw-nn's learner from a seed (the trained
nets' last layers scaled up so that every layer's gradient is well above f32
rounding, targets equal to their sources), draws a mini-batch of 16 and the noise the
algorithm reads, runs a few updates and returns every weight and Adam moment before
and after each. ``sttw.torch_reference`` builds the same networks in PyTorch from the
native state before each update, feeds the same batch and noise, runs the same update
(autograd's gradients, the same Adam) and compares every tensor after it: every
network's weights (actor, critics, all targets), every Adam first and second moment
(the first moment after one step is 0.1 x the gradient, so the moments check the
gradients' magnitudes, which Adam's normalised step hides), SAC's log-alpha, Adam's
step counts. TD3 runs three updates (critics only; the delayed actor and the soft
target updates; critics only) and also compares the three loss gradients at the
initial weights.

Tolerance, TOL = 1e-5 relative to each tensor's largest magnitude:

- gradients and moments: max |native - PyTorch| <= 1e-5 max |native| (second moments
  as sqrt(v), in gradient units; a bias against the larger of its own and its layer
  weight's largest magnitude, since a bias gradient is a sum over the batch that can
  nearly cancel);
- weights: each within 1e-5 of its tensor's largest magnitude (before or after the
  update), plus, only where Adam stepped, how far Adam's step moves for a gradient
  within the gradient tolerance above (``torch_reference.adam_step_spread``). That
  allowance is ~0 wherever |g| >> Adam's eps = 1e-8 and reaches ~lr where a gradient
  is within a few eps of zero: there the first step, lr g / (|g| + eps), turns f32
  rounding of a 1e-8 gradient into a different step (measured over 12 seeds: up to
  1.2e-3 of a tensor's largest weight, in at most 7 of ~560 000 weights per run). The
  test also requires such weights to be fewer than 1 in 10 000.

A deliberately wrong update (a changed hyperparameter) must fail the same comparison
by more than 10x its tolerance, so that the check cannot pass vacuously.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from sttw import _sttw  # noqa: E402
from sttw import torch_reference as tr  # noqa: E402

TOL = 1e-5
BATCH = 16
UPDATES = dict(td3=3, ddpg=2, sac=2, ddqn=2)
# The trained nets' last layers x100 (init +-3e-3), SAC's x30: at x100 the squashed
# Gaussian saturates (a^2 within 1e-6 of 1), where log pi's 1/(1 + 1e-6 - a^2) turns
# f32 rounding of a into gradient differences of 1e-4.
FC4_SCALE = dict(td3=100.0, ddpg=100.0, sac=30.0, ddqn=100.0)
CASES = [("td3", 0.0), ("td3", 2.5), ("ddpg", 0.0), ("sac", 0.0), ("ddqn", 0.0)]


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def native(algo: str, bc_alpha: float = 0.0, seed: int = 3) -> dict:
    return _sttw.reference_updates(algo, seed=seed, batch_size=BATCH, updates=UPDATES[algo],
                                   fc4_scale=FC4_SCALE[algo], bc_alpha=bc_alpha)


def replay(doc: dict, **overrides) -> tuple[dict[str, dict], list[dict]]:
    """Each native update ``u`` again in PyTorch, from the native state before it
    (weights, moments, step counts), compared (``torch_reference.compare_update``) with
    the native state after it: per tensor the worst over the updates; and PyTorch's
    update statistics."""
    batch = tr.Batch(doc["batch"], doc["noise"])
    worst: dict[str, dict] = {}
    stats = []
    for u in range(len(doc["stats"])):
        learner = tr.from_reference(doc, state=u, **overrides)
        stats.append(learner.update(batch, u))
        for k, c in tr.compare_update(doc, u, learner.state(), TOL).items():
            w = worst.setdefault(k, dict(strict=0.0, well=0.0, ratio=0.0, excused=0, size=c["size"]))
            for key in ("strict", "well", "ratio"):
                w[key] = max(w[key], c[key])
            w["excused"] += c["excused"]
    return worst, stats


def summary(worst: dict[str, dict], key: str = "strict") -> str:
    top = sorted(worst.items(), key=lambda kv: -kv[1][key])[:3]
    return ", ".join(f"{k} {c[key]:.1e}" for k, c in top)


@pytest.mark.parametrize("algo,bc_alpha", CASES, ids=[a if b == 0 else f"{a}+bc" for a, b in CASES])
def test_native_learner_matches_pytorch(algo: str, bc_alpha: float):
    doc = native(algo, bc_alpha)
    worst, stats = replay(doc)
    weights = {k: c for k, c in worst.items() if not k.startswith("moments.")}
    n_w, n_excused = sum(c["size"] for c in weights.values()), sum(c["excused"] for c in weights.values())
    print(f"\n{algo}{'+bc' if bc_alpha else ''}: {len(worst)} tensors; max relative error of weights "
          f"{max(c['strict'] for c in weights.values()):.2e} ({summary(weights)}), where Adam's step is well "
          f"conditioned {max(c['well'] for c in weights.values()):.2e}, of moments "
          f"{max(c['strict'] for k, c in worst.items() if k.startswith('moments.')):.2e}; {n_excused} of {n_w} "
          f"weight updates beyond 1e-5 within Adam's spread; worst error / tolerance {max(c['ratio'] for c in worst.values()):.2f}")
    bad = {k: c for k, c in worst.items() if not c["ratio"] <= 1.0}
    assert not bad, f"{len(bad)} tensors beyond tolerance: {summary(bad, 'ratio')}"
    assert n_excused <= 1e-4 * n_w, f"{n_excused} of {n_w} weight updates needed Adam's spread"
    # Every network and optimiser the learner has is in the comparison.
    nets = set(doc["states"][0]["nets"])
    assert {k.split(".")[1] for k in worst if k.startswith("nets.")} == nets
    assert {k.split(".")[1] for k in worst if k.startswith("moments.")} == set(doc["states"][0]["moments"])
    for u, (n, t) in enumerate(zip(doc["stats"], stats)):
        for key in ("critic_loss", "mean_q"):
            assert math.isclose(n[key], t[key], rel_tol=1e-4, abs_tol=1e-6), (u, key, n[key], t[key])
        assert (n["actor_loss"] is None) == (t["actor_loss"] is None), u
        if n["actor_loss"] is not None:
            assert math.isclose(n["actor_loss"], t["actor_loss"], rel_tol=1e-4, abs_tol=1e-6), (u, n, t)
    # The updates did something: every trained net moved, the targets followed.
    first, last = doc["states"][0]["nets"], doc["states"][-1]["nets"]
    for name in nets:
        assert any(not np.array_equal(first[name][t], last[name][t]) for t in first[name]), f"{name} never moved"


def test_td3_delays_the_actor_and_matches_pytorchs_gradients():
    doc = native("td3")
    assert doc["actor_turns"] == [False, True, False]
    s = [st["nets"] for st in doc["states"]]
    w = "fc3.weight"
    # The actor and every target move on the actor's turn only.
    for name in ("actor", "actor_target", "critic1_target", "critic2_target"):
        assert np.array_equal(s[0][name][w], s[1][name][w]), name
        assert not np.array_equal(s[1][name][w], s[2][name][w]), name
        assert np.array_equal(s[2][name][w], s[3][name][w]), name
    for name in ("critic1", "critic2"):
        assert all(not np.array_equal(s[u][name][w], s[u + 1][name][w]) for u in range(3)), name
    assert [doc["states"][3]["moments"][n]["steps"] for n in ("actor", "critic1", "critic2")] == [1, 3, 3]
    # Some target-smoothing noise is clipped (|z| > 2.5 at sigma 0.02, clip 0.05).
    assert (np.abs(doc["noise"]) * doc["params"]["target_noise_std"] > doc["params"]["target_noise_clip"]).any()
    grads = tr.from_reference(doc).gradients(tr.Batch(doc["batch"], doc["noise"]))
    errs = tr.max_relative_errors(doc["grads"], grads, layer_scale=True)
    worst = sorted(errs.items(), key=lambda kv: -kv[1])[:3]
    print(f"\ntd3 gradients at the initial weights: max relative error {worst[0][1]:.2e}; worst: {worst}")
    assert worst[0][1] <= TOL, worst


def test_sac_learns_its_temperature():
    doc = native("sac")
    la = [st["log_alpha"][0] for st in doc["states"]]
    assert math.isclose(la[0], math.log(doc["params"]["init_alpha"]), rel_tol=1e-6)
    assert la[1] != la[0] and la[2] != la[1]


WRONG = [
    ("td3", dict(gamma=0.99)),
    ("td3", dict(critic_lrs=[1.5e-3, 1e-3])),
    ("td3", dict(target_noise_clip=0.5)),
    ("ddpg", dict(tau=2e-3)),
    ("sac", dict(target_entropy=-0.5)),
    ("ddqn", dict(lr=1.05e-3)),
]


@pytest.mark.parametrize("algo,wrong", WRONG, ids=[f"{a}-{next(iter(w))}" for a, w in WRONG])
def test_a_wrong_update_fails_the_comparison(algo: str, wrong: dict):
    worst, _ = replay(native(algo), **wrong)
    assert max(c["ratio"] for c in worst.values()) > 10, f"{wrong} went unnoticed: {summary(worst, 'ratio')}"


def test_bad_arguments_are_python_errors():
    with pytest.raises(ValueError, match='"td3", "ddpg", "sac", "ddqn"'):
        _sttw.reference_updates("ppo")
    with pytest.raises(ValueError, match="batch_size 0"):
        _sttw.native_update_ms("td3", batch_size=0)
    with pytest.raises(ValueError, match="bc_alpha"):
        _sttw.reference_updates("sac", bc_alpha=1.0)
    assert list(_sttw.LEARNERS) == ["td3", "ddpg", "sac", "ddqn"]


def test_flop_count_matches_pytorchs_counter():
    """update_flops against torch.utils.flop_counter on PyTorch's TD3 cycle (a critics-only
    update and an actor update); sttw-nn also back-propagates into FC2's inputs in a
    critic's regression, which PyTorch skips (0.1 %)."""
    from torch.utils.flop_counter import FlopCounterMode

    doc = native("td3")
    learner, b = tr.from_reference(doc), tr.Batch(doc["batch"], doc["noise"])
    with FlopCounterMode(display=False) as counter:
        learner.update(b, 0)
        learner.update(b, 1)
    counted = counter.get_total_flops() / 2
    ours = tr.update_flops("td3", doc["shape"], BATCH)
    assert abs(ours - counted) <= 0.005 * counted, (ours, counted)
    # The estimate at batch 250: ~0.8 GFLOP.
    assert 0.6e9 < tr.update_flops("td3", doc["shape"], 250) < 0.9e9


def test_native_update_ms_times_each_cycle():
    ms = _sttw.native_update_ms("ddqn", batch_size=4, cycles=3, warmup=0)
    assert len(ms) == 3 and all(m > 0 for m in ms)


def test_learner_bench_cli_runs():
    """`python -m sttw.bench --learner` end to end with one cycle each (the CLI path,
    not a timing)."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-m", "sttw.bench", "--learner", "--learner-cycles", "1",
                          "--learner-warmup", "0"], capture_output=True, text=True, env=env, timeout=120, check=True).stdout
    assert "GEMM 250x676x128" in out
    for algo in ("td3", "ddpg", "sac", "ddqn"):
        assert f"| {algo} |" in out, out
