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

use super::actor_critic::{
    actor, critic, load_stores, regress_critics, save_stores, with_frozen, BatchTensors, Owned, Target,
};
use super::adam::{Adam, AdamParams};
use super::backend::{Learner, UpdateStats};
use super::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::tch_nets::{grid_tensor, rows_tensor, ActorNet, CriticNet};
use super::train_config::{LearnerConfig, TuningConfig};
use super::weight_average::ACTOR_FILE;
use super::TrainError;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;
use tch::{Device, Tensor};

/// TD3 on libtorch.
#[derive(Debug)]
pub struct TchTd3 {
    learner: LearnerConfig,
    tuning: TuningConfig,
    device: Device,
    actor: Owned<ActorNet>,
    actor_target: Owned<ActorNet>,
    critics: Vec<Owned<CriticNet>>,
    critic_targets: Vec<Owned<CriticNet>>,
    actor_opt: Adam,
    critic_opts: Vec<Adam>,
    actor_sync: Target,
    critic_sync: Vec<Target>,
    spec: NetSpec,
}

impl TchTd3 {
    /// Fresh networks (initialised from tch's global seed: call
    /// `tch::manual_seed` first), targets equal to their sources, at the
    /// paper's tuning until [`Learner::retune`] gives a run's.
    pub fn new(learner: LearnerConfig, spec: NetSpec, device: Device) -> Self {
        let tuning = TuningConfig::default();
        let actor_src = actor(device, spec);
        let actor_target = actor(device, spec);
        // Both critics, then both targets (the order fixes the initial
        // weights drawn from one seed).
        let critics: Vec<_> = (0..CRITICS).map(|_| critic(device, spec)).collect();
        let critic_targets: Vec<_> = (0..CRITICS).map(|_| critic(device, spec)).collect();
        let adam = AdamParams::default();
        let actor_opt = Adam::new(&actor_src.vs, tuning.actor_lr, adam);
        let critic_opts =
            critics.iter().enumerate().map(|(k, c)| Adam::new(&c.vs, learner.critic_lr(k), adam)).collect();
        // θ_Q'k = θ_Qk, θ_μ' = θ_μ (§3.5).
        let actor_sync = Target::of(&actor_target.vs, &actor_src.vs);
        let critic_sync = critic_targets.iter().zip(&critics).map(|(t, c)| Target::of(&t.vs, &c.vs)).collect();
        Self {
            learner,
            tuning,
            device,
            actor: actor_src,
            actor_target,
            critics,
            critic_targets,
            actor_opt,
            critic_opts,
            actor_sync,
            critic_sync,
            spec,
        }
    }

    pub fn device(&self) -> Device {
        self.device
    }

    /// μ(s) for a batch (no gradient), normalised.
    pub fn act_batch(&self, grid: &Tensor, s_b: &Tensor) -> Tensor {
        tch::no_grad(|| self.actor.net.forward(grid, s_b))
    }
}

/// TD3's two critics (§3.5: clipped double Q).
const CRITICS: usize = 2;

/// The networks of a checkpoint, without the optimiser states.
pub const NETWORK_FILES: [&str; 6] =
    [ACTOR_FILE, ACTOR_TARGET_FILE, "critic1.ot", "critic2.ot", "critic1_target.ot", "critic2_target.ot"];

const ACTOR_TARGET_FILE: &str = "actor_target.ot";
const ADAM_ACTOR_FILE: &str = "adam_actor.ot";

fn critic_file(k: usize) -> String {
    format!("critic{}.ot", k + 1)
}

fn critic_target_file(k: usize) -> String {
    format!("critic{}_target.ot", k + 1)
}

fn adam_critic_file(k: usize) -> String {
    format!("adam_critic{}.ot", k + 1)
}

