//! `sttw run`: one episode of a controller on a terrain.

use super::terrain_arg::{load_terrain, StepWarner};
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use sttw_core::control::Controller;
use sttw_core::controllers::{build_controller, controller_info, ControllerError, ControllerOptions};
use sttw_core::env::{run_episode, Env, EnvParams, RewardKind, Scenario, TraceRow};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Built-in terrain name or a terrain JSON file.
    #[arg(long, default_value = "training")]
    pub terrain: String,
    /// A controller of the registry: pid, td3 (needs --policy), apf, ryou, rrt.
    #[arg(long, default_value = "pid", value_parser = controller_name)]
    pub controller: String,
    /// The exported actor `td3` drives with (an ONNX file).
    #[arg(long)]
    pub policy: Option<PathBuf>,
    #[arg(long, default_value = "none")]
    pub scenario: Scenario,
    #[arg(long, default_value = "r0")]
    pub reward: RewardKind,
    /// Seed of the episode's random draws (scenario noise).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// K_rid of the lean PID (eq. 11), degrees of lean per metre of error
    /// (0 < K_rid ≤ 100).
    #[arg(long, default_value_t = 9.0, value_parser = k_rid_deg_per_m)]
    pub k_rid: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write every step to this CSV.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Draw the Fig. 8 panels to this PNG (a path ending in .png).
    #[arg(long, value_parser = crate::files::png_path)]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct RunReport<'a> {
    terrain: &'a str,
    controller: &'a str,
    scenario: &'static str,
    seed: u64,
    completed: bool,
    termination: &'static str,
    distance_m: f64,
    max_distance_m: f64,
    sim_time_s: f64,
    wall_time_s: f64,
    episode_return: f64,
    steps: u64,
}

pub fn run(args: &RunArgs) -> Result<()> {
    run_warning_to(args, &mut std::io::stderr())
}

/// [`run`], writing the terrain's height-step warnings
/// (`warning: <file>: …`) to `warnings`.
pub fn run_warning_to(args: &RunArgs, warnings: &mut impl Write) -> Result<()> {
    check_outputs(args)?;
    let terrain = load_terrain(&args.terrain)?;
    let name = terrain.name().to_string();
    let params = EnvParams { reward: args.reward, ..Default::default() };
    StepWarner::default().warn(warnings, &args.terrain, &terrain, params.max_step_m);
    let mut env = Env::new(terrain, params, args.scenario).context("setting up the environment")?;
    let mut controller = make_controller(args, &env)?;
    let keep = args.trace.is_some() || args.plot.is_some();
    let t0 = Instant::now();
    let out = run_episode(&mut env, controller.as_mut(), args.seed, keep)?;
    let wall = t0.elapsed().as_secs_f64();
    if let Some(path) = &args.trace {
        write_trace(path, &out.trace)?;
    }
    if let Some(path) = &args.plot {
        crate::plot::episode::draw_episode(env.terrain(), &out.trace, &format!("{name}: {}", args.controller), path)?;
    }
    let report = RunReport {
        terrain: &name,
        controller: &args.controller,
        scenario: args.scenario.as_str(),
        seed: args.seed,
        completed: out.completed,
        termination: out.termination.as_str(),
        distance_m: out.distance_m,
        max_distance_m: out.max_distance_m,
        sim_time_s: out.sim_time_s,
        wall_time_s: wall,
        episode_return: out.episode_return,
        steps: out.steps,
    };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "{name} / {} / scenario {}: {} after {:.2} s at x = {:.2} m (return {:.1}; {:.1} ms wall, {:.0}× real time)",
            args.controller,
            report.scenario,
            report.termination,
            report.sim_time_s,
            report.distance_m,
            report.episode_return,
            wall * 1e3,
            report.sim_time_s / wall.max(1e-9)
        );
        if let Some(p) = &args.trace {
            println!("trace written to {}", p.display());
        }
        if let Some(p) = &args.plot {
            println!("plot written to {}", p.display());
        }
    }
    Ok(())
}

/// Refuses, before anything runs, an output that is an input (the terrain
/// file, the actor) or the other output.
fn check_outputs(args: &RunArgs) -> Result<()> {
    let mut inputs: Vec<(&str, &Path)> =
        super::terrain_arg::terrain_file(&args.terrain).map(|t| ("terrain file", t)).into_iter().collect();
    inputs.extend(args.policy.as_deref().map(|p| ("actor", p)));
    let outputs: Vec<(&str, &Path)> = [("--trace", &args.trace), ("--plot", &args.plot)]
        .into_iter()
        .filter_map(|(f, p)| p.as_deref().map(|p| (f, p)))
        .collect();
    crate::files::check_distinct(&inputs, &outputs)
}

/// `--k-rid`: a gain a PID can have (finite, positive, at most
/// [`MAX_K_RID_DEG_PER_M`]), not NaN or infinity.
pub fn k_rid_deg_per_m(text: &str) -> Result<f64, String> {
    let v: f64 = text.trim().parse().map_err(|e| format!("`{text}` is not a number: {e}"))?;
    if !(v.is_finite() && v > 0.0 && v <= MAX_K_RID_DEG_PER_M) {
        return Err(format!("{v} is not a gain in (0, {MAX_K_RID_DEG_PER_M}] deg/m"));
    }
    Ok(v)
}

