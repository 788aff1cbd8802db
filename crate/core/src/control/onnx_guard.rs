//! What an ONNX model may ask of the machine, checked on its protobuf
//! before tract analyses or optimises it: tract folds constants while it
//! optimises, so a 257-byte model whose `ConstantOfShape` asks for
//! [100000, 100000, 1000] floats aborts the process on the allocation (no
//! panic to catch), and one asking for [1000, 1000, 250] stalls a browser
//! tab. An actor needs none of that: its tensors are small, its shapes
//! fixed. The limits are [`OnnxLimits`]; docs/training.md ("The ONNX
//! contract") lists them.

use super::onnx_actor::ActorError;
use prost::Message;
use tract_onnx::pb;

/// The limits every actor model is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnnxLimits {
    /// Largest model file, bytes (the committed actor is 0.45 MB).
    pub max_bytes: usize,
    /// Most elements in any constant (an initializer, a `Constant`), and
    /// largest product of a small integer constant, which may be a shape.
    pub max_elements: u64,
    /// Largest |value| of an integer constant or attribute (axes, pads,
    /// strides and sizes of an actor are small).
    pub max_int: i64,
    /// Most nodes in the graph (the committed actor has 20).
    pub max_nodes: usize,
}

pub const ONNX_LIMITS: OnnxLimits =
    OnnxLimits { max_bytes: 16 * 1024 * 1024, max_elements: 4_000_000, max_int: 4_000_000, max_nodes: 10_000 };

/// Ops that make tensors whose size comes from data (or run subgraphs):
/// a fixed-shape actor needs none of them.
const AMPLIFYING_OPS: [&str; 14] = [
    "ConstantOfShape",
    "Expand",
    "Tile",
    "Range",
    "Resize",
    "Upsample",
    "Loop",
    "Scan",
    "If",
    "RandomNormal",
    "RandomUniform",
    "RandomNormalLike",
    "RandomUniformLike",
    "Multinomial",
];

/// ONNX's FLOAT element type.
const ONNX_FLOAT: i32 = 1;
/// ONNX's integer element types (INT32, INT64, UINT32, UINT64, INT16, INT8, UINT8, UINT16).
const ONNX_INTEGERS: [i32; 8] = [6, 7, 12, 13, 5, 3, 2, 4];

/// Refuses a model that could allocate without bound, or whose declared
/// inputs are not an actor's (`expected`: name-free shapes in order, all
/// float32), naming what is wrong. Returns the decoded model, for tract to
/// read without decoding it again.
pub fn check_actor_model(
    bytes: &[u8],
    expected: &[(&'static str, &[usize])],
    lim: &OnnxLimits,
) -> Result<pb::ModelProto, ActorError> {
    if bytes.len() > lim.max_bytes {
        return Err(ActorError::TooLarge {
            what: "the model file".into(),
            size: bytes.len() as u64,
            max: lim.max_bytes as u64,
        });
    }
    let model = pb::ModelProto::decode(bytes).map_err(|e| ActorError::Parse(e.to_string()))?;
    let graph = model.graph.as_ref().ok_or_else(|| ActorError::Parse("the model has no graph".into()))?;
    if graph.node.len() > lim.max_nodes {
        return Err(ActorError::TooLarge {
            what: "the graph's node count".into(),
            size: graph.node.len() as u64,
            max: lim.max_nodes as u64,
        });
    }
    for t in &graph.initializer {
        check_tensor(&format!("initializer `{}`", t.name), t, lim)?;
    }
    if !graph.sparse_initializer.is_empty() {
        return Err(ActorError::Unsupported("sparse initializers".into()));
    }
    for n in &graph.node {
        let who = || format!("node `{}` ({})", n.name, n.op_type);
        if AMPLIFYING_OPS.contains(&n.op_type.as_str()) {
            return Err(ActorError::Unsupported(format!(
                "{}: this op makes tensors whose size comes from data; an actor needs none",
                who()
            )));
        }
        for a in &n.attribute {
            if a.g.is_some() || !a.graphs.is_empty() {
                return Err(ActorError::Unsupported(format!("{}: subgraphs", who())));
            }
            if a.i.abs() > lim.max_int || a.ints.iter().any(|v| v.abs() > lim.max_int) {
                return Err(ActorError::TooLarge {
                    what: format!("{} attribute `{}`", who(), a.name),
                    size: a.i.unsigned_abs().max(a.ints.iter().map(|v| v.unsigned_abs()).max().unwrap_or(0)),
                    max: lim.max_int as u64,
                });
            }
            if let Some(t) = &a.t {
                check_tensor(&format!("{} attribute `{}`", who(), a.name), t, lim)?;
            }
            for t in &a.tensors {
                check_tensor(&format!("{} attribute `{}`", who(), a.name), t, lim)?;
            }
        }
    }
    check_inputs(graph, expected)?;
    Ok(model)
}

/// One constant tensor: its element count, and for an integer one its
/// values (a shape, pads, an axis) and, when small, their product.
fn check_tensor(what: &str, t: &pb::TensorProto, lim: &OnnxLimits) -> Result<(), ActorError> {
    if t.data_location == Some(1) || !t.external_data.is_empty() {
        return Err(ActorError::Unsupported(format!("{what}: data in an external file")));
    }
    let mut elements: u64 = 1;
    for &d in &t.dims {
        if d < 0 {
            return Err(ActorError::Parse(format!("{what} has a negative dimension {d}")));
        }
        elements = elements.saturating_mul(d as u64);
    }
    if elements > lim.max_elements {
        return Err(ActorError::TooLarge {
            what: format!("{what} ({:?})", t.dims),
            size: elements,
            max: lim.max_elements,
        });
    }
    if ONNX_INTEGERS.contains(&t.data_type) {
        let values = integer_values(t);
        if let Some(v) = values.iter().find(|v| v.abs() > lim.max_int) {
            return Err(ActorError::TooLarge {
                what: format!("{what}: integer {v}"),
                size: v.unsigned_abs(),
                max: lim.max_int as u64,
            });
        }
        // A short positive integer tensor may be a shape: what it would
        // make must fit too.
        if values.len() <= 8 && values.iter().all(|&v| v > 0) {
            let product = values.iter().fold(1u64, |p, &v| p.saturating_mul(v as u64));
            if product > lim.max_elements {
                return Err(ActorError::TooLarge {
                    what: format!("{what}: the shape {values:?}"),
                    size: product,
                    max: lim.max_elements,
                });
            }
        }
    }
    Ok(())
}

/// The integer values of `t`, from whichever field holds them (at most
/// the first 64: only short tensors are shapes).
fn integer_values(t: &pb::TensorProto) -> Vec<i64> {
    const MOST: usize = 64;
    if !t.int64_data.is_empty() {
        return t.int64_data.iter().take(MOST).copied().collect();
    }
    if !t.int32_data.is_empty() {
        return t.int32_data.iter().take(MOST).map(|&v| v as i64).collect();
    }
    if !t.uint64_data.is_empty() {
        return t.uint64_data.iter().take(MOST).map(|&v| v.min(i64::MAX as u64) as i64).collect();
    }
    let raw = &t.raw_data;
    match t.data_type {
        7 => raw.chunks_exact(8).take(MOST).map(|c| i64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect(),
        6 => {
            raw.chunks_exact(4).take(MOST).map(|c| i32::from_le_bytes(c.try_into().unwrap_or([0; 4])) as i64).collect()
        }
        13 => raw
            .chunks_exact(8)
            .take(MOST)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8])).min(i64::MAX as u64) as i64)
            .collect(),
        12 => {
            raw.chunks_exact(4).take(MOST).map(|c| u32::from_le_bytes(c.try_into().unwrap_or([0; 4])) as i64).collect()
        }
        _ => Vec::new(),
    }
}

