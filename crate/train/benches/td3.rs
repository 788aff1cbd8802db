//! Criterion bench of one TD3 update (both critics + half an actor update,
//! batch 250, the default net) and of the tract actor at batch 1.
//! `cargo bench -p sttw-train --bench td3`.

use criterion::{criterion_group, criterion_main, Criterion};
use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_train::onnx_export::actor_to_onnx;
use sttw_train::update_timing::UpdateWorkload;
use sttw_train::{Learner, LearnerConfig, NetSpec};

fn td3(c: &mut Criterion) {
    let mut w = UpdateWorkload::new(LearnerConfig::default(), NetSpec::default(), 1).expect("the paper's net");
    c.bench_function("td3_update_batch250", |b| b.iter(|| w.step()));
    let bytes = actor_to_onnx(&w.learner.actor_weights().expect("the actor's weights"));
    let mut actor = OnnxActor::from_bytes(&bytes).expect("exported actor loads");
    let grid = [1.0f32; GRID_LEN];
    let s_b = [0.1f32; 10];
    c.bench_function("actor_infer_tract_batch1", |b| b.iter(|| actor.torque_nm(&grid, &s_b).expect("runs")));
}

criterion_group! { name = benches; config = Criterion::default().sample_size(20); targets = td3 }
criterion_main!(benches);
