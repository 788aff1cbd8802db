//! Soft actor-critic (Haarnoja et al., the paper's ref. 26) on TD3's twin
//! critics, as crate/train's sac.rs: the actor's FC4 gives a mean and a
//! raw scale, std = softplus(raw) + 1e-4 (§5.4: "adds the soft plus
//! layer"), actions are tanh(mean + std·z). Per update, with α = e^{log α}
//! fixed for the update:
//! * y = r + γ·(1 − done)·(min_k Q'_k(s', a') − α·log π(a'|s')), a' ~ π(·|s');
//! * each critic regresses onto y (eq. 4);
//! * on the actor's turn: the actor minimises E[α·log π(ã|s) − min_k Q_k(s, ã)],
//!   ã ~ π(·|s), then log α descends −E[log α·(log π(ã|s) + H̄)];
//! * the critic targets follow with τ at every update.
//!
//! log π(a|s) = −z²/2 − ln std − ln(2π)/2 − ln(1 + 1e-6 − a²), the
//! Gaussian's density of the raw normal z with tanh's change of variables.

use crate::actor_critic::{self, BatchRef, UpdateStats, Work};
use crate::adam::{soft_update, Adam, AdamConfig};
use crate::shape::{Arch, NetShape};
use crate::two_branch::{Backprop, TwoBranchNet};
use rand::Rng;

/// Smallest std of the Gaussian (keeps log π finite), tch_nets.rs's.
pub const MIN_STD: f32 = 1e-4;
/// PyTorch's softplus threshold: above it softplus(x) = x.
const SOFTPLUS_THRESHOLD: f32 = 20.0;
/// Inside the squash term's log: 1 − a² + 1e-6.
const SQUASH_EPS: f64 = 1e-6;

/// SAC's hyperparameters (crate/train's `Td3Config` and `AlgoConfig`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SacParams {
    /// Discount γ (§4.3: 0.998).
    pub gamma: f64,
    /// Soft target update factor τ (§4.3: 1e-3).
    pub tau: f64,
    /// Actor learning rate (§4.3: 1e-4).
    pub actor_lr: f64,
    /// Learning rates of critics 1 and 2 (§4.3: 1e-3, 1.5e-3).
    pub critic_lrs: [f64; 2],
    /// The temperature's initial value α₀ (0.1).
    pub init_alpha: f64,
    /// log α's learning rate (3e-4).
    pub alpha_lr: f64,
    /// The target entropy H̄ (−1: minus the action's dimension).
    pub target_entropy: f64,
    pub adam: AdamConfig,
}

impl Default for SacParams {
    fn default() -> Self {
        Self {
            gamma: 0.998,
            tau: 1e-3,
            actor_lr: 1e-4,
            critic_lrs: [1e-3, 1.5e-3],
            init_alpha: 0.1,
            alpha_lr: 3e-4,
            target_entropy: -1.0,
            adam: AdamConfig::default(),
        }
    }
}

/// SAC's networks, temperature, optimisers and buffers.
#[derive(Debug, Clone)]
pub struct Sac {
    pub params: SacParams,
    /// The Gaussian actor: FC4's outputs are (mean, raw scale).
    pub actor: TwoBranchNet,
    pub critics: [TwoBranchNet; 2],
    pub critic_targets: [TwoBranchNet; 2],
    /// `[log α]`, a one-element buffer for its Adam.
    pub log_alpha: Vec<f32>,
    pub actor_opt: Adam,
    pub critic_opts: [Adam; 2],
    pub alpha_opt: Adam,
    work: Work,
    /// log π of the samples, `[K]`; the sampled std, `[K]`.
    logp: Vec<f32>,
    std: Vec<f32>,
}

/// softplus(x) = ln(1 + eˣ), x above the threshold as is (PyTorch's).
fn softplus(x: f32) -> f32 {
    if x > SOFTPLUS_THRESHOLD {
        x
    } else {
        x.exp().ln_1p()
    }
}

/// d softplus / dx.
fn softplus_grad(x: f32) -> f32 {
    if x > SOFTPLUS_THRESHOLD {
        1.0
    } else {
        let e = x.exp();
        e / (e + 1.0)
    }
}

