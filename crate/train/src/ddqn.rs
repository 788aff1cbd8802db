//! Double DQN (van Hasselt et al., the paper's ref. 14) over §5.4's 11
//! steering torques (−10 … 10 N m every 2 N m), on the critic's network
//! with one Q value per action. The online network picks the next action,
//! the target network values it: y = r + γ·(1 − done)·Q'(s', argmax_a Q(s', a));
//! the loss is the squared error on the taken action's Q; the target
//! follows with τ. Exploration is ε-greedy with a linear ε schedule.
//! Actions are stored normalised like the continuous agents' (−1 … 1 in
//! steps of 0.2), so the replay buffer is shared.

use super::actor_critic::{load_stores, save_stores, BatchTensors, Owned, Target};
use super::adam::{Adam, AdamParams};
use super::algo::AlgoConfig;
use super::backend::{ExploreDraw, Learner, UpdateStats};
use super::net_spec::{ActorWeights, NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::tch_nets::{grid_tensor, rows_tensor, QValuesNet};
use super::train_config::{LearnerConfig, TuningConfig};
use super::TrainError;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;
use tch::{Device, Kind};

const FILES: [&str; 3] = ["q.ot", "q_target.ot", "adam_q.ot"];

#[derive(Debug)]
pub struct TchDdqn {
    learner: LearnerConfig,
    /// `learner.algo` with at least two actions.
    extra: AlgoConfig,
    tuning: TuningConfig,
    device: Device,
    q: Owned<QValuesNet>,
    q_target: Owned<QValuesNet>,
    opt: Adam,
    sync: Target,
}

impl TchDdqn {
    /// A fresh Q network of `learner.algo`'s actions, at the paper's tuning
    /// until [`Learner::retune`].
    pub fn new(learner: LearnerConfig, spec: NetSpec, device: Device) -> Self {
        let extra = learner.algo;
        let n = extra.ddqn_actions.max(2);
        let q = Owned::build(device, |p| QValuesNet::new(p, spec, n));
        let q_target = Owned::build(device, |p| QValuesNet::new(p, spec, n));
        let opt = Adam::new(&q.vs, learner.critic1_lr, AdamParams::default());
        let sync = Target::of(&q_target.vs, &q.vs);
        let extra = AlgoConfig { ddqn_actions: n, ..extra };
        Self { learner, extra, tuning: TuningConfig::default(), device, q, q_target, opt, sync }
    }

    fn n(&self) -> usize {
        self.extra.ddqn_actions
    }

    /// Normalised action of index `i`.
    pub fn action_of(&self, i: usize) -> f32 {
        -1.0 + 2.0 * i as f32 / (self.n() - 1) as f32
    }

    /// Index of the discrete action nearest the normalised `a`.
    pub fn index_of(&self, a: f32) -> usize {
        (((a.clamp(-1.0, 1.0) + 1.0) / 2.0 * (self.n() - 1) as f32).round() as usize).min(self.n() - 1)
    }

    /// ε after `steps` environment steps.
    pub fn epsilon(&self, steps: u64) -> f64 {
        let e = &self.extra;
        let f = (steps as f64 / e.ddqn_epsilon_decay_steps.max(1) as f64).min(1.0);
        e.ddqn_epsilon_start + (e.ddqn_epsilon_end - e.ddqn_epsilon_start) * f
    }

    fn greedy(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> usize {
        let (g, s) = (grid_tensor(grid, self.device), rows_tensor(s_b, STATE_LEN, self.device));
        tch::no_grad(|| self.q.net.forward(&g, &s).argmax(1, false)).int64_value(&[0]).max(0) as usize
    }
}

impl Learner for TchDdqn {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        self.action_of(self.greedy(grid, s_b))
    }

    fn explore(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN], draw: &ExploreDraw) -> f32 {
        let eps = self.epsilon(draw.total_steps);
        if draw.u < eps {
            // u/ε is uniform on [0, 1) given u < ε: a uniform action index.
            let i = ((draw.u / eps) * self.n() as f64) as usize;
            self.action_of(i.min(self.n() - 1))
        } else {
            self.act(grid, s_b)
        }
    }

    fn project(&self, action: f32) -> f32 {
        self.action_of(self.index_of(action))
    }

    fn update(&mut self, batch: &Batch, _noise: &[f32], _update_actor: bool) -> UpdateStats {
        let t = BatchTensors::of(batch, self.device);
        let n1 = (self.n() - 1) as f64;
        let idx = ((&t.a + 1.0) * (n1 / 2.0)).round().clamp(0.0, n1).to_kind(Kind::Int64);
        let y = tch::no_grad(|| {
            let best = self.q.net.forward(&t.s2_a, &t.s2_b).argmax(1, true);
            let q2 = self.q_target.net.forward(&t.s2_a, &t.s2_b).gather(1, &best, false);
            &t.r + (1.0 - &t.done) * self.learner.gamma * q2
        });
        let q = self.q.net.forward(&t.s_a, &t.s_b).gather(1, &idx, false);
        let loss = (&y - &q).square().mean(None);
        self.opt.minimize(&loss);
        self.sync.soft_update(self.tuning.tau);
        UpdateStats {
            critic_loss: loss.double_value(&[]) as f32,
            actor_loss: None,
            mean_q: q.mean(None).double_value(&[]) as f32,
        }
    }

    fn retune(&mut self, tuning: &TuningConfig) {
        self.tuning = *tuning;
    }

    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        save_stores(dir, &[(&self.q.vs, FILES[0]), (&self.q_target.vs, FILES[1])], &[(&self.opt, FILES[2])])
    }

    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        load_stores(
            dir,
            &mut [(&mut self.q.vs, FILES[0]), (&mut self.q_target.vs, FILES[1])],
            &mut [(&mut self.opt, FILES[2])],
        )
    }

    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        Err(TrainError::Backend("DDQN is value-based: it has no actor to export (evaluate it inside training)".into()))
    }
}
