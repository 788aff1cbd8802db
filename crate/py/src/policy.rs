//! `sttw.OnnxPolicy`: an exported actor loaded by the core's loader,
//! `sttw_core::control::OnnxActor::from_bytes` — the one `sttw eval` uses
//! natively and the playground uses compiled to WASM, behind the same
//! ONNX guard. A file that loads here is accepted there, and the torque it
//! computes here is the one they compute.

use crate::errors::{ActionError, PolicyError};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::sync::Mutex;
use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::S_B_LEN;

#[pyclass(name = "OnnxPolicy", module = "sttw")]
pub struct PyPolicy {
    /// tract's execution state is used by one call at a time.
    actor: Mutex<OnnxActor>,
}

#[pymethods]
impl PyPolicy {
    /// Loads an actor from the bytes of an ONNX file (see docs/python.md,
    /// "The ONNX contract"); `PolicyError` names what is wrong.
    #[new]
    fn new(onnx: &[u8]) -> PyResult<Self> {
        let actor = OnnxActor::from_bytes(onnx).map_err(|e| PolicyError::new_err(e.to_string()))?;
        Ok(Self { actor: Mutex::new(actor) })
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
        let mut actor = self
            .actor
            .lock()
            .map_err(|_| PolicyError::new_err("the actor's state was poisoned by an earlier failure"))?;
        actor.torque_nm(g, s).map_err(|e| PolicyError::new_err(e.to_string()))
    }
}
