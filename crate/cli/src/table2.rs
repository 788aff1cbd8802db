//! `sttw table2`: the classical baselines of §5.3 (APF, Ryou's polygon
//! decomposition, RRT*; each + pure pursuit + lean PID) and the TD3 actor on
//! the five paper terrains, as in Table 2, with Fig. 15-style maps.

use super::terrain_arg::load_terrain;
use crate::plot::terrain_map::{draw_terrain_map, Trajectory};
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::PathBuf;
use sttw_core::control::{OnnxActor, PurePursuitParams};
use sttw_core::env::{run_episode, Env, EnvParams, EpisodeOutcome, Scenario};
use sttw_core::planning::{baseline_controller, paper_k_rid, plan_baseline, BaselinePlan, Planner, PlannerParams};
use sttw_core::terrain::Terrain;

/// The terrains of Table 2, in its order.
pub const TABLE2_TERRAINS: [&str; 5] = ["training", "test1", "test2", "test3", "test4"];

/// The K_rid grid of `--k-rid-sweep`, deg/m.
pub const K_RID_SWEEP: [f64; 12] = [1.0, 2.0, 2.5, 3.0, 4.0, 4.5, 5.0, 5.5, 6.0, 7.0, 9.0, 12.0];

/// Time allowed to cover the terrain: its own limit, or 1.25 × the time
/// to drive start → finish at the set speed where that is longer (the
/// training terrain's 11 s covers only 76 of its 100 m: a limit for
/// training episodes, not for a pass of the whole terrain).
pub fn table2_time_limit_s(terrain: &Terrain, speed_mps: f64) -> f64 {
    let run_m = terrain.finish_x_m() - terrain.start().x_m;
    terrain.time_limit_s().max(1.25 * run_m / speed_mps)
}

#[derive(Debug, clap::Args)]
pub struct Table2Args {
    /// Print the rows as one JSON object (and write table2.json into --plot-dir).
    #[arg(long)]
    pub json: bool,
    /// Write one Fig. 15-style map per terrain (plans and trajectories)
    /// into this folder (created if missing).
    #[arg(long)]
    pub plot_dir: Option<PathBuf>,
    /// Also try a grid of K_rid per method and terrain and report the best.
    #[arg(long)]
    pub k_rid_sweep: bool,
    /// The TD3 actor; its row is skipped if the file is missing.
    #[arg(long, default_value = "models/td3_actor.onnx")]
    pub policy: PathBuf,
    /// RRT* seed (any u64).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Pure-pursuit look-ahead of the baselines, m: a finite number in
    /// [0.1, 100] (the look-ahead point must lie ahead of the bike, and no
    /// further than a runway's length; the default is 7 m).
    #[arg(long, default_value_t = sttw_core::planning::BASELINE_LOOKAHEAD_M, value_parser = lookahead_m)]
    pub lookahead_m: f64,
    /// Comma-separated terrains (built-in names or files).
    #[arg(long, value_delimiter = ',', default_values_t = TABLE2_TERRAINS.map(String::from))]
    pub terrain: Vec<String>,
}

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct Table2Row {
    pub terrain: String,
    pub method: String,
    pub completed: bool,
    /// Final x, m.
    pub distance_m: f64,
    pub max_distance_m: f64,
    /// K_rid used, deg/m (none for TD3).
    pub k_rid: Option<f64>,
    pub termination: &'static str,
    /// Whether the planner found a path to the finish (TD3: none needed).
    pub path_found: Option<bool>,
    /// Why there is no path, when there is none.
    pub plan_error: Option<String>,
    pub time_limit_s: f64,
}

/// Best K_rid of a sweep for one method on one terrain.
#[derive(Debug, Clone, Serialize)]
pub struct SweepBest {
    pub terrain: String,
    pub method: String,
    pub k_rid: f64,
    pub completed: bool,
    pub distance_m: f64,
    /// K_rid values of the grid that completed.
    pub completing_k_rid: Vec<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    rows: Vec<Table2Row>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    sweep: Vec<SweepBest>,
    notes: Vec<String>,
}

fn env_for(terrain: &Terrain) -> Result<Env> {
    let base = EnvParams::default();
    let params = EnvParams { time_limit_s: Some(table2_time_limit_s(terrain, base.speed_mps)), ..base };
    Env::new(terrain.clone(), params, Scenario::None).with_context(|| format!("environment on {}", terrain.name()))
}

/// `--lookahead-m`: [`MIN_LOOKAHEAD_M`] to [`MAX_LOOKAHEAD_M`].
fn lookahead_m(text: &str) -> Result<f64, String> {
    crate::files::finite_in(text, MIN_LOOKAHEAD_M, MAX_LOOKAHEAD_M, "m")
}

/// Shortest pure-pursuit look-ahead, m: a point ahead of the bike (0 or
/// less would steer at the bike itself).
pub const MIN_LOOKAHEAD_M: f64 = 0.1;
/// Longest look-ahead, m: past a runway's length every target is its end.
pub const MAX_LOOKAHEAD_M: f64 = 100.0;

fn drive(env: &mut Env, plan: &BaselinePlan, k_rid: f64, lookahead_m: f64, keep: bool) -> Result<EpisodeOutcome> {
    let mut c = baseline_controller(plan, k_rid, PurePursuitParams { lookahead_m });
    Ok(run_episode(env, &mut c, 0, keep)?)
}

