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
    #[error("the model's output is {dtype} of shape {found:?}; an actor's is float32 of shape [1, 1]")]
    OutputShape { found: Vec<usize>, dtype: String },
    #[error("running the model failed: {0}")]
    Run(String),
    #[error("{what} is {size}; an actor's is at most {max}")]
    TooLarge { what: String, size: u64, max: u64 },
    #[error("the model uses {0}, which an actor does not")]
    Unsupported(String),
    #[error("input {index} (`{input}`) is declared as {found}; an actor's is float32")]
    InputType { index: usize, input: &'static str, found: String },
    #[error("input {index} (`{input}`) is declared with shape {found}; an actor's is {expected}")]
    DeclaredShape { index: usize, input: &'static str, found: String, expected: String },
    #[error("the model could not be loaded: tract stopped with `{0}`")]
    Panicked(String),
    #[error("{node} uses the op `{op}`, which is not in the actor contract's list: {allowed}")]
    OpNotAllowed { node: String, op: String, allowed: String },
    #[error("the model's graph is not an actor's: {0}")]
    Graph(String),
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
    /// Loads and optimises an actor from ONNX bytes: first held to the
    /// contract ([`super::onnx_guard`]: allowed ops with bounded attributes,
    /// every tensor's shape inferred from the fixed inputs and bounded, the
    /// actor's inputs and one output), then given to tract, whose panics
    /// (where it offers no fallible path) come back as
    /// [`ActorError::Panicked`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ActorError> {
        let proto = super::onnx_guard::check_actor_model(
            bytes,
            &[("grid", &[1, 1, GRID_SIDE, GRID_SIDE]), ("state", &[1, S_B_LEN])],
            &super::onnx_guard::ONNX_LIMITS,
        )?;
        std::panic::catch_unwind(|| Self::load_checked(&proto)).unwrap_or_else(|p| {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic".into());
            Err(ActorError::Panicked(what.chars().take(300).collect()))
        })
    }

    fn load_checked(proto: &tract_onnx::pb::ModelProto) -> Result<Self, ActorError> {
        let mut model =
            tract_onnx::onnx().model_for_proto_model(proto).map_err(|e| ActorError::Parse(format!("{e:#}")))?;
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
        let typed = model.into_optimized().map_err(|e| ActorError::InputShape {
            input: "grid and state",
            shape: "[1, 1, 41, 41] and [1, 10]",
            message: format!("{e:#}"),
        })?;
        let out_fact = typed.output_fact(0).map_err(|e| ActorError::Parse(format!("{e:#}")))?;
        let found: Vec<usize> = out_fact.shape.as_concrete().map(|s| s.to_vec()).unwrap_or_default();
        if found != [1, 1] || out_fact.datum_type != f32::datum_type() {
            return Err(ActorError::OutputShape { found, dtype: format!("{:?}", out_fact.datum_type).to_lowercase() });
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
    /// no torque (NaN): the episode ends as `bad_action`, never as
    /// "steers straight".
    fn act(&mut self, obs: &Observation, _info: &StepInfo) -> f64 {
        self.torque_nm(&obs.grid, &obs.s_b).map(f64::from).unwrap_or(f64::NAN)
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

#[cfg(test)]
mod guard_tests {
    use super::*;
    use prost::Message;
    use tract_onnx::pb;

    fn value_info(name: &str, elem_type: i32, dims: &[i64]) -> pb::ValueInfoProto {
        use pb::tensor_shape_proto::{dimension::Value, Dimension};
        let shape = pb::TensorShapeProto {
            dim: dims.iter().map(|&d| Dimension { value: Some(Value::DimValue(d)), ..Default::default() }).collect(),
        };
        pb::ValueInfoProto {
            name: name.into(),
            r#type: Some(pb::TypeProto {
                value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                    elem_type,
                    shape: Some(shape),
                })),
                ..Default::default()
            }),
            ..Default::default()
        }
    }

    fn int64s(name: &str, values: &[i64]) -> pb::TensorProto {
        pb::TensorProto {
            name: name.into(),
            dims: vec![values.len() as i64],
            data_type: 7,
            int64_data: values.to_vec(),
            ..Default::default()
        }
    }

    fn node(op: &str, inputs: &[&str], output: &str) -> pb::NodeProto {
        pb::NodeProto {
            op_type: op.into(),
            name: output.into(),
            input: inputs.iter().map(|s| s.to_string()).collect(),
            output: vec![output.into()],
            ..Default::default()
        }
    }

    /// An actor-shaped model: `grid` and `state` in, `extra` nodes, then
    /// `out` (which `nodes` must produce) out.
    fn model(
        inputs: [pb::ValueInfoProto; 2],
        nodes: Vec<pb::NodeProto>,
        initializer: Vec<pb::TensorProto>,
        out: &str,
    ) -> Vec<u8> {
        let graph = pb::GraphProto {
            node: nodes,
            initializer,
            input: inputs.to_vec(),
            output: vec![value_info(out, 1, &[1, 1])],
            name: "g".into(),
            ..Default::default()
        };
        pb::ModelProto {
            ir_version: 7,
            opset_import: vec![pb::OperatorSetIdProto { domain: String::new(), version: 13 }],
            graph: Some(graph),
            ..Default::default()
        }
        .encode_to_vec()
    }

    fn actor_inputs() -> [pb::ValueInfoProto; 2] {
        [value_info("grid", 1, &[1, 1, 41, 41]), value_info("state", 1, &[1, 10])]
    }

    /// ConstantOfShape to [100000, 100000, 1000]: the 257-byte model that
    /// aborted `sttw eval`.
    pub(super) fn huge_shape_model() -> Vec<u8> {
        model(
            actor_inputs(),
            vec![node("ConstantOfShape", &["shape"], "out")],
            vec![int64s("shape", &[100_000, 100_000, 1000])],
            "out",
        )
    }

    #[test]
    fn a_model_that_would_allocate_without_bound_is_refused_before_tract_sees_it() {
        // The huge ConstantOfShape, and the same through Expand.
        let huge = huge_shape_model();
        assert!(huge.len() < 300, "{} bytes", huge.len());
        let e = OnnxActor::from_bytes(&huge).unwrap_err().to_string();
        assert!(e.contains("ConstantOfShape") || e.contains("the shape [100000, 100000, 1000]"), "{e}");
        let expand = model(
            actor_inputs(),
            vec![node("Expand", &["state", "shape"], "out")],
            vec![int64s("shape", &[1000, 1000, 250])],
            "out",
        );
        assert!(matches!(OnnxActor::from_bytes(&expand).unwrap_err(), ActorError::TooLarge { .. }));
        // Expand is refused whatever its shape: its size may come from data.
        let expand = model(
            actor_inputs(),
            vec![node("Expand", &["state", "shape"], "out")],
            vec![int64s("shape", &[1, 10])],
            "out",
        );
        assert!(OnnxActor::from_bytes(&expand).unwrap_err().to_string().contains("Expand"));
        // A shape-like constant fed to an op that is allowed (Reshape) is
        // caught by its product.
        let reshape = model(
            actor_inputs(),
            vec![node("Reshape", &["state", "shape"], "out")],
            vec![int64s("shape", &[100_000, 100_000])],
            "out",
        );
        assert!(matches!(OnnxActor::from_bytes(&reshape).unwrap_err(), ActorError::TooLarge { .. }));
        // A big initializer (5e6 floats declared).
        let big = pb::TensorProto { name: "w".into(), dims: vec![5_000_000], data_type: 1, ..Default::default() };
        let e =
            OnnxActor::from_bytes(&model(actor_inputs(), vec![node("Identity", &["state"], "out")], vec![big], "out"))
                .unwrap_err();
        assert!(matches!(e, ActorError::TooLarge { .. }), "{e}");
        // Past the file-size cap.
        assert!(matches!(
            OnnxActor::from_bytes(&vec![0u8; 17 * 1024 * 1024]).unwrap_err(),
            ActorError::TooLarge { .. }
        ));
    }

    #[test]
    fn declared_input_shapes_and_types_are_checked_not_overridden_and_the_output_type_is_named() {
        let body = || vec![node("ReduceSum", &["state"], "out")];
        let e = OnnxActor::from_bytes(&model(
            [value_info("grid", 1, &[1, 1, 20, 20]), value_info("state", 1, &[1, 10])],
            body(),
            vec![],
            "out",
        ))
        .unwrap_err();
        assert!(matches!(e, ActorError::DeclaredShape { index: 0, .. }), "{e}");
        assert!(e.to_string().contains("[1, 1, 20, 20]"), "{e}");
        let e = OnnxActor::from_bytes(&model(
            [value_info("grid", 1, &[1, 1, 41, 41]), value_info("state", 11, &[1, 10])],
            body(),
            vec![],
            "out",
        ))
        .unwrap_err();
        assert!(e.to_string().contains("float64"), "{e}");
        // An int64 output: the error names the type.
        let mut cast = node("Cast", &["sum"], "out");
        cast.attribute.push(pb::AttributeProto { name: "to".into(), r#type: 2, i: 7, ..Default::default() });
        let e = OnnxActor::from_bytes(&model(
            actor_inputs(),
            vec![node("ReduceSum", &["state"], "sum"), cast],
            vec![],
            "out",
        ))
        .unwrap_err();
        let ActorError::OutputShape { dtype, .. } = &e else { panic!("{e}") };
        assert_ne!(dtype, "f32", "{e}");
        assert!(e.to_string().starts_with(&format!("the model's output is {dtype} of shape")), "{e}");
    }

    #[test]
    fn every_committed_actor_passes_the_guard() {
        let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        let mut checked = 0;
        for dir in [models.clone(), models.join("td3-training/record")] {
            for e in std::fs::read_dir(&dir).unwrap().flatten() {
                if e.path().extension().is_some_and(|x| x == "onnx") {
                    let bytes = std::fs::read(e.path()).unwrap();
                    OnnxActor::from_bytes(&bytes).unwrap_or_else(|err| panic!("{}: {err}", e.path().display()));
                    checked += 1;
                }
            }
        }
        assert!(checked >= 4, "{checked} models");
    }
}

#[cfg(test)]
mod page_fixture {
    /// The browser test drops this on the page: the 257-byte model whose
    /// `ConstantOfShape` asks for [100000, 100000, 1000] floats. Written on
    /// first run, compared after (so the fixture is what this test builds).
    #[test]
    fn the_huge_shape_fixture_is_the_refused_model() {
        let bytes = super::guard_tests::huge_shape_model();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../wasm/tests/fixtures/huge_shape.onnx");
        if !path.exists() {
            std::fs::write(&path, &bytes).unwrap();
        }
        assert_eq!(std::fs::read(&path).unwrap(), bytes);
        assert!(super::OnnxActor::from_bytes(&bytes).is_err());
    }
}
