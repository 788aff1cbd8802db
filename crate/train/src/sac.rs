//! Soft actor-critic (Haarnoja et al.; §5.4's comparison) on sttw-nn's
//! networks behind the [`Learner`] trait: a learned temperature
//! (`learner.algo`'s settings), a tanh-squashed Gaussian policy.

use crate::backend::{ExploreDraw, Learner, UpdateStats};
use crate::learners::batch_ref;
use crate::learners::{actor_weights_of, net_shape, to_stats};
use crate::net_files::{adam_tensors, adam_values, net_tensors, Reader, Writer};
use crate::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use crate::replay_buffer::Batch;
use crate::train_config::{LearnerConfig, TuningConfig};
use crate::TrainError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::cell::RefCell;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;
use sttw_nn::sac::{Sac, SacParams, MIN_STD};
use sttw_nn::{Activations, AdamConfig, Grids, NetShape, TwoBranchNet};

/// The learner's name in its checkpoint header.
const LEARNER: &str = "sac";

/// Above this, softplus(x) is x (PyTorch's threshold).
const SOFTPLUS_THRESHOLD: f32 = 20.0;

/// SAC on sttw-nn.
#[derive(Debug)]
pub struct SacLearner {
    spec: NetSpec,
    shape: NetShape,
    sac: Sac,
    /// The mini-batch size the update's buffers are for.
    batch: usize,
    /// Batch-1 buffers for [`Learner::act`] (behind `&self`).
    one: RefCell<(Grids, Activations)>,
}

impl SacLearner {
    /// Fresh networks drawn from `seed` (actor, both critics, both
    /// targets, set equal), log α = ln `learner.algo.sac_init_alpha`, at
    /// the paper's tuning until [`Learner::retune`].
    pub fn new(learner: LearnerConfig, spec: NetSpec, seed: u64) -> Result<Self, TrainError> {
        let shape = net_shape(&spec)?;
        let (tuning, extra) = (TuningConfig::default(), learner.algo);
        let params = SacParams {
            gamma: learner.gamma,
            tau: tuning.tau,
            actor_lr: tuning.actor_lr,
            critic_lrs: [learner.critic1_lr, learner.critic2_lr],
            init_alpha: extra.sac_init_alpha,
            alpha_lr: extra.sac_alpha_lr,
            target_entropy: extra.sac_target_entropy,
            adam: AdamConfig::default(),
        };
        let batch = learner.batch_size.max(1);
        let sac = Sac::new(params, shape, batch, &mut ChaCha8Rng::seed_from_u64(seed));
        let layout = &sac.actor.layout;
        let one = RefCell::new((Grids::new(layout, 1), Activations::new(layout, 1)));
        Ok(Self { spec, shape, sac, batch, one })
    }

    pub fn inner(&self) -> &Sac {
        &self.sac
    }

    pub fn inner_mut(&mut self) -> &mut Sac {
        &mut self.sac
    }