/// The graph's declared inputs (those that are not initializers) are the
/// actor's, in order: float32, and where a shape is declared, the actor's
/// (a symbolic dimension stands for any).
fn check_inputs(graph: &pb::GraphProto, expected: &[(&'static str, &[usize])]) -> Result<(), ActorError> {
    let inits: std::collections::HashSet<&str> = graph.initializer.iter().map(|t| t.name.as_str()).collect();
    let inputs: Vec<&pb::ValueInfoProto> = graph.input.iter().filter(|i| !inits.contains(i.name.as_str())).collect();
    if inputs.len() != expected.len() {
        return Err(ActorError::Arity { what: "inputs", found: inputs.len(), expected: expected.len() });
    }
    for (i, (&(name, want), got)) in expected.iter().zip(&inputs).enumerate() {
        let Some(pb::type_proto::Value::TensorType(tt)) = got.r#type.as_ref().and_then(|t| t.value.as_ref()) else {
            continue;
        };
        if tt.elem_type != 0 && tt.elem_type != ONNX_FLOAT {
            return Err(ActorError::InputType { index: i, input: name, found: onnx_type_name(tt.elem_type) });
        }
        let Some(shape) = &tt.shape else { continue };
        let declared: Vec<Option<i64>> = shape
            .dim
            .iter()
            .map(|d| match &d.value {
                Some(pb::tensor_shape_proto::dimension::Value::DimValue(v)) => Some(*v),
                _ => None,
            })
            .collect();
        let fits = declared.len() == want.len()
            && declared.iter().zip(want.iter()).all(|(d, &w)| d.is_none_or(|d| d == w as i64));
        if !fits {
            let shown: Vec<String> = declared.iter().map(|d| d.map_or("?".into(), |d| d.to_string())).collect();
            return Err(ActorError::DeclaredShape {
                index: i,
                input: name,
                found: format!("[{}]", shown.join(", ")),
                expected: format!("{want:?}"),
            });
        }
    }
    Ok(())
}

/// ONNX's name of an element type.
pub fn onnx_type_name(t: i32) -> String {
    let name = match t {
        1 => "float32",
        2 => "uint8",
        3 => "int8",
        4 => "uint16",
        5 => "int16",
        6 => "int32",
        7 => "int64",
        8 => "string",
        9 => "bool",
        10 => "float16",
        11 => "float64",
        12 => "uint32",
        13 => "uint64",
        16 => "bfloat16",
        _ => return format!("element type {t}"),
    };
    name.into()
}
