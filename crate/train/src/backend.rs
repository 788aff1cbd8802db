//! The boundary between the training loop and the DL library: the loop
//! (episodes, replay, noise, logs, checkpoints) talks to a [`Learner`];
//! only its implementations ([`super::td3`], [`super::ddpg`],
//! [`super::sac`], [`super::ddqn`]) touch tensors. A burn (or any other)
//! backend implements this trait and nothing else changes.

use super::net_spec::{ActorWeights, STATE_LEN};
use super::replay_buffer::Batch;
use super::TrainError;
use std::path::Path;
use sttw_core::env::observation::GRID_LEN;

/// What one gradient update reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateStats {
    /// The critics' mean loss (eq. 4; DDQN: its Q network's).
    pub critic_loss: f32,
    /// The actor's loss, when the actor was updated this time.
    pub actor_loss: Option<f32>,
    /// Mean Q_1(s, a) over the mini-batch.
    pub mean_q: f32,
}

/// The random numbers the trainer drew (from its one seeded stream) for one
/// exploratory action; each algorithm uses the ones it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExploreDraw {
    /// A standard normal.
    pub z: f64,
    /// A uniform in [0, 1).
    pub u: f64,
    /// The Gaussian exploration std of this step, normalised action units.
    pub noise_std: f64,
    /// Environment steps so far (for an algorithm's own schedule).
    pub total_steps: u64,
}

/// A learning agent with normalised actions in [−1, 1].
pub trait Learner {
    /// The deterministic policy (what evaluation and export use).
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32;

    /// The exploratory action; by default the deterministic one plus the
    /// trainer's decaying Gaussian noise (TD3, DDPG; §4.3).
    fn explore(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN], draw: &ExploreDraw) -> f32 {
        (self.act(grid, s_b) + (draw.z * draw.noise_std) as f32).clamp(-1.0, 1.0)
    }

    /// The action the environment gets for a warm-up draw (DDQN snaps it to
    /// its discrete set; the others take it as is).
    fn project(&self, action: f32) -> f32 {
        action
    }

    /// Standard normals the trainer draws per mini-batch sample for one
    /// update (TD3: target smoothing; SAC: two policy samples).
    fn noise_per_sample(&self) -> usize {
        0
    }

    /// One gradient update; `noise` holds `noise_per_sample()` raw N(0, 1)
    /// draws per sample (sample-major), so a resumed run draws the same
    /// numbers; `update_actor` follows the policy delay.
    fn update(&mut self, batch: &Batch, noise: &[f32], update_actor: bool) -> UpdateStats;

    /// Changes τ of the soft target updates (a resumed run may use another).
    fn set_tau(&mut self, tau: f64);

    /// Changes the actor's learning rate (a resumed run may use another);
    /// algorithms without a separate actor ignore it.
    fn set_actor_lr(&mut self, _lr: f64) {}

    /// Changes the TD3+BC weight ([`super::Td3Config::bc_alpha`]);
    /// algorithms without it ignore it.
    fn set_bc_alpha(&mut self, _alpha: f64) {}

    /// Writes networks and optimiser states into the directory `dir`.
    fn save(&self, dir: &Path) -> Result<(), TrainError>;

    /// Reads what [`save`](Self::save) wrote.
    fn load(&mut self, dir: &Path) -> Result<(), TrainError>;

    /// The actor's weights, for export (an error for a value-based agent).
    fn actor_weights(&self) -> Result<ActorWeights, TrainError>;

    /// Sets actor and target actor to `w` (a run started from an exported
    /// actor, `sttw train --init-actor`). Only deterministic actors of the
    /// exported structure can take it: an error for the others.
    fn init_actor(&mut self, _w: &ActorWeights) -> Result<(), TrainError> {
        Err(TrainError::Backend("this algorithm cannot start from an exported actor (only TD3 can)".into()))
    }

    /// While frozen, updates train the critics and move the targets but
    /// leave the actor as it is: critics learned from scratch under a
    /// given actor must first learn its values before their gradient may
    /// change it. Algorithms without the option ignore it.
    fn set_actor_frozen(&mut self, _frozen: bool) {}
}

impl<T: Learner + ?Sized> Learner for Box<T> {
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32 {
        (**self).act(grid, s_b)
    }
    fn explore(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN], draw: &ExploreDraw) -> f32 {
        (**self).explore(grid, s_b, draw)
    }
    fn project(&self, action: f32) -> f32 {
        (**self).project(action)
    }
    fn noise_per_sample(&self) -> usize {
        (**self).noise_per_sample()
    }
    fn update(&mut self, batch: &Batch, noise: &[f32], update_actor: bool) -> UpdateStats {
        (**self).update(batch, noise, update_actor)
    }
    fn set_tau(&mut self, tau: f64) {
        (**self).set_tau(tau)
    }
    fn set_actor_lr(&mut self, lr: f64) {
        (**self).set_actor_lr(lr)
    }
    fn set_bc_alpha(&mut self, alpha: f64) {
        (**self).set_bc_alpha(alpha)
    }
    fn save(&self, dir: &Path) -> Result<(), TrainError> {
        (**self).save(dir)
    }
    fn load(&mut self, dir: &Path) -> Result<(), TrainError> {
        (**self).load(dir)
    }
    fn actor_weights(&self) -> Result<ActorWeights, TrainError> {
        (**self).actor_weights()
    }
    fn init_actor(&mut self, w: &ActorWeights) -> Result<(), TrainError> {
        (**self).init_actor(w)
    }
    fn set_actor_frozen(&mut self, frozen: bool) {
        (**self).set_actor_frozen(frozen)
    }
}
