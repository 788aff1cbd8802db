//! Double DQN (van Hasselt et al.; §5.4's comparison) on sttw-nn's
//! networks behind the [`Learner`] trait: 11 discrete torques, an ε-greedy
//! schedule, the double-Q target.

use crate::algo::AlgoConfig;
use crate::backend::{ExploreDraw, Learner, UpdateStats};
use crate::learners::batch_ref;
use crate::learners::{net_shape, to_stats};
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
use sttw_nn::ddqn::{Ddqn, DdqnParams};
use sttw_nn::{Activations, AdamConfig, Grids, NetShape};

/// The learner's name in its checkpoint header.
const LEARNER: &str = "ddqn";

/// DDQN on sttw-nn.
#[derive(Debug)]
pub struct DdqnLearner {
    /// `learner.algo` with at least two actions.
    extra: AlgoConfig,
    shape: NetShape,
    ddqn: Ddqn,
    /// The mini-batch size the update's buffers are for.
    batch: usize,
    /// Batch-1 buffers for [`Learner::act`] (behind `&self`).
    one: RefCell<(Grids, Activations)>,
}

impl DdqnLearner {
    /// A fresh Q network of `learner.algo`'s actions drawn from `seed`
    /// (then its target, set equal), learning at `learner.critic1_lr`, at
    /// the paper's τ until [`Learner::retune`].
    pub fn new(learner: LearnerConfig, spec: NetSpec, seed: u64) -> Result<Self, TrainError> {
        let shape = net_shape(&spec)?;
        let n = learner.algo.ddqn_actions.max(2);
        let extra = AlgoConfig { ddqn_actions: n, ..learner.algo };
        let params = DdqnParams {
            gamma: learner.gamma,
            tau: TuningConfig::default().tau,
            lr: learner.critic1_lr,
            actions: n,
            adam: AdamConfig::default(),
        };
        let batch = learner.batch_size.max(1);
        let ddqn = Ddqn::new(params, shape, batch, &mut ChaCha8Rng::seed_from_u64(seed));
        let layout = &ddqn.q.layout;
        let one = RefCell::new((Grids::new(layout, 1), Activations::new(layout, 1)));
        Ok(Self { extra, shape, ddqn, batch, one })
    }

    pub fn inner(&self) -> &Ddqn {
        &self.ddqn
    }

    pub fn inner_mut(&mut self) -> &mut Ddqn {
        &mut self.ddqn
    }

    fn n(&self) -> usize {
        self.extra.ddqn_actions
    }

    /// ε after `steps` environment steps (linear, then flat).
    pub fn epsilon(&self, steps: u64) -> f64 {
        let e = &self.extra;
        let f = (steps as f64 / e.ddqn_epsilon_decay_steps.max(1) as f64).min(1.0);
        e.ddqn_epsilon_start + (e.ddqn_epsilon_end - e.ddqn_epsilon_start) * f
    }

    /// The first action of the largest Q (PyTorch's `argmax`).
    fn greedy(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> usize {
        let mut one = self.one.borrow_mut();
        let (g, a) = &mut *one;
        g.set(grid);
        a.inputs(s_b, &[]);
        self.ddqn.q.infer(a, g);
        let mut best = 0;
        for (i, &q) in a.out.iter().enumerate() {
            if q > a.out[best] {
                best = i;
            }
        }
        best
    }

    fn fit_batch(&mut self, k: usize) {
        if self.batch == k {
            return;
        }
        let old = &self.ddqn;
        let mut fresh = Ddqn::new(old.params, self.shape, k, &mut ChaCha8Rng::seed_from_u64(0));
        fresh.q = old.q.clone();
        fresh.q_target = old.q_target.clone();
        fresh.opt = old.opt.clone();
        self.ddqn = fresh;
        self.batch = k;
    }
}

impl Learner for DdqnLearner {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        self.ddqn.action_of(self.greedy(grid, s_b))
    }

    fn explore(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN], draw: &ExploreDraw) -> f32 {
        let eps = self.epsilon(draw.total_steps);
        if draw.u < eps {
            // u/ε is uniform on [0, 1) given u < ε: a uniform action index.
            let i = ((draw.u / eps) * self.n() as f64) as usize;
            self.ddqn.action_of(i.min(self.n() - 1))
        } else {
            self.act(grid, s_b)
        }
    }

    fn project(&self, action: f32) -> f32 {
        // The nearest action (half away from zero).
        let n1 = (self.n() - 1) as f32;
        let i = (((action.clamp(-1.0, 1.0) + 1.0) / 2.0 * n1).round() as usize).min(self.n() - 1);
        self.ddqn.action_of(i)
    }

    fn update(&mut self, batch: &Batch, _noise: &[f32], _update_actor: bool) -> UpdateStats {
        self.fit_batch(batch.len);
        let b = batch_ref(batch);
        to_stats(self.ddqn.update(&b))
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.ddqn.params.tau = tuning.tau;
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        let d = &self.ddqn;
        let mut w = Writer::new(dir, LEARNER);
        w.set("q", &d.q.params, net_tensors(&d.q.layout))?;
        w.set("q_target", &d.q_target.params, net_tensors(&d.q_target.layout))?;
        w.set("adam_q", &adam_values(&d.opt), adam_tensors(&d.q.layout))?;
        w.steps("adam_q", d.opt.steps);
        w.finish()
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        let r = Reader::open(dir, LEARNER)?;
        let d = &self.ddqn;
        let q = r.set("q", &net_tensors(&d.q.layout))?;
        let qt = r.set("q_target", &net_tensors(&d.q_target.layout))?;
        let adam = r.set("adam_q", &adam_tensors(&d.q.layout))?;
        let steps = r.steps("adam_q")?;
        let d = &mut self.ddqn;
        d.q.params.copy_from_slice(&q);
        d.q_target.params.copy_from_slice(&qt);
        let n = d.opt.m.len();
        d.opt.m.copy_from_slice(&adam[..n]);
        d.opt.v.copy_from_slice(&adam[n..]);
        d.opt.steps = steps;
        Ok(())
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Err(TrainError::Backend("DDQN is value-based: it has no actor to export (evaluate it inside training)".into()))
    }
}