impl Sac {
    /// Fresh networks drawn from `rng` (actor, both critics, both critic
    /// targets: crate/train's order), targets set equal to their sources,
    /// log α = ln α₀, buffers for mini-batches of `batch`.
    pub fn new(params: SacParams, shape: NetShape, batch: usize, rng: &mut impl Rng) -> Self {
        let actor = TwoBranchNet::new(Arch { shape, extra_inputs: 0, outputs: 2 }, rng);
        let critics = [TwoBranchNet::new(Arch::critic(shape), rng), TwoBranchNet::new(Arch::critic(shape), rng)];
        let mut critic_targets =
            [TwoBranchNet::new(Arch::critic(shape), rng), TwoBranchNet::new(Arch::critic(shape), rng)];
        for (t, c) in critic_targets.iter_mut().zip(&critics) {
            t.params.copy_from_slice(&c.params);
        }
        let actor_opt = Adam::new(actor.params.len(), params.actor_lr, params.adam);
        let critic_opts = [0, 1].map(|k| Adam::new(critics[k].params.len(), params.critic_lrs[k], params.adam));
        let alpha_opt = Adam::new(1, params.alpha_lr, params.adam);
        let work = Work::new(&actor, &critics[0], 2, batch);
        Self {
            params,
            log_alpha: vec![params.init_alpha.ln() as f32],
            actor,
            critics,
            critic_targets,
            actor_opt,
            critic_opts,
            alpha_opt,
            work,
            logp: vec![0.0; batch],
            std: vec![0.0; batch],
        }
    }

    /// The temperature α.
    pub fn alpha(&self) -> f32 {
        self.log_alpha[0].exp()
    }

    /// One update on `batch`; `noise` holds two standard normals per
    /// sample (sample-major: the next state's draw, then this state's);
    /// `update_actor`: the actor's (and temperature's) turn.
    pub fn update(&mut self, batch: &BatchRef, noise: &[f32], update_actor: bool) -> UpdateStats {
        let k = self.work.batch;
        batch.check(k);
        assert_eq!(noise.len(), 2 * k, "two normals per sample");
        self.work.set_grids(batch);
        let alpha = self.alpha();
        self.target(batch, noise, alpha);
        let mut stats = UpdateStats::default();
        for j in 0..2 {
            let (loss, mean_q) = actor_critic::critic_gradient(&self.critics[j], &mut self.work, j, batch);
            stats.critic_loss += loss / 2.0;
            if j == 0 {
                stats.mean_q = mean_q;
            }
            self.critic_opts[j].step(&mut self.critics[j].params, &self.work.critic_grads[j]);
        }
        if update_actor {
            stats.actor_loss = Some(self.actor_gradient(batch, noise, alpha));
            self.actor_opt.step(&mut self.actor.params, &self.work.actor_grads);
            // ∂/∂log α of −mean(log α·(log π + H̄)), log π held fixed.
            let h = self.params.target_entropy as f32;
            let g = -(self.logp.iter().map(|l| (l + h) as f64).sum::<f64>() / k as f64) as f32;
            self.alpha_opt.step(&mut self.log_alpha, &[g]);
        }
        for (t, c) in self.critic_targets.iter_mut().zip(&self.critics) {
            soft_update(&mut t.params, &c.params, self.params.tau);
        }
        stats
    }

    /// Samples the actor's policy for the states whose FC4 outputs are in
    /// `work.actor.out`, with the normals `noise[2i + which]`: the actions
    /// into `out`, log π into `self.logp`, std into `self.std`.
    fn sample(&mut self, noise: &[f32], which: usize, next: bool) {
        let w = &mut self.work;
        let log_2pi = (2.0 * std::f64::consts::PI).ln() as f32;
        let one = (1.0 + SQUASH_EPS) as f32;
        for i in 0..w.batch {
            let (mean, raw) = (w.actor.out[2 * i], w.actor.out[2 * i + 1]);
            let std = softplus(raw) + MIN_STD;
            let z = noise[2 * i + which];
            let a = (mean + std * z).tanh();
            let squash = (one - a * a).ln();
            self.logp[i] = z * z * -0.5 - std.ln() - 0.5 * log_2pi - squash;
            self.std[i] = std;
            if next {
                w.next_action[i] = a;
            } else {
                w.mu[i] = a;
            }
        }
    }

