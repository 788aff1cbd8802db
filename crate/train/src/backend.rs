//! The boundary between the training loop and the networks: the loop
//! (episodes, replay, noise, logs, checkpoints) talks to a [`Learner`];
//! only its implementations (the [`super::native`] learners on sttw-nn)
//! touch weights. Another implementation implements this trait and
//! nothing else changes.

use super::net_spec::{ActorWeights, STATE_LEN};
use super::replay_buffer::Batch;
use super::train_config::TuningConfig;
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

    /// Takes a run's [`TuningConfig`] (τ, the actor's learning rate,
    /// TD3+BC's α: what a resumed run may change); each algorithm uses the
    /// ones it has. The trainer calls it whenever its state's tuning is
    /// set, so the learner always runs at the state's values.
    fn retune(&mut self, tuning: &TuningConfig);

    /// Writes networks and optimiser states into the directory `dir`.
    fn save(&self, dir: &Path) -> Result<(), TrainError>;

    /// Reads what [`save`](Self::save) wrote.
    fn load(&mut self, dir: &Path) -> Result<(), TrainError>;

    /// The actor's weights, for export (an error for a value-based agent).
    fn actor_weights(&self) -> Result<ActorWeights, TrainError>;

    /// Threads one update may use (TD3: 2 runs its critics' passes side by
    /// side, with the same result bit for bit); others ignore it.
    fn set_threads(&mut self, _threads: usize) {}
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
    fn retune(&mut self, tuning: &TuningConfig) {
        (**self).retune(tuning)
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
    fn set_threads(&mut self, threads: usize) {
        (**self).set_threads(threads)
    }
}
