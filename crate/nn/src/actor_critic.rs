//! What the actor-critic learners (TD3, DDPG) share: the mini-batch as
//! slices, the update's statistics, the buffers an update needs, the
//! critics' regression (eq. 4) and the actor's gradient through the
//! critics (eq. 6), written once for one critic or two.

use crate::activation::{tanh, tanh_backward};
use crate::shape::{GRID_LEN, STATE_LEN};
use crate::two_branch::{Activations, Backprop, Grids, TwoBranchNet};

/// One mini-batch as plain slices (crate/train's `Batch`): grids
/// `[K, 41·41]` (±1), raw `s_B` `[K, 10]`, everything else `[K]`.
#[derive(Debug, Clone, Copy)]
pub struct BatchRef<'a> {
    pub grid: &'a [f32],
    pub s_b: &'a [f32],
    /// Normalised actions.
    pub action: &'a [f32],
    pub reward: &'a [f32],
    pub next_grid: &'a [f32],
    pub next_s_b: &'a [f32],
    /// 1 for a real end, 0 otherwise (a time limit included).
    pub done: &'a [f32],
    /// 1 where the actor acted, 0 for a demonstration (TD3+BC only).
    pub own: &'a [f32],
}

impl BatchRef<'_> {
    pub fn len(&self) -> usize {
        self.action.len()
    }

    pub fn is_empty(&self) -> bool {
        self.action.is_empty()
    }

    pub(crate) fn check(&self, k: usize) {
        let ok = self.grid.len() == k * GRID_LEN
            && self.next_grid.len() == k * GRID_LEN
            && self.s_b.len() == k * STATE_LEN
            && self.next_s_b.len() == k * STATE_LEN
            && [self.action, self.reward, self.done, self.own].iter().all(|v| v.len() == k);
        assert!(ok, "a mini-batch of {k} samples has arrays of other lengths");
    }
}

/// What one update reports (crate/train's `UpdateStats`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateStats {
    /// The critics' mean loss (eq. 4).
    pub critic_loss: f32,
    /// The actor's loss, when the actor was updated.
    pub actor_loss: Option<f32>,
    /// Mean Q_1(s, a) over the mini-batch.
    pub mean_q: f32,
}

/// The update's buffers, for a batch of `batch`.
#[derive(Debug, Clone)]
pub(crate) struct Work {
    pub(crate) batch: usize,
    /// The batch's grids s and s', prepared once per update.
    pub(crate) grids: Grids,
    pub(crate) next_grids: Grids,
    pub(crate) actor: Activations,
    pub(crate) critics: Vec<Activations>,
    pub(crate) actor_grads: Vec<f32>,
    /// One gradient buffer per critic (two critics may run at once).
    pub(crate) critic_grads: Vec<Vec<f32>>,
    /// y of eq. (5), μ'(s') smoothed, μ(s), ∂L/∂μ: `[K]` each.
    pub(crate) y: Vec<f32>,
    pub(crate) next_action: Vec<f32>,
    pub(crate) mu: Vec<f32>,
    pub(crate) d_mu: Vec<f32>,
}

impl Work {
    /// Buffers for `critics` critics and mini-batches of `batch`.
    pub(crate) fn new(actor: &TwoBranchNet, critic: &TwoBranchNet, critics: usize, batch: usize) -> Self {
        Self {
            batch,
            grids: Grids::new(&actor.layout, batch),
            next_grids: Grids::new(&actor.layout, batch),
            actor: Activations::new(&actor.layout, batch),
            critics: (0..critics).map(|_| Activations::new(&critic.layout, batch)).collect(),
            actor_grads: vec![0.0; actor.params.len()],
            critic_grads: (0..critics).map(|_| vec![0.0; critic.params.len()]).collect(),
            y: vec![0.0; batch],
            next_action: vec![0.0; batch],
            mu: vec![0.0; batch],
            d_mu: vec![0.0; batch],
        }
    }

    /// Prepares the batch's grids s and s' once for every net.
    pub(crate) fn set_grids(&mut self, batch: &BatchRef) {
        self.grids.set(batch.grid);
        self.next_grids.set(batch.next_grid);
    }
}

