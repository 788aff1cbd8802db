//! TD3 (§3.5) in libtorch: the update reads like eqs. (4)–(8), in order.
//!
//! Six networks: critics Q_1, Q_2, actor μ and their targets Q'_1, Q'_2,
//! μ' (initialised equal to their sources). Per update:
//! * eq. (5): y = r + γ·(1 − done)·min_k Q'_k(s', clip(μ'(s') + clip(ε), a_min, a_max));
//!   `done` is 1 only for a real end (fell off, collided, capsized,
//!   finished), so a time-limit end is bootstrapped through;
//! * eq. (4): each critic minimises (1/K) Σ (y − Q_k(s, a))²;
//! * every `policy_delay` updates, eq. (6): the actor ascends
//!   (1/K) Σ min_k Q_k(s, μ(s)) (the paper's G_a takes the gradient of the
//!   minimum of both critics), and eqs. (7)–(8): soft target updates.

use super::actor_critic::{regress_critics, actor, critic, load_stores, save_stores, with_frozen, BatchTensors, Owned, Target};
use super::adam::Adam;
use super::backend::{Learner, UpdateStats};
use super::config::{AdamConfig, Td3Config};
use super::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::tch_nets::{grid_tensor, rows_tensor, ActorNet, CriticNet};
use super::TrainError;
use crate::env::observation::GRID_LEN;
use std::path::Path;
use tch::{Device, Tensor};

/// TD3 on libtorch.
#[derive(Debug)]
pub struct TchTd3 {
    cfg: Td3Config,
    device: Device,
    actor: Owned<ActorNet>,
    actor_target: Owned<ActorNet>,
    critics: [Owned<CriticNet>; 2],
    critic_targets: [Owned<CriticNet>; 2],
    actor_opt: Adam,
    critic_opts: [Adam; 2],
    actor_sync: Target,
    critic_sync: [Target; 2],
    /// See [`Learner::set_actor_frozen`]; not checkpointed (the trainer
    /// sets it before every update from the schedule).
    actor_frozen: bool,
    /// The fixed actor the TD3+BC term pulls toward instead of the
    /// replay's actions ([`Learner::set_bc_reference`]); checkpointed as
    /// [`BC_REFERENCE_FILE`] so that a resumed run keeps it.
    bc_reference: Option<Owned<ActorNet>>,
    spec: NetSpec,
}

impl TchTd3 {
    /// Fresh networks (initialised from tch's global seed: call
    /// `tch::manual_seed` first), targets equal to their sources.
    pub fn new(cfg: Td3Config, spec: NetSpec, device: Device) -> Self {
        let actor_src = actor(device, spec);
        let actor_target = actor(device, spec);
        let critics = [critic(device, spec, cfg.critic_layer_norm), critic(device, spec, cfg.critic_layer_norm)];
        let critic_targets = [critic(device, spec, cfg.critic_layer_norm), critic(device, spec, cfg.critic_layer_norm)];
        let adam = AdamConfig::default();
        let actor_opt = Adam::new(&actor_src.vs, cfg.actor_lr, adam);
        let critic_opts = [Adam::new(&critics[0].vs, cfg.critic1_lr, adam), Adam::new(&critics[1].vs, cfg.critic2_lr, adam)];
        // θ_Q'k = θ_Qk, θ_μ' = θ_μ (§3.5).
        let actor_sync = Target::of(&actor_target.vs, &actor_src.vs);
        let critic_sync = [Target::of(&critic_targets[0].vs, &critics[0].vs), Target::of(&critic_targets[1].vs, &critics[1].vs)];
        Self { cfg, device, actor: actor_src, actor_target, critics, critic_targets, actor_opt, critic_opts, actor_sync, critic_sync, actor_frozen: false, bc_reference: None, spec }
    }

    pub fn device(&self) -> Device {
        self.device
    }

    /// The BC reference actor's weights, if it has one
    /// ([`Learner::set_bc_reference`]).
    pub fn bc_reference_weights(&self) -> Option<ActorWeights> {
        self.bc_reference.as_ref().map(|r| r.net.weights())
    }

    /// μ(s) for a batch (no gradient), normalised.
    pub fn act_batch(&self, grid: &Tensor, s_b: &Tensor) -> Tensor {
        tch::no_grad(|| self.actor.net.forward(grid, s_b))
    }
}

/// The networks of a checkpoint, without the optimiser states: what
/// `sttw train --init-networks` reads, and what `scripts/package_model.sh`
/// keeps of the chosen checkpoint in `models/td3-training/networks/`.
pub const NETWORK_FILES: [&str; 6] = ["actor.ot", "actor_target.ot", "critic1.ot", "critic2.ot", "critic1_target.ot", "critic2_target.ot"];

