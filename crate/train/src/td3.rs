//! TD3 (§3.5, eqs. 4–8) on sttw-nn's hand-written networks behind the
//! [`Learner`] trait: the paper's hyperparameters, target smoothing and
//! delayed actor (compared with PyTorch weight by weight in
//! crate/py/tests/test_learner_reference.py).

use crate::backend::{Learner, UpdateStats};
use crate::learners::batch_ref;
use crate::learners::{actor_weights_of, net_shape, to_stats};
use crate::net_files::{adam_tensors, adam_values, net_tensors, Reader, Writer};
use crate::net_spec::{ActorWeights, Dense, NetSpec, STATE_LEN};
use crate::replay_buffer::Batch;
use crate::train_config::{LearnerConfig, TuningConfig};
use crate::TrainError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;
use sttw_nn::td3::{Td3, Td3Params};
use sttw_nn::{AdamConfig, NetShape, Tensor};

/// The learner's name in its checkpoint header.
const LEARNER: &str = "td3";

/// TD3 on sttw-nn.
#[derive(Debug)]
pub struct Td3Learner {
    learner: LearnerConfig,
    spec: NetSpec,
    shape: NetShape,
    td3: Td3,
    /// The mini-batch size the update's buffers are for.
    batch: usize,
}

/// sttw-nn's TD3 parameters from a run's learner settings and tuning,
/// torques normalised by the spec's bound.
pub fn td3_params(learner: &LearnerConfig, tuning: &TuningConfig, spec: &NetSpec) -> Td3Params {
    Td3Params {
        gamma: learner.gamma,
        tau: tuning.tau,
        actor_lr: tuning.actor_lr,
        critic_lrs: [learner.critic_lr(0), learner.critic_lr(1)],
        policy_delay: learner.policy_delay,
        target_noise_std: learner.target_noise_std_nm / spec.max_torque_nm,
        target_noise_clip: learner.target_noise_clip_nm / spec.max_torque_nm,
        bc_alpha: tuning.bc_alpha,
        adam: AdamConfig::default(),
    }
}

impl Td3Learner {
    /// Fresh networks drawn from `seed`, targets equal to their sources,
    /// at the paper's tuning until [`Learner::retune`] gives a run's. A
    /// spec the hand-written layers do not implement is refused, naming
    /// the field.
    pub fn new(learner: LearnerConfig, spec: NetSpec, seed: u64) -> Result<Self, TrainError> {
        let shape = net_shape(&spec)?;
        let params = td3_params(&learner, &TuningConfig::default(), &spec);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let batch = learner.batch_size.max(1);
        let td3 = Td3::new(params, shape, batch, &mut rng);
        Ok(Self { learner, spec, shape, td3, batch })
    }

    /// The networks and optimisers (for tests and tools that copy
    /// weights in or out).
    pub fn inner(&self) -> &Td3 {
        &self.td3
    }

    pub fn inner_mut(&mut self) -> &mut Td3 {
        &mut self.td3
    }

    pub fn learner_config(&self) -> &LearnerConfig {
        &self.learner
    }

    /// The net spec the networks were built for.
    pub fn spec(&self) -> &NetSpec {
        &self.spec
    }

    /// Takes an exported actor's weights (`w`, read by
    /// [`crate::onnx_import::actor_from_onnx`]) as its actor and actor
    /// target: where a fine-tune starts. The actor's optimiser starts
    /// afresh (an `.onnx` keeps no moments). Weights of another net spec
    /// are refused, and nothing changes.
    pub fn set_actor(&mut self, w: &ActorWeights) -> Result<(), TrainError> {
        if w.spec != self.spec {
            return Err(TrainError::Backend(format!(
                "the actor's net spec {:?} is not this learner's {:?}",
                w.spec, self.spec
            )));
        }
        let mut actor = self.td3.actor.clone();
        for (t, d) in actor_tensors(w) {
            actor.set_tensor(t, &d.values).map_err(|e| TrainError::Backend(format!("exported actor: {e}")))?;
        }
        self.td3.actor_target.params.copy_from_slice(&actor.params);
        self.td3.actor = actor;
        self.td3.actor_opt =
            sttw_nn::Adam::new(self.td3.actor.params.len(), self.td3.params.actor_lr, self.td3.params.adam);
        Ok(())
    }

    /// Both critics' parameters, in [`sttw_nn::TwoBranchNet::params`]'
    /// order (what [`crate::critic_file`] stores).
    pub fn critic_params(&self) -> [&[f32]; 2] {
        [&self.td3.critics[0].params, &self.td3.critics[1].params]
    }

    /// Takes `values` (checked by [`crate::critic_file::read`]) as both
    /// critics and their targets; their optimisers start afresh.
    pub fn set_critics(&mut self, values: &[Vec<f32>; 2]) -> Result<(), TrainError> {
        for (k, v) in values.iter().enumerate() {
            let want = self.td3.critics[k].params.len();
            if v.len() != want {
                return Err(TrainError::Critics(format!(
                    "critic {} holds {} values, this learner's {want}",
                    k + 1,
                    v.len()
                )));
            }
        }
        let t = &mut self.td3;
        for (k, v) in values.iter().enumerate().take(2) {
            t.critics[k].params.copy_from_slice(v);
            t.critic_targets[k].params.copy_from_slice(v);
            t.critic_opts[k] = sttw_nn::Adam::new(v.len(), t.params.critic_lrs[k], t.params.adam);
        }
        Ok(())
    }