/// Eq. (4) for critic `net` (buffers `w.critics[j]`) against `w.y`: its
/// loss (1/K) Σ (y − Q(s, a))² and mean Q; the gradient into
/// `w.critic_grads[j]`.
pub(crate) fn critic_gradient(net: &TwoBranchNet, w: &mut Work, j: usize, batch: &BatchRef) -> (f32, f32) {
    regress(net, &mut w.critics[j], &mut w.critic_grads[j], &w.grids, &w.y, batch)
}

/// [`critic_gradient`] on its buffers alone, so that two critics can run
/// on two threads.
pub(crate) fn regress(
    net: &TwoBranchNet,
    act: &mut Activations,
    grads: &mut [f32],
    grids: &Grids,
    y: &[f32],
    batch: &BatchRef,
) -> (f32, f32) {
    let k = act.batch;
    act.inputs(batch.s_b, batch.action);
    net.forward(act, grids);
    let mut loss = 0.0f64;
    for ((d, &q), &yi) in act.d_out.iter_mut().zip(&act.out).zip(y) {
        let e = yi - q;
        loss += (e * e) as f64;
        *d = -2.0 * e / k as f32;
    }
    let mean_q = act.out.iter().map(|q| *q as f64).sum::<f64>() / k as f64;
    net.backward(act, grids, Backprop::Params, grads);
    ((loss / k as f64) as f32, mean_q as f32)
}

/// Runs `a` and `b`, on two threads when `threads` ≥ 2 (natively; wasm32
/// has no threads here), and returns both results. The two touch
/// disjoint buffers, so the results are the same bits either way.
pub(crate) fn in_parallel<A: Send, B: Send>(
    threads: usize,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    if threads >= 2 {
        return std::thread::scope(|s| {
            let other = s.spawn(b);
            let ra = a();
            (ra, other.join().expect("a learner's worker thread panicked"))
        });
    }
    let _ = threads;
    (a(), b())
}

/// Each of two critics' forward pass at (s, `actions`) (`train`: keeping
/// what a backward pass needs, else [`TwoBranchNet::infer`]), on two
/// threads when `threads` ≥ 2.
#[allow(clippy::too_many_arguments)]
pub(crate) fn two_critics_forward(
    threads: usize,
    nets: &[TwoBranchNet],
    acts: &mut [Activations],
    grids: &Grids,
    s_b: &[f32],
    actions: &[f32],
    train: bool,
) {
    let run = |n: &TwoBranchNet, a: &mut Activations| {
        a.inputs(s_b, actions);
        if train {
            n.forward(a, grids)
        } else {
            n.infer(a, grids)
        }
    };
    match (nets, acts) {
        ([n0, n1], [a0, a1]) => {
            in_parallel(threads, || run(n0, a0), || run(n1, a1));
        }
        (nets, acts) => {
            for (n, a) in nets.iter().zip(acts.iter_mut()) {
                run(n, a);
            }
        }
    }
}

/// Eq. (6): the actor's loss −(1/K) Σ min_k Q_k(s, μ(s)) (one critic:
/// DDPG's −(1/K) Σ Q(s, μ(s)); TD3+BC: scaled by λ, plus the anchor)
/// through the critics, their weights held fixed; the actor's gradient
/// into `w.actor_grads`. The two critics run on two threads when
/// `threads` ≥ 2.
pub(crate) fn actor_gradient(
    actor: &TwoBranchNet,
    critics: &[TwoBranchNet],
    w: &mut Work,
    batch: &BatchRef,
    bc_alpha: f64,
    threads: usize,
) -> f32 {
    w.actor.inputs(batch.s_b, &[]);
    actor.forward(&mut w.actor, &w.grids);
    w.mu.copy_from_slice(&w.actor.out);
    tanh(&mut w.mu);
    two_critics_forward(threads, critics, &mut w.critics, &w.grids, batch.s_b, &w.mu, false);
    let loss = actor_loss(w, batch, bc_alpha);
    let grids = &w.grids;
    let back = |n: &TwoBranchNet, a: &mut Activations| n.backward(a, grids, Backprop::StateInputs, &mut []);
    match (critics, &mut w.critics[..]) {
        ([n0, n1], [a0, a1]) => {
            in_parallel(threads, || back(n0, a0), || back(n1, a1));
        }
        (nets, acts) => {
            for (n, a) in nets.iter().zip(acts.iter_mut()) {
                back(n, a);
            }
        }
    }
    for i in 0..w.batch {
        w.d_mu[i] += w.critics.iter().map(|c| c.d_extra(i, 0)).sum::<f32>();
    }
    w.actor.d_out.copy_from_slice(&w.d_mu);
    tanh_backward(&mut w.actor.d_out, &w.mu);
    actor.backward(&mut w.actor, &w.grids, Backprop::Params, &mut w.actor_grads);
    loss
}

