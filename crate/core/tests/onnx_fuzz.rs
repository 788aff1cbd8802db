//! The ONNX loader against hostile and random graphs (issue 38): the
//! models of a few hundred bytes that once panicked in tract's allocator or
//! aborted the process are fixed regression tests, and a structure-aware
//! generator (random ops drawn from the whole ONNX op set, random
//! attributes, shapes, wiring and initializers) checks the property "a clean
//! error, or an actor whose every call returns within the bounds".
//!
//! `cargo test -p sttw-core --test onnx_fuzz` runs 256 random graphs (14 s
//! in a debug build on a loaded 2-core machine); `STTW_ONNX_FUZZ_CASES=1000000 cargo test
//! -p sttw-core --release --test onnx_fuzz` is the long run (docs/limits.md).

use proptest::prelude::*;
use prost::Message;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};
use sttw_core::control::{ActorError, OnnxActor};
use tract_onnx::pb;

// ---- building models ----------------------------------------------------

fn value_info(name: &str, elem_type: i32, dims: &[i64]) -> pb::ValueInfoProto {
    use pb::tensor_shape_proto::{dimension::Value, Dimension};
    let shape = pb::TensorShapeProto {
        dim: dims.iter().map(|&d| Dimension { value: Some(Value::DimValue(d)), ..Default::default() }).collect(),
    };
    pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor { elem_type, shape: Some(shape) })),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn int64s(name: &str, dims: &[i64], values: &[i64]) -> pb::TensorProto {
    pb::TensorProto {
        name: name.into(),
        dims: dims.to_vec(),
        data_type: 7,
        int64_data: values.to_vec(),
        ..Default::default()
    }
}

fn floats(name: &str, dims: &[i64], values: Vec<f32>) -> pb::TensorProto {
    pb::TensorProto { name: name.into(), dims: dims.to_vec(), data_type: 1, float_data: values, ..Default::default() }
}

