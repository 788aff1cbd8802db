//! What an ONNX model may ask of the machine, checked on its protobuf
//! before tract analyses or optimises it. tract folds constants and sizes
//! its buffers while it optimises, and where an allocation fails it panics
//! or aborts the process (a 257-byte `ConstantOfShape`, a `Pad` of 4·10⁶, a
//! `Conv` with huge pads, a broadcasting `Add` of 10⁶ × 10⁶): a check of a
//! few constants cannot rule that out, so the contract is built the other
//! way round.
//!
//! - **An allow-list of ops** ([`ALLOWED_OPS`]): those our exporter writes
//!   (crate/train/src/onnx_export.rs, the ensemble's `Sum` included), those
//!   an SB3 actor exported by `torch.onnx` uses (crate/py/python/sttw/sb3.py:
//!   `Constant`, `Reshape`, `Pow`), and a short list of common alternatives
//!   (`MatMul`, `Sigmoid`, `LRN`, `BatchNormalization`, pooling, …). Each op's
//!   attributes are named and bounded (kernel, pads, strides, dilations,
//!   group, axes); an unknown attribute is refused.
//! - **Static shape inference** from the fixed inputs (grid [1, 1, 41, 41],
//!   state [1, 10]) over those ops, node by node in the graph's order, so
//!   every tensor's shape is known before anything is allocated: each is
//!   held to [`OnnxLimits::max_tensor_elements`], all of them together to
//!   [`OnnxLimits::max_total_bytes`], and the arithmetic of one call to
//!   [`OnnxLimits::max_work`].
//! - **A well-formed actor graph**: the two inputs as declared, exactly one
//!   output made by a node, every node input defined before it is used, each
//!   name defined once.
//!
//! The limits are [`ONNX_LIMITS`]; docs/limits.md lists them with their
//! reasons, docs/training.md ("The ONNX contract") the ops.

use super::onnx_actor::ActorError;
use prost::Message;
use std::collections::HashMap;
use tract_onnx::pb;

/// The limits every actor model is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnnxLimits {
    /// Largest model file, bytes (the committed actor is 0.45 MB).
    pub max_bytes: usize,
    /// Most elements in any constant (an initializer, a `Constant`), and
    /// largest product of a small integer constant, which may be a shape.
    pub max_elements: u64,
    /// Largest |value| of an integer constant or attribute.
    pub max_int: i64,
    /// Most nodes in the graph (the committed actor has 20, an ensemble of
    /// n members 20 n + 2: 742 for the 37 that fit in `max_bytes`).
    pub max_nodes: usize,
    /// Most inputs of one node (`Concat`, `Sum`, `Max`, …; an ensemble's
    /// `Sum` has one per member).
    pub max_node_inputs: usize,
    /// Largest rank of any tensor.
    pub max_rank: usize,
    /// Largest kernel side, stride, dilation, pad, `LRN` size.
    pub max_window: i64,
    /// Most elements of any one tensor, as inferred from the fixed inputs.
    pub max_tensor_elements: u64,
    /// Most bytes of all tensors together (inputs, constants and every
    /// node's output, as if none were freed).
    pub max_total_bytes: u64,
    /// Most arithmetic of one call: multiply-adds of `Conv`/`Gemm`/`MatMul`,
    /// window elements of pooling, one per element of any other output.
    pub max_work: u64,
}

pub const ONNX_LIMITS: OnnxLimits = OnnxLimits {
    max_bytes: 16 * 1024 * 1024,
    max_elements: 4_000_000,
    max_int: 4_000_000,
    max_nodes: 1000,
    max_node_inputs: 64,
    max_rank: 6,
    max_window: 64,
    max_tensor_elements: 16 * 1024 * 1024,
    max_total_bytes: 256 * 1024 * 1024,
    max_work: 256 * 1024 * 1024,
};

/// The ops an actor may use (default ONNX domain), each with the names of
/// the attributes it may carry.
pub const ALLOWED_OPS: &[(&str, &[&str])] = &[
    // What our exporter writes (the ensemble adds Sum).
    ("Conv", &["kernel_shape", "strides", "pads", "dilations", "group", "auto_pad"]),
    ("Relu", &[]),
    ("Mul", &[]),
    ("Add", &[]),
    ("Log", &[]),
    ("Exp", &[]),
    ("Div", &[]),
    ("Flatten", &["axis"]),
    ("Gemm", &["alpha", "beta", "transA", "transB"]),
    ("Concat", &["axis"]),
    ("Tanh", &[]),
    ("Sum", &[]),
    // What torch.onnx writes for an SB3 actor besides.
    ("Constant", &["value", "value_float", "value_floats", "value_int", "value_ints"]),
    ("Reshape", &["allowzero"]),
    ("Pow", &[]),
    ("Sub", &[]),
    ("Identity", &[]),
    // Common alternatives.
    ("MatMul", &[]),
    ("Sigmoid", &[]),
    ("LRN", &["alpha", "beta", "bias", "size"]),
    ("BatchNormalization", &["epsilon", "momentum", "training_mode"]),
    ("MaxPool", &["kernel_shape", "strides", "pads", "dilations", "ceil_mode", "auto_pad", "storage_order"]),
    ("AveragePool", &["kernel_shape", "strides", "pads", "ceil_mode", "count_include_pad", "auto_pad"]),
    ("GlobalAveragePool", &[]),
    ("GlobalMaxPool", &[]),
    ("LeakyRelu", &["alpha"]),
    ("Elu", &["alpha"]),
    ("Selu", &["alpha", "gamma"]),
    ("HardSigmoid", &["alpha", "beta"]),
    ("Softplus", &[]),
    ("Softsign", &[]),
    ("Abs", &[]),
    ("Neg", &[]),
    ("Sqrt", &[]),
    ("Reciprocal", &[]),
    ("Erf", &[]),
    ("Clip", &["min", "max"]),
    ("Max", &[]),
    ("Min", &[]),
    ("Mean", &[]),
    ("PRelu", &[]),
    ("Softmax", &["axis"]),
    ("LogSoftmax", &["axis"]),
    ("Transpose", &["perm"]),
    ("Squeeze", &["axes"]),
    ("Unsqueeze", &["axes"]),
    ("ReduceSum", &["axes", "keepdims", "noop_with_empty_axes"]),
    ("ReduceMean", &["axes", "keepdims", "noop_with_empty_axes"]),
    ("ReduceMax", &["axes", "keepdims", "noop_with_empty_axes"]),
    ("ReduceMin", &["axes", "keepdims", "noop_with_empty_axes"]),
    ("Cast", &["to", "saturate"]),
];