pub fn run(args: &Table2Args) -> Result<()> {
    let params = {
        let mut p = PlannerParams::default();
        p.rrt_star.seed = args.seed;
        p
    };
    let mut notes = Vec::new();
    let mut actor = if args.policy.exists() {
        let bytes = crate::files::read_policy(&args.policy)?;
        Some(OnnxActor::from_bytes(&bytes).with_context(|| format!("loading {}", args.policy.display()))?)
    } else {
        notes.push(format!("TD3 rows skipped: {} does not exist", args.policy.display()));
        None
    };
    if let Some(d) = &args.plot_dir {
        crate::files::create_output_dir(d, "--plot-dir")?;
    }
    let (mut rows, mut sweep) = (Vec::new(), Vec::new());
    for name in &args.terrain {
        let terrain = load_terrain(name)?;
        let tname = terrain.name().to_string();
        let mut env = env_for(&terrain)?;
        let time_limit_s = env.time_limit_s();
        let mut overlay = Vec::new();
        for planner in Planner::ALL {
            let plan = plan_baseline(planner, &terrain, &params);
            let k_rid = paper_k_rid(&terrain, planner);
            let out = drive(&mut env, &plan, k_rid, args.lookahead_m, args.plot_dir.is_some())?;
            let method = planner.as_str().to_string();
            overlay.push(Trajectory {
                label: format!("{method} plan{}", if plan.path_found() { "" } else { " (partial: no path)" }),
                points: plan.followed[..plan.followed.len() - 1].iter().map(|p| (p.x, p.y)).collect(),
            });
            overlay.push(Trajectory {
                label: format!(
                    "{method} driven, K_rid {k_rid}: {} at x = {:.1} m",
                    out.termination.as_str(),
                    out.distance_m
                ),
                points: out.trace.iter().map(|r| (r.x_m, r.y_m)).collect(),
            });
            rows.push(Table2Row {
                terrain: tname.clone(),
                method: method.clone(),
                completed: out.completed,
                distance_m: out.distance_m,
                max_distance_m: out.max_distance_m,
                k_rid: Some(k_rid),
                termination: out.termination.as_str(),
                path_found: Some(plan.path_found()),
                plan_error: plan.result.as_ref().err().map(|e| e.to_string()),
                time_limit_s,
            });
            if args.k_rid_sweep {
                let mut best: Option<(f64, EpisodeOutcome)> = None;
                let mut completing = Vec::new();
                for k in K_RID_SWEEP {
                    let o = drive(&mut env, &plan, k, args.lookahead_m, false)?;
                    if o.completed {
                        completing.push(k);
                    }
                    let better = best
                        .as_ref()
                        .is_none_or(|(_, b)| (o.completed, o.max_distance_m) > (b.completed, b.max_distance_m));
                    if better {
                        best = Some((k, o));
                    }
                }
                if let Some((k, o)) = best {
                    sweep.push(SweepBest {
                        terrain: tname.clone(),
                        method,
                        k_rid: k,
                        completed: o.completed,
                        distance_m: o.max_distance_m,
                        completing_k_rid: completing,
                    });
                }
            }
        }
        if let Some(actor) = actor.as_mut() {
            let out = run_episode(&mut env, actor, 0, args.plot_dir.is_some())?;
            overlay.push(Trajectory {
                label: format!("td3 driven: {} at x = {:.1} m", out.termination.as_str(), out.distance_m),
                points: out.trace.iter().map(|r| (r.x_m, r.y_m)).collect(),
            });
            rows.push(Table2Row {
                terrain: tname.clone(),
                method: "td3".into(),
                completed: out.completed,
                distance_m: out.distance_m,
                max_distance_m: out.max_distance_m,
                k_rid: None,
                termination: out.termination.as_str(),
                path_found: None,
                plan_error: None,
                time_limit_s,
            });
        }
        if let Some(d) = &args.plot_dir {
            let path = d.join(format!("{}.png", terrain.file_stem()));
            draw_terrain_map(&terrain, &path, &overlay)?;
        }
    }
    let report = Report { rows, sweep, notes };
    if args.json {
        let text = serde_json::to_string_pretty(&report)?;
        if let Some(d) = &args.plot_dir {
            let path = d.join("table2.json");
            crate::files::write_bytes(&path, format!("{text}\n").as_bytes(), "the table")?;
        }
        println!("{text}");
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(report: &Report) {
    println!(
        "{:<10} {:<6} {:>9} {:>6} {:>12} {:>12} {:>6}",
        "terrain", "method", "completed", "K_rid", "termination", "distance_m", "path"
    );
    for r in &report.rows {
        println!(
            "{:<10} {:<6} {:>9} {:>6} {:>12} {:>12.1} {:>6}",
            r.terrain,
            r.method,
            if r.completed { "yes" } else { "no" },
            r.k_rid.map_or("-".into(), |k| k.to_string()),
            r.termination,
            r.distance_m,
            r.path_found.map_or("-", |f| if f { "yes" } else { "no" })
        );
    }
    for s in &report.sweep {
        println!(
            "sweep {} / {}: best K_rid {} ({} at max x {:.1} m); completing: {:?}",
            s.terrain,
            s.method,
            s.k_rid,
            if s.completed { "completed" } else { "not completed" },
            s.distance_m,
            s.completing_k_rid
        );
    }
    for n in &report.notes {
        println!("note: {n}");
    }
}