fn attr_ints(name: &str, v: &[i64]) -> pb::AttributeProto {
    pb::AttributeProto { name: name.into(), r#type: 7, ints: v.to_vec(), ..Default::default() }
}

fn attr_int(name: &str, v: i64) -> pb::AttributeProto {
    pb::AttributeProto { name: name.into(), r#type: 2, i: v, ..Default::default() }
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

/// A model with the actor's inputs, `nodes`, `initializer`, and `outputs`.
fn model_with(nodes: Vec<pb::NodeProto>, initializer: Vec<pb::TensorProto>, outputs: &[&str], opset: i64) -> Vec<u8> {
    let graph = pb::GraphProto {
        node: nodes,
        initializer,
        input: vec![value_info("grid", 1, &[1, 1, 41, 41]), value_info("state", 1, &[1, 10])],
        output: outputs.iter().map(|o| value_info(o, 1, &[1, 1])).collect(),
        name: "g".into(),
        ..Default::default()
    };
    pb::ModelProto {
        ir_version: 7,
        opset_import: vec![pb::OperatorSetIdProto { domain: String::new(), version: opset }],
        graph: Some(graph),
        ..Default::default()
    }
    .encode_to_vec()
}

/// `nodes` then a ReduceSum to [1, 1] named `out`, so the torque is a
/// scalar whatever the nodes made (opset 11: ReduceSum's axes an attribute).
fn model(mut nodes: Vec<pb::NodeProto>, initializer: Vec<pb::TensorProto>, last: &str) -> Vec<u8> {
    nodes.push(node("ReduceSum", &[last], "sum", vec![attr_int("keepdims", 0)]));
    nodes.push(node("Reshape", &["sum", "one_one"], "out", vec![]));
    let mut initializer = initializer;
    initializer.push(int64s("one_one", &[2], &[1, 1]));
    model_with(nodes, initializer, &["out"], 13)
}

/// The loader refuses `bytes` with an [`ActorError`] (no panic, no abort)
/// whose message holds every one of `words`.
fn refused(bytes: &[u8], words: &[&str]) -> ActorError {
    let t = Instant::now();
    let e = match OnnxActor::from_bytes(bytes) {
        Ok(_) => panic!("accepted ({} bytes)", bytes.len()),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert!(!matches!(e, ActorError::Panicked(_)), "tract panicked: {msg}");
    for w in words {
        assert!(msg.contains(w), "`{w}` not in: {msg}");
    }
    assert!(t.elapsed() < Duration::from_secs(5), "{:?} to refuse", t.elapsed());
    e
}

// ---- the issue's hostile cases -----------------------------------------

const BIG: i64 = 4_000_000;

#[test]
fn pad_with_pads_of_four_million_is_refused() {
    let b = model(
        vec![node("Pad", &["grid", "pads"], "p", vec![])],
        vec![int64s("pads", &[8], &[0, 0, BIG, BIG, 0, 0, BIG, BIG])],
        "p",
    );
    assert!(b.len() < 400, "{} bytes", b.len());
    refused(&b, &["Pad"]);
}

fn conv_like(op: &str, attrs: Vec<pb::AttributeProto>, with_weight: bool) -> Vec<u8> {
    let inputs: &[&str] = if with_weight { &["grid", "w"] } else { &["grid"] };
    let init = if with_weight { vec![floats("w", &[1, 1, 1, 1], vec![1.0])] } else { vec![] };
    model(vec![node(op, inputs, "c", attrs)], init, "c")
}

#[test]
fn conv_with_huge_pads_is_refused() {
    refused(
        &conv_like("Conv", vec![attr_ints("kernel_shape", &[1, 1]), attr_ints("pads", &[BIG; 4])], true),
        &["pads"],
    );
}

#[test]
fn conv_with_huge_strides_is_refused() {
    refused(
        &conv_like("Conv", vec![attr_ints("kernel_shape", &[1, 1]), attr_ints("strides", &[BIG, BIG])], true),
        &["strides"],
    );
}

#[test]
fn maxpool_with_huge_pads_or_strides_is_refused() {
    refused(
        &conv_like("MaxPool", vec![attr_ints("kernel_shape", &[1, 1]), attr_ints("pads", &[BIG; 4])], false),
        &["pads"],
    );
    refused(
        &conv_like("MaxPool", vec![attr_ints("kernel_shape", &[2, 2]), attr_ints("strides", &[BIG, BIG])], false),
        &["strides"],
    );
}

#[test]
fn conv_transpose_with_huge_pads_or_strides_is_refused() {
    refused(
        &conv_like("ConvTranspose", vec![attr_ints("kernel_shape", &[1, 1]), attr_ints("strides", &[BIG, BIG])], true),
        &["ConvTranspose"],
    );
    refused(
        &conv_like("ConvTranspose", vec![attr_ints("kernel_shape", &[1, 1]), attr_ints("pads", &[-BIG; 4])], true),
        &["ConvTranspose"],
    );
}

#[test]
fn one_hot_of_depth_four_million_is_refused() {
    let b = model(
        vec![node("OneHot", &["grid", "depth", "values"], "h", vec![])],
        vec![int64s("depth", &[1], &[BIG]), floats("values", &[2], vec![0.0, 1.0])],
        "h",
    );
    assert!(b.len() < 400, "{} bytes", b.len());
    refused(&b, &["OneHot"]);
}

/// Two [n] × [1] and [1] × [n] constants: a broadcasting `op` of them is n².
fn outer(op: &str, n: i64) -> Vec<u8> {
    let col = pb::TensorProto {
        name: "a".into(),
        dims: vec![n, 1],
        data_type: 1,
        raw_data: vec![0; 4 * n as usize],
        ..Default::default()
    };
    let row = pb::TensorProto { name: "b".into(), dims: vec![1, n], ..col.clone() };
    model(vec![node(op, &["a", "b"], "o", vec![])], vec![col, row], "o")
}

#[test]
fn a_broadcasting_add_of_a_million_by_a_million_is_refused() {
    refused(&outer("Add", 1_000_000), &["element count"]);
}

#[test]
fn an_outer_matmul_of_a_million_by_a_million_is_refused() {
    refused(&outer("MatMul", 1_000_000), &["element count"]);
}

#[test]
fn a_concat_of_9000_inputs_is_refused() {
    let inputs = vec!["state"; 9000];
    let b = model(vec![node("Concat", &inputs, "c", vec![attr_int("axis", 0)])], vec![], "c");
    refused(&b, &["Concat", "inputs"]);
}

#[test]
fn a_graph_with_no_output_or_two_is_refused() {
    let nodes = || vec![node("ReduceSum", &["state"], "out", vec![])];
    refused(&model_with(nodes(), vec![], &[], 11), &["outputs"]);
    let mut two = nodes();
    two.push(node("Identity", &["out"], "out2", vec![]));
    refused(&model_with(two, vec![], &["out", "out2"], 11), &["outputs"]);
}

#[test]
fn an_op_outside_the_list_is_refused_naming_it_and_the_list() {
    let b = model(vec![node("Hardmax", &["state"], "h", vec![])], vec![], "h");
    refused(&b, &["Hardmax", "Gemm", "Conv"]);
}

#[test]
fn unknown_wiring_is_refused() {
    // An input no graph input, initializer or earlier node gives.
    refused(&model(vec![node("Relu", &["nowhere"], "r", vec![])], vec![], "r"), &["nowhere"]);
    // An output that no node makes.
    refused(&model_with(vec![node("Relu", &["state"], "r", vec![])], vec![], &["elsewhere"], 13), &["elsewhere"]);
}

// ---- what must still load ---------------------------------------------

#[test]
fn every_committed_model_loads_and_runs() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut paths = vec![root.join("crate/wasm/tests/fixtures/actor_fixture.onnx")];
    let mut dirs = vec![root.join("models")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "onnx") {
                paths.push(p);
            }
        }
    }
    assert!(paths.len() >= 5, "{paths:?}");
    // Other exports to check the same way (an SB3 actor from
    // `sttw.sb3.export_actor_onnx`, say): STTW_ONNX_MODELS=a.onnx:b.onnx.
    let extra = std::env::var("STTW_ONNX_MODELS").unwrap_or_default();
    paths.extend(extra.split(':').filter(|p| !p.is_empty()).map(std::path::PathBuf::from));
    for p in paths {
        let mut a =
            OnnxActor::from_bytes(&std::fs::read(&p).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let t = a.torque_nm(&[1.0; 1681], &[0.0; 10]).unwrap();
        assert!(t.is_finite() && t.abs() <= 10.0, "{}: {t}", p.display());
    }
}

/// An ensemble as `sttw ensemble` writes it (crate/train/src/onnx_export.rs,
/// `ensemble_to_onnx`): every member's nodes and initializers under the
/// prefix `m{i}.`, their torques summed and divided by the count.
fn ensemble_of(members: usize) -> Vec<u8> {
    let actor = pb::ModelProto::decode(&include_bytes!("../../wasm/tests/fixtures/actor_fixture.onnx")[..]).unwrap();
    let mut ensemble = actor.clone();
    let g = ensemble.graph.as_mut().unwrap();
    let one = actor.graph.as_ref().unwrap();
    let (mut nodes, mut inits, mut outs) = (Vec::new(), Vec::new(), Vec::new());
    let keep = |n: &str| n == "grid" || n == "state";
    for i in 0..members {
        let p = |n: &String| if keep(n) { n.clone() } else { format!("m{i}.{n}") };
        for n in &one.node {
            let mut n = n.clone();
            n.name = p(&n.name);
            n.input = n.input.iter().map(p).collect();
            n.output = n.output.iter().map(p).collect();
            nodes.push(n);
        }
        for t in &one.initializer {
            inits.push(pb::TensorProto { name: p(&t.name), ..t.clone() });
        }
        outs.push(format!("m{i}.torque_nm"));
    }
    let refs: Vec<&str> = outs.iter().map(String::as_str).collect();
    nodes.push(node("Sum", &refs, "ensemble.sum", vec![]));
    nodes.push(node("Div", &["ensemble.sum", "ensemble.size"], "torque_nm", vec![]));
    inits.push(floats("ensemble.size", &[1], vec![members as f32]));
    g.node = nodes;
    g.initializer = inits;
    ensemble.encode_to_vec()
}

#[test]
fn an_ensemble_loads_and_averages() {
    let actor = include_bytes!("../../wasm/tests/fixtures/actor_fixture.onnx");
    let (grid, state) = ([1.0f32; 1681], [0.1f32, 7.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let one = OnnxActor::from_bytes(actor).unwrap().torque_nm(&grid, &state).unwrap();
    let three = OnnxActor::from_bytes(&ensemble_of(3)).unwrap().torque_nm(&grid, &state).unwrap();
    assert!((one - three).abs() < 1e-5, "{one} {three}");
}

// ---- structure-aware fuzzing ------------------------------------------

/// Every op of the default ONNX domain (opsets 1 to 21): the generator draws
/// from all of them, not only from the contract's.
const ONNX_OPS: &[&str] = &[
    "Abs",
    "Acos",
    "Acosh",
    "Add",
    "AffineGrid",
    "And",
    "ArgMax",
    "ArgMin",
    "Asin",
    "Asinh",
    "Atan",
    "Atanh",
    "AveragePool",
    "BatchNormalization",
    "Bernoulli",
    "BitShift",
    "BitwiseAnd",
    "BitwiseNot",
    "BitwiseOr",
    "BitwiseXor",
    "BlackmanWindow",
    "Cast",
    "CastLike",
    "Ceil",
    "Celu",
    "CenterCropPad",
    "Clip",
    "Col2Im",
    "Compress",
    "Concat",
    "ConcatFromSequence",
    "Constant",
    "ConstantOfShape",
    "Conv",
    "ConvInteger",
    "ConvTranspose",
    "Cos",
    "Cosh",
    "CumSum",
    "DFT",
    "DeformConv",
    "DepthToSpace",
    "DequantizeLinear",
    "Det",
    "Div",
    "Dropout",
    "DynamicQuantizeLinear",
    "Einsum",
    "Elu",
    "Equal",
    "Erf",
    "Exp",
    "Expand",
    "EyeLike",
    "Flatten",
    "Floor",
    "GRU",
    "Gather",
    "GatherElements",
    "GatherND",
    "Gelu",
    "Gemm",
    "GlobalAveragePool",
    "GlobalLpPool",
    "GlobalMaxPool",
    "Greater",
    "GreaterOrEqual",
    "GridSample",
    "GroupNormalization",
    "HammingWindow",
    "HannWindow",
    "HardSigmoid",
    "HardSwish",
    "Hardmax",
    "Identity",
    "If",
    "InstanceNormalization",
    "IsInf",
    "IsNaN",
    "LRN",
    "LSTM",
    "LayerNormalization",
    "LeakyRelu",
    "Less",
    "LessOrEqual",
    "Log",
    "LogSoftmax",
    "Loop",
    "LpNormalization",
    "LpPool",
    "MatMul",
    "MatMulInteger",
    "Max",
    "MaxPool",
    "MaxRoiPool",
    "MaxUnpool",
    "Mean",
    "MeanVarianceNormalization",
    "MelWeightMatrix",
    "Min",
    "Mish",
    "Mod",
    "Mul",
    "Multinomial",
    "Neg",
    "NegativeLogLikelihoodLoss",
    "NonMaxSuppression",
    "NonZero",
    "Not",
    "OneHot",
    "Optional",
    "OptionalGetElement",
    "OptionalHasElement",
    "Or",
    "PRelu",
    "Pad",
    "Pow",
    "QLinearConv",
    "QLinearMatMul",
    "QuantizeLinear",
    "RNN",
    "RandomNormal",
    "RandomNormalLike",
    "RandomUniform",
    "RandomUniformLike",
    "Range",
    "Reciprocal",
    "ReduceL1",
    "ReduceL2",
    "ReduceLogSum",
    "ReduceLogSumExp",
    "ReduceMax",
    "ReduceMean",
    "ReduceMin",
    "ReduceProd",
    "ReduceSum",
    "ReduceSumSquare",
    "RegexFullMatch",
    "Relu",
    "Reshape",
    "Resize",
    "ReverseSequence",
    "RoiAlign",
    "Round",
    "STFT",
    "Scan",
    "Scatter",
    "ScatterElements",
    "ScatterND",
    "Selu",
    "SequenceAt",
    "SequenceConstruct",
    "SequenceEmpty",
    "SequenceErase",
    "SequenceInsert",
    "SequenceLength",
    "SequenceMap",
    "Shape",
    "Shrink",
    "Sigmoid",
    "Sign",
    "Sin",
    "Sinh",
    "Size",
    "Slice",
    "Softmax",
    "SoftmaxCrossEntropyLoss",
    "Softplus",
    "Softsign",
    "SpaceToDepth",
    "Split",
    "SplitToSequence",
    "Sqrt",
    "Squeeze",
    "StringConcat",
    "StringNormalizer",
    "StringSplit",
    "Sub",
    "Sum",
    "Tan",
    "Tanh",
    "TfIdfVectorizer",
    "ThresholdedRelu",
    "Tile",
    "TopK",
    "Transpose",
    "Trilu",
    "Unique",
    "Unsqueeze",
    "Upsample",
    "Where",
    "Xor",
];

/// Attribute names the ops above read.
const ATTRS: &[&str] = &[
    "axis",
    "axes",
    "kernel_shape",
    "strides",
    "pads",
    "dilations",
    "group",
    "perm",
    "keepdims",
    "transA",
    "transB",
    "alpha",
    "beta",
    "gamma",
    "bias",
    "size",
    "to",
    "value",
    "value_float",
    "value_floats",
    "value_int",
    "value_ints",
    "allowzero",
    "auto_pad",
    "ceil_mode",
    "epsilon",
    "training_mode",
    "depth",
    "mode",
    "output_padding",
    "output_shape",
    "noop_with_empty_axes",
    "min",
    "max",
    "count_include_pad",
    "storage_order",
    "blocksize",
    "k",
];

/// A random small integer, now and then a large or negative one.
fn small_int(r: &mut impl Rng) -> i64 {
    match r.random_range(0..20) {
        0 => -r.random_range(1..4),
        1 => r.random_range(0..5_000_000),
        2 => 0,
        _ => r.random_range(1..8),
    }
}

fn random_tensor(r: &mut impl Rng, name: String) -> pb::TensorProto {
    let rank = r.random_range(0..5);
    let dims: Vec<i64> = (0..rank)
        .map(|_| match r.random_range(0..12) {
            0 if r.random_bool(0.3) => 0,
            1 => 41,
            2 => 10,
            _ => r.random_range(1..6),
        })
        .collect();
    let n = dims.iter().product::<i64>().clamp(0, 4096) as usize;
    let n = if r.random_bool(0.05) { n + 1 } else { n };
    let data_type = [1, 1, 1, 1, 1, 1, 7, 7, 6, 11, 9][r.random_range(0..11)];
    let mut t = pb::TensorProto { name, dims, data_type, ..Default::default() };
    match data_type {
        1 => t.float_data = (0..n).map(|_| r.random_range(-2.0f32..2.0)).collect(),
        7 => t.int64_data = (0..n).map(|_| small_int(r)).collect(),
        6 => t.int32_data = (0..n).map(|_| small_int(r) as i32).collect(),
        _ => t.raw_data = (0..n * 8).map(|_| r.random()).collect(),
    }
    t
}

/// A random attribute, its name mostly one `own` (the op's) holds.
fn random_attr(r: &mut impl Rng, own: &[&str]) -> pb::AttributeProto {
    let name = if !own.is_empty() && r.random_bool(0.9) {
        own[r.random_range(0..own.len())]
    } else {
        ATTRS[r.random_range(0..ATTRS.len())]
    }
    .to_string();
    let mut a = pb::AttributeProto { name, ..Default::default() };
    match r.random_range(0..6) {
        0 => {
            a.r#type = 2;
            a.i = small_int(r);
        }
        1 | 2 => {
            a.r#type = 7;
            a.ints = (0..r.random_range(0..7)).map(|_| small_int(r)).collect();
        }
        3 => {
            a.r#type = 1;
            a.f = r.random_range(-2.0..2.0);
        }
        4 => {
            a.r#type = 3;
            a.s = ["NOTSET", "VALID", "SAME_UPPER", "SAME_LOWER", "x"][r.random_range(0..5)].as_bytes().to_vec();
        }
        _ => {
            a.r#type = 4;
            a.t = Some(random_tensor(r, String::new()));
        }
    }
    a
}

/// A random graph over the actor's two inputs: a few initializers, a few
/// nodes (most of the contract's ops, some of any), wired mostly to the
/// value just made, often closed by a reduction to [1, 1] so that it may
/// load and run.
fn random_model(seed: u64) -> Vec<u8> {
    let r = &mut ChaCha8Rng::seed_from_u64(seed);
    let allowed = sttw_core::control::onnx_guard::ALLOWED_OPS;
    let mut names: Vec<String> = vec!["grid".into(), "state".into()];
    let mut initializer = Vec::new();
    for i in 0..r.random_range(0..4) {
        let t = random_tensor(r, format!("i{i}"));
        names.push(t.name.clone());
        initializer.push(t);
    }
    let mut nodes = Vec::new();
    for k in 0..[1, 1, 2, 2, 3, 3, 4, 6][r.random_range(0..8)] {
        let (op, own) = if r.random_bool(0.7) {
            allowed[r.random_range(0..allowed.len())]
        } else {
            let op = ONNX_OPS[r.random_range(0..ONNX_OPS.len())];
            (op, allowed.iter().find(|(o, _)| *o == op).map_or(&[][..], |(_, a)| *a))
        };
        // Mostly as many inputs as the op takes.
        let typical = match op {
            "Add" | "Sub" | "Mul" | "Div" | "Pow" | "PRelu" | "MatMul" | "Reshape" | "Conv" => 2,
            "Gemm" => 3,
            "BatchNormalization" => 5,
            "Sum" | "Max" | "Min" | "Mean" | "Concat" => r.random_range(1..4),
            "Constant" => 0,
            "Squeeze" | "Unsqueeze" | "ReduceSum" | "ReduceMean" | "ReduceMax" | "ReduceMin" | "Clip" => {
                r.random_range(1..3)
            }
            _ => 1,
        };
        let count = if r.random_bool(0.8) { typical } else { r.random_range(0..6) };
        let mut inputs: Vec<String> = Vec::new();
        for j in 0..count {
            inputs.push(match r.random_range(0..10) {
                0 if r.random_bool(0.3) => String::new(),
                1 if r.random_bool(0.3) => "ghost".into(),
                _ if j == 0 && r.random_bool(0.6) => names[names.len() - 1].clone(),
                _ => names[r.random_range(0..names.len())].clone(),
            });
        }
        let attrs = if own.is_empty() && r.random_bool(0.9) { 0 } else { r.random_range(0..3) };
        let attribute = (0..attrs).map(|_| random_attr(r, own)).collect();
        let out = format!("n{k}");
        let refs: Vec<&str> = inputs.iter().map(String::as_str).collect();
        nodes.push(node(op, &refs, &out, attribute));
        names.push(out);
    }
    let last = names[names.len() - 1].clone();
    let opset = [13, 13, 13, 11, 17, 9, 21, 7, 1][r.random_range(0..9)];
    if r.random_bool(0.5) {
        let mut b = model(nodes, initializer, &last);
        if r.random_bool(0.1) {
            b.truncate(r.random_range(0..b.len()));
        }
        b
    } else {
        let outs: Vec<&str> = match r.random_range(0..10) {
            0 => vec![],
            1 => vec![&last, "state"],
            2 => vec!["ghost"],
            _ => vec![&last],
        };
        model_with(nodes, initializer, &outs, opset)
    }
}

/// A random graph that is mostly well formed: a chain from `grid` or
/// `state` through the contract's ops with attributes drawn inside (and now
/// and then just outside) their bounds and weights of fitting shapes, so
/// that most load and run in tract.
fn random_valid_model(seed: u64) -> Vec<u8> {
    let r = &mut ChaCha8Rng::seed_from_u64(seed);
    let mut init = Vec::new();
    let mut nodes = Vec::new();
    let (mut cur, mut shape): (String, Vec<i64>) =
        if r.random_bool(0.6) { ("grid".into(), vec![1, 1, 41, 41]) } else { ("state".into(), vec![1, 10]) };
    fn weight(init: &mut Vec<pb::TensorProto>, r: &mut ChaCha8Rng, dims: &[i64]) -> String {
        let name = format!("w{}", init.len());
        let n = dims.iter().product::<i64>() as usize;
        init.push(floats(&name, dims, (0..n).map(|_| r.random_range(-1.0f32..1.0)).collect()));
        name
    }
    let off =
        |r: &mut ChaCha8Rng, v: i64| if r.random_bool(0.05) { [0, -1, 65, 4_000_000][r.random_range(0..4)] } else { v };
    for k in 0..r.random_range(1..6) {
        let out = format!("v{k}");
        let (op, ins, attrs, next): (&str, Vec<String>, Vec<pb::AttributeProto>, Vec<i64>) = if shape.len() == 4 {
            let (c, h) = (shape[1], shape[2]);
            match r.random_range(0..9) {
                0..=2 => {
                    let (kk, st, p, d) =
                        (r.random_range(1..6), r.random_range(1..4), r.random_range(0..3), r.random_range(1..3));
                    let m = r.random_range(1..5);
                    let side = (h + 2 * p - ((kk - 1) * d + 1)) / st + 1;
                    if side < 1 {
                        continue;
                    }
                    let w = weight(&mut init, r, &[m, c, kk, kk]);
                    let b = weight(&mut init, r, &[m]);
                    let attrs = vec![
                        attr_ints("kernel_shape", &[kk, kk]),
                        attr_ints("strides", &[off(r, st), st]),
                        attr_ints("pads", &[p, off(r, p), p, p]),
                        attr_ints("dilations", &[d, d]),
                    ];
                    ("Conv", vec![cur.clone(), w, b], attrs, vec![1, m, side, side])
                }
                3 | 4 => {
                    let (kk, st) = (r.random_range(1..4), r.random_range(1..3));
                    let p = r.random_range(0..kk);
                    let side = (h + 2 * p - kk) / st + 1;
                    let op = if r.random_bool(0.5) { "MaxPool" } else { "AveragePool" };
                    let attrs = vec![
                        attr_ints("kernel_shape", &[off(r, kk), kk]),
                        attr_ints("strides", &[st, st]),
                        attr_ints("pads", &[p; 4]),
                    ];
                    (op, vec![cur.clone()], attrs, vec![1, c, side, side])
                }
                5 => {
                    let size = r.random_range(1..6);
                    ("LRN", vec![cur.clone()], vec![attr_int("size", off(r, size))], shape.clone())
                }
                6 => {
                    let ws: Vec<String> = (0..4).map(|_| weight(&mut init, r, &[c])).collect();
                    let mut ins = vec![cur.clone()];
                    ins.extend(ws);
                    ("BatchNormalization", ins, vec![], shape.clone())
                }
                7 => ("GlobalAveragePool", vec![cur.clone()], vec![], vec![1, c, 1, 1]),
                _ => ("Flatten", vec![cur.clone()], vec![attr_int("axis", 1)], vec![1, c * h * shape[3]]),
            }
        } else {
            let f = *shape.last().unwrap_or(&1);
            let rows: i64 = shape[..shape.len().saturating_sub(1)].iter().product();
            match r.random_range(0..10) {
                0 | 1 => {
                    let o = r.random_range(1..17);
                    let o = off(r, o);
                    if !(1..=64).contains(&o) || shape.len() != 2 {
                        ("Relu", vec![cur.clone()], vec![], shape.clone())
                    } else {
                        let w = weight(&mut init, r, &[o, f]);
                        let b = weight(&mut init, r, &[o]);
                        ("Gemm", vec![cur.clone(), w, b], vec![attr_int("transB", 1)], vec![shape[0], o])
                    }
                }
                2 => {
                    let o = r.random_range(1..9);
                    let w = weight(&mut init, r, &[f, o]);
                    let mut next = shape.clone();
                    *next.last_mut().unwrap() = o;
                    ("MatMul", vec![cur.clone(), w], vec![], next)
                }
                3 => {
                    let b = weight(&mut init, r, &[f]);
                    let op = ["Add", "Sub", "Mul", "Div", "Pow", "PRelu", "Max"][r.random_range(0..7)];
                    (op, vec![cur.clone(), b], vec![], shape.clone())
                }
                4 => {
                    let op = ["Softmax", "LogSoftmax"][r.random_range(0..2)];
                    (op, vec![cur.clone()], vec![attr_int("axis", off(r, -1))], shape.clone())
                }
                5 => {
                    let next: Vec<i64> = shape.iter().rev().copied().collect();
                    ("Transpose", vec![cur.clone()], vec![], next)
                }
                6 => {
                    let name = format!("s{k}");
                    init.push(int64s(&name, &[2], &[-1, off(r, 1)]));
                    ("Reshape", vec![cur.clone(), name], vec![], vec![rows * f, 1])
                }
                7 => {
                    let mut next = shape.clone();
                    *next.last_mut().unwrap() = 2 * f;
                    let a = shape.len() as i64 - 1;
                    ("Concat", vec![cur.clone(), cur.clone()], vec![attr_int("axis", off(r, a))], next)
                }
                8 => {
                    let name = format!("s{k}");
                    init.push(int64s(&name, &[1], &[0]));
                    let mut next = shape.clone();
                    next.insert(0, 1);
                    ("Unsqueeze", vec![cur.clone(), name], vec![], next)
                }
                _ => {
                    let op = ["Tanh", "Sigmoid", "Elu", "Softplus", "Abs", "Sqrt", "Log", "Exp", "Erf"]
                        [r.random_range(0..9)];
                    (op, vec![cur.clone()], vec![], shape.clone())
                }
            }
        };
        let refs: Vec<&str> = ins.iter().map(String::as_str).collect();
        nodes.push(node(op, &refs, &out, attrs));
        cur = out;
        shape = next;
    }
    model(nodes, init, &cur)
}

fn fuzz_cases() -> u32 {
    std::env::var("STTW_ONNX_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: fuzz_cases(),
        failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..ProptestConfig::default()
    })]

    /// A clean error, never tract's panic; or an actor whose calls return
    /// (an answer or an error) quickly.
    #[test]
    fn any_random_graph_is_refused_cleanly_or_runs_within_the_bounds(seed in any::<u64>()) {
        let bytes = if seed % 2 == 0 { random_model(seed) } else { random_valid_model(seed) };
        let t = Instant::now();
        match OnnxActor::from_bytes(&bytes) {
            Err(e) => prop_assert!(!matches!(e, ActorError::Panicked(_)), "seed {seed}: {e}"),
            Ok(mut actor) => {
                for x in [0.0f32, 1.0, -1.0, f32::NAN] {
                    let c = Instant::now();
                    let _ = actor.torque_nm(&[x; 1681], &[x; 10]);
                    prop_assert!(c.elapsed() < Duration::from_secs(2), "seed {seed}: a call took {:?}", c.elapsed());
                }
            }
        }
        prop_assert!(t.elapsed() < Duration::from_secs(10), "seed {seed}: {:?}", t.elapsed());
    }
}

/// How the generator's graphs fare (`cargo test -p sttw-core --test
/// onnx_fuzz -- --ignored --nocapture`): that some load and run is what
/// makes the property's second half bite.
#[test]
#[ignore]
fn fuzz_outcomes() {
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for seed in 0..fuzz_cases() as u64 {
        let bytes = if seed % 2 == 0 { random_model(seed) } else { random_valid_model(seed) };
        let key = match OnnxActor::from_bytes(&bytes) {
            Ok(_) => "loaded".to_string(),
            Err(e @ (ActorError::Parse(_) | ActorError::InputShape { .. } | ActorError::Run(_)))
                if std::env::var("STTW_ONNX_FUZZ_TRACT").is_ok() =>
            {
                eprintln!("{seed}: {}", e.to_string().chars().take(200).collect::<String>());
                "tract".into()
            }
            Err(e) if std::env::var("STTW_ONNX_FUZZ_WHY").is_ok() => {
                let m = e.to_string();
                let m = m.split_once("): ").map_or(m.as_str(), |(_, b)| b).to_string();
                m.chars().take(40).collect()
            }
            Err(e) => format!("{e:?}").split(['(', ' ', '{']).next().unwrap_or("").to_string(),
        };
        *counts.entry(key).or_default() += 1;
    }
    eprintln!("{counts:?}");
}

/// A model just inside the arithmetic bound (a 41 × 41 `Conv` of 64
/// channels with pads of 20: 1.8·10⁸ multiply-adds) loads, and a call
/// ends (the times are printed with `--nocapture`; docs/limits.md).
#[test]
fn a_model_near_the_arithmetic_bound_loads_and_each_call_ends() {
    let w = floats("w", &[64, 1, 41, 41], vec![0.001; 64 * 41 * 41]);
    let b = model(
        vec![node(
            "Conv",
            &["grid", "w"],
            "c",
            vec![attr_ints("kernel_shape", &[41, 41]), attr_ints("pads", &[20; 4])],
        )],
        vec![w],
        "c",
    );
    let t = Instant::now();
    let mut a = OnnxActor::from_bytes(&b).unwrap();
    let load = t.elapsed();
    let t = Instant::now();
    let v = a.torque_nm(&[1.0; 1681], &[0.0; 10]).unwrap();
    eprintln!("near the bound: load {load:?}, one call {:?} ({v})", t.elapsed());
    assert!(t.elapsed() < Duration::from_secs(30), "{:?}", t.elapsed());
}

#[test]
fn an_attribute_given_twice_or_two_default_opsets_are_refused() {
    let twice = conv_like("Conv", vec![attr_ints("pads", &[0; 4]), attr_ints("pads", &[BIG; 4])], true);
    refused(&twice, &["pads", "twice"]);
    // Many attributes: refused at once, not compared pairwise (the time
    // is prost decoding them; pairwise would be ~10¹¹ comparisons).
    let many = conv_like("Conv", vec![attr_ints("pads", &[0; 4]); 500_000], true);
    let t = Instant::now();
    refused(&many, &["attributes"]);
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    let mut m = pb::ModelProto::decode(&conv_like("Conv", vec![], true)[..]).unwrap();
    m.opset_import.push(pb::OperatorSetIdProto { domain: "ai.onnx".into(), version: 7 });
    refused(&m.encode_to_vec(), &["versions of the default ONNX op set"]);
}
