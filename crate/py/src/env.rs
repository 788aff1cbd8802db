//! `sttw._sttw.CoreEnv`: one `sttw_core::env::Env`, observations as fresh
//! NumPy arrays. The Gymnasium class (`sttw.NarrowTerrainEnv`) wraps it;
//! this layer checks nothing Python could get wrong twice: the core
//! refuses a non-finite torque and a step after the end, and those become
//! `ActionError` and `EpisodeOverError`.

use crate::errors::{env_error, EnvConfigError};
use crate::info::info_dict;
use crate::terrain::PyTerrain;
use crate::top_view;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sttw_core::env::observation::{GRID_COLS, GRID_ROWS};
use sttw_core::env::{Env, EnvParams, Observation, RewardKind, Scenario};

/// An environment of `terrain` with the reward and scenario named.
pub fn make_env(terrain: &PyTerrain, reward: &str, scenario: &str) -> PyResult<Env> {
    let reward: RewardKind =
        reward.parse().map_err(|e: sttw_core::env::UnknownName| EnvConfigError::new_err(e.to_string()))?;
    let scenario: Scenario =
        scenario.parse().map_err(|e: sttw_core::env::UnknownName| EnvConfigError::new_err(e.to_string()))?;
    let params = EnvParams { reward, ..Default::default() };
    Env::new(terrain.inner.clone(), params, scenario).map_err(env_error)
}

type ObsArrays<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<f32>>);
type ResetTuple<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>);

/// `s_A` as a (41, 41) float32 array and `s_B` as (10,).
pub fn obs_arrays<'py>(py: Python<'py>, obs: &Observation) -> PyResult<ObsArrays<'py>> {
    let grid = PyArray1::from_slice(py, &obs.grid[..]).reshape([GRID_ROWS, GRID_COLS])?;
    Ok((grid, PyArray1::from_slice(py, &obs.s_b)))
}

#[pyclass(name = "CoreEnv", module = "sttw._sttw")]
pub struct PyEnv {
    env: Env,
}

type StepTuple<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (terrain, reward = "r0", scenario = "none"))]
    fn new(terrain: &PyTerrain, reward: &str, scenario: &str) -> PyResult<Self> {
        Ok(Self { env: make_env(terrain, reward, scenario)? })
    }

    /// Starts an episode; `seed` seeds the scenario's noise (all there is
    /// random in an episode). Returns (grid, state, info).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<ResetTuple<'py>> {
        let (obs, info) = self.env.reset(seed);
        let (grid, state) = obs_arrays(py, &obs)?;
        Ok((grid, state, info_dict(py, &info)?))
    }

    /// One control step (40 ms) with steering torque `action_nm` (N m,
    /// clamped to ±10). Returns (grid, state, reward, terminated,
    /// truncated, info).
    fn step<'py>(&mut self, py: Python<'py>, action_nm: f64) -> PyResult<StepTuple<'py>> {
        let step = self.env.step(action_nm).map_err(env_error)?;
        let (grid, state) = obs_arrays(py, &step.obs)?;
        Ok((grid, state, step.reward, step.terminated, step.truncated, info_dict(py, &step.info)?))
    }

    /// The top view as an RGB image, (height_px, width_px, 3) uint8.
    #[pyo3(signature = (width_px = 480, height_px = 240))]
    fn render_top<'py>(
        &self,
        py: Python<'py>,
        width_px: usize,
        height_px: usize,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let pixels = top_view::draw(&self.env, width_px, height_px).map_err(EnvConfigError::new_err)?;
        PyArray1::from_vec(py, pixels).reshape([height_px, width_px, 3])
    }

    #[getter]
    fn terrain(&self) -> PyTerrain {
        PyTerrain { inner: self.env.terrain().clone() }
    }

    #[getter]
    fn time_limit_s(&self) -> f64 {
        self.env.time_limit_s()
    }

    #[getter]
    fn control_dt_s(&self) -> f64 {
        self.env.params().control_dt_s()
    }
}
