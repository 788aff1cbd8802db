//! `sttw eval`: an exported actor on terrains under a robustness scenario
//! (§5.1–5.2), with per-run plots (Fig. 8) and, for several runs, all
//! trajectories of a terrain on one map (Figs. 12–14); with `--suite`, a
//! split of the benchmark. The runs are [`sttw_core::eval`]'s: this reads
//! the files, times the runs, draws the plots and prints.

use super::terrain_arg::{load_terrain, StepWarner};
use crate::plot::terrain_map::{draw_terrain_map, Trajectory};
use crate::suite;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use sttw_core::control::OnnxActor;
use sttw_core::env::{EnvParams, Scenario, TraceRow};
use sttw_core::eval::{
    evaluate_runway, evaluate_suite, Driver, Evaluation, Run, RunObserver, TerrainReport, TerrainRun,
};
use sttw_core::terrain::Terrain;

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The exported actor (`sttw export`).
    #[arg(long, default_value = "models/td3_actor.onnx")]
    pub policy: PathBuf,
    /// Comma-separated built-in terrain names or files.
    #[arg(long, default_value = "training,test1,test2,test3,test4", value_delimiter = ',', conflicts_with = "suite")]
    pub terrain: Vec<String>,
    /// A split of the frozen benchmark (`suites/validation`, `suites/test`,
    /// `suites/paper`): pass rates with 95% intervals, by difficulty and by
    /// the feature that ended failed runs, beside the baselines.
    #[arg(long)]
    pub suite: Option<PathBuf>,
    /// Who drives on the suite: `td3` (with --policy) or a baseline
    /// (ryou, rrt, apf, pid).
    #[arg(long, default_value = "td3")]
    pub controller: String,
    /// Threads for a suite, 1 to 256 (default: every core); results do
    /// not depend on it.
    #[arg(long, value_parser = suite::threads)]
    pub threads: Option<usize>,
    #[arg(long, default_value = "none")]
    pub scenario: Scenario,
    /// Runs per terrain (seeds S, S+1, …), 1 to 10000 (0 runs would
    /// report nothing as a pass; 10000 seeds of a suite's 450 runways is
    /// days of runs).
    #[arg(long, default_value_t = 1, value_parser = suite::runs)]
    pub runs: u64,
    /// The first run's seed (any u64 whose runs' seeds stay within u64).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write one Fig. 8-style PNG per run into this folder (created if
    /// missing).
    #[arg(long)]
    pub plot_dir: Option<PathBuf>,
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
    OnnxActor::from_bytes(&bytes).with_context(|| format!("loading {}", args.policy.display()))?;
    if let Some(d) = &args.plot_dir {
        super::files::create_output_dir(d, "--plot-dir")?;
    }
    let job = Evaluation {
        driver: Driver { controller: "td3", actor_onnx: Some(&bytes) },
        scenario: args.scenario,
        seeds: suite::seeds(args.seed, args.runs)?,
    };
    let mut report = TerrainReport::default();
    let mut warner = StepWarner::default();
    for name in &args.terrain {
        let terrain = load_terrain(name)?;
        warner.warn(warnings, name, &terrain, EnvParams::default().max_step_m);
        let mut observer = Observer::new(&terrain, args);
        let runs =
            evaluate_runway(&terrain, 0, &job, &mut observer).with_context(|| format!("evaluating on {name}"))?;
        if let Some(e) = observer.error {
            return Err(e);
        }
        for (run, wall_s) in runs.iter().zip(&observer.wall_s) {
            report.runs.push(TerrainRun::of(run, terrain.name(), args.scenario, *wall_s));
        }
        // Figs. 12–14: every run's front-wheel trajectory on one map.
        if let (Some(d), true) = (&args.plot_dir, observer.overlays.len() > 1) {
            let path = d.join(format!("{}_{}_all.png", terrain.file_stem(), args.scenario.as_str()));
            draw_terrain_map(&terrain, &path, &observer.overlays)?;
        }
    }
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.table());
    }
    Ok(())
}

/// Times each run and, with `--plot-dir`, draws it (Fig. 8) and keeps its
/// trajectory for the map of all runs.
struct Observer<'a> {
    terrain: &'a Terrain,
    plot_dir: Option<&'a Path>,
    scenario: Scenario,
    started: Option<Instant>,
    wall_s: Vec<f64>,
    overlays: Vec<Trajectory>,
    /// The first plot that could not be written.
    error: Option<anyhow::Error>,
}

impl<'a> Observer<'a> {
    fn new(terrain: &'a Terrain, args: &'a EvalArgs) -> Self {
        Self {
            terrain,
            plot_dir: args.plot_dir.as_deref(),
            scenario: args.scenario,
            started: None,
            wall_s: Vec::new(),
            overlays: Vec::new(),
            error: None,
        }
    }

    fn plot(&mut self, run: &Run, trace: &[TraceRow], dir: &Path) -> Result<()> {
        let (seed, scenario, end) = (run.seed, self.scenario.as_str(), run.termination.as_str());
        let path = dir.join(format!("{}_{scenario}_{seed}.png", self.terrain.file_stem()));
        let title = format!("td3 on {}, scenario {scenario}, seed {seed}: {end}", self.terrain.name());
        crate::plot::episode::draw_episode(self.terrain, trace, &title, &path)?;
        self.overlays.push(Trajectory {
            label: format!("seed {seed}: {end}"),
            points: trace.iter().map(|r| (r.front_x_m, r.front_y_m)).collect(),
        });
        Ok(())
    }
}

impl RunObserver for Observer<'_> {
    fn keeps_trace(&self) -> bool {
        self.plot_dir.is_some()
    }

    fn before_run(&mut self, _runway: usize, _seed: u64) {
        self.started = Some(Instant::now());
    }

    fn after_run(&mut self, run: &Run, trace: &[TraceRow]) {
        self.wall_s.push(self.started.take().map_or(0.0, |t| t.elapsed().as_secs_f64()));
        if let (Some(dir), None) = (self.plot_dir, &self.error) {
            if let Err(e) = self.plot(run, trace, dir) {
                self.error = Some(e);
            }
        }
    }
}

/// `sttw eval --suite DIR`.
fn run_suite(args: &EvalArgs, dir: &Path) -> Result<()> {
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
    let job = Evaluation {
        driver: Driver { controller: &args.controller, actor_onnx: bytes.as_deref() },
        scenario: args.scenario,
        seeds: suite::seeds(args.seed, args.runs)?,
    };
    let policy = bytes.is_some().then(|| args.policy.display().to_string());
    let threads = args.threads.unwrap_or_else(suite::default_threads);
    let report = evaluate_suite(&s, &dir.display().to_string(), policy.as_deref(), &job, threads)
        .map_err(|e| suite::named(e, |i| s.index.runways.get(i).map(|r| r.file.clone())))?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        suite::print_report(&report);
    }
    Ok(())
}