/// The default-domain opsets the contract reads (our export writes 13,
/// `sttw.sb3` 17): below 9 several ops had other inputs and attributes.
pub const OPSETS: std::ops::RangeInclusive<i64> = 9..=21;

/// ONNX's FLOAT element type.
const ONNX_FLOAT: i32 = 1;
/// ONNX's INT32 and INT64.
const ONNX_INT32: i32 = 6;
const ONNX_INT64: i32 = 7;
/// ONNX's integer element types (INT32, INT64, UINT32, UINT64, INT16, INT8, UINT8, UINT16).
const ONNX_INTEGERS: [i32; 8] = [6, 7, 12, 13, 5, 3, 2, 4];

/// A node as errors name it: by its name, or by its place when unnamed.
fn node_label(n: &pb::NodeProto, index: usize) -> String {
    if n.name.is_empty() {
        format!("node {} of the graph", index + 1)
    } else {
        format!("node `{}`", n.name)
    }
}

/// The allow-list as one line, for errors.
fn allowed_list() -> String {
    ALLOWED_OPS.iter().map(|(o, _)| *o).collect::<Vec<_>>().join(", ")
}

/// Refuses a model that is not an actor under the contract (an op outside
/// [`ALLOWED_OPS`], an attribute out of its bounds, a tensor, a total or a
/// call past `lim`, inputs that are not `expected` — shapes in order, all
/// float32 —, not exactly one output, unknown wiring), naming what is
/// wrong. Returns the decoded model, for tract to read without decoding it
/// again.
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
    let mut model = pb::ModelProto::decode(bytes).map_err(|e| ActorError::Parse(e.to_string()))?;
    let opset = default_opset(&model)?;
    let graph = model.graph.as_mut().ok_or_else(|| ActorError::Parse("the model has no graph".into()))?;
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
    for (index, n) in graph.node.iter().enumerate() {
        let who = || format!("{} ({})", node_label(n, index), n.op_type);
        let Some((_, attrs)) = ALLOWED_OPS.iter().find(|(o, _)| *o == n.op_type) else {
            return Err(ActorError::OpNotAllowed {
                node: node_label(n, index),
                op: n.op_type.clone(),
                allowed: allowed_list(),
            });
        };
        if !(n.domain.is_empty() || n.domain == "ai.onnx") {
            return Err(ActorError::Unsupported(format!("{}: the op domain `{}`", who(), n.domain)));
        }
        if n.input.len() > lim.max_node_inputs {
            return Err(ActorError::TooLarge {
                what: format!("the number of inputs of {}", who()),
                size: n.input.len() as u64,
                max: lim.max_node_inputs as u64,
            });
        }
        if n.attribute.len() > attrs.len() {
            return Err(ActorError::Graph(format!(
                "{} has {} attributes; the contract reads at most {} for this op",
                who(),
                n.attribute.len(),
                attrs.len()
            )));
        }
        for (i, a) in n.attribute.iter().enumerate() {
            if n.attribute[..i].iter().any(|b| b.name == a.name) {
                return Err(ActorError::Graph(format!("{}: the attribute `{}` is given twice", who(), a.name)));
            }
            if !attrs.contains(&a.name.as_str()) {
                return Err(ActorError::Graph(format!(
                    "{}: the attribute `{}` (the contract reads {} for this op)",
                    who(),
                    a.name,
                    if attrs.is_empty() { "none".to_string() } else { attrs.join(", ") }
                )));
            }
            let want = attribute_type(&a.name);
            if a.r#type != want {
                return Err(ActorError::Graph(format!(
                    "{}: the attribute `{}` is of ONNX attribute type {}; the contract's is {want}",
                    who(),
                    a.name,
                    a.r#type
                )));
            }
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
    let inputs = check_inputs(graph, expected)?;
    if graph.output.len() != 1 {
        return Err(ActorError::Arity { what: "outputs", found: graph.output.len(), expected: 1 });
    }
    infer_graph(graph, &inputs, opset, lim)?;
    // Shapes of intermediate values are hints tract may read; the inferred
    // ones follow from the inputs, so a hostile hint has no say.
    graph.value_info.clear();
    Ok(model)
}