/// [`NETWORK_FILES`] as the order the networks are saved in: the actor
/// and its target, the critics, then their targets.
fn network_files() -> Vec<String> {
    let mut files = vec![ACTOR_FILE.to_string(), ACTOR_TARGET_FILE.to_string()];
    files.extend((0..CRITICS).map(critic_file));
    files.extend((0..CRITICS).map(critic_target_file));
    files
}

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
        let sigma = self.learner.target_noise_std_nm / self.spec.max_torque_nm;
        let eps = rows_tensor(noise, 1, self.device) * sigma;
        let (gamma, c) = (self.learner.gamma, self.learner.target_noise_clip_nm / self.spec.max_torque_nm);

        // Eq. (5): the target, with target policy smoothing and clipped double Q.
        let y = tch::no_grad(|| {
            let a2 = (self.actor_target.net.forward(&t.s2_a, &t.s2_b) + eps.clamp(-c, c)).clamp(-1.0, 1.0);
            &t.r + (1.0 - &t.done) * gamma * min_q(&self.critic_targets, &t.s2_a, &t.s2_b, &a2)
        });

        // Eq. (4): each critic regresses onto y.
        let (critic_loss, mean_q) = regress_critics(&self.critics, &mut self.critic_opts, &t, &y);

        let mut actor_loss = None;
        if update_actor {
            // Eq. (6): ∇_θμ J ≈ (1/K) Σ ∇_a min_k Q_k(s, a)|_{a=μ(s)} ∇_θμ μ(s).
            // The critics' weights are held fixed: only the actor gets gradients.
            let critics = &self.critics;
            let (actor, opt) = (&self.actor, &mut self.actor_opt);
            let bc_alpha = self.tuning.bc_alpha;
            let frozen: Vec<_> = critics.iter().map(|c| &c.vs).collect();
            let loss = with_frozen(&frozen, || {
                let mu = actor.net.forward(&t.s_a, &t.s_b);
                let q = min_q(critics, &t.s_a, &t.s_b, &mu);
                let loss = if bc_alpha > 0.0 {
                    // TD3+BC: λ = α / mean|Q| (no gradient through λ).
                    let lambda = bc_alpha / (q.abs().mean(None).detach().double_value(&[]) + 1e-6);
                    // The actor's own actions only: pulled toward a
                    // demonstrator's too, the actor collapsed
                    // (docs/training.md, "Deviations").
                    // On the device: no host read beside λ's.
                    let own_n = t.own.sum(tch::Kind::Float).clamp_min(1.0);
                    let anchor = ((&mu - &t.a).square() * &t.own).sum(tch::Kind::Float) / own_n;
                    -q.mean(None) * lambda + anchor
                } else {
                    -q.mean(None)
                };
                opt.minimize(&loss);
                loss.double_value(&[]) as f32
            });
            actor_loss = Some(loss);
            // Eqs. (7)–(8): soft target updates.
            let tau = self.tuning.tau;
            self.actor_sync.soft_update(tau);
            for s in self.critic_sync.iter_mut() {
                s.soft_update(tau);
            }
        }
        UpdateStats { critic_loss, actor_loss, mean_q }
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.tuning = *tuning;
        self.actor_opt.set_lr(tuning.actor_lr);
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let files = network_files();
        let nets = [&self.actor, &self.actor_target]
            .into_iter()
            .map(|a| &a.vs)
            .chain(self.critics.iter().chain(&self.critic_targets).map(|c| &c.vs));
        let stores: Vec<_> = nets.zip(files.iter().map(String::as_str)).collect();
        let opt_files: Vec<_> = (0..self.critics.len()).map(adam_critic_file).collect();
        let mut opts = vec![(&self.actor_opt, ADAM_ACTOR_FILE)];
        opts.extend(self.critic_opts.iter().zip(opt_files.iter().map(String::as_str)));
        save_stores(dir, &stores, &opts)
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        // The networks, then the optimisers.
        self.load_networks(dir)?;
        let opt_files: Vec<_> = (0..self.critic_opts.len()).map(adam_critic_file).collect();
        let mut opts = vec![(&mut self.actor_opt, ADAM_ACTOR_FILE)];
        opts.extend(self.critic_opts.iter_mut().zip(opt_files.iter().map(String::as_str)));
        load_stores(dir, &mut [], &mut opts)
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Ok(self.actor.net.weights())
    }
}

impl TchTd3 {
    /// Every network from the checkpoint directory `dir`, in place (the
    /// soft-update pairs still point at the same tensors).
    fn load_networks(&mut self, dir: &Path) -> Result<(), TrainError> {
        let files = network_files();
        let nets = [&mut self.actor, &mut self.actor_target]
            .into_iter()
            .map(|a| &mut a.vs)
            .chain(self.critics.iter_mut().chain(self.critic_targets.iter_mut()).map(|c| &mut c.vs));
        let mut stores: Vec<_> = nets.zip(files.iter().map(String::as_str)).collect();
        load_stores(dir, &mut stores, &mut [])
    }
}

/// min_k Q_k(s, a) over the critics (clipped double Q).
fn min_q(critics: &[Owned<CriticNet>], s_a: &Tensor, s_b: &Tensor, a: &Tensor) -> Tensor {
    let mut q = critics[0].net.forward(s_a, s_b, a);
    for c in &critics[1..] {
        q = q.minimum(&c.net.forward(s_a, s_b, a));
    }
    q
}

/// Loads only the actor of a checkpoint directory (for export).
pub fn load_actor(dir: &Path, spec: NetSpec) -> Result<ActorWeights, TrainError> {
    let mut a = actor(Device::Cpu, spec);
    let path = dir.join(ACTOR_FILE);
    a.vs.load(&path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    Ok(a.net.weights())
}

/// The actor's output on raw inputs, as the exported graph computes it
/// (tanh × max torque), for checking an export.
pub fn actor_torque_nm(weights_dir: &Path, spec: NetSpec, grid: &[f32], s_b: &[f32]) -> Result<Vec<f32>, TrainError> {
    let mut a = actor(Device::Cpu, spec);
    let path = weights_dir.join(ACTOR_FILE);
    a.vs.load(&path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    let out =
        tch::no_grad(|| a.net.forward(&grid_tensor(grid, Device::Cpu), &rows_tensor(s_b, STATE_LEN, Device::Cpu)))
            * spec.max_torque_nm;
    Vec::<f32>::try_from(&out.flatten(0, -1)).map_err(|e| TrainError::Backend(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_and_the_actor_take_the_smaller_of_the_two_critics() {
        tch::manual_seed(4);
        let l = TchTd3::new(LearnerConfig::default(), NetSpec::default(), Device::Cpu);
        let g = Tensor::rand([16, 1, 41, 41], (tch::Kind::Float, Device::Cpu));
        let s = Tensor::randn([16, STATE_LEN as i64], (tch::Kind::Float, Device::Cpu));
        let a = Tensor::rand([16, 1], (tch::Kind::Float, Device::Cpu)) * 2.0 - 1.0;
        let (q1, q2) = (l.critics[0].net.forward(&g, &s, &a), l.critics[1].net.forward(&g, &s, &a));
        assert!(min_q(&l.critics, &g, &s, &a).equal(&q1.minimum(&q2)));
        // Two fresh critics disagree, so the minimum is not one of them alone.
        assert!(!q1.equal(&q2), "two fresh critics gave the same Q");
    }
}
