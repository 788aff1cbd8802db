"""One TD3 update of the paper's networks in PyTorch, batch 250, one thread:
the reference for crate/nn's benches/update.rs, written op for op as
crate/train's td3.rs, tch_nets.rs and adam.rs do it on libtorch (so it
measures libtorch's per-op overhead plus Python's, a little above tch's).

    python3 crate/nn/benches/td3_update_torch.py

Prints wall (mean, and the fastest pair: on a shared machine the least
disturbed) and CPU (this process's) ms per update, the mean of a
critic-only update and an actor update (policy delay 2).
"""
import time

import torch

torch.set_num_threads(1)
torch.manual_seed(0)
B, SIDE = 250, 41
SCALE = torch.tensor([10.0, 7.0, 0.5, 2.0, 0.5, 0.5, 2.0, 2.0, 10.0, 10.0]).view(1, 10)
ALPHA, BETA, K, SIZE = 1e-4, 0.75, 2.0, 3


def lrn(x):
    # tch_nets.rs's fast form: a channel pad, shifted views added, exp(-β ln(.)).
    c = x.shape[1]
    q = torch.nn.functional.pad(x.square(), (0, 0, 0, 0, 1, 1))
    s = q.narrow(1, 0, c)
    for k in range(1, SIZE):
        s = s + q.narrow(1, k, c)
    base = s * (ALPHA / SIZE) + K
    return x * (base.log() * -BETA).exp()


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


class Adam:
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
        bc1, bc2 = 1 - 0.9**self.t, 1 - 0.999**self.t
        with torch.no_grad():
            for p, m, v in zip(self.p, self.m, self.v):
                g = p.grad
                m.lerp_(g, 0.1)
                v.lerp_(g.square(), 0.001)
                p.addcdiv_(m * (-self.lr / bc1), (v / bc2).sqrt() + 1e-8)


actor, actor_t = Net(0), Net(0)
critics = [Net(1), Net(1)]
critic_ts = [Net(1), Net(1)]
actor_t.load_state_dict(actor.state_dict())
for t, c in zip(critic_ts, critics):
    t.load_state_dict(c.state_dict())
for n in [actor_t] + critic_ts:
    n.requires_grad_(False)
opt_a = Adam(actor.parameters(), 1e-4)
opt_c = [Adam(critics[0].parameters(), 1e-3), Adam(critics[1].parameters(), 1.5e-3)]

g = torch.where(torch.rand(B, 1, SIDE, SIDE) < 0.3, 1.0, -1.0)
g2 = torch.where(torch.rand(B, 1, SIDE, SIDE) < 0.3, 1.0, -1.0)
s, s2 = torch.rand(B, 10) * 2 - 1, torch.rand(B, 10) * 2 - 1
a, r, z = torch.rand(B, 1) * 2 - 1, torch.rand(B, 1) * 2 - 1, torch.randn(B, 1)
done = torch.zeros(B, 1)


def update(update_actor):
    with torch.no_grad():
        eps = (z * 0.02).clamp(-0.05, 0.05)
        a2 = (torch.tanh(actor_t(g2, s2)) + eps).clamp(-1, 1)
        q2 = torch.minimum(critic_ts[0](g2, s2, a2), critic_ts[1](g2, s2, a2))
        y = r + (1 - done) * 0.998 * q2
    for c, o in zip(critics, opt_c):
        loss = (y - c(g, s, a)).square().mean()
        o.minimize(loss)
        loss.item()
    if update_actor:
        for c in critics:
            c.requires_grad_(False)
        mu = torch.tanh(actor(g, s))
        loss = -torch.minimum(critics[0](g, s, mu), critics[1](g, s, mu)).mean()
        opt_a.minimize(loss)
        loss.item()
        for c in critics:
            c.requires_grad_(True)
        with torch.no_grad():
            for t, src in [(actor_t, actor)] + list(zip(critic_ts, critics)):
                for pt, ps in zip(t.parameters(), src.parameters()):
                    pt.lerp_(ps, 1e-3)


for i in range(6):
    update(i % 2 == 1)
pairs = 30
w0, c0 = time.perf_counter(), time.process_time()
fastest = float("inf")
for _ in range(pairs):
    t = time.perf_counter()
    update(False)
    update(True)
    fastest = min(fastest, (time.perf_counter() - t) * 1e3 / 2)
wall = (time.perf_counter() - w0) * 1e3 / (2 * pairs)
cpu = (time.process_time() - c0) * 1e3 / (2 * pairs)
print(
    f"PyTorch {torch.__version__} TD3 update, batch {B}, one thread: {wall:.2f} ms wall (mean), "
    f"{fastest:.2f} ms wall (fastest pair), {cpu:.2f} ms CPU per update"
)
