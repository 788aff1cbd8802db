//! DDPG (Lillicrap et al., the paper's ref. 19) on the same networks as TD3
//! (§5.4): one critic and its target, the actor and its target; the target
//! is y = r + γ·(1 − done)·Q'(s', μ'(s')) with no smoothing and no second
//! critic, and the actor and targets update at every critic update.
//! Exploration is the trainer's Gaussian noise, as for TD3.

use super::actor_critic::{
    actor, critic, load_stores, regress_critics, save_stores, with_frozen, BatchTensors, Owned, Target,
};
use super::adam::{Adam, AdamParams};
use super::backend::{Learner, UpdateStats};
use super::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::tch_nets::{grid_tensor, rows_tensor, ActorNet, CriticNet};
use super::train_config::{LearnerConfig, TuningConfig};
use super::TrainError;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;
use tch::Device;

const FILES: [&str; 6] =
    ["actor.ot", "actor_target.ot", "critic1.ot", "critic1_target.ot", "adam_actor.ot", "adam_critic1.ot"];

#[derive(Debug)]
pub struct TchDdpg {
    learner: LearnerConfig,
    tuning: TuningConfig,
    device: Device,
    actor: Owned<ActorNet>,
    actor_target: Owned<ActorNet>,
    critic: Owned<CriticNet>,
    critic_target: Owned<CriticNet>,
    actor_opt: Adam,
    critic_opt: Adam,
    actor_sync: Target,
    critic_sync: Target,
}

impl TchDdpg {
    /// Fresh networks; the critic learns at TD3's first critic rate; the
    /// paper's tuning until [`Learner::retune`].
    pub fn new(learner: LearnerConfig, spec: NetSpec, device: Device) -> Self {
        let tuning = TuningConfig::default();
        let (a, at) = (actor(device, spec), actor(device, spec));
        let (c, ct) = (critic(device, spec), critic(device, spec));
        let adam = AdamParams::default();
        let actor_opt = Adam::new(&a.vs, tuning.actor_lr, adam);
        let critic_opt = Adam::new(&c.vs, learner.critic1_lr, adam);
        let actor_sync = Target::of(&at.vs, &a.vs);
        let critic_sync = Target::of(&ct.vs, &c.vs);
        Self {
            learner,
            tuning,
            device,
            actor: a,
            actor_target: at,
            critic: c,
            critic_target: ct,
            actor_opt,
            critic_opt,
            actor_sync,
            critic_sync,
        }
    }
}

impl Learner for TchDdpg {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        let (g, s) = (grid_tensor(grid, self.device), rows_tensor(s_b, STATE_LEN, self.device));
        tch::no_grad(|| self.actor.net.forward(&g, &s)).double_value(&[0, 0]) as f32
    }

    fn update(&mut self, batch: &Batch, _noise: &[f32], update_actor: bool) -> UpdateStats {
        let t = BatchTensors::of(batch, self.device);
        let y = tch::no_grad(|| {
            let a2 = self.actor_target.net.forward(&t.s2_a, &t.s2_b);
            &t.r + (1.0 - &t.done) * self.learner.gamma * self.critic_target.net.forward(&t.s2_a, &t.s2_b, &a2)
        });
        let (critic_loss, mean_q) =
            regress_critics(std::slice::from_ref(&self.critic), std::slice::from_mut(&mut self.critic_opt), &t, &y);
        let mut actor_loss = None;
        if update_actor {
            let (c, actor, opt) = (&self.critic, &self.actor, &mut self.actor_opt);
            actor_loss = Some(with_frozen(&[&c.vs], || {
                let mu = actor.net.forward(&t.s_a, &t.s_b);
                let loss = -c.net.forward(&t.s_a, &t.s_b, &mu).mean(None);
                opt.minimize(&loss);
                loss.double_value(&[]) as f32
            }));
            self.actor_sync.soft_update(self.tuning.tau);
            self.critic_sync.soft_update(self.tuning.tau);
        }
        UpdateStats { critic_loss, actor_loss, mean_q }
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.tuning = *tuning;
        self.actor_opt.set_lr(tuning.actor_lr);
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let stores = [
            (&self.actor.vs, FILES[0]),
            (&self.actor_target.vs, FILES[1]),
            (&self.critic.vs, FILES[2]),
            (&self.critic_target.vs, FILES[3]),
        ];
        save_stores(dir, &stores, &[(&self.actor_opt, FILES[4]), (&self.critic_opt, FILES[5])])
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        let mut stores = [
            (&mut self.actor.vs, FILES[0]),
            (&mut self.actor_target.vs, FILES[1]),
            (&mut self.critic.vs, FILES[2]),
            (&mut self.critic_target.vs, FILES[3]),
        ];
        load_stores(dir, &mut stores, &mut [(&mut self.actor_opt, FILES[4]), (&mut self.critic_opt, FILES[5])])
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Ok(self.actor.net.weights())
    }
}