/// [`critic_gradient`]'s loss alone (a forward pass): what a
/// finite-difference check differentiates.
#[cfg(test)]
pub(crate) fn critic_objective(net: &TwoBranchNet, w: &mut Work, j: usize, batch: &BatchRef) -> f32 {
    let act = &mut w.critics[j];
    act.inputs(batch.s_b, batch.action);
    net.infer(act, &w.grids);
    let sum: f64 = act.out.iter().zip(&w.y).map(|(q, y)| ((y - q) * (y - q)) as f64).sum();
    (sum / w.batch as f64) as f32
}

/// [`actor_gradient`]'s loss alone (forward passes only).
#[cfg(test)]
pub(crate) fn actor_objective(
    actor: &TwoBranchNet,
    critics: &[TwoBranchNet],
    w: &mut Work,
    batch: &BatchRef,
    bc_alpha: f64,
) -> f32 {
    w.actor.inputs(batch.s_b, &[]);
    actor.infer(&mut w.actor, &w.grids);
    w.mu.copy_from_slice(&w.actor.out);
    tanh(&mut w.mu);
    two_critics_forward(1, critics, &mut w.critics, &w.grids, batch.s_b, &w.mu, false);
    actor_loss(w, batch, bc_alpha)
}

/// The smaller of the critics' outputs for sample `i`.
fn min_q(w: &Work, i: usize) -> f32 {
    w.critics.iter().map(|c| c.out[i]).fold(f32::INFINITY, f32::min)
}

/// The actor's loss from the critics' outputs on (s, μ(s)) in
/// `w.critics[*].out`, setting each critic's `d_out` (∂L/∂Q_k, split as
/// PyTorch's `minimum` splits it: all to the smaller, half each on a tie)
/// and `w.d_mu` to the loss's direct part (TD3+BC's anchor).
fn actor_loss(w: &mut Work, batch: &BatchRef, bc_alpha: f64) -> f32 {
    let k = w.batch;
    let mean_q = (0..k).map(|i| min_q(w, i) as f64).sum::<f64>() / k as f64;
    // −mean(q)·λ; λ = 1 for plain TD3, α / mean|q| for TD3+BC.
    let lambda = if bc_alpha > 0.0 {
        let mean_abs = (0..k).map(|i| min_q(w, i).abs() as f64).sum::<f64>() / k as f64;
        bc_alpha / (mean_abs + 1e-6)
    } else {
        1.0
    };
    let dq = -(lambda as f32) / k as f32;
    for i in 0..k {
        let q = min_q(w, i);
        let ties = w.critics.iter().filter(|c| c.out[i] == q).count() as f32;
        for c in w.critics.iter_mut() {
            c.d_out[i] = if c.out[i] == q { dq / ties } else { 0.0 };
        }
    }
    w.d_mu.fill(0.0);
    let mut loss = -mean_q * lambda;
    if bc_alpha > 0.0 {
        // The anchor Σ own·(μ − a)² / max(Σ own, 1), the actor's own
        // actions only.
        let own_n = batch.own.iter().map(|o| *o as f64).sum::<f64>().max(1.0);
        let mut anchor = 0.0f64;
        for i in 0..k {
            let e = w.mu[i] - batch.action[i];
            anchor += (e * e * batch.own[i]) as f64;
            w.d_mu[i] = 2.0 * e * batch.own[i] / own_n as f32;
        }
        loss += anchor / own_n;
    }
    loss as f32
}