/// The BC reference actor's file in a checkpoint (only where the run has one).
pub const BC_REFERENCE_FILE: &str = "bc_reference.ot";

const FILES: [&str; 9] = [
    NETWORK_FILES[0],
    NETWORK_FILES[1],
    NETWORK_FILES[2],
    NETWORK_FILES[3],
    NETWORK_FILES[4],
    NETWORK_FILES[5],
    "adam_actor.ot",
    "adam_critic1.ot",
    "adam_critic2.ot",
];

impl Learner for TchTd3 {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        let g = grid_tensor(grid, self.device);
        let s = rows_tensor(s_b, STATE_LEN, self.device);
        self.act_batch(&g, &s).double_value(&[0, 0]) as f32
    }

    fn noise_per_sample(&self) -> usize {
        1
    }

    fn update(&mut self, batch: &Batch, noise: &[f32], update_actor: bool) -> UpdateStats {
        let t = BatchTensors::of(batch, self.device);
        let sigma = self.cfg.target_noise_std_nm / self.spec.max_torque_nm;
        let eps = rows_tensor(noise, 1, self.device) * sigma;
        let (gamma, c) = (self.cfg.gamma, self.cfg.target_noise_clip_nm / self.spec.max_torque_nm);

        // Eq. (5): the target, with target policy smoothing and clipped double Q.
        let y = tch::no_grad(|| {
            let a2 = (self.actor_target.net.forward(&t.s2_a, &t.s2_b) + eps.clamp(-c, c)).clamp(-1.0, 1.0);
            let q1 = self.critic_targets[0].net.forward(&t.s2_a, &t.s2_b, &a2);
            let q2 = self.critic_targets[1].net.forward(&t.s2_a, &t.s2_b, &a2);
            &t.r + (1.0 - &t.done) * gamma * q1.minimum(&q2)
        });

        // Eq. (4): each critic regresses onto y.
        let (critic_loss, mean_q) = regress_critics(&self.critics, &mut self.critic_opts, &t, &y);

        let mut actor_loss = None;
        if update_actor && !self.actor_frozen {
            // Eq. (6): ∇_θμ J ≈ (1/K) Σ ∇_a min_k Q_k(s, a)|_{a=μ(s)} ∇_θμ μ(s).
            // The critics' weights are held fixed: only the actor gets gradients.
            let (c0, c1) = (&self.critics[0], &self.critics[1]);
            let (actor, opt) = (&self.actor, &mut self.actor_opt);
            let bc_alpha = self.cfg.bc_alpha;
            let loss = with_frozen(&[&c0.vs, &c1.vs], || {
                let mu = actor.net.forward(&t.s_a, &t.s_b);
                let q = c0.net.forward(&t.s_a, &t.s_b, &mu).minimum(&c1.net.forward(&t.s_a, &t.s_b, &mu));
                let loss = if bc_alpha > 0.0 {
                    // TD3+BC: λ = α / mean|Q| (no gradient through λ).
                    let lambda = bc_alpha / (q.abs().mean(None).detach().double_value(&[]) + 1e-6);
                    let anchor = match &self.bc_reference {
                        // A fixed actor on every sampled state (its actions
                        // need no gradient): the pull cannot follow the actor
                        // as the replay's own actions do (README, 2026-12-17).
                        Some(r) => (&mu - tch::no_grad(|| r.net.forward(&t.s_a, &t.s_b))).square().mean(None),
                        // The actor's own actions only: pulled toward a
                        // demonstrator's too, the actor collapsed (README).
                        // On the device: no host read beside λ's.
                        None => {
                            let own_n = t.own.sum(tch::Kind::Float).clamp_min(1.0);
                            ((&mu - &t.a).square() * &t.own).sum(tch::Kind::Float) / own_n
                        }
                    };
                    -q.mean(None) * lambda + anchor
                } else {
                    -q.mean(None)
                };
                opt.minimize(&loss);
                loss.double_value(&[]) as f32
            });
            actor_loss = Some(loss);
        }
        if update_actor {
            // Eqs. (7)–(8): soft target updates (the critics' also while
            // the actor is frozen, so that their targets learn too).
            let tau = self.cfg.tau;
            self.actor_sync.soft_update(tau);
            for s in self.critic_sync.iter_mut() {
                s.soft_update(tau);
            }
        }
        UpdateStats { critic_loss, actor_loss, mean_q }
    }

    fn set_tau(&mut self, tau: f64) {
        self.cfg.tau = tau;
    }

    fn set_bc_alpha(&mut self, alpha: f64) {
        self.cfg.bc_alpha = alpha;
    }

    fn set_actor_lr(&mut self, lr: f64) {
        self.cfg.actor_lr = lr;
        self.actor_opt.set_lr(lr);
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let stores = [
            (&self.actor.vs, FILES[0]),
            (&self.actor_target.vs, FILES[1]),
            (&self.critics[0].vs, FILES[2]),
            (&self.critics[1].vs, FILES[3]),
            (&self.critic_targets[0].vs, FILES[4]),
            (&self.critic_targets[1].vs, FILES[5]),
        ];
        save_stores(dir, &stores, &[(&self.actor_opt, FILES[6]), (&self.critic_opts[0], FILES[7]), (&self.critic_opts[1], FILES[8])])?;
        match &self.bc_reference {
            Some(r) => save_stores(dir, &[(&r.vs, BC_REFERENCE_FILE)], &[]),
            None => Ok(()),
        }
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        // The networks as `init_networks` reads them, then the optimisers.
        self.init_networks(dir)?;
        let [o1, o2] = &mut self.critic_opts;
        load_stores(dir, &mut [], &mut [(&mut self.actor_opt, FILES[6]), (o1, FILES[7]), (o2, FILES[8])])?;
        self.bc_reference = if dir.join(BC_REFERENCE_FILE).is_file() {
            let mut r = actor(self.device, self.spec);
            load_stores(dir, &mut [(&mut r.vs, BC_REFERENCE_FILE)], &mut [])?;
            Some(r)
        } else {
            None
        };
        Ok(())
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Ok(self.actor.net.weights())
    }

    fn init_actor(&mut self, w: &ActorWeights) -> Result<(), TrainError> {
        self.actor.net.set_weights(w).map_err(|e| TrainError::Backend(format!("initial actor: {e}")))?;
        // θ_μ' = θ_μ again (§3.5), as for fresh networks.
        self.actor_sync = Target::of(&self.actor_target.vs, &self.actor.vs);
        Ok(())
    }

    fn init_networks(&mut self, dir: &Path) -> Result<(), TrainError> {
        let [c1, c2] = &mut self.critics;
        let [t1, t2] = &mut self.critic_targets;
        let mut stores = [
            (&mut self.actor.vs, NETWORK_FILES[0]),
            (&mut self.actor_target.vs, NETWORK_FILES[1]),
            (&mut c1.vs, NETWORK_FILES[2]),
            (&mut c2.vs, NETWORK_FILES[3]),
            (&mut t1.vs, NETWORK_FILES[4]),
            (&mut t2.vs, NETWORK_FILES[5]),
        ];
        // In place: the soft-update pairs still point at the same tensors.
        load_stores(dir, &mut stores, &mut [])
    }

    fn set_actor_frozen(&mut self, frozen: bool) {
        self.actor_frozen = frozen;
    }

    fn set_bc_reference(&mut self, w: &ActorWeights) -> Result<(), TrainError> {
        let mut r = actor(self.device, self.spec);
        r.net.set_weights(w).map_err(|e| TrainError::Backend(format!("BC reference actor: {e}")))?;
        self.bc_reference = Some(r);
        Ok(())
    }

    fn clear_bc_reference(&mut self) {
        self.bc_reference = None;
    }
}

/// Loads only the actor of a checkpoint directory (for export).
pub fn load_actor(dir: &Path, spec: NetSpec) -> Result<ActorWeights, TrainError> {
    let mut a = actor(Device::Cpu, spec);
    let path = dir.join(FILES[0]);
    a.vs.load(&path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    Ok(a.net.weights())
}

/// The actor's output on raw inputs, as the exported graph computes it
/// (tanh × max torque), for checking an export.
pub fn actor_torque_nm(weights_dir: &Path, spec: NetSpec, grid: &[f32], s_b: &[f32]) -> Result<Vec<f32>, TrainError> {
    let mut a = actor(Device::Cpu, spec);
    let path = weights_dir.join(FILES[0]);
    a.vs.load(&path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    let out = tch::no_grad(|| a.net.forward(&grid_tensor(grid, Device::Cpu), &rows_tensor(s_b, STATE_LEN, Device::Cpu))) * spec.max_torque_nm;
    Vec::<f32>::try_from(&out.flatten(0, -1)).map_err(|e| TrainError::Backend(e.to_string()))
}
