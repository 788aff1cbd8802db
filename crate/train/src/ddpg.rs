//! DDPG (Lillicrap et al.; §5.4's comparison) on sttw-nn's networks
//! behind the [`Learner`] trait: one critic at `learner.critic1_lr`, no
//! target smoothing, no delay.

use crate::backend::{Learner, UpdateStats};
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
use sttw_nn::ddpg::{Ddpg, DdpgParams};
use sttw_nn::{Activations, AdamConfig, Grids, NetShape, TwoBranchNet};

/// The learner's name in its checkpoint header.
const LEARNER: &str = "ddpg";

/// DDPG on sttw-nn.
#[derive(Debug)]
pub struct DdpgLearner {
    spec: NetSpec,
    shape: NetShape,
    ddpg: Ddpg,
    /// The mini-batch size the update's buffers are for.
    batch: usize,
    /// Batch-1 buffers for [`Learner::act`] (behind `&self`).
    one: RefCell<(Grids, Activations)>,
}

impl DdpgLearner {
    /// Fresh networks drawn from `seed` (actor, its target, critic, its
    /// target), targets equal to their sources, at the paper's tuning
    /// until [`Learner::retune`].
    pub fn new(learner: LearnerConfig, spec: NetSpec, seed: u64) -> Result<Self, TrainError> {
        let shape = net_shape(&spec)?;
        let tuning = TuningConfig::default();
        let params = DdpgParams {
            gamma: learner.gamma,
            tau: tuning.tau,
            actor_lr: tuning.actor_lr,
            critic_lr: learner.critic1_lr,
            adam: AdamConfig::default(),
        };
        let batch = learner.batch_size.max(1);
        let ddpg = Ddpg::new(params, shape, batch, &mut ChaCha8Rng::seed_from_u64(seed));
        let layout = &ddpg.actor.layout;
        let one = RefCell::new((Grids::new(layout, 1), Activations::new(layout, 1)));
        Ok(Self { spec, shape, ddpg, batch, one })
    }

    pub fn inner(&self) -> &Ddpg {
        &self.ddpg
    }

    pub fn inner_mut(&mut self) -> &mut Ddpg {
        &mut self.ddpg
    }

    /// Rebuilds the update's buffers for mini-batches of `k`, keeping
    /// networks and optimisers.
    fn fit_batch(&mut self, k: usize) {
        if self.batch == k {
            return;
        }
        let old = &self.ddpg;
        let mut fresh = Ddpg::new(old.params, self.shape, k, &mut ChaCha8Rng::seed_from_u64(0));
        fresh.actor = old.actor.clone();
        fresh.actor_target = old.actor_target.clone();
        fresh.critic = old.critic.clone();
        fresh.critic_target = old.critic_target.clone();
        fresh.actor_opt = old.actor_opt.clone();
        fresh.critic_opt = old.critic_opt.clone();
        self.ddpg = fresh;
        self.batch = k;
    }
}

fn nets(d: &Ddpg) -> [(&'static str, &TwoBranchNet); 4] {
    [
        ("actor", &d.actor),
        ("actor_target", &d.actor_target),
        ("critic1", &d.critic),
        ("critic1_target", &d.critic_target),
    ]
}

fn opts(d: &Ddpg) -> [(&'static str, &sttw_nn::Adam, &TwoBranchNet); 2] {
    [("adam_actor", &d.actor_opt, &d.actor), ("adam_critic1", &d.critic_opt, &d.critic)]
}

impl Learner for DdpgLearner {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        let mut one = self.one.borrow_mut();
        let (g, a) = &mut *one;
        g.set(grid);
        a.inputs(s_b, &[]);
        self.ddpg.actor.infer(a, g);
        a.out[0].tanh()
    }

    fn update(&mut self, batch: &Batch, _noise: &[f32], update_actor: bool) -> UpdateStats {
        self.fit_batch(batch.len);
        let b = batch_ref(batch);
        to_stats(self.ddpg.update(&b, update_actor))
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.ddpg.params.tau = tuning.tau;
        self.ddpg.params.actor_lr = tuning.actor_lr;
        self.ddpg.actor_opt.lr = tuning.actor_lr;
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let mut w = Writer::new(dir, LEARNER);
        for (name, net) in nets(&self.ddpg) {
            w.set(name, &net.params, net_tensors(&net.layout))?;
        }
        for (name, opt, net) in opts(&self.ddpg) {
            w.set(name, &adam_values(opt), adam_tensors(&net.layout))?;
            w.steps(name, opt.steps);
        }
        w.finish()
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        let r = Reader::open(dir, LEARNER)?;
        let net_values = nets(&self.ddpg)
            .map(|(name, net)| r.set(name, &net_tensors(&net.layout)))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let opt_values = opts(&self.ddpg)
            .map(|(name, _, net)| Ok::<_, TrainError>((r.set(name, &adam_tensors(&net.layout))?, r.steps(name)?)))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let d = &mut self.ddpg;
        for (net, values) in
            [&mut d.actor, &mut d.actor_target, &mut d.critic, &mut d.critic_target].into_iter().zip(&net_values)
        {
            net.params.copy_from_slice(values);
        }
        for (opt, (values, steps)) in [&mut d.actor_opt, &mut d.critic_opt].into_iter().zip(opt_values) {
            let n = opt.m.len();
            opt.m.copy_from_slice(&values[..n]);
            opt.v.copy_from_slice(&values[n..]);
            opt.steps = steps;
        }
        Ok(())
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Ok(actor_weights_of(&self.ddpg.actor, self.spec, 0))
    }
}
