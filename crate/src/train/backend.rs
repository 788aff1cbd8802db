//! The boundary between the training loop and the DL library: the loop
//! (episodes, replay, noise, logs, checkpoints) talks to a [`Td3Learner`];
//! only its implementation ([`super::td3::TchTd3`]) touches tensors. A burn
//! (or any other) backend implements this trait and nothing else changes.

use super::net_spec::{ActorWeights, STATE_LEN};
use super::replay_buffer::Batch;
use super::TrainError;
use crate::env::observation::GRID_LEN;
use std::path::Path;

/// What one gradient update reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateStats {
    /// Mean of the two critics' losses, eq. (4).
    pub critic_loss: f32,
    /// −mean min_k Q_k(s, μ(s)), when the actor was updated this time.
    pub actor_loss: Option<f32>,
    /// Mean Q_1(s, a) over the mini-batch.
    pub mean_q: f32,
}

/// A TD3 learner: six networks and three optimisers.
pub trait Td3Learner {
    /// The deterministic policy μ(s), normalised to [−1, 1].
    fn act(&self, grid: &[f32; GRID_LEN], s_b: &[f32; STATE_LEN]) -> f32;

    /// One critic update (eqs. 4–5) and, when `update_actor`, one actor
    /// update (eq. 6) and the soft target updates (eqs. 7–8).
    /// `target_noise` holds one raw N(0, σ) draw per sample (clipping is the
    /// learner's, as eq. 5 says), drawn by the caller's seeded RNG so a
    /// resumed run draws the same numbers.
    fn update(&mut self, batch: &Batch, target_noise: &[f32], update_actor: bool) -> UpdateStats;

    /// Writes networks and optimiser states into the directory `dir`.
    fn save(&self, dir: &Path) -> Result<(), TrainError>;

    /// Reads what [`save`](Self::save) wrote.
    fn load(&mut self, dir: &Path) -> Result<(), TrainError>;

    /// The actor's weights, for export.
    fn actor_weights(&self) -> ActorWeights;
}
