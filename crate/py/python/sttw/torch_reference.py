"""sttw-nn's networks and learners written again in PyTorch, for checking and timing
the native learner (``sttw._sttw.reference_updates``, ``native_update_ms``).

Importing this module needs torch (``pip install sttw[sb3]``); nothing else in the
package imports it.

- :class:`TwoBranchNet` is crate/nn's two_branch.rs: conv 1->4 5x5 stride 3, ReLU,
  LRN with ONNX semantics (:func:`lrn`), flatten -> FC1; s_B divided by its scales
  (then the extra inputs, a critic's action) -> FC2; ReLU of the concatenation
  FC1 || FC2 -> FC3, ReLU -> FC4. Parameter names and layouts are PyTorch's, as
  sttw-nn keeps them.
- :class:`Adam` is crate/nn's adam.rs (PyTorch's formula and bias correction, on
  explicit moments), soft target updates are ``lerp_``.
- :class:`Td3` (and TD3+BC), :class:`Ddpg`, :class:`Sac`, :class:`Ddqn` are td3.rs,
  ddpg.rs, sac.rs and ddqn.rs: the same targets, losses, order of steps, actor turns
  (update ``u`` trains the actor when ``u % policy_delay == policy_delay - 1``) and
  soft updates. Gradients are autograd's.

:func:`from_reference` builds one from what ``reference_updates`` returns (its
weights, hyperparameters, mini-batch and noise); :func:`compare_update` compares the
native state after an update with PyTorch's after the same update, tensor by tensor
(:func:`max_relative_errors`: plain relative errors); :func:`update_flops` counts one
update's products and convolutions from the layer shapes.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

import numpy as np
import torch
import torch.nn.functional as F


def lrn(x: torch.Tensor, size: int, alpha: float, beta: float, k: float) -> torch.Tensor:
    """Eq. (3), ONNX ``LRN``: ``x_c / (k + alpha/size * sum_{c' in W(c)} x_c'^2)^beta``,
    the window ``c - (size-1)//2 .. c + size//2``, zero-padded (x: ``[B, C, H, W]``)."""
    c = x.shape[1]
    lo, hi = (size - 1) // 2, size // 2
    q = F.pad(x.square(), (0, 0, 0, 0, lo, hi))
    s = q.narrow(1, 0, c)
    for i in range(1, size):
        s = s + q.narrow(1, i, c)
    return x / (s * (alpha / size) + k).pow(beta)


class TwoBranchNet(torch.nn.Module):
    """crate/nn's ``TwoBranchNet`` for ``shape`` (``reference_updates``' ``shape``),
    ``extra`` inputs after s_B and ``outputs`` units out of FC4."""

    def __init__(self, shape: dict, extra: int, outputs: int):
        super().__init__()
        ch, ker, stride = shape["conv_channels"], shape["conv_kernel"], shape["conv_stride"]
        side = (shape["grid_side"] - ker) // stride + 1
        self.lrn_args = (shape["lrn_size"], shape["lrn_alpha"], shape["lrn_beta"], shape["lrn_k"])
        self.conv = torch.nn.Conv2d(1, ch, ker, stride=stride)
        self.fc1 = torch.nn.Linear(ch * side * side, shape["fc1"])
        self.fc2 = torch.nn.Linear(shape["state_len"] + extra, shape["fc2"])
        self.fc3 = torch.nn.Linear(shape["fc1"] + shape["fc2"], shape["fc3"])
        self.fc4 = torch.nn.Linear(shape["fc3"], outputs)
        self.register_buffer("scale", torch.as_tensor(np.asarray(shape["state_scale"], np.float32)).view(1, -1))

    def forward(self, grid: torch.Tensor, s_b: torch.Tensor, extra: torch.Tensor | None = None) -> torch.Tensor:
        """grid ``[B, 1, 41, 41]``, raw s_B ``[B, 10]``, extra ``[B, n]``: FC4's output."""
        a = self.fc1(lrn(torch.relu(self.conv(grid)), *self.lrn_args).flatten(1))
        b = s_b / self.scale
        if extra is not None:
            b = torch.cat([b, extra], 1)
        x = torch.relu(torch.cat([a, self.fc2(b)], 1))
        return self.fc4(torch.relu(self.fc3(x)))

    def load(self, tensors: dict[str, np.ndarray]) -> "TwoBranchNet":
        with torch.no_grad():
            for name, p in self.named_parameters():
                p.copy_(torch.as_tensor(np.asarray(tensors[name], np.float32)).view(p.shape))
        return self

    def export(self) -> dict[str, np.ndarray]:
        return {name: p.detach().numpy().copy() for name, p in self.named_parameters()}


class Adam:
    """crate/nn's adam.rs on a list of tensors: ``m += (1-b1)(g-m)``, ``v += (1-b2)(g^2-v)``,
    ``p += (-lr/(1-b1^t)) * m / (sqrt(v/(1-b2^t)) + eps)``."""

    def __init__(self, params: list[torch.Tensor], lr: float, beta1: float, beta2: float, eps: float,
                 names: list[str] | None = None):
        self.p = list(params)
        self.names = names
        self.m = [torch.zeros_like(p) for p in self.p]
        self.v = [torch.zeros_like(p) for p in self.p]
        self.lr, self.beta1, self.beta2, self.eps, self.t = lr, beta1, beta2, eps, 0

    def step(self, grads: list[torch.Tensor]) -> None:
        self.t += 1
        bc1, bc2 = 1 - self.beta1**self.t, 1 - self.beta2**self.t
        step = -self.lr / bc1
        with torch.no_grad():
            for p, g, m, v in zip(self.p, grads, self.m, self.v):
                m.lerp_(g, 1 - self.beta1)
                v.lerp_(g * g, 1 - self.beta2)
                p.add_(m * step / ((v * (1 / bc2)).sqrt() + self.eps))

    def minimize(self, loss: torch.Tensor) -> None:
        """One step along ``loss``'s gradient with respect to these parameters only."""
        self.step(list(torch.autograd.grad(loss, self.p)))

    def export(self) -> dict:
        if self.names is None:
            return dict(m=self.m[0].numpy().copy(), v=self.v[0].numpy().copy(), steps=self.t)
        return dict(m={n: m.numpy().copy() for n, m in zip(self.names, self.m)},
                    v={n: v.numpy().copy() for n, v in zip(self.names, self.v)}, steps=self.t)


class Batch:
    """``reference_updates``' ``batch`` and ``noise`` as tensors: grids ``[K, 1, 41, 41]``,
    s_B ``[K, 10]``, the rest ``[K, 1]``; noise ``[K, 1]`` (TD3) or ``[K, 2]`` (SAC)."""

    def __init__(self, batch: dict, noise: np.ndarray):
        def t(x):
            return torch.as_tensor(np.asarray(x, np.float32))

        k = len(batch["action"])
        self.g, self.g2 = t(batch["grid"]).view(k, 1, *batch["grid"].shape[1:]), t(batch["next_grid"]).view(k, 1, *batch["grid"].shape[1:])
        self.s, self.s2 = t(batch["s_b"]), t(batch["next_s_b"])
        self.a, self.r = t(batch["action"]).view(k, 1), t(batch["reward"]).view(k, 1)
        self.done, self.own = t(batch["done"]).view(k, 1), t(batch["own"]).view(k, 1)
        self.z = t(noise).view(k, -1)


def _lerp(target: torch.nn.Module, source: torch.nn.Module, tau: float) -> None:
    with torch.no_grad():
        for pt, ps in zip(target.parameters(), source.parameters()):
            pt.lerp_(ps, tau)


class _Learner:
    """What the four share: nets and optimisers by name, the state export, the
    actor-turn rule."""

    nets: dict[str, TwoBranchNet]
    opts: dict[str, Adam]

    def __init__(self, doc: dict, params: dict, state: int = 0):
        self.p = params
        self.shape = doc["shape"]
        self.init = doc["states"][state]

    def _net(self, name: str, extra: int, outputs: int, trained: bool = True) -> TwoBranchNet:
        n = TwoBranchNet(self.shape, extra, outputs).load(self.init["nets"][name])
        n.requires_grad_(trained)
        return n

    def _adam(self, net: TwoBranchNet, lr: float, name: str) -> Adam:
        names = [n for n, _ in net.named_parameters()]
        a = Adam(net.parameters(), lr, self.p["beta1"], self.p["beta2"], self.p["eps"], names)
        saved = self.init["moments"][name]
        with torch.no_grad():
            for n, m, v in zip(names, a.m, a.v):
                m.copy_(torch.as_tensor(saved["m"][n]))
                v.copy_(torch.as_tensor(saved["v"][n]))
        a.t = saved["steps"]
        return a

    def actor_turn(self, u: int) -> bool:
        d = max(int(self.p["policy_delay"]), 1)
        return u % d == d - 1

    def state(self) -> dict:
        out: dict[str, Any] = dict(nets={n: net.export() for n, net in self.nets.items()},
                                   moments={n: o.export() for n, o in self.opts.items()})
        return out

    def update(self, b: Batch, u: int) -> dict:
        raise NotImplementedError


def _regress(critic: TwoBranchNet, opt: Adam, b: Batch, y: torch.Tensor) -> tuple[float, float]:
    """Eq. (4): one Adam step of (1/K) sum (y - Q(s, a))^2; (loss, mean Q)."""
    q = critic(b.g, b.s, b.a)
    loss = (y - q).square().mean()
    opt.minimize(loss)
    return loss.item(), q.mean().item()


class Td3(_Learner):
    """td3.rs: twin critics and targets, target policy smoothing, the delayed actor
    (and TD3+BC's anchor when ``bc_alpha`` > 0)."""

    def __init__(self, doc: dict, params: dict, state: int = 0):
        super().__init__(doc, params, state)
        self.actor = self._net("actor", 0, 1)
        self.actor_target = self._net("actor_target", 0, 1, trained=False)
        self.critics = [self._net("critic1", 1, 1), self._net("critic2", 1, 1)]
        self.critic_targets = [self._net("critic1_target", 1, 1, False), self._net("critic2_target", 1, 1, False)]
        self.nets = dict(actor=self.actor, actor_target=self.actor_target, critic1=self.critics[0],
                         critic2=self.critics[1], critic1_target=self.critic_targets[0],
                         critic2_target=self.critic_targets[1])
        lrs = params["critic_lrs"]
        self.opts = dict(actor=self._adam(self.actor, params["actor_lr"], "actor"),
                         critic1=self._adam(self.critics[0], lrs[0], "critic1"),
                         critic2=self._adam(self.critics[1], lrs[1], "critic2"))

    def target(self, b: Batch) -> torch.Tensor:
        """Eq. (5): y = r + gamma (1 - done) min_k Q'_k(s', clip(mu'(s') + clip(sigma z, +-c), -1, 1))."""
        p = self.p
        with torch.no_grad():
            c = p["target_noise_clip"]
            a2 = (torch.tanh(self.actor_target(b.g2, b.s2)) + (b.z * p["target_noise_std"]).clamp(-c, c)).clamp(-1, 1)
            q = torch.minimum(self.critic_targets[0](b.g2, b.s2, a2), self.critic_targets[1](b.g2, b.s2, a2))
            return b.r + (1 - b.done) * p["gamma"] * q

    def actor_loss(self, b: Batch) -> torch.Tensor:
        """Eq. (6) through both critics' minimum (TD3+BC: scaled by
        alpha / mean|Q| (held fixed), plus the own actions' anchor)."""
        mu = torch.tanh(self.actor(b.g, b.s))
        q = torch.minimum(self.critics[0](b.g, b.s, mu), self.critics[1](b.g, b.s, mu))
        bc = self.p.get("bc_alpha", 0.0)
        if bc <= 0:
            return -q.mean()
        lam = bc / (q.detach().abs().mean() + 1e-6)
        return -lam * q.mean() + (b.own * (mu - b.a).square()).sum() / b.own.sum().clamp_min(1.0)

    def gradients(self, b: Batch) -> dict[str, dict[str, np.ndarray]]:
        """The critics' (eq. 4) and the actor's (eq. 6) loss gradients, no step."""
        y = self.target(b)
        out = {}
        for name, c in [("critic1", self.critics[0]), ("critic2", self.critics[1])]:
            g = torch.autograd.grad((y - c(b.g, b.s, b.a)).square().mean(), list(c.parameters()))
            out[name] = {n: t.numpy().copy() for (n, _), t in zip(c.named_parameters(), g)}
        g = torch.autograd.grad(self.actor_loss(b), list(self.actor.parameters()))
        out["actor"] = {n: t.numpy().copy() for (n, _), t in zip(self.actor.named_parameters(), g)}
        return out

    def update(self, b: Batch, u: int) -> dict:
        y = self.target(b)
        (l0, q0), (l1, _) = [_regress(c, self.opts[f"critic{j + 1}"], b, y) for j, c in enumerate(self.critics)]
        stats = dict(critic_loss=l0 / 2 + l1 / 2, mean_q=q0, actor_loss=None)
        if self.actor_turn(u):
            loss = self.actor_loss(b)
            self.opts["actor"].minimize(loss)
            stats["actor_loss"] = loss.item()
            _lerp(self.actor_target, self.actor, self.p["tau"])
            for t, c in zip(self.critic_targets, self.critics):
                _lerp(t, c, self.p["tau"])
        return stats


class Ddpg(_Learner):
    """ddpg.rs: one critic and its target, no smoothing, the actor every update."""

    def __init__(self, doc: dict, params: dict, state: int = 0):
        super().__init__(doc, params, state)
        self.actor = self._net("actor", 0, 1)
        self.actor_target = self._net("actor_target", 0, 1, trained=False)
        self.critic = self._net("critic", 1, 1)
        self.critic_target = self._net("critic_target", 1, 1, trained=False)
        self.nets = dict(actor=self.actor, actor_target=self.actor_target, critic=self.critic,
                         critic_target=self.critic_target)
        self.opts = dict(actor=self._adam(self.actor, params["actor_lr"], "actor"),
                         critic=self._adam(self.critic, params["critic_lr"], "critic"))

    def update(self, b: Batch, u: int) -> dict:
        p = self.p
        with torch.no_grad():
            a2 = torch.tanh(self.actor_target(b.g2, b.s2))
            y = b.r + (1 - b.done) * p["gamma"] * self.critic_target(b.g2, b.s2, a2)
        loss, mean_q = _regress(self.critic, self.opts["critic"], b, y)
        stats = dict(critic_loss=loss, mean_q=mean_q, actor_loss=None)
        if self.actor_turn(u):
            actor_loss = -self.critic(b.g, b.s, torch.tanh(self.actor(b.g, b.s))).mean()
            self.opts["actor"].minimize(actor_loss)
            stats["actor_loss"] = actor_loss.item()
            _lerp(self.actor_target, self.actor, p["tau"])
            _lerp(self.critic_target, self.critic, p["tau"])
        return stats


class Sac(_Learner):
    """sac.rs: a Gaussian actor (FC4: mean, raw scale; std = softplus(raw) + min_std),
    actions tanh(mean + std z), the twin critics and targets, the learned temperature
    (alpha = e^log_alpha, held fixed within an update)."""

    def __init__(self, doc: dict, params: dict, state: int = 0):
        super().__init__(doc, params, state)
        self.actor = self._net("actor", 0, 2)
        self.critics = [self._net("critic1", 1, 1), self._net("critic2", 1, 1)]
        self.critic_targets = [self._net("critic1_target", 1, 1, False), self._net("critic2_target", 1, 1, False)]
        self.nets = dict(actor=self.actor, critic1=self.critics[0], critic2=self.critics[1],
                         critic1_target=self.critic_targets[0], critic2_target=self.critic_targets[1])
        self.log_alpha = torch.tensor(np.asarray(self.init["log_alpha"], np.float32), requires_grad=True)
        lrs = params["critic_lrs"]
        alpha_opt = Adam([self.log_alpha], params["alpha_lr"], params["beta1"], params["beta2"], params["eps"])
        saved = self.init["moments"]["log_alpha"]
        alpha_opt.m[0].copy_(torch.as_tensor(saved["m"]))
        alpha_opt.v[0].copy_(torch.as_tensor(saved["v"]))
        alpha_opt.t = saved["steps"]
        self.opts = dict(actor=self._adam(self.actor, params["actor_lr"], "actor"),
                         critic1=self._adam(self.critics[0], lrs[0], "critic1"),
                         critic2=self._adam(self.critics[1], lrs[1], "critic2"),
                         log_alpha=alpha_opt)

    def sample(self, out: torch.Tensor, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Actions tanh(mean + std z) and log pi: -z^2/2 - ln std - ln(2 pi)/2 - ln(1 + 1e-6 - a^2)."""
        mean, raw = out[:, 0:1], out[:, 1:2]
        std = F.softplus(raw) + self.p["min_std"]
        a = torch.tanh(mean + std * z)
        logp = z * z * -0.5 - std.log() - 0.5 * math.log(2 * math.pi) - ((1 + 1e-6) - a * a).log()
        return a, logp

    def update(self, b: Batch, u: int) -> dict:
        p = self.p
        alpha = self.log_alpha.detach().exp()
        with torch.no_grad():
            a2, logp2 = self.sample(self.actor(b.g2, b.s2), b.z[:, 0:1])
            q = torch.minimum(self.critic_targets[0](b.g2, b.s2, a2), self.critic_targets[1](b.g2, b.s2, a2))
            y = b.r + (1 - b.done) * p["gamma"] * (q - alpha * logp2)
        (l0, q0), (l1, _) = [_regress(c, self.opts[f"critic{j + 1}"], b, y) for j, c in enumerate(self.critics)]
        stats = dict(critic_loss=l0 / 2 + l1 / 2, mean_q=q0, actor_loss=None)
        if self.actor_turn(u):
            a, logp = self.sample(self.actor(b.g, b.s), b.z[:, 1:2])
            q = torch.minimum(self.critics[0](b.g, b.s, a), self.critics[1](b.g, b.s, a))
            loss = (alpha * logp - q).mean()
            self.opts["actor"].minimize(loss)
            stats["actor_loss"] = loss.item()
            alpha_loss = -(self.log_alpha * (logp.detach() + p["target_entropy"])).mean()
            self.opts["log_alpha"].minimize(alpha_loss)
        for t, c in zip(self.critic_targets, self.critics):
            _lerp(t, c, p["tau"])
        return stats

    def state(self) -> dict:
        out = super().state()
        out["log_alpha"] = self.log_alpha.detach().numpy().copy()
        return out


class Ddqn(_Learner):
    """ddqn.rs: one Q value per discrete action; the online net picks the next action,
    the target net values it; the squared error on the taken action's Q."""

    def __init__(self, doc: dict, params: dict, state: int = 0):
        super().__init__(doc, params, state)
        n = len(params["actions"])
        self.q = self._net("q", 0, n)
        self.q_target = self._net("q_target", 0, n, trained=False)
        self.nets = dict(q=self.q, q_target=self.q_target)
        self.opts = dict(q=self._adam(self.q, params["lr"], "q"))

    def update(self, b: Batch, u: int) -> dict:
        p, n = self.p, len(self.p["actions"])
        with torch.no_grad():
            best = self.q(b.g2, b.s2).argmax(1, keepdim=True)
            y = b.r + (1 - b.done) * p["gamma"] * self.q_target(b.g2, b.s2).gather(1, best)
            taken = ((b.a + 1) * ((n - 1) / 2)).round().clamp(0, n - 1).long()
        q = self.q(b.g, b.s).gather(1, taken)
        loss = (y - q).square().mean()
        self.opts["q"].minimize(loss)
        _lerp(self.q_target, self.q, p["tau"])
        return dict(critic_loss=loss.item(), mean_q=q.mean().item(), actor_loss=None)


LEARNERS: dict[str, type[_Learner]] = dict(td3=Td3, ddpg=Ddpg, sac=Sac, ddqn=Ddqn)


def from_reference(doc: dict, state: int = 0, **overrides: Any) -> _Learner:
    """The PyTorch twin of ``reference_updates``' learner, from its ``states[state]``;
    ``overrides`` replace hyperparameters (a deliberately wrong update, for a test)."""
    params = dict(doc["params"], **overrides)
    return LEARNERS[doc["algo"]](doc, params, state)


def _flatten(tree: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(tree, dict):
        out = {}
        for k, v in tree.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else k))
        return out
    return {prefix: tree}


def _scale(flat: dict[str, Any], key: str) -> float:
    """The largest |value| of tensor ``key``, or of its layer's weight if larger (a
    bias's gradient is the sum over the batch of the terms the weight's gradient
    multiplies by its inputs: when that sum nearly cancels, its own size is no scale
    for rounding)."""
    x = np.abs(np.asarray(flat[key], np.float64)).max(initial=0.0)
    if key.endswith(".bias") and key[:-5] + ".weight" in flat:
        x = max(x, np.abs(np.asarray(flat[key[:-5] + ".weight"], np.float64)).max(initial=0.0))
    return float(x)


def max_relative_errors(native: dict, reference: dict, layer_scale: bool = False) -> dict[str, float]:
    """For every array of ``native`` (nested dicts), max |native - reference| divided by
    the largest |native| of that array (``layer_scale``: of the array or, for a bias,
    its layer's weight, whichever is larger; an all-zero array: by 1e-30); Adam's step
    counts must be equal (else inf). Keys are dotted paths, e.g.
    ``nets.critic1.fc1.weight``, ``moments.actor.v.conv.bias``."""
    a, b = _flatten(native), _flatten(reference)
    if a.keys() != b.keys():
        raise KeyError(f"different tensors: only native {sorted(a.keys() - b.keys())}, "
                       f"only reference {sorted(b.keys() - a.keys())}")
    out = {}
    for k, x in a.items():
        if isinstance(x, (int, np.integer)):
            out[k] = 0.0 if x == b[k] else math.inf
            continue
        x, y = np.asarray(x, np.float64), np.asarray(b[k], np.float64)
        if x.shape != y.shape:
            raise ValueError(f"{k}: shape {x.shape} against {y.shape}")
        scale = _scale(a, k) if layer_scale else float(np.abs(x).max(initial=0.0))
        out[k] = float(np.abs(x - y).max() / max(scale, 1e-30)) if x.size else 0.0
    return out


def learning_rates(doc: dict) -> dict[str, float]:
    """Each optimiser's learning rate (``reference_updates``' names)."""
    p = doc["params"]
    return dict(td3=lambda: dict(actor=p["actor_lr"], critic1=p["critic_lrs"][0], critic2=p["critic_lrs"][1]),
                ddpg=lambda: dict(actor=p["actor_lr"], critic=p["critic_lr"]),
                sac=lambda: dict(actor=p["actor_lr"], critic1=p["critic_lrs"][0], critic2=p["critic_lrs"][1],
                                 log_alpha=p["alpha_lr"]),
                ddqn=lambda: dict(q=p["lr"]))[doc["algo"]]()


def adam_step_spread(m0, v0, m1, steps: int, lr: float, beta1: float, beta2: float, eps: float,
                     delta: float) -> np.ndarray:
    """How far Adam's step (number ``steps``, from moments ``m0``, ``v0``) moves when the
    gradient it was given, recovered from the new first moment ``m1``, is off by
    ``delta`` either way (float64, per element). Small where |g| >> eps, up to ~2 lr
    where |g| is within a few eps of 0 (the first step is lr g / (|g| + eps))."""
    m0, v0, m1 = (np.asarray(x, np.float64) for x in (m0, v0, m1))
    g = (m1 - beta1 * m0) / (1 - beta1)
    bc1, bc2 = 1 - beta1**steps, 1 - beta2**steps

    def step(g):
        m, v = beta1 * m0 + (1 - beta1) * g, beta2 * v0 + (1 - beta2) * g * g
        return -lr / bc1 * m / (np.sqrt(v / bc2) + eps)

    base = step(g)
    return np.maximum(np.abs(step(g + delta) - base), np.abs(step(g - delta) - base))


def compare_update(doc: dict, u: int, reference: dict, rel: float = 1e-5) -> dict[str, dict]:
    """Native ``doc["states"][u + 1]`` against ``reference`` (a PyTorch learner's
    :meth:`state` after the same update ``u`` from ``doc["states"][u]``), per tensor:

    - moments: ``strict`` = max |native - PyTorch| / max |native| (second moments as
      sqrt(v), in the gradient's units); passes when within ``rel`` of the tensor's
      (a bias: or its layer weight's, if larger) largest magnitude;
    - weights: ``strict`` likewise; passes element by element within ``rel`` max |w|
      (the larger of before and after the update)
      plus, for a tensor Adam stepped in this update, :func:`adam_step_spread` with
      ``delta`` = ``rel`` x the tensor's (a bias: or its layer weight's) largest
      gradient, the moments' tolerance: what a gradient within the
      gradient tolerance can do to Adam's step where the gradient is within a few eps
      of zero (there f32 rounding alone flips or rescales a step of ~lr);
      ``excused`` counts the elements beyond ``rel`` max |w|.

    ``ratio`` is the largest error over its tolerance (the check: <= 1); ``well`` the
    relative error over the elements whose Adam step is well conditioned (its spread
    under a tenth of ``rel`` max |w|)."""
    p = doc["params"]
    before, after = doc["states"][u], doc["states"][u + 1]
    lrs = learning_rates(doc)
    nat, ref = _flatten(after), _flatten(reference)
    if nat.keys() != ref.keys():
        raise KeyError(f"different tensors: only native {sorted(nat.keys() - ref.keys())}, "
                       f"only PyTorch {sorted(ref.keys() - nat.keys())}")
    out: dict[str, dict] = {}
    for k, x in nat.items():
        if isinstance(x, (int, np.integer)):
            ok = x == ref[k]
            out[k] = dict(strict=0.0 if ok else math.inf, well=0.0 if ok else math.inf, ratio=0.0 if ok else math.inf,
                          excused=0, size=1)
            continue
        x, y = np.asarray(x, np.float64), np.asarray(ref[k], np.float64)
        if x.shape != y.shape:
            raise ValueError(f"{k}: shape {x.shape} against {y.shape}")
        second = k.startswith("moments.") and k.split(".")[2] == "v"
        if second:
            # Second moments as sqrt(v), in the gradient's units (v's relative error
            # is twice the gradient's).
            x, y = np.sqrt(x), np.sqrt(y)
        d = np.abs(x - y)
        own = max(float(np.abs(x).max(initial=0.0)), 1e-30)
        strict = float(d.max(initial=0.0)) / own
        if k.startswith("moments."):
            scale = _scale(nat, k)
            tol = np.full(x.shape, rel * max(np.sqrt(scale) if second else scale, 1e-30))
            excused = 0
        else:
            # nets.<net>.<tensor>, or log_alpha (SAC's, stepped by its own Adam).
            opt, tensor = ("log_alpha", None) if k == "log_alpha" else (k.split(".")[1], k.split(".", 2)[2])
            # A weight's scale is its tensor's largest magnitude before or after the
            # update (a one-element bias stepped from 1e-3 to 4e-6 was computed at
            # the precision of 1e-3).
            bef = _flatten(before)[k]
            own = max(own, float(np.abs(np.asarray(bef, np.float64)).max(initial=0.0)))
            tol = np.full(x.shape, rel * own)
            mo0, mo1 = before["moments"].get(opt), after["moments"].get(opt)
            if mo0 is not None and mo1["steps"] > mo0["steps"]:
                def grad(t):
                    pick = (lambda d: d) if t is None else (lambda d: d[t])
                    m0, m1 = np.asarray(pick(mo0["m"]), np.float64), np.asarray(pick(mo1["m"]), np.float64)
                    return float(np.abs((m1 - p["beta1"] * m0) / (1 - p["beta1"])).max(initial=0.0))

                # The gradient tolerance of the moments' check: the tensor's largest
                # gradient, or for a bias its layer weight's if larger.
                delta = rel * grad(tensor)
                if tensor is not None and tensor.endswith(".bias"):
                    delta = max(delta, rel * grad(tensor[:-5] + ".weight"))
                pick = (lambda d: d) if tensor is None else (lambda d: d[tensor])
                m0, v0, m1 = pick(mo0["m"]), pick(mo0["v"]), pick(mo1["m"])
                tol = tol + adam_step_spread(m0, v0, m1, mo1["steps"], lrs[opt], p["beta1"], p["beta2"], p["eps"], delta)
            excused = int((d > rel * own).sum())
        # The relative error where Adam's step is well conditioned (its spread below a
        # tenth of the tolerance).
        well = d[tol - rel * own <= 0.1 * rel * own] if not k.startswith("moments.") else d
        out[k] = dict(strict=strict, well=float(well.max(initial=0.0)) / own, ratio=float((d / tol).max(initial=0.0)),
                      excused=excused, size=int(x.size))
    return out


def _macs(shape: dict) -> dict[str, Callable[..., int]]:
    """Multiply-adds per sample of a forward pass, a backward pass to every parameter,
    and one to the s_B branch's inputs only (a frozen critic's dQ/da), as sttw-nn runs
    them (the grid is never differentiated: the convolution's backward pass is its
    weights' gradient alone)."""
    ch, ker, stride = shape["conv_channels"], shape["conv_kernel"], shape["conv_stride"]
    side = (shape["grid_side"] - ker) // stride + 1
    conv = ch * side * side * ker * ker
    fc1 = ch * side * side * shape["fc1"]
    fc3 = (shape["fc1"] + shape["fc2"]) * shape["fc3"]

    def fc2(extra):
        return (shape["state_len"] + extra) * shape["fc2"]

    def fc4(outputs):
        return shape["fc3"] * outputs

    return dict(
        forward=lambda e, o: conv + fc1 + fc2(e) + fc3 + fc4(o),
        backward=lambda e, o: conv + 2 * (fc1 + fc2(e) + fc3 + fc4(o)),
        backward_inputs=lambda e, o: fc4(o) + fc3 + fc2(e),
    )


def update_flops(algo: str, shape: dict, batch: int, actions: int = 11, policy_delay: int = 2) -> float:
    """FLOPs (2 per multiply-add) of the products and convolutions of one update at
    ``batch``, averaged over a policy delay (TD3: a critics-only update and an actor
    update); elementwise work (LRN, activations, Adam) is not counted."""
    m = _macs(shape)
    fwd, bwd, bwd_in = m["forward"], m["backward"], m["backward_inputs"]
    critic_fwd, critic_bwd = fwd(1, 1), bwd(1, 1)
    if algo == "td3":
        critics = fwd(0, 1) + 2 * critic_fwd + 2 * (critic_fwd + critic_bwd)
        actor = fwd(0, 1) + 2 * critic_fwd + 2 * bwd_in(1, 1) + bwd(0, 1)
        per = critics + actor / policy_delay
    elif algo == "ddpg":
        per = fwd(0, 1) + critic_fwd + (critic_fwd + critic_bwd) + fwd(0, 1) + critic_fwd + bwd_in(1, 1) + bwd(0, 1)
    elif algo == "sac":
        per = (fwd(0, 2) + 2 * critic_fwd + 2 * (critic_fwd + critic_bwd)
               + fwd(0, 2) + 2 * critic_fwd + 2 * bwd_in(1, 1) + bwd(0, 2))
    elif algo == "ddqn":
        per = 3 * fwd(0, actions) + bwd(0, actions)
    else:
        raise ValueError(f"unknown learner {algo!r}: one of {', '.join(map(repr, LEARNERS))}")
    return 2.0 * per * batch


def time_update_ms(learner: _Learner, b: Batch, cycles: int, warmup: int = 2) -> tuple[list[float], float]:
    """PyTorch's updates of ``learner`` on ``b``, timed as ``native_update_ms`` times
    sttw-nn's: ``warmup`` untimed cycles of one policy delay of updates, then ``cycles``
    timed ones; each cycle's wall ms per update, and this thread's CPU ms per update
    over the timed cycles."""
    d = max(int(learner.p["policy_delay"]), 1)
    u = 0

    def cycle() -> float:
        nonlocal u
        t0 = time.perf_counter()
        for _ in range(d):
            learner.update(b, u)
            u += 1
        return (time.perf_counter() - t0) * 1e3 / d

    for _ in range(warmup):
        cycle()
    c0 = time.thread_time()
    wall = [cycle() for _ in range(cycles)]
    return wall, (time.thread_time() - c0) * 1e3 / (cycles * d)


def gemm_gflops(m: int = 250, k: int = 676, n: int = 128, seconds: float = 0.5) -> float:
    """This thread's ``[m, k] x [k, n]`` float32 matrix product rate in PyTorch (GFLOP/s,
    the best of several timed runs)."""
    a, w = torch.randn(m, k), torch.randn(k, n)
    out = torch.empty(m, n)
    for _ in range(20):
        torch.mm(a, w, out=out)
    best, t_end = math.inf, time.perf_counter() + seconds
    while True:
        t0 = time.perf_counter()
        for _ in range(20):
            torch.mm(a, w, out=out)
        best = min(best, (time.perf_counter() - t0) / 20)
        if time.perf_counter() > t_end:
            break
    return 2.0 * m * k * n / best / 1e9
