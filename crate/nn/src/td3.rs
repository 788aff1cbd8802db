//! TD3 (§3.5) on the hand-written networks: the update reads like
//! eqs. (4)–(8), in order, as crate/train's td3.rs does on libtorch.
//!
//! Six networks: critics Q_1, Q_2, actor μ and their targets Q'_1, Q'_2,
//! μ' (initialised equal to their sources). Per update:
//! * eq. (5): y = r + γ·(1 − done)·min_k Q'_k(s', clip(μ'(s') + clip(ε, ±c), −1, 1)),
//!   ε = σ·z from the caller's standard normals z; `done` is 1 only for a
//!   real end, so a time-limit end is bootstrapped through;
//! * eq. (4): each critic minimises (1/K) Σ (y − Q_k(s, a))², one Adam
//!   step each;
//! * when the caller says it is the actor's turn (every `policy_delay`
//!   updates), eq. (6): the actor ascends (1/K) Σ min_k Q_k(s, μ(s))
//!   through the just-updated, frozen critics (optionally TD3+BC's
//!   anchor), and eqs. (7)–(8): soft target updates.
//!
//! Every buffer is allocated in [`Td3::new`]; an update allocates nothing.

use crate::activation::{tanh, tanh_backward};
use crate::adam::{soft_update, Adam, AdamConfig};
use crate::shape::{Arch, NetShape, GRID_LEN, STATE_LEN};
use crate::two_branch::{Activations, Backprop, Grids, TwoBranchNet};
use rand::Rng;
use std::cell::RefCell;

/// TD3's hyperparameters (crate/train's `Td3Config`, in normalised
/// action units: divide the N m values by the 10 N m bound).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Td3Params {
    /// Discount γ of eq. (5) (§4.3: 0.998).
    pub gamma: f64,
    /// Soft target update factor τ of eqs. (7)–(8) (§4.3: 1e-3).
    pub tau: f64,
    /// Actor learning rate (§4.3: 1e-4).
    pub actor_lr: f64,
    /// Learning rates of critics 1 and 2 (§4.3: 1e-3, 1.5e-3).
    pub critic_lrs: [f64; 2],
    /// The actor and targets update every `policy_delay` critic updates
    /// (§3.5: 2); the caller counts (see [`Td3Params::actor_turn`]).
    pub policy_delay: u64,
    /// Target policy smoothing std σ, normalised (MATLAB's 0.2 N m / 10 N m).
    pub target_noise_std: f64,
    /// ε is clipped to ±this, normalised (0.5 N m / 10 N m).
    pub target_noise_clip: f64,
    /// TD3+BC's α (0: plain TD3, the paper's).
    pub bc_alpha: f64,
    pub adam: AdamConfig,
}

impl Default for Td3Params {
    fn default() -> Self {
        Self {
            gamma: 0.998,
            tau: 1e-3,
            actor_lr: 1e-4,
            critic_lrs: [1e-3, 1.5e-3],
            policy_delay: 2,
            target_noise_std: 0.02,
            target_noise_clip: 0.05,
            bc_alpha: 0.0,
            adam: AdamConfig::default(),
        }
    }
}