/// Largest K_rid accepted, deg/m (Table 2's are 2.5 to 9).
pub const MAX_K_RID_DEG_PER_M: f64 = 100.0;

/// A name of the controller registry (for clap: the error lists the known).
fn controller_name(name: &str) -> Result<String, String> {
    controller_info(name).map(|c| c.name.to_string()).map_err(|e| e.to_string())
}

fn make_controller(args: &RunArgs, env: &Env) -> Result<Box<dyn Controller>> {
    let actor = match (&args.policy, args.controller.as_str()) {
        (Some(p), "td3") => Some(super::files::read_policy(p)?),
        (Some(_), other) => anyhow::bail!("--policy: the {other} controller takes no actor (only td3 does)"),
        (None, _) => None,
    };
    let options =
        ControllerOptions { k_rid_deg_per_m: Some(args.k_rid), rrt_seed: args.seed, actor_onnx: actor.as_deref() };
    let built = build_controller(&args.controller, env, env.info(), &options).map_err(|e| match e {
        // The registry's one message, with the flag that gives the actor.
        ControllerError::NoActor => anyhow::Error::new(e)
            .context("--controller td3: give the actor with --policy FILE.onnx (e.g. models/td3_actor.onnx)"),
        // The actor's error, named by the flag that gave the file.
        ControllerError::Actor(a) => {
            let p = args.policy.as_deref().unwrap_or(Path::new("")).display();
            anyhow::anyhow!("--policy {p}: not an actor: {a}")
        }
        e => anyhow::anyhow!("{e}"),
    })?;
    if let Some(Err(e)) = built.plan.as_ref().map(|p| &p.result) {
        eprintln!(
            "{}: no path ({e}); following {}",
            args.controller,
            if e.partial_path().len() >= 2 { "the partial path" } else { "the line ahead" }
        );
    }
    Ok(built.controller)
}

/// Writes the trace as CSV (a header of the field names, one row a step).
pub fn write_trace(path: &Path, rows: &[TraceRow]) -> Result<()> {
    // Through a temporary file: a failed write leaves `path` as it was, and
    // every I/O error names the file (`--trace /dev/full`: "No space left").
    crate::files::write_with(path, "the trace", |f| {
        writeln!(
            f,
            "t_s,x_m,y_m,front_x_m,front_y_m,heading_rad,speed_mps,steer_rad,roll_rad,yaw_rad,steer_torque_nm,reward"
        )?;
        for r in rows {
            writeln!(
                f,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                r.t_s,
                r.x_m,
                r.y_m,
                r.front_x_m,
                r.front_y_m,
                r.heading_rad,
                r.speed_mps,
                r.steer_rad,
                r.roll_rad,
                r.yaw_rad,
                r.steer_torque_nm,
                r.reward
            )?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{self, EvalArgs};

    #[test]
    fn run_and_eval_warn_of_a_height_step_once_a_terrain_file() {
        let dir = crate::scratch("run-steps");
        let f = crate::terrain_arg::tests::write_raised_terrain(&dir);
        let name = f.to_str().unwrap().to_string();
        let is_warning = |l: &str| l.starts_with(&format!("warning: {name}: piece #")) && l.contains("hit_step");
        let args = RunArgs {
            terrain: name.clone(),
            controller: "pid".into(),
            policy: None,
            scenario: Scenario::None,
            reward: RewardKind::R0,
            seed: 0,
            k_rid: 9.0,
            json: true,
            trace: None,
            plot: None,
        };
        let mut out = Vec::new();
        run_warning_to(&args, &mut out).unwrap();
        let run_lines: Vec<String> = String::from_utf8(out).unwrap().lines().map(String::from).collect();
        assert!(!run_lines.is_empty() && run_lines.iter().all(|l| is_warning(l)), "{run_lines:?}");
        // `sttw eval --terrain FILE,FILE,training --runs 2`: the file's warnings once, nothing for training.
        let policy = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/td3_actor.onnx");
        let args = EvalArgs {
            policy,
            terrain: vec![name.clone(), name.clone(), "training".into()],
            suite: None,
            controller: "td3".into(),
            threads: None,
            scenario: Scenario::None,
            runs: 2,
            seed: 0,
            json: true,
            plot_dir: None,
        };
        let mut out = Vec::new();
        eval::run_warning_to(&args, &mut out).unwrap();
        assert_eq!(String::from_utf8(out).unwrap().lines().collect::<Vec<_>>(), run_lines);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_gain_that_is_not_a_number_is_refused_and_a_full_disk_names_the_file() {
        for bad in ["NaN", "inf", "-inf", "0", "-3", "1e9", "nine"] {
            assert!(k_rid_deg_per_m(bad).is_err(), "{bad}");
        }
        assert_eq!(k_rid_deg_per_m("5.5"), Ok(5.5));
        if Path::new("/dev/full").exists() {
            let row = TraceRow {
                t_s: 0.0,
                x_m: 0.0,
                y_m: 0.0,
                front_x_m: 0.0,
                front_y_m: 0.0,
                heading_rad: 0.0,
                speed_mps: 0.0,
                steer_rad: 0.0,
                roll_rad: 0.0,
                yaw_rad: 0.0,
                steer_torque_nm: 0.0,
                reward: 0.0,
            };
            let e = format!("{:#}", write_trace(Path::new("/dev/full"), &vec![row; 10_000]).unwrap_err());
            assert!(e.contains("/dev/full"), "{e}");
        }
    }
}
