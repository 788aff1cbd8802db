//! The trained TD3 actor as a [`Controller`]: an ONNX graph run by tract,
//! the same code natively and in the browser.
//!
//! The graph takes the raw observation (`grid` `[1, 1, 41, 41]` ±1,
//! `state` `[1, 10]` in SI units) and returns `torque_nm` `[1, 1]`; any
//! scaling lives inside it (see `sttw export`). The model is optimised once
//! at load and one execution state is kept, so a control step is one plan
//! run at batch 1 with no allocation of the plan.

use super::Controller;
use crate::env::observation::GRID_LEN;
use crate::env::{Observation, StepInfo, S_B_LEN};
use thiserror::Error;
use tract_onnx::prelude::*;

/// Side of the grid input.
const GRID_SIDE: usize = 41;

/// Why an actor model could not be loaded or run.
#[derive(Debug, Error)]
pub enum ActorError {
    #[error("not a readable ONNX model: {0}")]
    Parse(String),
    #[error("the model has {found} {what}; an actor has {expected} (grid [1,1,41,41] and state [1,10] in, torque_nm [1,1] out)")]
    Arity { what: &'static str, found: usize, expected: usize },
    #[error("the model does not accept {input} of shape {shape}: {message}")]
    InputShape { input: &'static str, shape: &'static str, message: String },
    #[error("the model's output has shape {found:?}; an actor's is [1, 1]")]
    OutputShape { found: Vec<usize> },
    #[error("running the model failed: {0}")]
    Run(String),
}

/// A loaded actor.
pub struct OnnxActor {
    state: TypedSimpleState,
    name: String,
}

impl std::fmt::Debug for OnnxActor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxActor").field("name", &self.name).finish_non_exhaustive()
    }
}

impl OnnxActor {
    /// Loads and optimises an actor from ONNX bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ActorError> {
        let mut model = tract_onnx::onnx().model_for_read(&mut &bytes[..]).map_err(|e| ActorError::Parse(format!("{e:#}")))?;
        let (n_in, n_out) = (model.inputs.len(), model.outputs.len());
        if n_in != 2 {
            return Err(ActorError::Arity { what: "inputs", found: n_in, expected: 2 });
        }
        if n_out != 1 {
            return Err(ActorError::Arity { what: "outputs", found: n_out, expected: 1 });
        }
        let facts: [(&'static str, &'static str, TVec<usize>); 2] =
            [("grid", "[1, 1, 41, 41]", tvec!(1, 1, GRID_SIDE, GRID_SIDE)), ("state", "[1, 10]", tvec!(1, S_B_LEN))];
        for (i, (input, shape, dims)) in facts.into_iter().enumerate() {
            model
                .set_input_fact(i, InferenceFact::dt_shape(f32::datum_type(), dims))
                .map_err(|e| ActorError::InputShape { input, shape, message: format!("{e:#}") })?;
        }
        let typed = model
            .into_optimized()
            .map_err(|e| ActorError::InputShape { input: "grid and state", shape: "[1, 1, 41, 41] and [1, 10]", message: format!("{e:#}") })?;
        let out_fact = typed.output_fact(0).map_err(|e| ActorError::Parse(format!("{e:#}")))?;
        let found: Vec<usize> = out_fact.shape.as_concrete().map(|s| s.to_vec()).unwrap_or_default();
        if found != [1, 1] || out_fact.datum_type != f32::datum_type() {
            return Err(ActorError::OutputShape { found });
        }
        let plan = typed.into_runnable().map_err(|e| ActorError::Parse(format!("{e:#}")))?;
        let state = plan.spawn().map_err(|e| ActorError::Parse(format!("{e:#}")))?;
        Ok(Self { state, name: "td3".into() })
    }

    /// The steering torque for raw `s_A` and `s_B`, N m.
    pub fn torque_nm(&mut self, grid: &[f32; GRID_LEN], s_b: &[f32; S_B_LEN]) -> Result<f32, ActorError> {
        let run = |e: TractError| ActorError::Run(format!("{e:#}"));
        let g = Tensor::from_shape(&[1, 1, GRID_SIDE, GRID_SIDE], &grid[..]).map_err(run)?;
        let s = Tensor::from_shape(&[1, S_B_LEN], &s_b[..]).map_err(run)?;
        let out = self.state.run(tvec!(g.into_tvalue(), s.into_tvalue())).map_err(run)?;
        let view = out[0].try_as_plain_ram().map_err(run)?;
        let v = view.as_slice::<f32>().map_err(run)?;
        v.first().copied().ok_or_else(|| ActorError::Run("empty output".into()))
    }
}

impl Controller for OnnxActor {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self) {}

    /// A failed run (which a loaded, shape-checked model does not do) gives
    /// zero torque rather than a panic.
    fn act(&mut self, obs: &Observation, _info: &StepInfo) -> f64 {
        self.torque_nm(&obs.grid, &obs.s_b).map(f64::from).unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_bytes_are_an_error_not_a_panic() {
        let err = OnnxActor::from_bytes(b"this is not a protobuf at all").unwrap_err();
        assert!(matches!(err, ActorError::Parse(_) | ActorError::Arity { .. }), "{err}");
        assert!(OnnxActor::from_bytes(&[]).is_err());
    }
}