/// ONNX's attribute type (FLOAT 1, INT 2, STRING 3, TENSOR 4, FLOATS 6,
/// INTS 7) of each attribute name in [`ALLOWED_OPS`].
fn attribute_type(name: &str) -> i32 {
    match name {
        "alpha" | "beta" | "gamma" | "bias" | "epsilon" | "momentum" | "min" | "max" | "value_float" => 1,
        "auto_pad" => 3,
        "value" => 4,
        "value_floats" => 6,
        "kernel_shape" | "strides" | "pads" | "dilations" | "perm" | "axes" | "value_ints" => 7,
        _ => 2,
    }
}

/// The version of the default ONNX domain the model imports.
fn default_opset(model: &pb::ModelProto) -> Result<i64, ActorError> {
    let default: Vec<i64> =
        model.opset_import.iter().filter(|o| o.domain.is_empty() || o.domain == "ai.onnx").map(|o| o.version).collect();
    let &[v] = default.as_slice() else {
        return Err(ActorError::Graph(format!(
            "it imports {} versions of the default ONNX op set; an actor imports one",
            default.len()
        )));
    };
    if !OPSETS.contains(&v) {
        return Err(ActorError::Graph(format!(
            "it is written for ONNX opset {v}; the contract reads opsets {} to {}",
            OPSETS.start(),
            OPSETS.end()
        )));
    }
    Ok(v)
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
    if t.dims.contains(&0) {
        return Err(ActorError::Graph(format!("{what} is empty ({:?})", t.dims)));
    }
    let size = elem_size(t.data_type).ok_or_else(|| {
        ActorError::Graph(format!(
            "{what} is {}; the contract's tensors are float32, int32 or int64",
            onnx_type_name(t.data_type)
        ))
    })?;
    let stored = match t.data_type {
        ONNX_FLOAT => t.float_data.len(),
        ONNX_INT32 => t.int32_data.len(),
        _ => t.int64_data.len(),
    };
    let stored = if t.raw_data.is_empty() {
        stored as u64
    } else if stored == 0 && (t.raw_data.len() as u64).is_multiple_of(size) {
        t.raw_data.len() as u64 / size
    } else {
        u64::MAX
    };
    if stored != elements {
        return Err(ActorError::Graph(format!(
            "{what} declares {elements} elements ({:?}) but holds {}",
            t.dims,
            if stored == u64::MAX { "its data twice or a partial element".to_string() } else { stored.to_string() }
        )));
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
/// (a symbolic dimension stands for any). Returns their names and shapes.
fn check_inputs(
    graph: &pb::GraphProto,
    expected: &[(&'static str, &[usize])],
) -> Result<Vec<(String, Vec<u64>)>, ActorError> {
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
    Ok(inputs
        .iter()
        .zip(expected)
        .map(|(i, (_, want))| (i.name.clone(), want.iter().map(|&d| d as u64).collect()))
        .collect())
}

/// What the guard knows of a value: its element type, its shape, and for a
/// short integer constant its values (a shape, axes).
#[derive(Debug, Clone)]
struct Val {
    dt: i32,
    shape: Vec<u64>,
    ints: Option<Vec<i64>>,
}

/// Bytes of one element of the contract's element types.
fn elem_size(dt: i32) -> Option<u64> {
    match dt {
        ONNX_FLOAT | ONNX_INT32 => Some(4),
        ONNX_INT64 => Some(8),
        _ => None,
    }
}

fn numel(s: &[u64]) -> u64 {
    s.iter().fold(1u64, |p, &d| p.saturating_mul(d))
}

fn tensor_val(t: &pb::TensorProto) -> Val {
    let shape: Vec<u64> = t.dims.iter().map(|&d| d as u64).collect();
    let ints = (t.data_type != ONNX_FLOAT && numel(&shape) <= 64).then(|| integer_values(t));
    Val { dt: t.data_type, shape, ints }
}

/// The values defined so far and what they cost.
struct Inference<'l> {
    env: HashMap<String, Val>,
    total_bytes: u64,
    work: u64,
    lim: &'l OnnxLimits,
}

impl Inference<'_> {
    fn define(&mut self, name: &str, v: Val, who: &str) -> Result<(), ActorError> {
        if name.is_empty() {
            return Err(ActorError::Graph(format!("{who} makes a value with no name")));
        }
        if self.env.contains_key(name) {
            return Err(ActorError::Graph(format!("`{name}` ({who}) is defined twice")));
        }
        if v.shape.len() > self.lim.max_rank {
            return Err(ActorError::TooLarge {
                what: format!("the rank of `{name}` ({who})"),
                size: v.shape.len() as u64,
                max: self.lim.max_rank as u64,
            });
        }
        if v.shape.contains(&0) {
            return Err(ActorError::Graph(format!("`{name}` ({who}) would be empty ({:?})", v.shape)));
        }
        let elements = numel(&v.shape);
        if elements > self.lim.max_tensor_elements {
            return Err(ActorError::TooLarge {
                what: format!("the element count of `{name}` ({who}, {:?})", v.shape),
                size: elements,
                max: self.lim.max_tensor_elements,
            });
        }
        let size = elem_size(v.dt)
            .ok_or_else(|| ActorError::Graph(format!("`{name}` ({who}) would be {}", onnx_type_name(v.dt))))?;
        self.total_bytes = self.total_bytes.saturating_add(elements.saturating_mul(size));
        if self.total_bytes > self.lim.max_total_bytes {
            return Err(ActorError::TooLarge {
                what: format!("the bytes of all tensors up to `{name}` ({who})"),
                size: self.total_bytes,
                max: self.lim.max_total_bytes,
            });
        }
        self.env.insert(name.to_string(), v);
        Ok(())
    }
}

/// Every value's shape from the fixed `inputs`, node by node in the
/// graph's order (ONNX's nodes are topologically sorted), each held to
/// `lim`; the one output must be a value the graph defines.
fn infer_graph(
    graph: &pb::GraphProto,
    inputs: &[(String, Vec<u64>)],
    opset: i64,
    lim: &OnnxLimits,
) -> Result<(), ActorError> {
    let mut inf = Inference { env: HashMap::new(), total_bytes: 0, work: 0, lim };
    for (name, shape) in inputs {
        inf.define(name, Val { dt: ONNX_FLOAT, shape: shape.clone(), ints: None }, "an input")?;
    }
    for t in &graph.initializer {
        inf.define(&t.name, tensor_val(t), "an initializer")?;
    }
    for (index, n) in graph.node.iter().enumerate() {
        let who = format!("{} ({})", node_label(n, index), n.op_type);
        let mut ins = Vec::with_capacity(n.input.len());
        for i in &n.input {
            if i.is_empty() {
                ins.push(None);
                continue;
            }
            let v = inf.env.get(i).ok_or_else(|| {
                ActorError::Graph(format!(
                    "{who} reads `{i}`, which is no graph input, initializer or earlier node's output"
                ))
            })?;
            ins.push(Some(v));
        }
        if n.output.len() != 1 {
            return Err(ActorError::Graph(format!(
                "{who} has {} outputs; the contract's ops have one",
                n.output.len()
            )));
        }
        let (out, cost) = infer_node(n, &ins, opset, lim).map_err(|m| ActorError::Graph(format!("{who}: {m}")))?;
        inf.define(&n.output[0], out, &who)?;
        inf.work = inf.work.saturating_add(cost);
        if inf.work > lim.max_work {
            return Err(ActorError::TooLarge {
                what: format!("the arithmetic of one call (multiply-adds and element operations) up to {who}"),
                size: inf.work,
                max: lim.max_work,
            });
        }
    }
    let out = &graph.output[0].name;
    if !inf.env.contains_key(out) {
        return Err(ActorError::Graph(format!("the graph's output `{out}` is made by no node")));
    }
    Ok(())
}

fn attr<'a>(n: &'a pb::NodeProto, name: &str) -> Option<&'a pb::AttributeProto> {
    n.attribute.iter().find(|a| a.name == name)
}

