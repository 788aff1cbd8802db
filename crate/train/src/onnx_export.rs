//! The actor as an ONNX graph, written from its weights with the ONNX
//! protobuf types that tract ships (`tract_onnx::pb`) and `prost`: neither
//! tch nor any pure-Rust DL library exports ONNX.
//!
//! Inputs `grid` `[1, 1, 41, 41]` (±1) and `state` `[1, 10]` (raw SI,
//! [`sttw_core::env::S_B_NAMES`]); output `torque_nm` `[1, 1]`. The `s_B`
//! scaling and the ×10 N m are inside the graph. Ops: Conv, Relu, the
//! cross-channel normalisation of eq. (3) written as Mul, a 1×1 Conv, Add,
//! Log, Mul, Exp and Div (see [`lrn_window_weights`]), Flatten, Gemm, Div,
//! Concat, Tanh, Mul (opset 13); an ensemble ([`ensemble_to_onnx`]) adds
//! Sum and Div.

use super::net_spec::{ActorWeights, Dense, NetSpec, GRID_SIDE, STATE_LEN, STATE_SCALE};
use prost::Message;
use tract_onnx::pb;

/// ONNX opset the graph is written for.
pub const OPSET: i64 = 13;
/// Input and output names of the exported graph.
pub const INPUT_GRID: &str = "grid";
pub const INPUT_STATE: &str = "state";
pub const OUTPUT_TORQUE: &str = "torque_nm";

const FLOAT: i32 = pb::tensor_proto::DataType::Float as i32;

fn tensor(name: &str, d: &Dense) -> pb::TensorProto {
    pb::TensorProto {
        name: name.into(),
        dims: d.shape.iter().map(|x| *x as i64).collect(),
        data_type: FLOAT,
        float_data: d.values.clone(),
        ..Default::default()
    }
}

fn value_info(name: &str, dims: &[i64]) -> pb::ValueInfoProto {
    use pb::tensor_shape_proto::{dimension::Value, Dimension};
    let shape = pb::TensorShapeProto {
        dim: dims.iter().map(|d| Dimension { value: Some(Value::DimValue(*d)), ..Default::default() }).collect(),
    };
    pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: FLOAT,
                shape: Some(shape),
            })),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn ints(name: &str, v: &[i64]) -> pb::AttributeProto {
    pb::AttributeProto {
        name: name.into(),
        r#type: pb::attribute_proto::AttributeType::Ints as i32,
        ints: v.to_vec(),
        ..Default::default()
    }
}

fn int(name: &str, v: i64) -> pb::AttributeProto {
    pb::AttributeProto {
        name: name.into(),
        r#type: pb::attribute_proto::AttributeType::Int as i32,
        i: v,
        ..Default::default()
    }
}

fn node(op: &str, inputs: &[&str], output: &str, attribute: Vec<pb::AttributeProto>) -> pb::NodeProto {
    pb::NodeProto {
        op_type: op.into(),
        name: output.into(),
        input: inputs.iter().map(|s| s.to_string()).collect(),
        output: vec![output.into()],
        attribute,
        ..Default::default()
    }
}

/// The cross-channel window of eq. (3) as a 1×1 convolution kernel
/// `[C, C, 1, 1]`: output channel `o` sums input channels
/// `o − ⌊(W−1)/2⌋ … o + ⌈(W−1)/2⌉` (ONNX `LRN`'s window), times α/W.
///
/// Why not ONNX's own `LRN` op: tract evaluates it unoptimised, ≈ 200 µs
/// of a 230 µs actor step here; so is its `Pow` (≈ 150 µs on these 676
/// values), hence the power as `exp(β·ln(·))`. The numbers are the same
/// (tested against the learner's own forward pass).
pub fn lrn_window_weights(s: &NetSpec) -> Dense {
    let c = s.conv_channels;
    let (lo, hi) = ((s.lrn_size - 1) / 2, s.lrn_size / 2);
    let mut values = vec![0.0f32; c * c];
    for o in 0..c {
        for i in o.saturating_sub(lo)..=(o + hi).min(c - 1) {
            values[o * c + i] = (s.lrn_alpha / s.lrn_size as f64) as f32;
        }
    }
    Dense { shape: vec![c, c, 1, 1], values }
}

