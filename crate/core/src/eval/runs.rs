//! Driving a controller on runways × seeds under a scenario: the loop
//! every evaluation shares (see the module's semantics).

use super::error::EvalError;
use crate::control::Controller;
use crate::controllers::{build_controller, ControllerOptions};
use crate::env::{run_episode, Env, EnvParams, Scenario, StepInfo, Termination, TraceRow};
use crate::terrain::{feature_at, FeatureKind, FeatureParams, Terrain};
use serde::Serialize;
use std::borrow::Borrow;

/// What drives: a name of the controller registry, with the exported
/// actor's bytes (an ONNX file) for `td3`.
#[derive(Debug, Clone, Copy)]
pub struct Driver<'a> {
    pub controller: &'a str,
    pub actor_onnx: Option<&'a [u8]>,
}

/// The seeds of the runs on each runway: `first`, `first + 1`, …,
/// `first + runs − 1` (at least one, none past u64's largest).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seeds {
    first: u64,
    runs: u64,
}

impl Seeds {
    pub fn new(first: u64, runs: u64) -> Result<Self, EvalError> {
        if runs == 0 {
            return Err(EvalError::NoRuns);
        }
        if first.checked_add(runs - 1).is_none() {
            return Err(EvalError::SeedsOverflow { first, runs });
        }
        Ok(Self { first, runs })
    }

    pub fn first(&self) -> u64 {
        self.first
    }

    /// Runs per runway.
    pub fn runs(&self) -> u64 {
        self.runs
    }

    pub fn iter(&self) -> impl Iterator<Item = u64> {
        // `new` checked that the last seed exists.
        self.first..=self.first + (self.runs - 1)
    }
}

/// One evaluation: who drives, under which scenario, with which seeds
/// (the environment's parameters are the paper's, [`EnvParams::default`]).
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<'a> {
    pub driver: Driver<'a>,
    pub scenario: Scenario,
    pub seeds: Seeds,
}

/// One run on one runway.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// The runway's index in the list evaluated.
    pub runway: usize,
    pub seed: u64,
    /// Crossed the finish line.
    pub completed: bool,
    pub termination: Termination,
    /// The paper's `d` at the end: the rear contact's x, m.
    pub distance_m: f64,
    /// Simulated time at the end, s.
    pub sim_time_s: f64,
    /// The front wheel's contact at the end, map frame, m.
    pub end_x_m: f64,
    pub end_y_m: f64,
    /// The feature the end is put down to (failed runs only; around the
    /// front contact, [`feature_at`]).
    pub feature: Option<FeatureKind>,
}

/// Sees each run of [`evaluate_runway`] as it happens: what a caller adds
/// around a run without the core knowing (a wall clock, plots).
pub trait RunObserver {
    /// Whether [`RunObserver::after_run`] wants each step's trace.
    fn keeps_trace(&self) -> bool {
        false
    }
    /// Just before the episode with `seed` starts (the controller built).
    fn before_run(&mut self, _runway: usize, _seed: u64) {}
    /// Just after it ended; `trace` is empty unless [`RunObserver::keeps_trace`].
    fn after_run(&mut self, _run: &Run, _trace: &[TraceRow]) {}
}

/// Observes nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl RunObserver for NoObserver {}

/// The registry's controllers whose build draws from the run's seed (RRT*
/// samples from it: [`ControllerOptions::rrt_seed`]); every other build
/// depends only on the runway.
pub fn build_draws_from_seed(controller: &str) -> bool {
    controller == "rrt"
}

/// One runway's runs, by its index.
type RunwayRuns = (usize, Result<Vec<Run>, EvalError>);

