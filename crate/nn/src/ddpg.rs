//! DDPG (Lillicrap et al., the paper's ref. 19) on the same networks as
//! TD3 (§5.4), as crate/train's ddpg.rs: one critic and its target, the
//! actor and its target; y = r + γ·(1 − done)·Q'(s', μ'(s')) with no
//! smoothing and no second critic; on the actor's turn (every update:
//! the trainer's policy delay for DDPG is 1) the actor ascends
//! (1/K) Σ Q(s, μ(s)) and both targets follow with τ.

use crate::actor_critic::{self, BatchRef, UpdateStats, Work};
use crate::adam::{soft_update, Adam, AdamConfig};
use crate::shape::{Arch, NetShape};
use crate::two_branch::TwoBranchNet;
use rand::Rng;

/// DDPG's hyperparameters (crate/train's `Td3Config` fields it reads).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdpgParams {
    /// Discount γ (§4.3: 0.998).
    pub gamma: f64,
    /// Soft target update factor τ (§4.3: 1e-3).
    pub tau: f64,
    /// Actor learning rate (§4.3: 1e-4).
    pub actor_lr: f64,
    /// The critic's learning rate: TD3's first critic's (§4.3: 1e-3).
    pub critic_lr: f64,
    pub adam: AdamConfig,
}

impl Default for DdpgParams {
    fn default() -> Self {
        Self { gamma: 0.998, tau: 1e-3, actor_lr: 1e-4, critic_lr: 1e-3, adam: AdamConfig::default() }
    }
}

/// DDPG's networks, optimisers and buffers.
#[derive(Debug, Clone)]
pub struct Ddpg {
    pub params: DdpgParams,
    pub actor: TwoBranchNet,
    pub actor_target: TwoBranchNet,
    pub critic: TwoBranchNet,
    pub critic_target: TwoBranchNet,
    pub actor_opt: Adam,
    pub critic_opt: Adam,
    work: Work,
}

impl Ddpg {
    /// Fresh networks drawn from `rng` (actor, actor target, critic,
    /// critic target: crate/train's order), targets set equal to their
    /// sources, buffers for mini-batches of `batch`.
    pub fn new(params: DdpgParams, shape: NetShape, batch: usize, rng: &mut impl Rng) -> Self {
        let actor = TwoBranchNet::new(Arch::actor(shape), rng);
        let mut actor_target = TwoBranchNet::new(Arch::actor(shape), rng);
        let critic = TwoBranchNet::new(Arch::critic(shape), rng);
        let mut critic_target = TwoBranchNet::new(Arch::critic(shape), rng);
        actor_target.params.copy_from_slice(&actor.params);
        critic_target.params.copy_from_slice(&critic.params);
        let actor_opt = Adam::new(actor.params.len(), params.actor_lr, params.adam);
        let critic_opt = Adam::new(critic.params.len(), params.critic_lr, params.adam);
        let work = Work::new(&actor, &critic, 1, batch);
        Self { params, actor, actor_target, critic, critic_target, actor_opt, critic_opt, work }
    }

    /// One update on `batch`; `update_actor`: the actor's turn.
    pub fn update(&mut self, batch: &BatchRef, update_actor: bool) -> UpdateStats {
        batch.check(self.work.batch);
        self.work.set_grids(batch);
        self.target(batch);
        let (critic_loss, mean_q) = actor_critic::critic_gradient(&self.critic, &mut self.work, 0, batch);
        self.critic_opt.step(&mut self.critic.params, &self.work.critic_grads[0]);
        let mut actor_loss = None;
        if update_actor {
            let critics = std::slice::from_ref(&self.critic);
            actor_loss = Some(actor_critic::actor_gradient(&self.actor, critics, &mut self.work, batch, 0.0, 1));
            self.actor_opt.step(&mut self.actor.params, &self.work.actor_grads);
            soft_update(&mut self.actor_target.params, &self.actor.params, self.params.tau);
            soft_update(&mut self.critic_target.params, &self.critic.params, self.params.tau);
        }
        UpdateStats { critic_loss, actor_loss, mean_q }
    }

    /// y = r + γ·(1 − done)·Q'(s', μ'(s')) into `work.y`.
    fn target(&mut self, batch: &BatchRef) {
        let w = &mut self.work;
        w.actor.inputs(batch.next_s_b, &[]);
        self.actor_target.infer(&mut w.actor, &w.next_grids);
        for (a2, &o) in w.next_action.iter_mut().zip(&w.actor.out) {
            *a2 = o.tanh();
        }
        let act = &mut w.critics[0];
        act.inputs(batch.next_s_b, &w.next_action);
        self.critic_target.infer(act, &w.next_grids);
        let gamma = self.params.gamma as f32;
        for i in 0..w.batch {
            w.y[i] = batch.reward[i] + (1.0 - batch.done[i]) * gamma * act.out[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_batch::{OwnedBatch, LEARNING_BATCH, LEARNING_UPDATES};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ddpg_updates_on_one_batch_lower_the_critic_loss_and_move_the_actor() {
        let k = LEARNING_BATCH;
        let mut l = Ddpg::new(DdpgParams::default(), NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(1));
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(2));
        let actor0 = l.actor.params.clone();
        let first = l.update(&b.view(), true);
        let mut last = first;
        for _ in 1..LEARNING_UPDATES {
            last = l.update(&b.view(), true);
        }
        assert!(last.critic_loss < 0.5 * first.critic_loss, "critic loss {first:?} → {last:?}");
        assert!(first.actor_loss.is_some() && l.actor.params != actor0);
        assert_ne!(l.critic_target.params, l.critic.params, "the target follows with τ, not at once");
    }

    #[test]
    fn ddpg_target_is_the_one_target_critic_at_the_target_actor() {
        let k = 4;
        let mut l = Ddpg::new(DdpgParams::default(), NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(3));
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(4));
        l.work.set_grids(&b.view());
        l.target(&b.view());
        for i in 0..k {
            let g = &b.next_grid[i * crate::GRID_LEN..(i + 1) * crate::GRID_LEN];
            let s = &b.next_s_b[i * crate::STATE_LEN..(i + 1) * crate::STATE_LEN];
            // One sample through batch-1 nets.
            let mut one = crate::Grids::new(&l.actor.layout, 1);
            one.set(g);
            let mut a = crate::Activations::new(&l.actor.layout, 1);
            a.inputs(s, &[]);
            l.actor_target.forward(&mut a, &one);
            let a2 = a.out[0].tanh();
            let mut c = crate::Activations::new(&l.critic.layout, 1);
            c.inputs(s, &[a2]);
            l.critic_target.forward(&mut c, &one);
            let want = b.reward[i] + (1.0 - b.done[i]) * 0.998 * c.out[0];
            assert!((l.work.y[i] - want).abs() < 1e-5, "sample {i}: {} vs {want}", l.work.y[i]);
        }
    }
}