/// The graph's initializers that are not weights but follow from the net
/// spec (eq. 3's window, K and β, the `s_B` scale, the torque bound): what
/// the exporter writes and the importer ([`super::onnx_import`]) checks.
pub fn graph_constants(s: &NetSpec) -> [(&'static str, Dense); 5] {
    [
        ("lrn.window", lrn_window_weights(s)),
        ("lrn.k", Dense { shape: vec![1], values: vec![s.lrn_k as f32] }),
        ("lrn.beta", Dense { shape: vec![1], values: vec![s.lrn_beta as f32] }),
        ("state_scale", Dense { shape: vec![1, STATE_LEN], values: STATE_SCALE.to_vec() }),
        ("max_torque_nm", Dense { shape: vec![1], values: vec![s.max_torque_nm as f32] }),
    ]
}

/// The ONNX model bytes of the actor `w`.
pub fn actor_to_onnx(w: &ActorWeights) -> Vec<u8> {
    let (node, initializer) = actor_graph_parts(w, "", OUTPUT_TORQUE);
    model_bytes(node, initializer, "TD3 actor (sttw): raw s_A and s_B in, steering torque in N m out")
}

/// Prefix of the `i`-th member's node and initializer names in an
/// ensemble graph ([`ensemble_to_onnx`]): `m0.`, `m1.`, …
pub fn member_prefix(i: usize) -> String {
    format!("m{i}.")
}

/// Initializer holding an ensemble's member count (the divisor of the mean).
pub const ENSEMBLE_SIZE: &str = "ensemble.size";

/// The ONNX model bytes of the output average of `members`: one graph in
/// which every member's actor reads the same `grid` and `state`, and
/// `torque_nm` is the mean of their torques (Sum, then Div by the count),
/// so it stays inside ±10 N m and loads wherever one actor does (tract,
/// the page). One member gives exactly [`actor_to_onnx`]'s bytes.
///
/// Why an output average and not a weight average (`sttw export
/// --average-with`): the members may come from different runs or far-apart
/// checkpoints, whose weights do not average into a working net.
pub fn ensemble_to_onnx(members: &[ActorWeights]) -> Result<Vec<u8>, super::TrainError> {
    match members {
        [] => Err(super::TrainError::Backend("an ensemble needs at least one member".into())),
        [one] => Ok(actor_to_onnx(one)),
        _ => {
            let (mut nodes, mut initializer) = (Vec::new(), Vec::new());
            let mut outputs = Vec::new();
            for (i, w) in members.iter().enumerate() {
                let out = format!("{}{OUTPUT_TORQUE}", member_prefix(i));
                let (n, t) = actor_graph_parts(w, &member_prefix(i), &out);
                nodes.extend(n);
                initializer.extend(t);
                outputs.push(out);
            }
            let refs: Vec<&str> = outputs.iter().map(String::as_str).collect();
            nodes.push(node("Sum", &refs, "ensemble.sum", vec![]));
            nodes.push(node("Div", &["ensemble.sum", ENSEMBLE_SIZE], OUTPUT_TORQUE, vec![]));
            initializer.push(tensor(ENSEMBLE_SIZE, &Dense { shape: vec![1], values: vec![members.len() as f32] }));
            let doc =
                format!("ensemble of {} TD3 actors (sttw): the mean of their steering torques, N m", members.len());
            Ok(model_bytes(nodes, initializer, &doc))
        }
    }
}

/// The nodes and initializers of the actor `w`, every name but the two
/// inputs prefixed with `prefix`, its torque written to `output`.
fn actor_graph_parts(w: &ActorWeights, prefix: &str, output: &str) -> (Vec<pb::NodeProto>, Vec<pb::TensorProto>) {
    let s = &w.spec;
    let k = s.conv_kernel as i64;
    let st = s.conv_stride as i64;
    let p = |name: &str| {
        if name == INPUT_GRID || name == INPUT_STATE || name == output {
            name.to_string()
        } else {
            format!("{prefix}{name}")
        }
    };
    let op = |op: &str, inputs: &[&str], out: &str, attribute: Vec<pb::AttributeProto>| {
        let inputs: Vec<String> = inputs.iter().map(|i| p(i)).collect();
        let refs: Vec<&str> = inputs.iter().map(String::as_str).collect();
        node(op, &refs, &p(out), attribute)
    };
    let gemm = |x: &str, name: &str, out: &str| {
        op("Gemm", &[x, &format!("{name}.weight"), &format!("{name}.bias")], out, vec![int("transB", 1)])
    };
    let nodes = vec![
        op(
            "Conv",
            &[INPUT_GRID, "conv.weight", "conv.bias"],
            "conv",
            vec![ints("kernel_shape", &[k, k]), ints("strides", &[st, st])],
        ),
        op("Relu", &["conv"], "conv_relu", vec![]),
        // Eq. (3) as primitive ops (see `lrn_window_weights`).
        op("Mul", &["conv_relu", "conv_relu"], "lrn_sq", vec![]),
        op("Conv", &["lrn_sq", "lrn.window"], "lrn_sum", vec![ints("kernel_shape", &[1, 1])]),
        op("Add", &["lrn_sum", "lrn.k"], "lrn_base", vec![]),
        // base^β as exp(β·ln base) (base ≥ K > 0): tract's Pow is slow.
        op("Log", &["lrn_base"], "lrn_log", vec![]),
        op("Mul", &["lrn_log", "lrn.beta"], "lrn_scaled_log", vec![]),
        op("Exp", &["lrn_scaled_log"], "lrn_denom", vec![]),
        op("Div", &["conv_relu", "lrn_denom"], "lrn", vec![]),
        op("Flatten", &["lrn"], "flat", vec![int("axis", 1)]),
        gemm("flat", "fc1", "fc1"),
        op("Div", &[INPUT_STATE, "state_scale"], "state_scaled", vec![]),
        gemm("state_scaled", "fc2", "fc2"),
        op("Concat", &["fc1", "fc2"], "concat", vec![int("axis", 1)]),
        op("Relu", &["concat"], "concat_relu", vec![]),
        gemm("concat_relu", "fc3", "fc3"),
        op("Relu", &["fc3"], "fc3_relu", vec![]),
        gemm("fc3_relu", "fc4", "fc4"),
        op("Tanh", &["fc4"], "tanh", vec![]),
        op("Mul", &["tanh", "max_torque_nm"], output, vec![]),
    ];
    let t = |name: &str, d: &Dense| tensor(&p(name), d);
    let [lrn_window, lrn_k, lrn_beta, state_scale, max_torque] = graph_constants(s);
    let constant = |(name, d): &(&str, Dense)| t(name, d);
    let initializer = vec![
        t("conv.weight", &w.conv_w),
        t("conv.bias", &w.conv_b),
        constant(&lrn_window),
        constant(&lrn_k),
        constant(&lrn_beta),
        t("fc1.weight", &w.fc1_w),
        t("fc1.bias", &w.fc1_b),
        constant(&state_scale),
        t("fc2.weight", &w.fc2_w),
        t("fc2.bias", &w.fc2_b),
        t("fc3.weight", &w.fc3_w),
        t("fc3.bias", &w.fc3_b),
        t("fc4.weight", &w.fc4_w),
        t("fc4.bias", &w.fc4_b),
        constant(&max_torque),
    ];
    (nodes, initializer)
}

/// A model of the graph `node`/`initializer` with our fixed inputs and output.
fn model_bytes(node: Vec<pb::NodeProto>, initializer: Vec<pb::TensorProto>, doc: &str) -> Vec<u8> {
    let side = GRID_SIDE as i64;
    let graph = pb::GraphProto {
        name: "td3_actor".into(),
        node,
        initializer,
        input: vec![value_info(INPUT_GRID, &[1, 1, side, side]), value_info(INPUT_STATE, &[1, STATE_LEN as i64])],
        output: vec![value_info(OUTPUT_TORQUE, &[1, 1])],
        doc_string: doc.into(),
        ..Default::default()
    };
    let model = pb::ModelProto {
        ir_version: 7,
        opset_import: vec![pb::OperatorSetIdProto { domain: String::new(), version: OPSET }],
        producer_name: "sttw".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        graph: Some(graph),
        ..Default::default()
    };
    model.encode_to_vec()
}
