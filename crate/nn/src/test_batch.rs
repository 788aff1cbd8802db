//! A reproducible mini-batch for the learners' tests.

use crate::actor_critic::BatchRef;
use crate::shape::{GRID_LEN, STATE_LEN};
use rand::Rng;

/// Updates a learning test runs on one batch: fewer in an unoptimised
/// (debug) build, where an update is ~30× slower.
pub const LEARNING_UPDATES: u64 = if cfg!(debug_assertions) { 30 } else { 60 };
/// Samples in a learning test's batch.
pub const LEARNING_BATCH: usize = if cfg!(debug_assertions) { 16 } else { 32 };
/// Coordinates a loss-gradient check tries per network.
pub const FD_COORDS: usize = if cfg!(debug_assertions) { 20 } else { 60 };

/// A reproducible mini-batch of `k` samples, and its target-smoothing
/// normals.
pub(crate) struct OwnedBatch {
    pub grid: Vec<f32>,
    pub s_b: Vec<f32>,
    pub action: Vec<f32>,
    pub reward: Vec<f32>,
    pub next_grid: Vec<f32>,
    pub next_s_b: Vec<f32>,
    pub done: Vec<f32>,
    pub own: Vec<f32>,
    pub noise: Vec<f32>,
}

impl OwnedBatch {
    pub fn new(k: usize, rng: &mut impl Rng) -> Self {
        let grid = |r: &mut dyn rand::RngCore| -> Vec<f32> {
            (0..k * GRID_LEN).map(|_| if r.random_bool(0.3) { 1.0 } else { -1.0 }).collect()
        };
        let uni = |r: &mut dyn rand::RngCore, n: usize, a: f32| -> Vec<f32> {
            (0..n).map(|_| r.random_range(-a..a)).collect()
        };
        Self {
            grid: grid(rng),
            s_b: uni(rng, k * STATE_LEN, 2.0),
            action: uni(rng, k, 1.0),
            reward: uni(rng, k, 1.0),
            next_grid: grid(rng),
            next_s_b: uni(rng, k * STATE_LEN, 2.0),
            done: (0..k).map(|_| if rng.random_bool(0.1) { 1.0 } else { 0.0 }).collect(),
            own: (0..k).map(|_| if rng.random_bool(0.8) { 1.0 } else { 0.0 }).collect(),
            noise: (0..k).map(|_| standard_normal(rng)).collect(),
        }
    }

    pub fn view(&self) -> BatchRef<'_> {
        BatchRef {
            grid: &self.grid,
            s_b: &self.s_b,
            action: &self.action,
            reward: &self.reward,
            next_grid: &self.next_grid,
            next_s_b: &self.next_s_b,
            done: &self.done,
            own: &self.own,
        }
    }
}

/// Box–Muller.
pub(crate) fn standard_normal(rng: &mut impl Rng) -> f32 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}
