//! One 41×41 sensor grid with occlusion, on the training runway and on
//! test 2 (its 2.5 m occluder in view), as the environment calls it.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use sttw_core::terrain::{builtin, SensorParams, SensorPose, BUILTIN_NAMES, PAPER_GRID_CELLS};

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

/// One call along each built-in's centre line, every 0.1 m over 100 m (the
/// poses an episode sees), per terrain.
fn bench_sense_along_each_builtin(c: &mut Criterion) {
    let params = SensorParams::default();
    let mut grid = vec![0.0f32; params.cells()];
    for name in BUILTIN_NAMES {
        let t = builtin(name).expect("built-in terrain");
        let poses: Vec<SensorPose> = (0..1000)
            .map(|k| {
                let x = t.start().x_m + k as f64 * 0.1;
                let y = (0..=40).map(|j| 2.0 - 0.1 * j as f64).find(|&y| t.is_passable(x, y)).unwrap_or(0.0);
                SensorPose::above_surface(&t, x, y, 0.05 * (k as f64 * 0.1).sin(), &params)
            })
            .collect();
        let mut k = 0;
        c.bench_function(&format!("sense along {name}"), |b| {
            b.iter(|| {
                k = (k + 1) % poses.len();
                t.sense(&params, black_box(poses[k]), &mut grid).expect("sense")
            })
        });
    }
}

criterion_group!(benches, bench_sense, bench_sense_along_each_builtin);
criterion_main!(benches);