    /// Keeps the actor as it is while the critics and targets learn
    /// (policy evaluation: a critic fit, or a fine-tune's critic warm-up).
    pub fn set_actor_frozen(&mut self, frozen: bool) {
        self.td3.actor_frozen = frozen;
    }

    /// Rebuilds the update's buffers for mini-batches of `k` (the
    /// networks, targets and optimisers kept): only when a batch of
    /// another size than the last arrives.
    fn fit_batch(&mut self, k: usize) {
        if self.batch == k {
            return;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut fresh = Td3::new(self.td3.params, self.shape, k, &mut rng);
        let old = &self.td3;
        fresh.actor = old.actor.clone();
        fresh.actor_target = old.actor_target.clone();
        fresh.critics = old.critics.clone();
        fresh.critic_targets = old.critic_targets.clone();
        fresh.actor_opt = old.actor_opt.clone();
        fresh.critic_opts = old.critic_opts.clone();
        fresh.actor_frozen = old.actor_frozen;
        fresh.threads = old.threads;
        self.td3 = fresh;
        self.batch = k;
    }
}

/// An exported actor's tensors by the network's names.
fn actor_tensors(w: &ActorWeights) -> [(Tensor, &Dense); 10] {
    [
        (Tensor::ConvW, &w.conv_w),
        (Tensor::ConvB, &w.conv_b),
        (Tensor::Fc1W, &w.fc1_w),
        (Tensor::Fc1B, &w.fc1_b),
        (Tensor::Fc2W, &w.fc2_w),
        (Tensor::Fc2B, &w.fc2_b),
        (Tensor::Fc3W, &w.fc3_w),
        (Tensor::Fc3B, &w.fc3_b),
        (Tensor::Fc4W, &w.fc4_w),
        (Tensor::Fc4B, &w.fc4_b),
    ]
}

/// The six networks' set names in the checkpoint, with each one's net.
fn nets(t: &Td3) -> [(&'static str, &sttw_nn::TwoBranchNet); 6] {
    [
        ("actor", &t.actor),
        ("actor_target", &t.actor_target),
        ("critic1", &t.critics[0]),
        ("critic2", &t.critics[1]),
        ("critic1_target", &t.critic_targets[0]),
        ("critic2_target", &t.critic_targets[1]),
    ]
}

/// The three optimisers' set names, with each one and its net.
fn opts(t: &Td3) -> [(&'static str, &sttw_nn::Adam, &sttw_nn::TwoBranchNet); 3] {
    [
        ("adam_actor", &t.actor_opt, &t.actor),
        ("adam_critic1", &t.critic_opts[0], &t.critics[0]),
        ("adam_critic2", &t.critic_opts[1], &t.critics[1]),
    ]
}

impl Learner for Td3Learner {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        self.td3.act(grid, s_b)
    }

    fn noise_per_sample(&self) -> usize {
        1
    }

    fn update(&mut self, batch: &Batch, noise: &[f32], update_actor: bool) -> UpdateStats {
        self.fit_batch(batch.len);
        let b = batch_ref(batch);
        to_stats(self.td3.update(&b, noise, update_actor))
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.td3.params.tau = tuning.tau;
        self.td3.params.bc_alpha = tuning.bc_alpha;
        self.td3.set_actor_lr(tuning.actor_lr);
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let mut w = Writer::new(dir, LEARNER);
        for (name, net) in nets(&self.td3) {
            w.set(name, &net.params, net_tensors(&net.layout))?;
        }
        for (name, opt, net) in opts(&self.td3) {
            w.set(name, &adam_values(opt), adam_tensors(&net.layout))?;
            w.steps(name, opt.steps);
        }
        w.finish()
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        // Everything read and checked first; the learner changes only
        // when all of it is good.
        let r = Reader::open(dir, LEARNER)?;
        let net_values = nets(&self.td3)
            .map(|(name, net)| r.set(name, &net_tensors(&net.layout)))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let opt_values = opts(&self.td3)
            .map(|(name, _, net)| Ok::<_, TrainError>((r.set(name, &adam_tensors(&net.layout))?, r.steps(name)?)))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let t = &mut self.td3;
        // `nets` order: actor, actor target, critics 1 and 2, their targets.
        let [c1, c2] = &mut t.critics;
        let [t1, t2] = &mut t.critic_targets;
        for (net, values) in [&mut t.actor, &mut t.actor_target, c1, c2, t1, t2].into_iter().zip(&net_values) {
            net.params.copy_from_slice(values);
        }
        let [o1, o2] = &mut t.critic_opts;
        for (opt, (values, steps)) in [&mut t.actor_opt, o1, o2].into_iter().zip(opt_values) {
            let n = opt.m.len();
            opt.m.copy_from_slice(&values[..n]);
            opt.v.copy_from_slice(&values[n..]);
            opt.steps = steps;
        }
        Ok(())
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Ok(actor_weights_of(&self.td3.actor, self.spec, 0))
    }

    fn set_threads(&mut self, threads: usize) {
        self.td3.threads = threads.max(1);
    }
}
