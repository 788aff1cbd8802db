//! Soft actor-critic (Haarnoja et al., the paper's ref. 26) on TD3's twin
//! critics (§5.4: "its critic networks are consistent with the networks
//! used in this article, and its actor network adds the soft plus layer"):
//! the actor outputs a mean and, through softplus, a std; actions are
//! tanh(mean + std·z). Per update:
//! * y = r + γ·(1 − done)·(min_k Q'_k(s', a') − α·log π(a'|s')), a' ~ π(·|s');
//! * each critic regresses onto y;
//! * the actor minimises E[α·log π(ã|s) − min_k Q_k(s, ã)], ã ~ π(·|s);
//! * log α descends −E[log α·(log π(ã|s) + H̄)] (H̄ the target entropy);
//! * the critic targets follow with τ.
//!
//! Exploration samples the policy (no added noise); evaluation and the
//! export use tanh(mean).

use super::actor_critic::{
    critic, load_stores, regress_critics, save_stores, with_frozen, BatchTensors, Owned, Target,
};
use super::adam::{Adam, AdamParams};
use super::backend::{ExploreDraw, Learner, UpdateStats};
use super::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::tch_nets::{grid_tensor, rows_tensor, CriticNet, GaussianActorNet};
use super::train_config::{LearnerConfig, TuningConfig};
use super::TrainError;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;
use tch::nn::VarStore;
use tch::{Device, Kind, Tensor};

const FILES: [&str; 10] = [
    "actor.ot",
    "critic1.ot",
    "critic2.ot",
    "critic1_target.ot",
    "critic2_target.ot",
    "log_alpha.ot",
    "adam_actor.ot",
    "adam_critic1.ot",
    "adam_critic2.ot",
    "adam_alpha.ot",
];

#[derive(Debug)]
pub struct TchSac {
    learner: LearnerConfig,
    tuning: TuningConfig,
    device: Device,
    actor: Owned<GaussianActorNet>,
    critics: [Owned<CriticNet>; 2],
    critic_targets: [Owned<CriticNet>; 2],
    alpha_vs: VarStore,
    log_alpha: Tensor,
    actor_opt: Adam,
    critic_opts: [Adam; 2],
    alpha_opt: Adam,
    critic_sync: [Target; 2],
}

impl TchSac {
    /// Fresh networks and temperature (`learner.algo`'s SAC settings), at
    /// the paper's tuning until [`Learner::retune`].
    pub fn new(learner: LearnerConfig, spec: NetSpec, device: Device) -> Self {
        let (tuning, extra) = (TuningConfig::default(), learner.algo);
        let actor = Owned::build(device, |p| GaussianActorNet::new(p, spec));
        let critics = [critic(device, spec), critic(device, spec)];
        let critic_targets = [critic(device, spec), critic(device, spec)];
        let alpha_vs = VarStore::new(device);
        let log_alpha = alpha_vs.root().var("log_alpha", &[1], tch::nn::Init::Const(extra.sac_init_alpha.ln()));
        let adam = AdamParams::default();
        let actor_opt = Adam::new(&actor.vs, tuning.actor_lr, adam);
        let critic_opts =
            [Adam::new(&critics[0].vs, learner.critic1_lr, adam), Adam::new(&critics[1].vs, learner.critic2_lr, adam)];
        let alpha_opt = Adam::new(&alpha_vs, extra.sac_alpha_lr, adam);
        let critic_sync =
            [Target::of(&critic_targets[0].vs, &critics[0].vs), Target::of(&critic_targets[1].vs, &critics[1].vs)];
        Self {
            learner,
            tuning,
            device,
            actor,
            critics,
            critic_targets,
            alpha_vs,
            log_alpha,
            actor_opt,
            critic_opts,
            alpha_opt,
            critic_sync,
        }
    }

    fn inputs(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> (Tensor, Tensor) {
        (grid_tensor(grid, self.device), rows_tensor(s_b, STATE_LEN, self.device))
    }

    /// The current temperature α.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp().double_value(&[0])
    }
}

