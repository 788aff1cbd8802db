"""crate/nn's TD3 against PyTorch's autograd on the same weights and batch.

    cargo run -p sttw-nn --release --example td3_reference -- /tmp/td3_ref.json
    python3 crate/nn/tests/td3_reference.py /tmp/td3_ref.json

Builds the paper's networks in PyTorch (the layers of crate/train's
tch_nets.rs, the Adam of adam.rs, the update of td3.rs), loads the initial
weights the Rust learner wrote, and checks
* the gradients of both critics' losses (eq. 4) and of the actor's loss
  (eq. 6) at those weights: per tensor, max |Rust − PyTorch| ≤ 1e-4 of
  the tensor's largest gradient;
* every weight of the six networks after three updates (critics only,
  with the actor, critics only), relative to max(|w|, 1e-2) (Adam moves a
  weight by ≈ its learning rate whatever its size, so a weight near zero
  is compared at the scale of a step): all within 1e-4, and all but one
  in 10⁴ within 1e-5. Why not all within 1e-5: Adam divides each
  gradient by its own running magnitude, so where a coordinate's gradient
  is a near-cancelling sum, f32's summation order (which differs between
  any two GEMMs) moves the step by more than 1e-5 of the weight (first
  measured: 1 weight of 24 576 in the actor's FC3 and 1 of 86 528 in
  critic 2's FC1, 2.0e-5 and 2.4e-5; every gradient within 2.5e-6 of its
  tensor's largest).
Exits 1 on a failed check.
"""
import json
import sys

import torch

torch.set_num_threads(1)
doc = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "td3_reference.json"))
P = doc["params"]
SCALE = torch.tensor(P["state_scale"]).view(1, 10)
ALPHA, BETA, K, SIZE = 1e-4, 0.75, 2.0, 3


def lrn(x):
    # Eq. (3) with ONNX semantics: the window c-1 .. c+1, α divided by 3.
    c = x.shape[1]
    q = torch.nn.functional.pad(x.square(), (0, 0, 0, 0, 1, 1))
    s = q.narrow(1, 0, c) + q.narrow(1, 1, c) + q.narrow(1, 2, c)
    return x / (s * (ALPHA / SIZE) + K).pow(BETA)


class Net(torch.nn.Module):
    def __init__(self, extra):
        super().__init__()
        self.conv = torch.nn.Conv2d(1, 4, 5, stride=3)
        self.fc1 = torch.nn.Linear(676, 128)
        self.fc2 = torch.nn.Linear(10 + extra, 64)
        self.fc3 = torch.nn.Linear(192, 128)
        self.fc4 = torch.nn.Linear(128, 1)

    def forward(self, g, s, e=None):
        a = self.fc1(lrn(torch.relu(self.conv(g))).flatten(1))
        b = s / SCALE
        if e is not None:
            b = torch.cat([b, e], 1)
        x = torch.relu(torch.cat([a, self.fc2(b)], 1))
        return self.fc4(torch.relu(self.fc3(x)))

    def load(self, tensors):
        with torch.no_grad():
            for name, p in self.named_parameters():
                shape, values = tensors[name]
                p.copy_(torch.tensor(values, dtype=torch.float32).view(shape))


class Adam:
    """crate/train's adam.rs."""

    def __init__(self, params, lr):
        self.p = list(params)
        self.m = [torch.zeros_like(p) for p in self.p]
        self.v = [torch.zeros_like(p) for p in self.p]
        self.lr, self.t = lr, 0

    def minimize(self, loss):
        for p in self.p:
            p.grad = None
        loss.backward()
        self.t += 1
        bc1, bc2 = 1 - P["beta1"] ** self.t, 1 - P["beta2"] ** self.t
        with torch.no_grad():
            for p, m, v in zip(self.p, self.m, self.v):
                m.lerp_(p.grad, 1 - P["beta1"])
                v.lerp_(p.grad.square(), 1 - P["beta2"])
                p.addcdiv_(m * (-self.lr / bc1), (v / bc2).sqrt() + P["eps"])


def net(name, extra):
    n = Net(extra)
    n.load(doc["init"][name])
    return n


