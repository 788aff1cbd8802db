//! `sttw.Terrain`: a validated terrain (built-in, JSON text or generated).
//! Reading files is the Python side's job (`sttw.terrain.load`): the core
//! does no I/O.

use crate::errors::TerrainError;
use pyo3::prelude::*;
use sttw_core::terrain::{builtin, generate, Terrain};

#[pyclass(name = "Terrain", module = "sttw", frozen)]
#[derive(Clone)]
pub struct PyTerrain {
    pub inner: Terrain,
}

#[pymethods]
impl PyTerrain {
    /// A built-in terrain by name (`sttw.BUILTIN_TERRAINS`).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        builtin(name).map(|inner| Self { inner }).map_err(|e| TerrainError::new_err(e.to_string()))
    }

    /// A terrain from the JSON of docs/terrain-format.md, validated.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Terrain::from_json(text).map(|inner| Self { inner }).map_err(|e| TerrainError::new_err(e.to_string()))
    }

    /// The seeded generator's terrain (the page's Generate): `difficulty`
    /// in [0, 1]. Out of range is an error here, not a clamp, so a typo
    /// does not silently train on another distribution.
    #[staticmethod]
    #[pyo3(signature = (seed, difficulty = 0.5))]
    fn generate(seed: u64, difficulty: f64) -> PyResult<Self> {
        if !(0.0..=1.0).contains(&difficulty) {
            return Err(TerrainError::new_err(format!("`difficulty` is {difficulty}; it must be a number in [0, 1]")));
        }
        Ok(Self { inner: generate(seed, difficulty) })
    }

    /// The terrain as JSON (loads back with `from_json`).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    #[getter]
    fn finish_x_m(&self) -> f64 {
        self.inner.finish_x_m()
    }

    #[getter]
    fn time_limit_s(&self) -> f64 {
        self.inner.time_limit_s()
    }

    fn __repr__(&self) -> String {
        format!(
            "sttw.Terrain({:?}, finish_x_m={}, time_limit_s={})",
            self.inner.name(),
            self.inner.finish_x_m(),
            self.inner.time_limit_s()
        )
    }
}