fn attr_int(n: &pb::NodeProto, name: &str, default: i64) -> i64 {
    attr(n, name).map_or(default, |a| a.i)
}

fn attr_ints(n: &pb::NodeProto, name: &str) -> Option<Vec<i64>> {
    attr(n, name).map(|a| a.ints.clone())
}

/// An int attribute that must be one of `allowed`.
fn attr_choice(n: &pb::NodeProto, name: &str, default: i64, allowed: &[i64]) -> Result<i64, String> {
    let v = attr_int(n, name, default);
    if allowed.contains(&v) {
        Ok(v)
    } else {
        Err(format!("`{name}` is {v}; the contract allows {allowed:?}"))
    }
}

/// `ins` has `min..=max` entries and the first `min` are given.
fn arity(ins: &[Option<&Val>], min: usize, max: usize) -> Result<(), String> {
    if ins.len() < min || ins.len() > max {
        let want = if min == max { min.to_string() } else { format!("{min} to {max}") };
        return Err(format!("it has {} inputs; the op takes {want}", ins.len()));
    }
    if ins[..min].iter().any(|i| i.is_none()) {
        return Err("a required input is empty".into());
    }
    Ok(())
}

/// Input `i`, which [`arity`] has checked is given.
fn input<'a>(ins: &[Option<&'a Val>], i: usize) -> &'a Val {
    ins[i].expect("checked by arity")
}

fn floats_only(ins: &[Option<&Val>]) -> Result<(), String> {
    match ins.iter().flatten().find(|v| v.dt != ONNX_FLOAT) {
        Some(v) => Err(format!("an input is {}; the op takes float32", onnx_type_name(v.dt))),
        None => Ok(()),
    }
}

/// `values` each in `lo..=hi`, named `what` in the error.
fn bounded(what: &str, values: &[i64], lo: i64, hi: i64) -> Result<(), String> {
    match values.iter().find(|&&v| v < lo || v > hi) {
        Some(v) => Err(format!("`{what}` holds {v}; the contract allows {lo} to {hi}")),
        None => Ok(()),
    }
}

/// `a` as an index of a rank-`r` tensor (negative from the end).
fn axis(a: i64, r: usize) -> Result<usize, String> {
    let r = r as i64;
    if a < -r || a >= r {
        return Err(format!("axis {a} is outside a rank-{r} tensor"));
    }
    Ok(if a < 0 { a + r } else { a } as usize)
}

/// Normalised, distinct `axes` of a rank-`r` tensor.
fn axes(list: &[i64], r: usize) -> Result<Vec<usize>, String> {
    let mut out = Vec::with_capacity(list.len());
    for &a in list {
        let a = axis(a, r)?;
        if out.contains(&a) {
            return Err(format!("axis {a} is named twice"));
        }
        out.push(a);
    }
    Ok(out)
}

