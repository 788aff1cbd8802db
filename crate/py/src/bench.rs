//! The benchmark's native reference: the core env stepped in a Rust loop,
//! no Python in it, with the same action stream the Python loops use
//! (`sttw.bench`): seeded uniform torques over the whole action space, ±10 N m
//! (what `action_space.sample()` gives Gymnasium's `benchmark_step`), reset
//! at every end.

use crate::errors::EnvConfigError;
use crate::terrain::PyTerrain;
use pyo3::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Steps `steps` control steps of one env on `terrain` with the GIL
/// released; returns the wall seconds taken.
#[pyfunction]
#[pyo3(signature = (terrain, steps, seed = 0))]
pub fn native_steps(py: Python<'_>, terrain: &PyTerrain, steps: u64, seed: u64) -> PyResult<f64> {
    let mut env = crate::env::make_env(terrain, "r0", "none")?;
    let max_nm = env.params().max_steer_torque_nm;
    py.detach(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let t0 = Instant::now();
        env.reset(seed);
        for _ in 0..steps {
            let a: f64 = rng.random_range(-max_nm..=max_nm);
            match env.step(a) {
                Ok(s) if s.terminated || s.truncated => {
                    env.reset(seed);
                }
                Ok(_) => {}
                Err(e) => return Err(e),
            }
        }
        Ok(t0.elapsed().as_secs_f64())
    })
    .map_err(|e| EnvConfigError::new_err(e.to_string()))
}