/// Runs `job` on every runway of `terrains` on `threads` threads (at least
/// one; one runs on the caller's thread). Runs come in runway order, then
/// seed order, whatever the thread count; an error is the first runway's
/// that failed.
pub fn evaluate<T: Borrow<Terrain> + Sync>(
    terrains: &[T],
    job: &Evaluation,
    threads: usize,
) -> Result<Vec<Run>, EvalError> {
    let threads = threads.clamp(1, terrains.len().max(1));
    let per_runway: Vec<Result<Vec<Run>, EvalError>> = if threads == 1 {
        terrains.iter().enumerate().map(|(i, t)| evaluate_runway(t.borrow(), i, job, &mut NoObserver)).collect()
    } else {
        let next = std::sync::atomic::AtomicUsize::new(0);
        let done: Vec<Vec<RunwayRuns>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|_| {
                    s.spawn(|| {
                        let mut out = Vec::new();
                        loop {
                            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            let Some(t) = terrains.get(i) else { return out };
                            out.push((i, evaluate_runway(t.borrow(), i, job, &mut NoObserver)));
                        }
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap_or_else(|_| vec![(0, Err(EvalError::Panicked))])).collect()
        });
        let mut all: Vec<RunwayRuns> = done.into_iter().flatten().collect();
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, r)| r).collect()
    };
    let mut runs = Vec::with_capacity(terrains.len() * job.seeds.runs() as usize);
    for r in per_runway {
        runs.extend(r?);
    }
    Ok(runs)
}

/// Runs `job` on one runway (`runway` is its index, recorded in each
/// [`Run`]), telling `observer` of each run.
pub fn evaluate_runway(
    terrain: &Terrain,
    runway: usize,
    job: &Evaluation,
    observer: &mut dyn RunObserver,
) -> Result<Vec<Run>, EvalError> {
    let env_error = |error| EvalError::Env { runway, error };
    let mut env = Env::new(terrain.clone(), EnvParams::default(), job.scenario).map_err(env_error)?;
    // The start every run resets to (a seed changes only the noise).
    let start = *env.info();
    let features = FeatureParams::default();
    let name = job.driver.controller;
    let mut controller: Option<Box<dyn Controller>> = None;
    let mut out = Vec::with_capacity(job.seeds.runs() as usize);
    for seed in job.seeds.iter() {
        let c = match controller.as_mut() {
            Some(c) if !build_draws_from_seed(name) => c,
            _ => controller.insert(build(&env, &start, runway, job.driver, seed)?),
        };
        observer.before_run(runway, seed);
        let outcome = run_episode(&mut env, c.as_mut(), seed, observer.keeps_trace()).map_err(env_error)?;
        let end = env.info().front_contact_m;
        let run = Run {
            runway,
            seed,
            completed: outcome.completed,
            termination: outcome.termination,
            distance_m: outcome.distance_m,
            sim_time_s: outcome.sim_time_s,
            end_x_m: end.x,
            end_y_m: end.y,
            feature: (!outcome.completed).then(|| feature_at(terrain.spec(), end.x, end.y, &features)),
        };
        observer.after_run(&run, &outcome.trace);
        out.push(run);
    }
    Ok(out)
}

/// The controller for `env`'s runway, built from its start (RRT* from
/// `seed`), with Table 2's gain on a paper terrain.
fn build(
    env: &Env,
    start: &StepInfo,
    runway: usize,
    driver: Driver,
    seed: u64,
) -> Result<Box<dyn Controller>, EvalError> {
    let options = ControllerOptions { k_rid_deg_per_m: None, rrt_seed: seed, actor_onnx: driver.actor_onnx };
    let controller = || driver.controller.chars().take(64).collect::<String>();
    let built = build_controller(driver.controller, env, start, &options).map_err(|error| EvalError::Controller {
        controller: controller(),
        runway,
        error,
    })?;
    // A planner's failure is a result; its refusal of a runway too large
    // for it is not (the bike would follow the line ahead, and might even
    // finish a straight one).
    if let Some(Err(error)) = built.plan.as_ref().map(|p| &p.result) {
        if error.is_too_large() {
            return Err(EvalError::PlannerBudget { controller: controller(), runway, error: error.clone() });
        }
    }
    Ok(built.controller)
}