    /// FC4's (mean, std) for one state (std = softplus(raw) + floor).
    fn mean_std(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> (f32, f32) {
        let mut one = self.one.borrow_mut();
        let (g, a) = &mut *one;
        g.set(grid);
        a.inputs(s_b, &[]);
        self.sac.actor.infer(a, g);
        let raw = a.out[1];
        let softplus = if raw > SOFTPLUS_THRESHOLD { raw } else { raw.exp().ln_1p() };
        (a.out[0], softplus + MIN_STD)
    }

    fn fit_batch(&mut self, k: usize) {
        if self.batch == k {
            return;
        }
        let old = &self.sac;
        let mut fresh = Sac::new(old.params, self.shape, k, &mut ChaCha8Rng::seed_from_u64(0));
        fresh.actor = old.actor.clone();
        fresh.critics = old.critics.clone();
        fresh.critic_targets = old.critic_targets.clone();
        fresh.log_alpha = old.log_alpha.clone();
        fresh.actor_opt = old.actor_opt.clone();
        fresh.critic_opts = old.critic_opts.clone();
        fresh.alpha_opt = old.alpha_opt.clone();
        self.sac = fresh;
        self.batch = k;
    }
}

fn nets(s: &Sac) -> [(&'static str, &TwoBranchNet); 5] {
    [
        ("actor", &s.actor),
        ("critic1", &s.critics[0]),
        ("critic2", &s.critics[1]),
        ("critic1_target", &s.critic_targets[0]),
        ("critic2_target", &s.critic_targets[1]),
    ]
}

fn opts(s: &Sac) -> [(&'static str, &sttw_nn::Adam, &TwoBranchNet); 3] {
    [
        ("adam_actor", &s.actor_opt, &s.actor),
        ("adam_critic1", &s.critic_opts[0], &s.critics[0]),
        ("adam_critic2", &s.critic_opts[1], &s.critics[1]),
    ]
}

/// log α's one value, and its Adam moments'.
fn alpha_tensors() -> Vec<(String, Vec<usize>)> {
    vec![("log_alpha".to_string(), vec![1])]
}

fn alpha_adam_tensors() -> Vec<(String, Vec<usize>)> {
    vec![("m.log_alpha".to_string(), vec![1]), ("v.log_alpha".to_string(), vec![1])]
}

impl Learner for SacLearner {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        self.mean_std(grid, s_b).0.tanh()
    }

    fn explore(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN], draw: &ExploreDraw) -> f32 {
        let (mean, std) = self.mean_std(grid, s_b);
        (mean + std * draw.z as f32).tanh()
    }

    fn noise_per_sample(&self) -> usize {
        2
    }

    fn update(&mut self, batch: &Batch, noise: &[f32], update_actor: bool) -> UpdateStats {
        self.fit_batch(batch.len);
        let b = batch_ref(batch);
        to_stats(self.sac.update(&b, noise, update_actor))
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.sac.params.tau = tuning.tau;
        self.sac.params.actor_lr = tuning.actor_lr;
        self.sac.actor_opt.lr = tuning.actor_lr;
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let s = &self.sac;
        let mut w = Writer::new(dir, LEARNER);
        for (name, net) in nets(s) {
            w.set(name, &net.params, net_tensors(&net.layout))?;
        }
        for (name, opt, net) in opts(s) {
            w.set(name, &adam_values(opt), adam_tensors(&net.layout))?;
            w.steps(name, opt.steps);
        }
        w.set("log_alpha", &s.log_alpha, alpha_tensors())?;
        w.set("adam_alpha", &adam_values(&s.alpha_opt), alpha_adam_tensors())?;
        w.steps("adam_alpha", s.alpha_opt.steps);
        w.finish()
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        let r = Reader::open(dir, LEARNER)?;
        let net_values = nets(&self.sac)
            .map(|(name, net)| r.set(name, &net_tensors(&net.layout)))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let opt_values = opts(&self.sac)
            .map(|(name, _, net)| Ok::<_, TrainError>((r.set(name, &adam_tensors(&net.layout))?, r.steps(name)?)))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let log_alpha = r.set("log_alpha", &alpha_tensors())?;
        let alpha_adam = r.set("adam_alpha", &alpha_adam_tensors())?;
        let alpha_steps = r.steps("adam_alpha")?;
        let s = &mut self.sac;
        let [c1, c2] = &mut s.critics;
        let [t1, t2] = &mut s.critic_targets;
        for (net, values) in [&mut s.actor, c1, c2, t1, t2].into_iter().zip(&net_values) {
            net.params.copy_from_slice(values);
        }
        let [o1, o2] = &mut s.critic_opts;
        for (opt, (values, steps)) in [&mut s.actor_opt, o1, o2].into_iter().zip(opt_values) {
            let n = opt.m.len();
            opt.m.copy_from_slice(&values[..n]);
            opt.v.copy_from_slice(&values[n..]);
            opt.steps = steps;
        }
        s.log_alpha.copy_from_slice(&log_alpha);
        s.alpha_opt.m.copy_from_slice(&alpha_adam[..1]);
        s.alpha_opt.v.copy_from_slice(&alpha_adam[1..]);
        s.alpha_opt.steps = alpha_steps;
        Ok(())
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        // The exported graph is tanh of the mean: FC4's first row.
        Ok(actor_weights_of(&self.sac.actor, self.spec, 0))
    }
}
