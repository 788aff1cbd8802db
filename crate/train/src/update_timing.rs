//! The cost of one TD3 update (both critics + half an actor update, as the
//! policy delay of 2 averages out) on a synthetic full mini-batch: what
//! `sttw bench` reports as `td3_update_ms` and the criterion bench runs.

use super::backend::Learner;
use super::net_spec::{NetSpec, STATE_LEN};
use super::replay_buffer::Batch;
use super::train_config::LearnerConfig;
use super::Td3Learner;
use super::TrainError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;
use sttw_core::env::observation::GRID_LEN;

/// A random mini-batch of `k` transitions (±1 grids, small states).
pub fn synthetic_batch(k: usize, seed: u64) -> Batch {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut grid = || (0..k * GRID_LEN).map(|_| if rng.random_bool(0.6) { 1.0 } else { -1.0 }).collect::<Vec<f32>>();
    let (g1, g2) = (grid(), grid());
    let mut rng = ChaCha8Rng::seed_from_u64(seed + 1);
    let mut vals = |n: usize, s: f32| (0..n).map(|_| rng.random_range(-s..s)).collect::<Vec<f32>>();
    Batch {
        len: k,
        grid: g1,
        next_grid: g2,
        s_b: vals(k * STATE_LEN, 1.0),
        next_s_b: vals(k * STATE_LEN, 1.0),
        action: vals(k, 1.0),
        reward: vals(k, 2.0),
        done: vec![0.0; k],
        own: vec![1.0; k],
    }
}

/// A TD3 learner of `learner` and `spec` (at the paper's tuning, on
/// `threads` threads) and a batch of `learner.batch_size` to time.
pub struct UpdateWorkload {
    pub learner: Td3Learner,
    pub batch: Batch,
    pub noise: Vec<f32>,
    n: u64,
}

impl UpdateWorkload {
    pub fn new(learner: LearnerConfig, spec: NetSpec, threads: usize) -> Result<Self, TrainError> {
        let k = learner.batch_size;
        let mut l = Td3Learner::new(learner, spec, 0)?;
        l.set_threads(threads);
        Ok(Self { learner: l, noise: vec![0.25; k], batch: synthetic_batch(k, 3), n: 0 })
    }

    /// One update, the actor's every second time.
    pub fn step(&mut self) {
        self.n += 1;
        self.learner.update(&self.batch, &self.noise, self.n.is_multiple_of(2));
    }
}

/// Median milliseconds per update over `batches` batches of 2 updates, on
/// `threads` threads.
pub fn median_update_ms(
    learner: LearnerConfig,
    spec: NetSpec,
    batches: usize,
    threads: usize,
) -> Result<f64, TrainError> {
    let mut w = UpdateWorkload::new(learner, spec, threads)?;
    for _ in 0..4 {
        w.step();
    }
    let mut t: Vec<f64> = (0..batches.max(1))
        .map(|_| {
            let t0 = Instant::now();
            w.step();
            w.step();
            t0.elapsed().as_secs_f64() * 1e3 / 2.0
        })
        .collect();
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}