    /// y = r + γ·(1 − done)·(min_k Q'_k(s', a') − α·log π(a'|s')) into
    /// `work.y`.
    fn target(&mut self, batch: &BatchRef, noise: &[f32], alpha: f32) {
        self.work.actor.inputs(batch.next_s_b, &[]);
        self.actor.infer(&mut self.work.actor, &self.work.next_grids);
        self.sample(noise, 0, true);
        let w = &mut self.work;
        for (net, act) in self.critic_targets.iter().zip(w.critics.iter_mut()) {
            act.inputs(batch.next_s_b, &w.next_action);
            net.infer(act, &w.next_grids);
        }
        let gamma = self.params.gamma as f32;
        for i in 0..w.batch {
            let q = w.critics[0].out[i].min(w.critics[1].out[i]);
            w.y[i] = batch.reward[i] + (1.0 - batch.done[i]) * gamma * (q - alpha * self.logp[i]);
        }
    }

    /// The actor's loss mean(α·log π(ã|s) − min_k Q_k(s, ã)) through the
    /// frozen critics; the gradient into `work.actor_grads`, log π into
    /// `self.logp`.
    fn actor_gradient(&mut self, batch: &BatchRef, noise: &[f32], alpha: f32) -> f32 {
        self.work.actor.inputs(batch.s_b, &[]);
        self.actor.forward(&mut self.work.actor, &self.work.grids);
        self.sample(noise, 1, false);
        let w = &mut self.work;
        let k = w.batch;
        for (net, act) in self.critics.iter().zip(w.critics.iter_mut()) {
            act.inputs(batch.s_b, &w.mu);
            net.infer(act, &w.grids);
        }
        let inv_k = 1.0 / k as f32;
        let mut loss = 0.0f64;
        for i in 0..k {
            let (q1, q2) = (w.critics[0].out[i], w.critics[1].out[i]);
            let q = q1.min(q2);
            loss += (alpha * self.logp[i] - q) as f64;
            // ∂L/∂Q_k: −1/K to the smaller critic, half each on a tie.
            let (g1, g2) = if q1 < q2 {
                (-inv_k, 0.0)
            } else if q2 < q1 {
                (0.0, -inv_k)
            } else {
                (-inv_k / 2.0, -inv_k / 2.0)
            };
            w.critics[0].d_out[i] = g1;
            w.critics[1].d_out[i] = g2;
        }
        for (net, act) in self.critics.iter().zip(w.critics.iter_mut()) {
            net.backward(act, &w.grids, Backprop::StateInputs, &mut []);
        }
        let one = (1.0 + SQUASH_EPS) as f32;
        for i in 0..k {
            let (a, std, z, raw) = (w.mu[i], self.std[i], noise[2 * i + 1], w.actor.out[2 * i + 1]);
            // Through Q (the critics) and through log π's squash term.
            let d_a = w.critics[0].d_extra(i, 0) + w.critics[1].d_extra(i, 0) + alpha * inv_k * 2.0 * a / (one - a * a);
            let d_u = d_a * (1.0 - a * a);
            // u = mean + std·z; log π has −ln std.
            let d_std = d_u * z - alpha * inv_k / std;
            w.actor.d_out[2 * i] = d_u;
            w.actor.d_out[2 * i + 1] = d_std * softplus_grad(raw);
        }
        self.actor.backward(&mut w.actor, &w.grids, Backprop::Params, &mut w.actor_grads);
        (loss / k as f64) as f32
    }
}

#[cfg(test)]
impl Sac {
    /// [`Sac::actor_gradient`]'s loss alone (forward passes only).
    fn actor_objective(&mut self, batch: &BatchRef, noise: &[f32], alpha: f32) -> f32 {
        self.work.actor.inputs(batch.s_b, &[]);
        self.actor.infer(&mut self.work.actor, &self.work.grids);
        self.sample(noise, 1, false);
        let w = &mut self.work;
        actor_critic::two_critics_forward(1, &self.critics, &mut w.critics, &w.grids, batch.s_b, &w.mu, false);
        let sum: f64 =
            (0..w.batch).map(|i| (alpha * self.logp[i] - w.critics[0].out[i].min(w.critics[1].out[i])) as f64).sum();
        (sum / w.batch as f64) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_batch::{standard_normal, OwnedBatch, FD_COORDS, LEARNING_BATCH, LEARNING_UPDATES};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn normals(n: usize, seed: u64) -> Vec<f32> {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| standard_normal(&mut r)).collect()
    }

