//! `sttw.OnnxPolicy`: an exported actor loaded by the core's loader,
//! `sttw_core::control::OnnxActor::from_bytes` — the one `sttw eval` uses
//! natively and the playground uses compiled to WASM, behind the same
//! ONNX guard. A file that loads here is accepted there, and the torque it
//! computes here is the one they compute.
//!
//! The Python class `sttw.OnnxPolicy` subclasses this one and adds
//! Stable-Baselines3's `predict` over [`PyPolicy::torque_nm_batch`]
//! (python/sttw/policy.py); `sttw.evaluate` drives the actor's bytes
//! through the core's registry, as `sttw eval --policy` does.

use crate::errors::{ActionError, PolicyError};
use numpy::{PyArray1, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::sync::Mutex;
use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::S_B_LEN;

#[pyclass(name = "OnnxPolicy", module = "sttw", subclass)]
pub struct PyPolicy {
    /// tract's execution state is used by one call at a time.
    actor: Mutex<OnnxActor>,
    /// The file's bytes, for evaluations that build their own actor.
    onnx: Vec<u8>,
}

impl PyPolicy {
    /// The ONNX file it was loaded from.
    pub fn onnx(&self) -> &[u8] {
        &self.onnx
    }

    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, OnnxActor>> {
        self.actor.lock().map_err(|_| PolicyError::new_err("the actor's state was poisoned by an earlier failure"))
    }
}

#[pymethods]
impl PyPolicy {
    /// Loads an actor from the bytes of an ONNX file (see docs/python.md,
    /// "The ONNX contract"); `PolicyError` names what is wrong.
    #[new]
    fn new(onnx: &[u8]) -> PyResult<Self> {
        let actor = OnnxActor::from_bytes(onnx).map_err(|e| PolicyError::new_err(e.to_string()))?;
        Ok(Self { actor: Mutex::new(actor), onnx: onnx.to_vec() })
    }

    /// The steering torque, N m, for raw `grid` (41 × 41 float32, any shape
    /// of 1681 elements) and `state` (10 float32).
    fn torque_nm(&self, grid: PyReadonlyArrayDyn<'_, f32>, state: PyReadonlyArrayDyn<'_, f32>) -> PyResult<f32> {
        let g = grid.as_slice().map_err(|_| ActionError::new_err("`grid` must be a C-contiguous float32 array"))?;
        let s = state.as_slice().map_err(|_| ActionError::new_err("`state` must be a C-contiguous float32 array"))?;
        let g: &[f32; GRID_LEN] = g.try_into().map_err(|_| {
            ActionError::new_err(format!(
                "`grid` has shape {:?}; it must hold {GRID_LEN} values (41 × 41)",
                grid.shape()
            ))
        })?;
        let s: &[f32; S_B_LEN] = s.try_into().map_err(|_| {
            ActionError::new_err(format!("`state` has shape {:?}; it must hold {S_B_LEN} values", state.shape()))
        })?;
        self.lock()?.torque_nm(g, s).map_err(|e| PolicyError::new_err(e.to_string()))
    }

    /// The torques, N m, for a batch: `grids` (n × 1681 float32, each row a
    /// raw 41 × 41 grid) and `states` (n × 10 float32), one row a sub-env.
    fn torque_nm_batch<'py>(
        &self,
        py: Python<'py>,
        grids: PyReadonlyArray2<'_, f32>,
        states: PyReadonlyArray2<'_, f32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let (gs, ss) = (grids.shape(), states.shape());
        if gs[1] != GRID_LEN || ss[1] != S_B_LEN || gs[0] != ss[0] {
            return Err(ActionError::new_err(format!(
                "`grids` has shape {gs:?} and `states` {ss:?}; they must be (n, {GRID_LEN}) and (n, {S_B_LEN})"
            )));
        }
        let g = grids.as_slice().map_err(|_| ActionError::new_err("`grids` must be a C-contiguous float32 array"))?;
        let s = states.as_slice().map_err(|_| ActionError::new_err("`states` must be a C-contiguous float32 array"))?;
        let mut actor = self.lock()?;
        let torques = g
            .chunks_exact(GRID_LEN)
            .zip(s.chunks_exact(S_B_LEN))
            .map(|(g, s)| {
                let short = |_| ActionError::new_err("a row of the batch is short");
                let (g, s): (&[f32; GRID_LEN], &[f32; S_B_LEN]) =
                    (g.try_into().map_err(short)?, s.try_into().map_err(short)?);
                actor.torque_nm(g, s).map_err(|e| PolicyError::new_err(e.to_string()))
            })
            .collect::<PyResult<Vec<f32>>>()?;
        Ok(PyArray1::from_vec(py, torques))
    }
}
