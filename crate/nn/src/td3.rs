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
//! Every buffer is allocated in [`Td3::new`]; an update allocates nothing
//! of its own (the `gemm` crate takes its packing buffers from the
//! allocator inside each product).
//!
//! Speed (`python -m sttw.bench --learner`: this update and the same one
//! op for op in PyTorch 2.13, one thread, batch 250, in one run on this
//! 2-core machine while two training runs shared it): 15.2 ms against
//! 52.1 ms, 3.4× (docs/speed.md has the runs). ≈ 0.73 GFLOP per update (products and
//! convolutions) at 31–54 GFLOP/s; the machine's single-core GEMM rate
//! (PyTorch, 250×676×128) is ≈ 78–81 GFLOP/s. Half the time is in `gemm`'s
//! micro-kernel; the convolution, the LRN and the grids' preparation take
//! most of the rest.

use crate::actor_critic::{self, Work};
pub use crate::actor_critic::{BatchRef, UpdateStats};
use crate::adam::{soft_update, Adam, AdamConfig};
use crate::shape::{Arch, NetShape};
use crate::two_branch::{Activations, Grids, TwoBranchNet};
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
    /// Threads an update may use: 1 (the default), or 2 to run the two
    /// critics (their targets, regressions and ∂Q/∂a) side by side; the
    /// weights come out bit for bit the same. Ignored on wasm32.
    pub threads: usize,
    work: Work,
    /// Batch-1 buffers for [`act`](Self::act) (behind `&self`).
    one: RefCell<(Grids, Activations)>,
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
        let work = Work::new(&actor, &critics[0], 2, batch);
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
            threads: 1,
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
        self.actor.infer(a, g);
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
        let ((l0, q0), (l1, _)) = self.regress_critics(batch);
        stats.critic_loss = l0 / 2.0 + l1 / 2.0;
        stats.mean_q = q0;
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

    /// The gradients of eq. (4)'s two critic losses and of eq. (6)'s
    /// actor loss at the current weights, without a step: `[critic 1,
    /// critic 2, actor]`, each in its net's buffer layout. For checking
    /// against another implementation (PyTorch's autograd, in
    /// crate/py/tests/test_learner_reference.py).
    pub fn gradients(&mut self, batch: &BatchRef, noise: &[f32]) -> [Vec<f32>; 3] {
        batch.check(self.work.batch);
        self.set_grids(batch);
        self.target(batch, noise);
        for j in 0..2 {
            actor_critic::critic_gradient(&self.critics[j], &mut self.work, j, batch);
        }
        self.actor_gradient(batch);
        let w = &self.work;
        [w.critic_grads[0].clone(), w.critic_grads[1].clone(), w.actor_grads.clone()]
    }

    /// Prepares the batch's grids s and s' once for every net.
    fn set_grids(&mut self, batch: &BatchRef) {
        self.work.set_grids(batch);
    }

    /// Eq. (5) into `work.y`: y = r + γ·(1 − done)·min_k Q'_k(s', ã'),
    /// ã' = clip(μ'(s') + clip(σ·z, ±c), −1, 1).
    fn target(&mut self, batch: &BatchRef, noise: &[f32]) {
        let (p, w) = (self.params, &mut self.work);
        w.actor.inputs(batch.next_s_b, &[]);
        self.actor_target.infer(&mut w.actor, &w.next_grids);
        let (sigma, c) = (p.target_noise_std as f32, p.target_noise_clip as f32);
        for ((a2, &o), &z) in w.next_action.iter_mut().zip(&w.actor.out).zip(noise) {
            *a2 = (o.tanh() + (z * sigma).clamp(-c, c)).clamp(-1.0, 1.0);
        }
        let (nets, acts) = (&self.critic_targets, &mut w.critics);
        actor_critic::two_critics_forward(
            self.threads,
            nets,
            acts,
            &w.next_grids,
            batch.next_s_b,
            &w.next_action,
            false,
        );
        let gamma = p.gamma as f32;
        for i in 0..w.batch {
            let q = w.critics[0].out[i].min(w.critics[1].out[i]);
            w.y[i] = batch.reward[i] + (1.0 - batch.done[i]) * gamma * q;
        }
    }

    /// Eq. (4): both critics regress onto `work.y`, one Adam step each,
    /// on two threads when [`threads`](Self::threads) ≥ 2; each critic's
    /// (loss, mean Q).
    fn regress_critics(&mut self, batch: &BatchRef) -> ((f32, f32), (f32, f32)) {
        let w = &mut self.work;
        let (grids, y) = (&w.grids, &w.y[..]);
        let [n0, n1] = &mut self.critics;
        let [o0, o1] = &mut self.critic_opts;
        let ([a0, a1], [g0, g1]) = (&mut w.critics[..], &mut w.critic_grads[..]) else {
            unreachable!("TD3 has two critics' buffers")
        };
        let job = |n: &mut TwoBranchNet, o: &mut Adam, a: &mut Activations, g: &mut Vec<f32>| {
            let r = actor_critic::regress(n, a, g, grids, y, batch);
            o.step(&mut n.params, g);
            r
        };
        actor_critic::in_parallel(self.threads, || job(n0, o0, a0, g0), || job(n1, o1, a1, g1))
    }

    /// Eq. (4) for critic `j` against `work.y` (see
    /// [`actor_critic::critic_gradient`]), without the Adam step: for the
    /// gradient check.
    #[cfg(test)]
    fn critic_gradient(&mut self, j: usize, batch: &BatchRef) -> (f32, f32) {
        actor_critic::critic_gradient(&self.critics[j], &mut self.work, j, batch)
    }

    /// Eq. (6) (see [`actor_critic::actor_gradient`]): through both
    /// critics' minimum.
    fn actor_gradient(&mut self, batch: &BatchRef) -> f32 {
        actor_critic::actor_gradient(
            &self.actor,
            &self.critics,
            &mut self.work,
            batch,
            self.params.bc_alpha,
            self.threads,
        )
    }
}

#[cfg(test)]
mod tests;