    #[test]
    fn sac_updates_on_one_batch_lower_the_critic_loss_and_move_the_temperature() {
        let k = LEARNING_BATCH;
        let mut l = Sac::new(SacParams::default(), NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(1));
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(2));
        let z = normals(2 * k, 3);
        let alpha0 = l.alpha();
        let first = l.update(&b.view(), &z, true);
        let mut last = first;
        for _ in 1..LEARNING_UPDATES {
            last = l.update(&b.view(), &z, true);
        }
        assert!(last.critic_loss < 0.5 * first.critic_loss, "critic loss {first:?} → {last:?}");
        // A fresh actor's std is ≈ softplus(0) ≈ 0.69: its entropy is above
        // H̄ = −1 (log π + H̄ < 0), so α falls.
        assert!(l.alpha() < alpha0, "α {alpha0} → {}", l.alpha());
    }

    #[test]
    fn the_sac_actor_loss_gradient_matches_finite_differences() {
        let k = 6;
        let mut l = Sac::new(SacParams::default(), NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(4));
        // Critics whose Q depends on the action, and a policy whose std
        // varies (FC4 larger than its ±3e-3 init).
        // (The actor's ×30 only: at ×300 tanh saturates, std sits at its
        // floor, and f32 finite differences of log π are noise.)
        for (net, scale) in l.critics.iter_mut().map(|c| (c, 300.0)).chain(std::iter::once((&mut l.actor, 30.0))) {
            let r = net.layout.range(crate::Tensor::Fc4W);
            net.params[r].iter_mut().for_each(|p| *p *= scale);
        }
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(5));
        let z = normals(2 * k, 6);
        let view = b.view();
        l.work.set_grids(&view);
        let alpha = 0.3;
        l.actor_gradient(&view, &z, alpha);
        let analytic = l.work.actor_grads.clone();
        let largest = analytic.iter().fold(0.0f32, |m, g| m.max(g.abs())) as f64;
        let (mut checked, mut tried) = (0, 0);
        for i in (0..analytic.len()).step_by(analytic.len() / FD_COORDS) {
            tried += 1;
            let mut fd = |h: f32| {
                let x0 = l.actor.params[i];
                l.actor.params[i] = x0 + h;
                let up = l.actor_objective(&view, &z, alpha) as f64;
                l.actor.params[i] = x0 - h;
                let down = l.actor_objective(&view, &z, alpha) as f64;
                l.actor.params[i] = x0;
                (up - down) / (2.0 * h as f64)
            };
            let (n1, n2) = (fd(3e-3), fd(1e-3));
            let tol = 1e-4 + 3e-3 * largest;
            if (n1 - n2).abs() > tol + 1e-2 * n1.abs() {
                continue; // a ReLU kink between the steps
            }
            let a = analytic[i] as f64;
            assert!((a - n1).abs() <= tol + 2e-2 * a.abs().max(n1.abs()), "coordinate {i}: analytic {a:e}, fd {n1:e}");
            checked += 1;
        }
        assert!(checked * 4 >= tried * 3, "only {checked} of {tried} coordinates away from kinks");
    }

    #[test]
    fn softplus_and_its_gradient_match_the_definition() {
        for x in [-30.0f32, -2.0, 0.0, 1.5, 19.0, 25.0] {
            let want = if x > 20.0 { x } else { (1.0 + (x as f64).exp()).ln() as f32 };
            assert!((softplus(x) - want).abs() <= 1e-6 * want.abs().max(1.0), "softplus({x})");
            let h = 1e-3;
            let fd = (softplus(x + h) - softplus(x - h)) / (2.0 * h);
            assert!((softplus_grad(x) - fd).abs() < 1e-3, "softplus'({x})");
        }
    }
}
