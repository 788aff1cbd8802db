//! Reads an actor back from the ONNX graph [`super::onnx_export`] writes:
//! the weights of a run's actor snapshots (`sttw select` averages them) and
//! of the members of an output average (`sttw ensemble`). The `.onnx` is
//! what a run keeps for good, and what git keeps of a model.
//!
//! Only graphs of our own exporter are accepted: the weights are found by
//! the initializer names it uses, and every shape and constant (the LRN
//! window, `s_B` scale, torque bound) must match the net spec the run
//! trains, so a model of another size or another normalisation is refused
//! with the name of the first thing that differs.

use super::net_spec::{ActorWeights, Dense, NetSpec, STATE_LEN};
use super::onnx_export::graph_constants;
use super::TrainError;
use prost::Message;
use std::collections::HashMap;
use tract_onnx::pb;

/// Tolerance on the constants of the graph (they are written as f32).
const CONSTANT_TOLERANCE: f32 = 1e-6;

fn refuse(message: String) -> TrainError {
    TrainError::Backend(format!("exported actor: {message}"))
}

/// The actor weights of the ONNX model `bytes`, checked against `spec`.
pub fn actor_from_onnx(bytes: &[u8], spec: NetSpec) -> Result<ActorWeights, TrainError> {
    let model = pb::ModelProto::decode(bytes).map_err(|e| refuse(format!("not an ONNX model ({e})")))?;
    let graph = model.graph.ok_or_else(|| refuse("the model has no graph".into()))?;
    let mut by_name: HashMap<String, pb::TensorProto> =
        graph.initializer.into_iter().map(|t| (t.name.clone(), t)).collect();
    if let Some(n) = by_name.get(super::onnx_export::ENSEMBLE_SIZE).and_then(|t| t.float_data.first()) {
        return Err(refuse(format!(
            "the model is an ensemble of {n} actors (`sttw ensemble`), not one actor: give one of its members"
        )));
    }
    let mut take = |name: &str, shape: &[usize]| -> Result<Dense, TrainError> {
        let t = by_name
            .remove(name)
            .ok_or_else(|| refuse(format!("no initializer `{name}` (not a graph of `sttw export`)")))?;
        let got: Vec<usize> = t.dims.iter().map(|d| *d as usize).collect();
        if got != shape {
            return Err(refuse(format!("`{name}` has shape {got:?}, the net spec wants {shape:?}")));
        }
        // Our exporter writes `float_data` (never `raw_data`).
        let values = t.float_data;
        if values.len() != shape.iter().product::<usize>() {
            return Err(refuse(format!("`{name}` holds {} values for shape {shape:?}", values.len())));
        }
        Ok(Dense { shape: shape.to_vec(), values })
    };
    let (c, k) = (spec.conv_channels, spec.conv_kernel);
    let w = ActorWeights {
        spec,
        conv_w: take("conv.weight", &[c, 1, k, k])?,
        conv_b: take("conv.bias", &[c])?,
        fc1_w: take("fc1.weight", &[spec.fc1, spec.conv_out_len()])?,
        fc1_b: take("fc1.bias", &[spec.fc1])?,
        fc2_w: take("fc2.weight", &[spec.fc2, STATE_LEN])?,
        fc2_b: take("fc2.bias", &[spec.fc2])?,
        fc3_w: take("fc3.weight", &[spec.fc3, spec.fc1 + spec.fc2])?,
        fc3_b: take("fc3.bias", &[spec.fc3])?,
        fc4_w: take("fc4.weight", &[1, spec.fc3])?,
        fc4_b: take("fc4.bias", &[1])?,
    };
    for (name, want) in graph_constants(&spec) {
        let got = take(name, &want.shape)?;
        if got.values.iter().zip(&want.values).any(|(a, b)| (a - b).abs() > CONSTANT_TOLERANCE * b.abs().max(1.0)) {
            return Err(refuse(format!(
                "`{name}` differs from the net spec's ({:?} vs {:?})",
                got.values, want.values
            )));
        }
    }
    Ok(w)
}
