//! One 41×41 sensor grid with occlusion, on the training runway and on
//! test 2 (its 2.5 m occluder in view), as the environment calls it.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use sttw::terrain::{builtin, SensorParams, SensorPose, PAPER_GRID_CELLS};

fn bench_sense(c: &mut Criterion) {
    let params = SensorParams::default();
    for (name, x_m, y_m) in [("training", 13.5, 0.0), ("training", 58.0, 0.0), ("test2", 12.0, 0.0)] {
        let terrain = builtin(name).expect("built-in terrain");
        let pose = SensorPose::above_surface(&terrain, x_m, y_m, 0.02, &params);
        let mut grid = [0.0f32; PAPER_GRID_CELLS];
        c.bench_function(&format!("sense {name} x={x_m}"), |b| {
            b.iter(|| terrain.sense(&params, black_box(pose), &mut grid).expect("sense"))
        });
    }
}

criterion_group!(benches, bench_sense);
criterion_main!(benches);