impl Td3Params {
    /// Whether update number `updates` (from 0) trains the actor: the
    /// trainer's rule, the last of every `policy_delay`.
    pub fn actor_turn(&self, updates: u64) -> bool {
        let d = self.policy_delay.max(1);
        updates % d == d - 1
    }
}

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

    fn check(&self, k: usize) {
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

/// TD3's networks, optimisers and every buffer an update needs.
#[derive(Debug, Clone)]
pub struct Td3 {
    pub params: Td3Params,
    pub actor: TwoBranchNet,
    pub actor_target: TwoBranchNet,
    pub critics: [TwoBranchNet; 2],
    pub critic_targets: [TwoBranchNet; 2],
    pub actor_opt: Adam,
    pub critic_opts: [Adam; 2],
    /// While frozen, updates train the critics and move the targets but
    /// leave the actor (crate/train's `set_actor_frozen`).
    pub actor_frozen: bool,
    work: Work,
    /// Batch-1 buffers for [`act`](Self::act) (behind `&self`).
    one: RefCell<(Grids, Activations)>,
}

/// The update's buffers, for a batch of `batch`.
#[derive(Debug, Clone)]
struct Work {
    batch: usize,
    /// The batch's grids s and s', prepared once per update.
    grids: Grids,
    next_grids: Grids,
    actor: Activations,
    critics: [Activations; 2],
    actor_grads: Vec<f32>,
    critic_grads: Vec<f32>,
    /// y of eq. (5), μ'(s') smoothed, μ(s), ∂L/∂μ: `[K]` each.
    y: Vec<f32>,
    next_action: Vec<f32>,
    mu: Vec<f32>,
    d_mu: Vec<f32>,
}

impl Td3 {
    /// Fresh networks drawn from `rng` (actor, actor target, both critics,
    /// both critic targets: crate/train's order), targets then set equal
    /// to their sources (§3.5), buffers for mini-batches of `batch`.
    pub fn new(params: Td3Params, shape: NetShape, batch: usize, rng: &mut impl Rng) -> Self {
        let actor = TwoBranchNet::new(Arch::actor(shape), rng);
        let mut actor_target = TwoBranchNet::new(Arch::actor(shape), rng);
        let critics = [TwoBranchNet::new(Arch::critic(shape), rng), TwoBranchNet::new(Arch::critic(shape), rng)];
        let mut critic_targets =
            [TwoBranchNet::new(Arch::critic(shape), rng), TwoBranchNet::new(Arch::critic(shape), rng)];
        actor_target.params.copy_from_slice(&actor.params);
        for (t, c) in critic_targets.iter_mut().zip(&critics) {
            t.params.copy_from_slice(&c.params);
        }
        let actor_opt = Adam::new(actor.params.len(), params.actor_lr, params.adam);
        let critic_opts = [0, 1].map(|k| Adam::new(critics[k].params.len(), params.critic_lrs[k], params.adam));
        let work = Work {
            batch,
            grids: Grids::new(&actor.layout, batch),
            next_grids: Grids::new(&actor.layout, batch),
            actor: Activations::new(&actor.layout, batch),
            critics: [Activations::new(&critics[0].layout, batch), Activations::new(&critics[1].layout, batch)],
            actor_grads: vec![0.0; actor.params.len()],
            critic_grads: vec![0.0; critics[0].params.len()],
            y: vec![0.0; batch],
            next_action: vec![0.0; batch],
            mu: vec![0.0; batch],
            d_mu: vec![0.0; batch],
        };
        let one = RefCell::new((Grids::new(&actor.layout, 1), Activations::new(&actor.layout, 1)));
        Self {
            params,
            actor,
            actor_target,
            critics,
            critic_targets,
            actor_opt,
            critic_opts,
            actor_frozen: false,
            work,
            one,
        }
    }

    /// μ(s) for one state, normalised.
    pub fn act(&self, grid: &[f32], s_b: &[f32]) -> f32 {
        let mut one = self.one.borrow_mut();
        let (g, a) = &mut *one;
        g.set(grid);
        a.inputs(s_b, &[]);
        self.actor.forward(a, g);
        a.out[0].tanh()
    }

    /// Changes the actor's learning rate; the moments stay.
    pub fn set_actor_lr(&mut self, lr: f64) {
        self.params.actor_lr = lr;
        self.actor_opt.lr = lr;
    }

    /// One update on `batch` (of the size given to [`new`](Self::new));
    /// `noise` holds one standard normal per sample (target smoothing);
    /// `update_actor`: the actor's turn ([`Td3Params::actor_turn`]).
    pub fn update(&mut self, batch: &BatchRef, noise: &[f32], update_actor: bool) -> UpdateStats {
        let k = self.work.batch;
        batch.check(k);
        assert_eq!(noise.len(), k, "one target-smoothing normal per sample");
        self.set_grids(batch);
        // Eq. (5).
        self.target(batch, noise);
        // Eq. (4): each critic regresses onto y, one Adam step each.
        let mut stats = UpdateStats::default();
        for j in 0..2 {
            let (loss, mean_q) = self.critic_gradient(j, batch);
            stats.critic_loss += loss / 2.0;
            if j == 0 {
                stats.mean_q = mean_q;
            }
            self.critic_opts[j].step(&mut self.critics[j].params, &self.work.critic_grads);
        }
        if update_actor && !self.actor_frozen {
            // Eq. (6).
            stats.actor_loss = Some(self.actor_gradient(batch));
            self.actor_opt.step(&mut self.actor.params, &self.work.actor_grads);
        }
        if update_actor {
            // Eqs. (7)–(8): soft target updates (the critics' also while
            // the actor is frozen, so that their targets learn too).
            let tau = self.params.tau;
            soft_update(&mut self.actor_target.params, &self.actor.params, tau);
            for (t, c) in self.critic_targets.iter_mut().zip(&self.critics) {
                soft_update(&mut t.params, &c.params, tau);
            }
        }
        stats
    }

    /// Prepares the batch's grids s and s' once for every net.
    fn set_grids(&mut self, batch: &BatchRef) {
        self.work.grids.set(batch.grid);
        self.work.next_grids.set(batch.next_grid);
    }

    /// Eq. (5) into `work.y`: y = r + γ·(1 − done)·min_k Q'_k(s', ã'),
    /// ã' = clip(μ'(s') + clip(σ·z, ±c), −1, 1).
    fn target(&mut self, batch: &BatchRef, noise: &[f32]) {
        let (p, w) = (self.params, &mut self.work);
        w.actor.inputs(batch.next_s_b, &[]);
        self.actor_target.forward(&mut w.actor, &w.next_grids);
        let (sigma, c) = (p.target_noise_std as f32, p.target_noise_clip as f32);
        for ((a2, &o), &z) in w.next_action.iter_mut().zip(&w.actor.out).zip(noise) {
            *a2 = (o.tanh() + (z * sigma).clamp(-c, c)).clamp(-1.0, 1.0);
        }
        for (net, act) in self.critic_targets.iter().zip(w.critics.iter_mut()) {
            act.inputs(batch.next_s_b, &w.next_action);
            net.forward(act, &w.next_grids);
        }
        let gamma = p.gamma as f32;
        for i in 0..w.batch {
            let q = w.critics[0].out[i].min(w.critics[1].out[i]);
            w.y[i] = batch.reward[i] + (1.0 - batch.done[i]) * gamma * q;
        }
    }

    /// Eq. (4) for critic `j` against `work.y`: its loss
    /// (1/K) Σ (y − Q_j(s, a))² and mean Q; the gradient into
    /// `work.critic_grads`.
    fn critic_gradient(&mut self, j: usize, batch: &BatchRef) -> (f32, f32) {
        let w = &mut self.work;
        let k = w.batch;
        let act = &mut w.critics[j];
        act.inputs(batch.s_b, batch.action);
        self.critics[j].forward(act, &w.grids);
        let mut loss = 0.0f64;
        for i in 0..k {
            let e = w.y[i] - act.out[i];
            loss += (e * e) as f64;
            act.d_out[i] = -2.0 * e / k as f32;
        }
        let mean_q = act.out.iter().map(|q| *q as f64).sum::<f64>() / k as f64;
        self.critics[j].backward(act, &w.grids, Backprop::Params, &mut w.critic_grads);
        ((loss / k as f64) as f32, mean_q as f32)
    }

    /// Eq. (6): the actor's loss −(1/K) Σ min_k Q_k(s, μ(s)) (TD3+BC:
    /// scaled by λ, plus the anchor) through the critics, their weights
    /// held fixed; the actor's gradient into `work.actor_grads`.
    fn actor_gradient(&mut self, batch: &BatchRef) -> f32 {
        let w = &mut self.work;
        w.actor.inputs(batch.s_b, &[]);
        self.actor.forward(&mut w.actor, &w.grids);
        w.mu.copy_from_slice(&w.actor.out);
        tanh(&mut w.mu);
        for (net, act) in self.critics.iter().zip(w.critics.iter_mut()) {
            act.inputs(batch.s_b, &w.mu);
            net.forward(act, &w.grids);
        }
        let loss = actor_loss(w, batch, self.params.bc_alpha);
        for (net, act) in self.critics.iter().zip(w.critics.iter_mut()) {
            net.backward(act, &w.grids, Backprop::StateInputs, &mut []);
        }
        for i in 0..w.batch {
            w.d_mu[i] += w.critics[0].d_extra(i, 0) + w.critics[1].d_extra(i, 0);
        }
        w.actor.d_out.copy_from_slice(&w.d_mu);
        tanh_backward(&mut w.actor.d_out, &w.mu);
        self.actor.backward(&mut w.actor, &w.grids, Backprop::Params, &mut w.actor_grads);
        loss
    }
}

/// The actor's loss from the critics' outputs on (s, μ(s)) in
/// `w.critics[*].out`, setting each critic's `d_out` (∂L/∂Q_k, split as
/// PyTorch's `minimum` splits it: all to the smaller, half each on a tie)
/// and `w.d_mu` to the loss's direct part (TD3+BC's anchor).
fn actor_loss(w: &mut Work, batch: &BatchRef, bc_alpha: f64) -> f32 {
    let k = w.batch;
    let q = |i: usize, w: &Work| w.critics[0].out[i].min(w.critics[1].out[i]);
    let mean_q = (0..k).map(|i| q(i, w) as f64).sum::<f64>() / k as f64;
    // −mean(q)·λ; λ = 1 for plain TD3, α / mean|q| for TD3+BC.
    let lambda = if bc_alpha > 0.0 {
        let mean_abs = (0..k).map(|i| q(i, w).abs() as f64).sum::<f64>() / k as f64;
        bc_alpha / (mean_abs + 1e-6)
    } else {
        1.0
    };
    let dq = -(lambda as f32) / k as f32;
    for i in 0..k {
        let (q1, q2) = (w.critics[0].out[i], w.critics[1].out[i]);
        let (g1, g2) = if q1 < q2 {
            (dq, 0.0)
        } else if q2 < q1 {
            (0.0, dq)
        } else {
            (dq / 2.0, dq / 2.0)
        };
        w.critics[0].d_out[i] = g1;
        w.critics[1].d_out[i] = g2;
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

#[cfg(test)]
mod tests;