/// NumPy's broadcast of two shapes.
fn broadcast(a: &[u64], b: &[u64]) -> Result<Vec<u64>, String> {
    let r = a.len().max(b.len());
    let at = |s: &[u64], i: usize| if i + s.len() >= r { s[i + s.len() - r] } else { 1 };
    (0..r)
        .map(|i| match (at(a, i), at(b, i)) {
            (x, y) if x == y || y == 1 => Ok(x),
            (1, y) => Ok(y),
            _ => Err(format!("the shapes {a:?} and {b:?} do not broadcast")),
        })
        .collect()
}

/// The axes a node names, from its attribute (opsets before `input_from`)
/// or its second input (from `input_from` on, a constant).
fn node_axes(n: &pb::NodeProto, ins: &[Option<&Val>], opset: i64, input_from: i64) -> Result<Option<Vec<i64>>, String> {
    if opset < input_from {
        if ins.len() > 1 {
            return Err(format!("at opset {opset} the axes are an attribute, not an input"));
        }
        return Ok(attr_ints(n, "axes"));
    }
    if attr(n, "axes").is_some() {
        return Err(format!("at opset {opset} the axes are an input, not an attribute"));
    }
    match ins.get(1).copied().flatten() {
        None => Ok(None),
        Some(v) if v.dt == ONNX_INT64 && v.shape.len() == 1 => {
            v.ints.clone().map(Some).ok_or_else(|| "the axes must be a constant".into())
        }
        Some(_) => Err("the axes must be a constant int64 vector".into()),
    }
}

