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

use super::adam::Adam;
use super::backend::{Td3Learner, UpdateStats};
use super::config::{AdamConfig, Td3Config};
use super::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::tch_nets::{grid_tensor, rows_tensor, ActorNet, CriticNet};
use super::TrainError;
use crate::env::observation::GRID_LEN;
use std::path::Path;
use tch::nn::VarStore;
use tch::{Device, Tensor};

/// One network with its variables.
#[derive(Debug)]
struct Owned<N> {
    vs: VarStore,
    net: N,
}

fn actor(device: Device, spec: NetSpec) -> Owned<ActorNet> {
    let vs = VarStore::new(device);
    let net = ActorNet::new(&vs.root(), spec);
    Owned { vs, net }
}

fn critic(device: Device, spec: NetSpec) -> Owned<CriticNet> {
    let vs = VarStore::new(device);
    let net = CriticNet::new(&vs.root(), spec);
    Owned { vs, net }
}

/// (target, source) variable pairs, matched by name.
fn pairs(target: &VarStore, source: &VarStore) -> Vec<(Tensor, Tensor)> {
    let src = source.variables();
    let mut names: Vec<_> = target.variables().into_iter().collect();
    names.sort_by(|a, b| a.0.cmp(&b.0));
    names.into_iter().filter_map(|(name, t)| src.get(&name).map(|s| (t, s.shallow_clone()))).collect()
}

/// θ' ← τ θ + (1 − τ) θ' (eqs. 7–8); `tau = 1` copies.
fn soft_update(pairs: &mut [(Tensor, Tensor)], tau: f64) {
    tch::no_grad(|| {
        for (t, s) in pairs.iter_mut() {
            let _ = t.lerp_(s, tau);
        }
    });
}

fn set_trainable(vs: &VarStore, on: bool) {
    for v in vs.trainable_variables() {
        let _ = v.set_requires_grad(on);
    }
}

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
    actor_pairs: Vec<(Tensor, Tensor)>,
    critic_pairs: [Vec<(Tensor, Tensor)>; 2],
    /// The action bound, N m (normalised action 1 ≡ this).
    max_torque_nm: f64,
}

impl TchTd3 {
    /// Fresh networks (initialised from tch's global seed: call
    /// `tch::manual_seed` first), targets equal to their sources.
    pub fn new(cfg: Td3Config, spec: NetSpec, device: Device) -> Self {
        let actor_src = actor(device, spec);
        let actor_target = actor(device, spec);
        let critics = [critic(device, spec), critic(device, spec)];
        let critic_targets = [critic(device, spec), critic(device, spec)];
        for t in [&actor_target.vs, &critic_targets[0].vs, &critic_targets[1].vs] {
            set_trainable(t, false);
        }
        let adam = AdamConfig::default();
        let actor_opt = Adam::new(&actor_src.vs, cfg.actor_lr, adam);
        let critic_opts = [Adam::new(&critics[0].vs, cfg.critic1_lr, adam), Adam::new(&critics[1].vs, cfg.critic2_lr, adam)];
        let mut actor_pairs = pairs(&actor_target.vs, &actor_src.vs);
        let mut critic_pairs = [pairs(&critic_targets[0].vs, &critics[0].vs), pairs(&critic_targets[1].vs, &critics[1].vs)];
        // θ_Q'k = θ_Qk, θ_μ' = θ_μ (§3.5).
        soft_update(&mut actor_pairs, 1.0);
        for p in critic_pairs.iter_mut() {
            soft_update(p, 1.0);
        }
        Self { cfg, device, actor: actor_src, actor_target, critics, critic_targets, actor_opt, critic_opts, actor_pairs, critic_pairs, max_torque_nm: spec.max_torque_nm }
    }

    pub fn device(&self) -> Device {
        self.device
    }

    /// Changes τ of eqs. (7)–(8) (a resumed run may use another).
    pub fn set_tau(&mut self, tau: f64) {
        self.cfg.tau = tau;
    }

    /// μ(s) for a batch (no gradient), normalised.
    pub fn act_batch(&self, grid: &Tensor, s_b: &Tensor) -> Tensor {
        tch::no_grad(|| self.actor.net.forward(grid, s_b))
    }
}

const FILES: [&str; 9] = [
    "actor.ot",
    "actor_target.ot",
    "critic1.ot",
    "critic2.ot",
    "critic1_target.ot",
    "critic2_target.ot",
    "adam_actor.ot",
    "adam_critic1.ot",
    "adam_critic2.ot",
];

