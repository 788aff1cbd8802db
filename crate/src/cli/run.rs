//! `sttw run`: one episode of a controller on a terrain.

use super::terrain_arg::load_terrain;
use crate::control::{Controller, LaneKeeper, LeanPid, LeanPidParams, PurePursuitParams};
use crate::planning::{baseline_controller, plan_baseline, Planner, PlannerParams, BASELINE_LOOKAHEAD_M};
use crate::env::{run_episode, Env, EnvParams, RewardKind, Scenario, TraceRow};
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Controllers `run` knows.
#[derive(Debug, Clone, Copy, clap::ValueEnum, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ControllerChoice {
    /// Pure pursuit of the lane straight ahead + the paper's lean PID.
    Pid,
    /// Artificial-potential-field path (planned once on the known map) + pure pursuit + lean PID.
    Apf,
    /// Ryou's polygon-decomposition path + pure pursuit + lean PID.
    Ryou,
    /// RRT* path (seeded by --seed) + pure pursuit + lean PID.
    Rrt,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Built-in terrain name or a terrain JSON file.
    #[arg(long, default_value = "training")]
    pub terrain: String,
    #[arg(long, value_enum, default_value = "pid")]
    pub controller: ControllerChoice,
    #[arg(long, value_enum, default_value = "none")]
    pub scenario: Scenario,
    #[arg(long, value_enum, default_value = "r0")]
    pub reward: RewardKind,
    /// Seed of the episode's random draws (scenario noise).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// K_rid of the lean PID (eq. 11), degrees of lean per metre of error.
    #[arg(long, default_value_t = 9.0)]
    pub k_rid: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write every step to this CSV.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Draw the Fig. 8 panels to this PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct RunReport<'a> {
    terrain: &'a str,
    controller: ControllerChoice,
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
    let terrain = load_terrain(&args.terrain)?;
    let name = terrain.name().to_string();
    let params = EnvParams { reward: args.reward, ..Default::default() };
    let mut env = Env::new(terrain, params, args.scenario).context("setting up the environment")?;
    let mut controller = make_controller(args, &env);
    let keep = args.trace.is_some() || args.plot.is_some();
    let t0 = Instant::now();
    let out = run_episode(&mut env, controller.as_mut(), args.seed, keep)?;
    let wall = t0.elapsed().as_secs_f64();
    if let Some(path) = &args.trace {
        write_trace(path, &out.trace)?;
    }
    if let Some(path) = &args.plot {
        crate::plot::episode::draw_episode(env.terrain(), &out.trace, &format!("{name}: {:?}", args.controller).to_lowercase(), path)?;
    }
    let report = RunReport {
        terrain: &name,
        controller: args.controller,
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
            "{name} / {:?} / scenario {}: {} after {:.2} s at x = {:.2} m (return {:.1}; {:.1} ms wall, {:.0}× real time)",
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

fn make_controller(args: &RunArgs, env: &Env) -> Box<dyn Controller> {
    match args.controller {
        ControllerChoice::Pid => {
            let info = env.info();
            let pid = LeanPid::new(LeanPidParams { k_rid_deg_per_m: args.k_rid, ..Default::default() });
            Box::new(LaneKeeper::from_start(info, pid))
        }
        ControllerChoice::Apf | ControllerChoice::Ryou | ControllerChoice::Rrt => {
            let planner = match args.controller {
                ControllerChoice::Apf => Planner::Apf,
                ControllerChoice::Ryou => Planner::PolygonDecomposition,
                _ => Planner::RrtStar,
            };
            let mut params = PlannerParams::default();
            params.rrt_star.seed = args.seed;
            let plan = plan_baseline(planner, env.terrain(), &params);
            if let Err(e) = &plan.result {
                eprintln!("{}: no path ({e}); following {}", planner.as_str(), if e.partial_path().len() >= 2 { "the partial path" } else { "the line ahead" });
            }
            Box::new(baseline_controller(&plan, args.k_rid, PurePursuitParams { lookahead_m: BASELINE_LOOKAHEAD_M }))
        }
    }
}

/// Writes the trace as CSV (a header of the field names, one row a step).
pub fn write_trace(path: &Path, rows: &[TraceRow]) -> Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?);
    writeln!(f, "t_s,x_m,y_m,front_x_m,front_y_m,heading_rad,speed_mps,steer_rad,roll_rad,yaw_rad,steer_torque_nm,reward")?;
    for r in rows {
        writeln!(
            f,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.t_s, r.x_m, r.y_m, r.front_x_m, r.front_y_m, r.heading_rad, r.speed_mps, r.steer_rad, r.roll_rad, r.yaw_rad, r.steer_torque_nm, r.reward
        )?;
    }
    f.flush()?;
    Ok(())
}
