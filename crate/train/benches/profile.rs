//! Profiles of the actor's inference and of a TD3 update's pieces: where
//! the time goes, printed (no statistics: `cargo bench --bench td3` has
//! those). `cargo bench -p sttw-train --bench profile` (OMP_NUM_THREADS=1).

use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_train::td3::TchTd3;
use sttw_train::{onnx_export, tch_nets, update_timing, Learner, LearnerConfig, NetSpec};

/// Profile of the tract actor : the whole
/// graph, then with the cross-channel normalisation bypassed.
fn profile_tract_actor_inference() {
    use prost::Message;
    tch::manual_seed(1);
    let learner = TchTd3::new(LearnerConfig::default(), NetSpec::default(), tch::Device::Cpu);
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

/// Profile of the pieces of an update :
/// forward + backward of each LRN form on a batch-250 conv output, and
/// one whole update.
fn profile_update_pieces() {
    use tch::{Device, Kind, Tensor};
    tch::set_num_threads(1);
    let spec = NetSpec::default();
    let x = Tensor::randn([250, 4, 13, 13], (Kind::Float, Device::Cpu)).set_requires_grad(true);
    let time = |f: &dyn Fn() -> Tensor| {
        for _ in 0..5 {
            f().sum(Kind::Float).backward();
        }
        let t = std::time::Instant::now();
        for _ in 0..50 {
            f().sum(Kind::Float).backward();
        }
        t.elapsed().as_secs_f64() * 1e3 / 50.0
    };
    eprintln!("LRN (fast form) fwd+bwd: {:.3} ms", time(&|| tch_nets::local_response_norm(&x, &spec)));
    eprintln!("LRN (definition) fwd+bwd: {:.3} ms", time(&|| tch_nets::local_response_norm_sliced(&x, &spec)));
    eprintln!("no LRN (identity) fwd+bwd: {:.3} ms", time(&|| &x * 1.0));
    let vs = tch::nn::VarStore::new(Device::Cpu);
    let critic = tch_nets::CriticNet::new(&vs.root(), spec);
    let batch = update_timing::synthetic_batch(250, 1);
    let g = tch_nets::grid_tensor(&batch.grid, Device::Cpu);
    let sb = tch_nets::rows_tensor(&batch.s_b, 10, Device::Cpu);
    let a = tch_nets::rows_tensor(&batch.action, 1, Device::Cpu);
    eprintln!("critic fwd+bwd: {:.3} ms", time(&|| critic.forward(&g, &sb, &a)));
    let conv = tch::nn::conv2d(vs.root() / "c", 1, 4, 5, tch::nn::ConvConfig { stride: 3, ..Default::default() });
    eprintln!("conv alone fwd+bwd: {:.3} ms", time(&|| g.apply(&conv)));
    let fc1 = tch::nn::linear(vs.root() / "f", 676, 128, Default::default());
    let h = Tensor::randn([250, 676], (Kind::Float, Device::Cpu));
    eprintln!("fc1 alone fwd+bwd: {:.3} ms", time(&|| h.apply(&fc1)));
    let t = std::time::Instant::now();
    for _ in 0..20 {
        let _ = tch::no_grad(|| critic.forward(&g, &sb, &a));
    }
    eprintln!("critic fwd (no grad): {:.3} ms", t.elapsed().as_secs_f64() * 1e3 / 20.0);
    eprintln!("one update: {:.2} ms", update_timing::median_update_ms(LearnerConfig::default(), spec, 9));
}

fn main() {
    profile_tract_actor_inference();
    profile_update_pieces();
}