impl Td3Learner for TchTd3 {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        let g = grid_tensor(grid, self.device);
        let s = rows_tensor(s_b, STATE_LEN, self.device);
        self.act_batch(&g, &s).double_value(&[0, 0]) as f32
    }

    fn update(&mut self, batch: &Batch, target_noise: &[f32], update_actor: bool) -> UpdateStats {
        let d = self.device;
        let s_a = grid_tensor(&batch.grid, d);
        let s_b = rows_tensor(&batch.s_b, STATE_LEN, d);
        let a = rows_tensor(&batch.action, 1, d);
        let r = rows_tensor(&batch.reward, 1, d);
        let s2_a = grid_tensor(&batch.next_grid, d);
        let s2_b = rows_tensor(&batch.next_s_b, STATE_LEN, d);
        let done = rows_tensor(&batch.done, 1, d);
        let eps = rows_tensor(target_noise, 1, d);
        let (gamma, c) = (self.cfg.gamma, self.cfg.target_noise_clip_nm / self.max_torque_nm);

        // Eq. (5): the target, with target policy smoothing and clipped double Q.
        let y = tch::no_grad(|| {
            let a2 = (self.actor_target.net.forward(&s2_a, &s2_b) + eps.clamp(-c, c)).clamp(-1.0, 1.0);
            let q1 = self.critic_targets[0].net.forward(&s2_a, &s2_b, &a2);
            let q2 = self.critic_targets[1].net.forward(&s2_a, &s2_b, &a2);
            &r + (1.0 - &done) * gamma * q1.minimum(&q2)
        });

        // Eq. (4): each critic regresses onto y.
        let mut critic_loss = 0.0;
        let mut mean_q = 0.0;
        for k in 0..2 {
            let q = self.critics[k].net.forward(&s_a, &s_b, &a);
            let loss = (&y - &q).square().mean(None);
            self.critic_opts[k].minimize(&loss);
            critic_loss += loss.double_value(&[]) as f32 / 2.0;
            if k == 0 {
                mean_q = q.mean(None).double_value(&[]) as f32;
            }
        }

        let mut actor_loss = None;
        if update_actor {
            // Eq. (6): ∇_θμ J ≈ (1/K) Σ ∇_a min_k Q_k(s, a)|_{a=μ(s)} ∇_θμ μ(s).
            // The critics' weights are held fixed: only the actor gets gradients.
            for c in &self.critics {
                set_trainable(&c.vs, false);
            }
            let mu = self.actor.net.forward(&s_a, &s_b);
            let q = self.critics[0].net.forward(&s_a, &s_b, &mu).minimum(&self.critics[1].net.forward(&s_a, &s_b, &mu));
            let loss = -q.mean(None);
            self.actor_opt.minimize(&loss);
            for c in &self.critics {
                set_trainable(&c.vs, true);
            }
            actor_loss = Some(loss.double_value(&[]) as f32);

            // Eqs. (7)–(8): soft target updates.
            let tau = self.cfg.tau;
            soft_update(&mut self.actor_pairs, tau);
            for p in self.critic_pairs.iter_mut() {
                soft_update(p, tau);
            }
        }
        UpdateStats { critic_loss, actor_loss, mean_q }
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let stores = [
            &self.actor.vs,
            &self.actor_target.vs,
            &self.critics[0].vs,
            &self.critics[1].vs,
            &self.critic_targets[0].vs,
            &self.critic_targets[1].vs,
        ];
        for (vs, name) in stores.iter().zip(FILES) {
            let path = dir.join(name);
            vs.save(&path).map_err(|e| TrainError::Backend(format!("saving {}: {e}", path.display())))?;
        }
        self.actor_opt.save(&dir.join(FILES[6]))?;
        self.critic_opts[0].save(&dir.join(FILES[7]))?;
        self.critic_opts[1].save(&dir.join(FILES[8]))?;
        Ok(())
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        let [c1, c2] = &mut self.critics;
        let [t1, t2] = &mut self.critic_targets;
        let stores = [&mut self.actor.vs, &mut self.actor_target.vs, &mut c1.vs, &mut c2.vs, &mut t1.vs, &mut t2.vs];
        for (vs, name) in stores.into_iter().zip(FILES) {
            let path = dir.join(name);
            vs.load(&path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
        }
        self.actor_opt.load(&dir.join(FILES[6]))?;
        self.critic_opts[0].load(&dir.join(FILES[7]))?;
        self.critic_opts[1].load(&dir.join(FILES[8]))?;
        Ok(())
    }

    fn actor_weights(&self) -> ActorWeights {
        self.actor.net.weights()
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
