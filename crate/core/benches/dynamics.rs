//! Criterion benches of the dynamics hot path (the same workload as
//! `sttw bench`): one 40 ms control step and one evaluation of the
//! equations of motion, robot at 25 km/h.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use sttw_core::dynamics::DynamicsWorkload;

fn dynamics(c: &mut Criterion) {
    let w = DynamicsWorkload::robot();
    c.bench_function("dynamics_step_40ms", |b| b.iter(|| black_box(w.control_step(black_box(&w.start)))));
    c.bench_function("dynamics_rhs_eval", |b| {
        b.iter(|| black_box(w.bike.evaluate(black_box(&w.start.q), &w.start.u, &w.loads).ok()))
    });
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