/// The output of an allowed op, and its arithmetic, from its inputs.
fn infer_node(n: &pb::NodeProto, ins: &[Option<&Val>], opset: i64, lim: &OnnxLimits) -> Result<(Val, u64), String> {
    let float = |shape: Vec<u64>| Val { dt: ONNX_FLOAT, shape, ints: None };
    let win = lim.max_window;
    let op = n.op_type.as_str();
    match op {
        "Relu" | "Log" | "Exp" | "Tanh" | "Sigmoid" | "LeakyRelu" | "Elu" | "Selu" | "HardSigmoid" | "Softplus"
        | "Softsign" | "Abs" | "Neg" | "Sqrt" | "Reciprocal" | "Erf" => {
            arity(ins, 1, 1)?;
            floats_only(ins)?;
            let s = input(ins, 0).shape.clone();
            let c = numel(&s);
            Ok((float(s), c))
        }
        "Identity" => {
            arity(ins, 1, 1)?;
            let v = input(ins, 0).clone();
            let c = numel(&v.shape);
            Ok((v, c))
        }
        "Clip" => {
            if opset < 11 {
                arity(ins, 1, 1)?;
            } else {
                if attr(n, "min").is_some() || attr(n, "max").is_some() {
                    return Err(format!("at opset {opset} min and max are inputs, not attributes"));
                }
                arity(ins, 1, 3)?;
                if ins[1..].iter().flatten().any(|v| numel(&v.shape) != 1) {
                    return Err("min and max must be scalars".into());
                }
            }
            floats_only(ins)?;
            let s = input(ins, 0).shape.clone();
            let c = numel(&s);
            Ok((float(s), c))
        }
        "Add" | "Sub" | "Mul" | "Div" | "Pow" | "PRelu" => {
            arity(ins, 2, 2)?;
            floats_only(ins)?;
            let (a, b) = (&input(ins, 0).shape, &input(ins, 1).shape);
            let s = broadcast(a, b)?;
            if op == "PRelu" && &s != a {
                return Err(format!("the slope {b:?} does not broadcast to the input {a:?}"));
            }
            let c = numel(&s);
            Ok((float(s), c))
        }
        "Sum" | "Max" | "Min" | "Mean" => {
            arity(ins, 1, lim.max_node_inputs)?;
            if ins.iter().any(|i| i.is_none()) {
                return Err("an input is empty".into());
            }
            floats_only(ins)?;
            let mut s = input(ins, 0).shape.clone();
            for i in 1..ins.len() {
                s = broadcast(&s, &input(ins, i).shape)?;
            }
            let c = numel(&s).saturating_mul(ins.len() as u64);
            Ok((float(s), c))
        }
        "MatMul" => {
            arity(ins, 2, 2)?;
            floats_only(ins)?;
            let (mut a, mut b) = (input(ins, 0).shape.clone(), input(ins, 1).shape.clone());
            if a.is_empty() || b.is_empty() {
                return Err("MatMul of a scalar".into());
            }
            let (a1, b1) = (a.len() == 1, b.len() == 1);
            if a1 {
                a.insert(0, 1);
            }
            if b1 {
                b.push(1);
            }
            let (m, k) = (a[a.len() - 2], a[a.len() - 1]);
            let (k2, nn) = (b[b.len() - 2], b[b.len() - 1]);
            if k != k2 {
                return Err(format!(
                    "the shapes {:?} and {:?} do not multiply",
                    input(ins, 0).shape,
                    input(ins, 1).shape
                ));
            }
            let mut s = broadcast(&a[..a.len() - 2], &b[..b.len() - 2])?;
            if !a1 {
                s.push(m);
            }
            if !b1 {
                s.push(nn);
            }
            let c = numel(&s).saturating_mul(k);
            Ok((float(s), c))
        }
        "Gemm" => {
            arity(ins, 2, 3)?;
            floats_only(ins)?;
            let (a, b) = (&input(ins, 0).shape, &input(ins, 1).shape);
            if a.len() != 2 || b.len() != 2 {
                return Err(format!("Gemm of {a:?} and {b:?}: both must be matrices"));
            }
            let ta = attr_choice(n, "transA", 0, &[0, 1])? == 1;
            let tb = attr_choice(n, "transB", 0, &[0, 1])? == 1;
            let (m, k) = if ta { (a[1], a[0]) } else { (a[0], a[1]) };
            let (k2, nn) = if tb { (b[1], b[0]) } else { (b[0], b[1]) };
            if k != k2 {
                return Err(format!("the shapes {a:?} and {b:?} do not multiply"));
            }
            if let Some(Some(cv)) = ins.get(2) {
                if cv.shape.len() > 2 || broadcast(&cv.shape, &[m, nn])? != [m, nn] {
                    return Err(format!("C {:?} does not broadcast to [{m}, {nn}]", cv.shape));
                }
            }
            Ok((float(vec![m, nn]), m.saturating_mul(nn).saturating_mul(k)))
        }
        "Conv" | "MaxPool" | "AveragePool" => window_op(n, ins, lim),
        "GlobalAveragePool" | "GlobalMaxPool" => {
            arity(ins, 1, 1)?;
            floats_only(ins)?;
            let x = &input(ins, 0).shape;
            if !(3..=5).contains(&x.len()) {
                return Err(format!("the input {x:?} is not [N, C, spatial…] of 1 to 3 spatial axes"));
            }
            let mut s = x[..2].to_vec();
            s.resize(x.len(), 1);
            Ok((float(s), numel(x)))
        }
        "BatchNormalization" => {
            arity(ins, 5, 5)?;
            floats_only(ins)?;
            attr_choice(n, "training_mode", 0, &[0])?;
            let x = &input(ins, 0).shape;
            if x.len() < 2 {
                return Err(format!("the input {x:?} has no channel axis"));
            }
            if (1..5).any(|i| input(ins, i).shape != [x[1]]) {
                return Err(format!("scale, bias, mean and variance must be [{}]", x[1]));
            }
            Ok((float(x.clone()), numel(x)))
        }
        "LRN" => {
            arity(ins, 1, 1)?;
            floats_only(ins)?;
            let x = &input(ins, 0).shape;
            if x.len() != 4 {
                return Err(format!("the input {x:?} is not [N, C, H, W]"));
            }
            let size = attr(n, "size").ok_or("LRN needs its `size`")?.i;
            bounded("size", &[size], 1, win)?;
            Ok((float(x.clone()), numel(x).saturating_mul(size as u64)))
        }
        "Softmax" | "LogSoftmax" => {
            arity(ins, 1, 1)?;
            floats_only(ins)?;
            let x = &input(ins, 0).shape;
            if x.is_empty() {
                return Err("softmax of a scalar".into());
            }
            axis(attr_int(n, "axis", if opset < 13 { 1 } else { -1 }), x.len())?;
            Ok((float(x.clone()), numel(x).saturating_mul(3)))
        }
        "Flatten" => {
            arity(ins, 1, 1)?;
            let v = input(ins, 0);
            let r = v.shape.len();
            let a = attr_int(n, "axis", 1);
            if a < -(r as i64) || a > r as i64 {
                return Err(format!("axis {a} is outside a rank-{r} tensor"));
            }
            let a = if a < 0 { a + r as i64 } else { a } as usize;
            let s = vec![numel(&v.shape[..a]), numel(&v.shape[a..])];
            Ok((Val { dt: v.dt, shape: s, ints: v.ints.clone() }, numel(&v.shape)))
        }
        "Reshape" => {
            arity(ins, 2, 2)?;
            let (v, sh) = (input(ins, 0), input(ins, 1));
            let Some(target) = sh.ints.as_ref().filter(|_| sh.dt == ONNX_INT64 && sh.shape.len() == 1) else {
                return Err("the shape must be a constant int64 vector".into());
            };
            if target.len() > lim.max_rank {
                return Err(format!("the shape {target:?} has more than {} axes", lim.max_rank));
            }
            let allowzero = attr_choice(n, "allowzero", 0, &[0, 1])? == 1;
            let mut s = Vec::with_capacity(target.len());
            let mut free = None;
            for (i, &d) in target.iter().enumerate() {
                match d {
                    -1 if free.is_none() => {
                        free = Some(i);
                        s.push(1);
                    }
                    0 if !allowzero && i < v.shape.len() => s.push(v.shape[i]),
                    d if d > 0 => s.push(d as u64),
                    _ => return Err(format!("the shape {target:?} is not one the contract reads")),
                }
            }
            let (have, known) = (numel(&v.shape), numel(&s));
            if let Some(i) = free {
                if !have.is_multiple_of(known) {
                    return Err(format!("{:?} cannot be reshaped to {target:?}", v.shape));
                }
                s[i] = have / known;
            } else if have != known {
                return Err(format!("{:?} cannot be reshaped to {target:?}", v.shape));
            }
            Ok((Val { dt: v.dt, shape: s, ints: v.ints.clone() }, have))
        }
        "Concat" => {
            arity(ins, 1, lim.max_node_inputs)?;
            if ins.iter().any(|i| i.is_none()) {
                return Err("an input is empty".into());
            }
            let first = input(ins, 0);
            let r = first.shape.len();
            if r == 0 {
                return Err("Concat of scalars".into());
            }
            let a = axis(attr(n, "axis").ok_or("Concat needs its `axis`")?.i, r)?;
            let mut s = first.shape.clone();
            for i in 1..ins.len() {
                let v = input(ins, i);
                let same = v.shape.len() == r && (0..r).all(|j| j == a || v.shape[j] == first.shape[j]);
                if v.dt != first.dt || !same {
                    return Err(format!("{:?} and {:?} do not concatenate on axis {a}", first.shape, v.shape));
                }
                s[a] = s[a].saturating_add(v.shape[a]);
            }
            let ints = if r == 1 && ins.iter().all(|v| input(&[*v], 0).ints.is_some()) {
                Some(ins.iter().flat_map(|v| input(&[*v], 0).ints.clone().unwrap_or_default()).collect())
            } else {
                None
            };
            let c = numel(&s);
            Ok((Val { dt: first.dt, shape: s, ints }, c))
        }
        "Transpose" => {
            arity(ins, 1, 1)?;
            let v = input(ins, 0);
            let r = v.shape.len();
            let perm = attr_ints(n, "perm").unwrap_or_else(|| (0..r as i64).rev().collect());
            let mut seen = vec![false; r];
            if perm.len() != r
                || perm.iter().any(|&p| p < 0 || p >= r as i64 || std::mem::replace(&mut seen[p as usize], true))
            {
                return Err(format!("{perm:?} is not a permutation of a rank-{r} tensor's axes"));
            }
            let s = perm.iter().map(|&p| v.shape[p as usize]).collect();
            Ok((Val { dt: v.dt, shape: s, ints: None }, numel(&v.shape)))
        }
        "Squeeze" | "Unsqueeze" => {
            arity(ins, 1, if opset < 13 { 1 } else { 2 })?;
            let v = input(ins, 0);
            let list = node_axes(n, ins, opset, 13)?;
            let mut s = v.shape.clone();
            if op == "Squeeze" {
                match list {
                    None => s.retain(|&d| d != 1),
                    Some(list) => {
                        let mut ax = axes(&list, s.len())?;
                        if ax.iter().any(|&a| s[a] != 1) {
                            return Err(format!("it squeezes an axis of {:?} that is not 1", v.shape));
                        }
                        ax.sort_unstable();
                        for a in ax.into_iter().rev() {
                            s.remove(a);
                        }
                    }
                }
            } else {
                let list = list.ok_or("Unsqueeze needs its axes")?;
                let rank = s.len() + list.len();
                if rank > lim.max_rank {
                    return Err(format!("it makes a rank-{rank} tensor"));
                }
                let mut ax = axes(&list, rank)?;
                ax.sort_unstable();
                for a in ax {
                    s.insert(a, 1);
                }
            }
            Ok((Val { dt: v.dt, shape: s, ints: v.ints.clone() }, numel(&v.shape)))
        }
        "ReduceSum" | "ReduceMean" | "ReduceMax" | "ReduceMin" => {
            arity(ins, 1, if opset < if op == "ReduceSum" { 13 } else { 18 } { 1 } else { 2 })?;
            let x = input(ins, 0);
            floats_only(&ins[..1])?;
            if x.shape.is_empty() {
                return Err("a reduction of a scalar".into());
            }
            let list = node_axes(n, ins, opset, if op == "ReduceSum" { 13 } else { 18 })?;
            let keep = attr_choice(n, "keepdims", 1, &[0, 1])? == 1;
            let noop = attr_choice(n, "noop_with_empty_axes", 0, &[0, 1])? == 1;
            let r = x.shape.len();
            let ax = match list {
                Some(l) if !l.is_empty() => axes(&l, r)?,
                _ if noop => Vec::new(),
                _ => (0..r).collect(),
            };
            let s = (0..r).filter_map(|i| if ax.contains(&i) { keep.then_some(1) } else { Some(x.shape[i]) }).collect();
            Ok((float(s), numel(&x.shape)))
        }
        "Cast" => {
            arity(ins, 1, 1)?;
            let v = input(ins, 0);
            let to = attr(n, "to").ok_or("Cast needs its `to`")?.i as i32;
            if elem_size(to).is_none() {
                return Err(format!(
                    "a cast to {}; the contract's tensors are float32, int32 or int64",
                    onnx_type_name(to)
                ));
            }
            let ints = if to == ONNX_FLOAT { None } else { v.ints.clone() };
            Ok((Val { dt: to, shape: v.shape.clone(), ints }, numel(&v.shape)))
        }
        "Constant" => {
            arity(ins, 0, 0)?;
            let [a] = n.attribute.as_slice() else {
                return Err("a Constant has exactly one of value, value_float(s), value_int(s)".into());
            };
            let v = match a.name.as_str() {
                "value" => tensor_val(a.t.as_ref().ok_or("its `value` holds no tensor")?),
                "value_float" => float(vec![]),
                "value_int" => Val { dt: ONNX_INT64, shape: vec![], ints: Some(vec![a.i]) },
                "value_floats" | "value_ints" => {
                    let len = if a.name == "value_floats" { a.floats.len() } else { a.ints.len() } as u64;
                    if len > lim.max_elements {
                        return Err(format!("it holds {len} values; at most {}", lim.max_elements));
                    }
                    if a.name == "value_floats" {
                        float(vec![len])
                    } else {
                        Val { dt: ONNX_INT64, shape: vec![len], ints: (len <= 64).then(|| a.ints.clone()) }
                    }
                }
                _ => return Err(format!("the attribute `{}`", a.name)),
            };
            Ok((v, 0))
        }
        _ => Err(format!("the op {op} has no shape rule (a bug: it is in ALLOWED_OPS)")),
    }
}