impl Learner for TchSac {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        let (g, s) = self.inputs(grid, s_b);
        tch::no_grad(|| self.actor.net.forward(&g, &s).0.tanh()).double_value(&[0, 0]) as f32
    }

    fn explore(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN], draw: &ExploreDraw) -> f32 {
        let (g, s) = self.inputs(grid, s_b);
        let z = Tensor::from_slice(&[draw.z as f32]).view([1, 1]).to_device(self.device);
        tch::no_grad(|| self.actor.net.sample(&g, &s, &z).0).double_value(&[0, 0]) as f32
    }

    fn noise_per_sample(&self) -> usize {
        2
    }

    fn update(&mut self, batch: &Batch, noise: &[f32], update_actor: bool) -> UpdateStats {
        let t = BatchTensors::of(batch, self.device);
        let z = Tensor::from_slice(noise).view([batch.len as i64, 2]).to_device(self.device);
        let (z_next, z_now) = (z.narrow(1, 0, 1), z.narrow(1, 1, 1));
        let alpha = self.log_alpha.exp().detach();

        let y = tch::no_grad(|| {
            let (a2, logp2) = self.actor.net.sample(&t.s2_a, &t.s2_b, &z_next);
            let q1 = self.critic_targets[0].net.forward(&t.s2_a, &t.s2_b, &a2);
            let q2 = self.critic_targets[1].net.forward(&t.s2_a, &t.s2_b, &a2);
            &t.r + (1.0 - &t.done) * self.learner.gamma * (q1.minimum(&q2) - &alpha * logp2)
        });
        let (critic_loss, mean_q) = regress_critics(&self.critics, &mut self.critic_opts, &t, &y);
        let mut actor_loss = None;
        if update_actor {
            let (c0, c1) = (&self.critics[0], &self.critics[1]);
            let (actor, opt) = (&self.actor, &mut self.actor_opt);
            let (loss, logp) = with_frozen(&[&c0.vs, &c1.vs], || {
                let (a, logp) = actor.net.sample(&t.s_a, &t.s_b, &z_now);
                let q = c0.net.forward(&t.s_a, &t.s_b, &a).minimum(&c1.net.forward(&t.s_a, &t.s_b, &a));
                let loss = (&alpha * &logp - q).mean(None);
                opt.minimize(&loss);
                (loss.double_value(&[]) as f32, logp.detach())
            });
            actor_loss = Some(loss);
            let alpha_loss = -(&self.log_alpha * (logp + self.learner.algo.sac_target_entropy)).mean(Kind::Float);
            self.alpha_opt.minimize(&alpha_loss);
        }
        for s in self.critic_sync.iter_mut() {
            s.soft_update(self.tuning.tau);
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
            (&self.critics[0].vs, FILES[1]),
            (&self.critics[1].vs, FILES[2]),
            (&self.critic_targets[0].vs, FILES[3]),
            (&self.critic_targets[1].vs, FILES[4]),
            (&self.alpha_vs, FILES[5]),
        ];
        save_stores(
            dir,
            &stores,
            &[
                (&self.actor_opt, FILES[6]),
                (&self.critic_opts[0], FILES[7]),
                (&self.critic_opts[1], FILES[8]),
                (&self.alpha_opt, FILES[9]),
            ],
        )
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        let [c1, c2] = &mut self.critics;
        let [t1, t2] = &mut self.critic_targets;
        let [o1, o2] = &mut self.critic_opts;
        let mut stores = [
            (&mut self.actor.vs, FILES[0]),
            (&mut c1.vs, FILES[1]),
            (&mut c2.vs, FILES[2]),
            (&mut t1.vs, FILES[3]),
            (&mut t2.vs, FILES[4]),
            (&mut self.alpha_vs, FILES[5]),
        ];
        load_stores(
            dir,
            &mut stores,
            &mut [(&mut self.actor_opt, FILES[6]), (o1, FILES[7]), (o2, FILES[8]), (&mut self.alpha_opt, FILES[9])],
        )
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Ok(self.actor.net.weights())
    }
}
