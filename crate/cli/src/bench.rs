//! `sttw bench`: the cost of the hot paths, measured on this machine.
//!
//! Each figure is the median over batches of the per-call time, so a noisy
//! neighbour inflates a batch rather than the result. Criterion benches
//! (`cargo bench`) measure the same functions with statistics.

use anyhow::Result;
use std::time::Instant;
use sttw_core::control::{Controller, LaneKeeper, LeanPid, LeanPidParams};
use sttw_core::dynamics::{BikeOutputs, DynamicsWorkload};
use sttw_core::env::{Env, EnvParams, Scenario};
use sttw_core::terrain::{builtin, SensorPose};

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Batches per figure (the median is reported), 1 to 1000: each batch
    /// is one timing kept in memory, and 1000 batches of the slowest figure
    /// (a learner update) already take minutes.
    #[arg(long, default_value_t = 15,
          value_parser = |s: &str| crate::files::count_in(s, 1, 1000, "batches").map(|n| n as usize))]
    pub batches: usize,
}

/// Median per-call microseconds of `f` over `batches` batches of `per_batch` calls.
pub fn median_us(batches: usize, per_batch: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..per_batch.min(50) {
        f();
    }
    let mut times: Vec<f64> = (0..batches.max(1))
        .map(|_| {
            let t = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / per_batch as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The environment workload: the lane keeper on the training terrain,
/// restarted whenever an episode ends.
fn env_step_us(batches: usize) -> Result<(f64, f64)> {
    let terrain = builtin("training")?;
    let params = EnvParams::default();
    let mut env = Env::new(terrain.clone(), params, Scenario::None)?;
    let mut controller = LaneKeeper::from_start(env.info(), LeanPid::new(LeanPidParams::default()));
    let (mut obs, mut info) = env.reset(0);
    let step_us = median_us(batches, 400, || {
        let a = controller.act(&obs, &info);
        match env.step(a) {
            Ok(s) if !(s.terminated || s.truncated) => {
                obs = s.obs;
                info = s.info;
            }
            _ => {
                (obs, info) = env.reset(0);
                controller.reset();
            }
        }
    });
    // One grid, with occlusion, from the start of the training runway
    // looking at platform 1 and the road leaving it.
    let pose = SensorPose::above_surface(&terrain, 10.0, 0.0, 0.0, &params.sensor);
    let mut grid = vec![0.0f32; params.sensor.cells()];
    let sensor_us = median_us(batches, 2000, || {
        std::hint::black_box(terrain.sense(&params.sensor, pose, &mut grid).ok());
    });
    Ok((step_us, sensor_us))
}

pub fn run(args: &BenchArgs) -> Result<()> {
    let w = DynamicsWorkload::robot();
    let mut s = w.start;
    let mut n = 0;
    let dynamics_step_us = median_us(args.batches, 500, || {
        s = w.control_step(&s);
        n += 1;
        if n % 25 == 0 {
            s = w.start;
        }
    });
    let rhs_eval_us = median_us(args.batches, 5000, || {
        std::hint::black_box(w.bike.evaluate(&w.start.q, &w.start.u, &w.loads).ok());
    });
    let outputs_us = median_us(args.batches, 5000, || {
        std::hint::black_box(BikeOutputs::read(&w.bike, &w.start, &w.loads).ok());
    });
    let substeps = (0.04 / w.params.substep_s).round() as usize;
    let (env_step_us, sensor_us) = env_step_us(args.batches)?;
    let mut report = serde_json::json!({
        "env_step_us": env_step_us,
        "env_realtime_factor": 0.04e6 / env_step_us,
        "sensor_us": sensor_us,
        "dynamics_step_us": dynamics_step_us,
        "dynamics_rhs_eval_us": rhs_eval_us,
        "dynamics_outputs_us": outputs_us,
        "dynamics_substeps_per_control_step": substeps,
        "dynamics_realtime_factor": 0.04e6 / dynamics_step_us,
    });
    let actor_us = actor_infer_us(args.batches)?;
    report["actor_infer_us"] = serde_json::json!(actor_us);
    // One TD3 update of the learner on a synthetic mini-batch, on one
    // thread and on two (the critics' backward passes side by side).
    let update_ms = |threads| {
        sttw_train::update_timing::median_update_ms(Default::default(), Default::default(), args.batches, threads)
    };
    let (one_ms, two_ms) = (update_ms(1)?, update_ms(2)?);
    report["td3_update_ms"] = serde_json::json!(one_ms);
    report["td3_update_ms_2threads"] = serde_json::json!(two_ms);
    report["td3_update_2thread_speedup"] = serde_json::json!(one_ms / two_ms);
    if args.json {
        println!("{report}");
    } else {
        println!(
            "dynamics: {dynamics_step_us:.2} µs per 40 ms control step ({substeps} RK4 substeps, {:.0}× real time)",
            0.04e6 / dynamics_step_us
        );
        println!("  one evaluation of the equations of motion: {rhs_eval_us:.3} µs ({} per step)", 4 * substeps);
        println!("  reading the outputs (s_B): {outputs_us:.3} µs");
        println!("environment: {env_step_us:.2} µs per step ({:.0}× real time); sensor grid with occlusion {sensor_us:.2} µs", 0.04e6 / env_step_us);
        println!("trained actor (tract, batch 1): {actor_us:.1} µs per control step");
        println!(
            "TD3 update (2 critics + half an actor update, batch 250): {one_ms:.1} ms on 1 thread, {two_ms:.1} ms on 2 ({:.2}×)",
            one_ms / two_ms
        );
    }
    Ok(())
}

/// Median µs of one actor inference (tract, batch 1) on the committed
/// model `models/td3_actor.onnx`, or, with no model, on a freshly
/// initialised actor of the same graph.
fn actor_infer_us(batches: usize) -> Result<f64> {
    let path = std::path::Path::new("models/td3_actor.onnx");
    let bytes = if path.is_file() {
        std::fs::read(path)?
    } else {
        use sttw_train::Learner;
        let l = sttw_train::Td3Learner::new(Default::default(), Default::default(), 0)?;
        sttw_train::onnx_export::actor_to_onnx(&l.actor_weights()?)
    };
    let mut actor = sttw_core::control::OnnxActor::from_bytes(&bytes)?;
    let grid = [1.0f32; sttw_core::env::observation::GRID_LEN];
    let s_b = [0.1f32; sttw_core::env::S_B_LEN];
    Ok(median_us(batches, 200, || {
        std::hint::black_box(actor.torque_nm(&grid, &s_b).ok());
    }))
}
