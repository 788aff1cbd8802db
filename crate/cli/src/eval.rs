//! `sttw eval`: an exported actor on terrains under a robustness scenario
//! (§5.1–5.2), with per-run plots (Fig. 8) and, for several runs, all
//! trajectories of a terrain on one map (Figs. 12–14).

use super::terrain_arg::{load_terrain, StepWarner};
use crate::plot::terrain_map::{draw_terrain_map, Trajectory};
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use sttw_core::control::OnnxActor;
use sttw_core::env::{run_episode, Env, EnvParams, Scenario};

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The exported actor (`sttw export`).
    #[arg(long, default_value = "models/td3_actor.onnx")]
    pub policy: PathBuf,
    /// Comma-separated built-in terrain names or files.
    #[arg(long, default_value = "training,test1,test2,test3,test4", value_delimiter = ',', conflicts_with = "suite")]
    pub terrain: Vec<String>,
    /// A split of the frozen benchmark (`bench/validation`, `bench/test`,
    /// `bench/paper`): pass rates with 95% intervals, by difficulty and by
    /// the feature that ended failed runs, beside the baselines.
    #[arg(long)]
    pub suite: Option<PathBuf>,
    /// Who drives on the suite: `td3` (with --policy) or a baseline
    /// (ryou, rrt, apf, pid).
    #[arg(long, default_value = "td3")]
    pub controller: String,
    /// Threads for a suite (default: every core); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, default_value = "none")]
    pub scenario: Scenario,
    /// Runs per terrain (seeds S, S+1, …).
    #[arg(long, default_value_t = 1)]
    pub runs: u64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write one Fig. 8-style PNG per run here.
    #[arg(long)]
    pub plot_dir: Option<PathBuf>,
}

/// One evaluation episode.
#[derive(Debug, Serialize)]
pub struct EvalRun {
    pub terrain: String,
    pub scenario: &'static str,
    pub seed: u64,
    pub completed: bool,
    pub termination: &'static str,
    pub distance_m: f64,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    runs: Vec<EvalRun>,
}

pub fn run(args: &EvalArgs) -> Result<()> {
    run_warning_to(args, &mut std::io::stderr())
}

/// [`run`], writing each terrain's height-step warnings
/// (`warning: <file>: …`, once a file) to `warnings`; a suite's output
/// stays as it is.
pub fn run_warning_to(args: &EvalArgs, warnings: &mut impl std::io::Write) -> Result<()> {
    if let Some(dir) = &args.suite {
        return run_suite(args, dir);
    }
    if args.controller != "td3" {
        anyhow::bail!("--controller {}: without --suite, eval drives the TD3 actor (use `sttw run --controller` or `sttw table2` for the baselines)", args.controller);
    }
    let bytes = super::files::read_policy(&args.policy)?;
    let mut actor = OnnxActor::from_bytes(&bytes).with_context(|| format!("loading {}", args.policy.display()))?;
    if let Some(d) = &args.plot_dir {
        std::fs::create_dir_all(d)?;
    }
    // Seeds S … S + runs − 1 must all exist (no wrap to 0).
    if args.seed.checked_add(args.runs.max(1) - 1).is_none() {
        anyhow::bail!(
            "--seed {} with --runs {}: the seeds would pass {} (u64's largest)",
            args.seed,
            args.runs,
            u64::MAX
        );
    }
    let mut runs = Vec::new();
    let params = EnvParams::default();
    let mut warner = StepWarner::default();
    for name in &args.terrain {
        let terrain = load_terrain(name)?;
        warner.warn(warnings, name, &terrain, params.max_step_m);
        let tname = terrain.name().to_string();
        let mut env = Env::new(terrain, params, args.scenario).with_context(|| format!("environment on {name}"))?;
        let mut overlays = Vec::new();
        for k in 0..args.runs.max(1) {
            let seed = args.seed + k;
            let t0 = Instant::now();
            let out = run_episode(&mut env, &mut actor, seed, args.plot_dir.is_some())?;
            let wall = t0.elapsed().as_secs_f64();
            if let Some(d) = &args.plot_dir {
                let path = d.join(format!("{}_{}_{seed}.png", env.terrain().file_stem(), args.scenario.as_str()));
                let title = format!(
                    "td3 on {tname}, scenario {}, seed {seed}: {}",
                    args.scenario.as_str(),
                    out.termination.as_str()
                );
                crate::plot::episode::draw_episode(env.terrain(), &out.trace, &title, &path)?;
                overlays.push(Trajectory {
                    label: format!("seed {seed}: {}", out.termination.as_str()),
                    points: out.trace.iter().map(|r| (r.front_x_m, r.front_y_m)).collect(),
                });
            }
            runs.push(EvalRun {
                terrain: tname.clone(),
                scenario: args.scenario.as_str(),
                seed,
                completed: out.completed,
                termination: out.termination.as_str(),
                distance_m: out.distance_m,
                sim_time_s: out.sim_time_s,
                wall_time_s: wall,
            });
        }
        // Figs. 12–14: every run's front-wheel trajectory on one map.
        if let (Some(d), true) = (&args.plot_dir, overlays.len() > 1) {
            let path = d.join(format!("{}_{}_all.png", env.terrain().file_stem(), args.scenario.as_str()));
            draw_terrain_map(env.terrain(), &path, &overlays)?;
        }
    }
    if args.json {
        println!("{}", serde_json::to_string(&Report { runs })?);
    } else {
        for r in &runs {
            println!(
                "{:<10} {:<10} seed {:<3} {:<10} x = {:6.1} m after {:5.2} s ({:.0} ms wall)",
                r.terrain,
                r.scenario,
                r.seed,
                r.termination,
                r.distance_m,
                r.sim_time_s,
                r.wall_time_s * 1e3
            );
        }
        let passed = runs.iter().filter(|r| r.completed).count();
        println!("passed {passed} of {}", runs.len());
    }
    Ok(())
}

/// `sttw eval --suite DIR`.
fn run_suite(args: &EvalArgs, dir: &std::path::Path) -> Result<()> {
    use crate::suite;
    sttw_core::controllers::controller_info(&args.controller)?;
    if args.plot_dir.is_some() {
        anyhow::bail!("--plot-dir: not with --suite (plot single runways with --terrain FILE)");
    }
    let bytes = match args.controller.as_str() {
        "td3" => Some(super::files::read_policy(&args.policy)?),
        _ => None,
    };
    if let Some(b) = &bytes {
        OnnxActor::from_bytes(b).with_context(|| format!("loading {}", args.policy.display()))?;
    }
    let s = suite::load_suite(dir)?;
    let driver = suite::Driver { controller: &args.controller, actor_onnx: bytes.as_deref() };
    let runs = suite::evaluate(
        &suite::entries(&s),
        &driver,
        args.scenario,
        args.runs,
        args.seed,
        args.threads.unwrap_or_else(suite::default_threads),
    )?;
    let report = suite::SuiteReport {
        suite: dir.display().to_string(),
        split: s.index.split.clone(),
        controller: args.controller.clone(),
        policy: bytes.is_some().then(|| args.policy.display().to_string()),
        scenario: args.scenario.as_str(),
        runs_per_runway: args.runs.max(1),
        seed: args.seed,
        groups: suite::summarise(&s.index, &runs),
        runs,
    };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        suite::print_report(&report);
    }
    Ok(())
}
