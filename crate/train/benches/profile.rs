//! Profile of the actor's inference in tract: where the time goes, printed
//! (no statistics: `cargo bench --bench td3` has those; the update's pieces
//! are crate/nn's benches). `cargo bench -p sttw-train --bench profile`.

use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_train::Td3Learner;
use sttw_train::{onnx_export, Learner, LearnerConfig, NetSpec};

/// Profile of the tract actor : the whole
/// graph, then with the cross-channel normalisation bypassed.
fn profile_tract_actor_inference() {
    use prost::Message;
    let learner = Td3Learner::new(LearnerConfig::default(), NetSpec::default(), 1).unwrap();
    let bytes = onnx_export::actor_to_onnx(&learner.actor_weights().unwrap());
    let mut model = tract_onnx::pb::ModelProto::decode(bytes.as_slice()).unwrap();
    let g = model.graph.as_mut().unwrap();
    g.node.retain(|n| !n.output[0].starts_with("lrn"));
    for n in g.node.iter_mut() {
        for i in n.input.iter_mut() {
            if i == "lrn" {
                *i = "conv_relu".into();
            }
        }
    }
    let no_lrn = model.encode_to_vec();
    // Variants: each LRN op in turn bypassed (its output replaced by its first input).
    let mut variants = vec![("full".to_string(), bytes.clone()), ("no LRN".to_string(), no_lrn)];
    for op in ["lrn_sum", "lrn_denom"] {
        let mut m = tract_onnx::pb::ModelProto::decode(bytes.as_slice()).unwrap();
        let g = m.graph.as_mut().unwrap();
        let input = g.node.iter().find(|n| n.output[0] == op).unwrap().input[0].clone();
        g.node.retain(|n| n.output[0] != op);
        for n in g.node.iter_mut() {
            for i in n.input.iter_mut() {
                if i == op {
                    *i = input.clone();
                }
            }
        }
        variants.push((format!("without {op}"), m.encode_to_vec()));
    }
    let (grid, s_b) = ([1.0f32; GRID_LEN], [0.1f32; 10]);
    for (name, b) in &variants {
        let mut a = OnnxActor::from_bytes(b).unwrap();
        for _ in 0..200 {
            a.torque_nm(&grid, &s_b).unwrap();
        }
        let t = std::time::Instant::now();
        for _ in 0..2000 {
            a.torque_nm(&grid, &s_b).unwrap();
        }
        eprintln!("{name}: {:.1} µs", t.elapsed().as_secs_f64() * 1e6 / 2000.0);
    }
}

fn main() {
    profile_tract_actor_inference();
}