actor, actor_t = net("actor", 0), net("actor_target", 0)
critics = [net("critic1", 1), net("critic2", 1)]
critic_ts = [net("critic1_target", 1), net("critic2_target", 1)]
for n in [actor_t] + critic_ts:
    n.requires_grad_(False)
B = doc["batch"]
k = len(B["action"])
g = torch.tensor(B["grid"]).view(k, 1, 41, 41)
g2 = torch.tensor(B["next_grid"]).view(k, 1, 41, 41)
s, s2 = torch.tensor(B["s_b"]).view(k, 10), torch.tensor(B["next_s_b"]).view(k, 10)
a, r = torch.tensor(B["action"]).view(k, 1), torch.tensor(B["reward"]).view(k, 1)
done = torch.tensor(B["done"]).view(k, 1)
z = torch.tensor(doc["noise"]).view(k, 1)


def target():
    with torch.no_grad():
        c = P["target_noise_clip"]
        a2 = (torch.tanh(actor_t(g2, s2)) + (z * P["target_noise_std"]).clamp(-c, c)).clamp(-1, 1)
        return r + (1 - done) * P["gamma"] * torch.minimum(critic_ts[0](g2, s2, a2), critic_ts[1](g2, s2, a2))


def actor_loss():
    for c in critics:
        c.requires_grad_(False)
    mu = torch.tanh(actor(g, s))
    loss = -torch.minimum(critics[0](g, s, mu), critics[1](g, s, mu)).mean()
    for c in critics:
        c.requires_grad_(True)
    return loss


failed = []

# The gradients at the initial weights.
y = target()
for name, c in [("critic1", critics[0]), ("critic2", critics[1]), ("actor", actor)]:
    for p in c.parameters():
        p.grad = None
    loss = (y - c(g, s, a)).square().mean() if name != "actor" else actor_loss()
    loss.backward()
    for pname, p in c.named_parameters():
        rust = torch.tensor(doc["grads"][name][pname]).view(p.shape)
        scale = p.grad.abs().max().item()
        err = (rust - p.grad).abs().max().item() / max(scale, 1e-30)
        ok = err <= 1e-4
        print(f"gradient {name:8} {pname:11} max |Δ| / max |g| = {err:.2e}{'' if ok else '  FAILED'}")
        if not ok:
            failed.append(f"gradient {name}.{pname}")

# Three updates.
opt_a = Adam(actor.parameters(), P["actor_lr"])
opt_c = [Adam(critics[j].parameters(), P["critic_lrs"][j]) for j in range(2)]
for u in range(3):
    y = target()
    for c, o in zip(critics, opt_c):
        o.minimize((y - c(g, s, a)).square().mean())
    if u % 2 == 1:
        opt_a.minimize(actor_loss())
        with torch.no_grad():
            for t, src in [(actor_t, actor)] + list(zip(critic_ts, critics)):
                for pt, ps in zip(t.parameters(), src.parameters()):
                    pt.lerp_(ps, P["tau"])
for name, n in [("actor", actor), ("actor_target", actor_t), ("critic1", critics[0]), ("critic2", critics[1]),
                ("critic1_target", critic_ts[0]), ("critic2_target", critic_ts[1])]:
    worst, over, total = 0.0, 0, 0
    for pname, p in n.named_parameters():
        shape, values = doc["after"][name][pname]
        rust = torch.tensor(values).view(shape)
        rel = (rust - p.detach()).abs() / p.detach().abs().clamp_min(1e-2)
        worst = max(worst, rel.max().item())
        over += (rel > 1e-5).sum().item()
        total += rel.numel()
    ok = worst <= 1e-4 and over <= total * 1e-4
    print(
        f"weights after 3 updates {name:15} max relative |Δ| = {worst:.2e}, "
        f"{over} of {total} above 1e-5{'' if ok else '  FAILED'}"
    )
    if not ok:
        failed.append(f"weights {name}")
print(f"{0 if failed else 1} passed, {1 if failed else 0} failed: {', '.join(failed) or 'every check'}")
sys.exit(1 if failed else 0)