/// Conv and the pools: `[N, C, spatial…]` in with 1 to 3 spatial axes, a
/// window of bounded kernel, strides, dilations and pads.
fn window_op(n: &pb::NodeProto, ins: &[Option<&Val>], lim: &OnnxLimits) -> Result<(Val, u64), String> {
    let conv = n.op_type == "Conv";
    if conv {
        arity(ins, 2, 3)?;
    } else {
        arity(ins, 1, 1)?;
    }
    floats_only(ins)?;
    let win = lim.max_window;
    let x = &input(ins, 0).shape;
    if !(3..=5).contains(&x.len()) {
        return Err(format!("the input {x:?} is not [N, C, spatial…] of 1 to 3 spatial axes"));
    }
    let sp = x.len() - 2;
    let list = |name: &str, default: i64, len: usize| -> Result<Vec<i64>, String> {
        match attr_ints(n, name) {
            Some(v) if v.len() != len => Err(format!("`{name}` has {} values; the input has {len} for it", v.len())),
            Some(v) => Ok(v),
            None => Ok(vec![default; len]),
        }
    };
    let (channels, per_out, kernel) = if conv {
        let w = &input(ins, 1).shape;
        let group = attr_int(n, "group", 1);
        bounded("group", &[group], 1, x[1] as i64)?;
        let group = group as u64;
        if w.len() != x.len() || w[1].saturating_mul(group) != x[1] || !w[0].is_multiple_of(group) {
            return Err(format!("the weight {w:?} does not fit the input {x:?} in {group} groups"));
        }
        let kernel: Vec<i64> = w[2..].iter().map(|&k| k.min(i64::MAX as u64) as i64).collect();
        if let Some(k) = attr_ints(n, "kernel_shape") {
            if k != kernel {
                return Err(format!("`kernel_shape` {k:?} is not the weight's {kernel:?}"));
            }
        }
        if let Some(Some(b)) = ins.get(2) {
            if b.shape != [w[0]] {
                return Err(format!("the bias {:?} is not [{}]", b.shape, w[0]));
            }
        }
        (w[0], w[1], kernel)
    } else {
        let kernel = attr_ints(n, "kernel_shape").ok_or("a pool needs its `kernel_shape`")?;
        if kernel.len() != sp {
            return Err(format!("`kernel_shape` has {} values; the input has {sp} spatial axes", kernel.len()));
        }
        (x[1], 1, kernel)
    };
    bounded("kernel_shape", &kernel, 1, win)?;
    let strides = list("strides", 1, sp)?;
    bounded("strides", &strides, 1, win)?;
    let dilations = list("dilations", 1, sp)?;
    bounded("dilations", &dilations, 1, win)?;
    let pads = list("pads", 0, 2 * sp)?;
    bounded("pads", &pads, 0, win)?;
    if !conv {
        for (i, p) in pads.iter().enumerate() {
            if *p >= kernel[i % sp] {
                return Err(format!("`pads` {pads:?}: a pool's pad must be smaller than its kernel {kernel:?}"));
            }
        }
    }
    let ceil = attr_choice(n, "ceil_mode", 0, &[0, 1])? == 1;
    attr_choice(n, "storage_order", 0, &[0, 1])?;
    attr_choice(n, "count_include_pad", 0, &[0, 1])?;
    let auto_pad = attr(n, "auto_pad").map(|a| String::from_utf8_lossy(&a.s).into_owned());
    let auto_pad = auto_pad.as_deref().unwrap_or("NOTSET");
    if auto_pad != "NOTSET" && attr(n, "pads").is_some() {
        return Err(format!("both `pads` and `auto_pad` {auto_pad}"));
    }
    let mut s = vec![x[0], channels];
    for i in 0..sp {
        let (inp, k, st, d) = (x[i + 2], kernel[i] as u64, strides[i] as u64, dilations[i] as u64);
        let dk = (k - 1) * d + 1;
        let padded = match auto_pad {
            "NOTSET" => inp + pads[i] as u64 + pads[i + sp] as u64,
            "VALID" => inp,
            "SAME_UPPER" | "SAME_LOWER" => {
                s.push(inp.div_ceil(st));
                continue;
            }
            other => return Err(format!("`auto_pad` {other}")),
        };
        if padded < dk {
            return Err(format!("the window {dk} is larger than the padded input {padded}"));
        }
        s.push(if ceil { (padded - dk).div_ceil(st) } else { (padded - dk) / st } + 1);
    }
    let window = kernel.iter().fold(per_out, |p, &k| p.saturating_mul(k as u64));
    // tract lays the input out as patches (im2col), one row per output
    // position: that buffer is held to the tensor cap too.
    let patches = numel(&s[2..]).saturating_mul(x[0]).saturating_mul(x[1]).saturating_mul(window / per_out.max(1));
    if patches > lim.max_tensor_elements {
        return Err(format!(
            "its patches of the input would hold {patches} elements; a tensor holds at most {}",
            lim.max_tensor_elements
        ));
    }
    let c = numel(&s).saturating_mul(window);
    Ok((Val { dt: ONNX_FLOAT, shape: s, ints: None }, c))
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
