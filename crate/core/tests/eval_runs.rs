//! `sttw_core::eval`'s runs: the one evaluation path every caller uses.

use sttw_core::controllers::{build_controller, ControllerError, ControllerOptions, CONTROLLERS};
use sttw_core::env::{run_episode, Env, EnvParams, Scenario, Termination, TraceRow};
use sttw_core::eval::{evaluate, evaluate_runway, Driver, EvalError, Evaluation, Run, RunObserver, Seeds};
use sttw_core::terrain::generator::generate_version;
use sttw_core::terrain::{builtin, feature_at, generate, FeatureParams, Terrain};

fn committed_actor() -> Vec<u8> {
    std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/td3_actor.onnx")).unwrap()
}

fn job<'a>(
    controller: &'a str,
    actor_onnx: Option<&'a [u8]>,
    scenario: Scenario,
    first: u64,
    runs: u64,
) -> Evaluation<'a> {
    Evaluation { driver: Driver { controller, actor_onnx }, scenario, seeds: Seeds::new(first, runs).unwrap() }
}

/// What a run is by definition: a fresh environment and a freshly built
/// controller for every seed, as `sttw run --seed S` has it.
fn fresh_run(
    terrain: &Terrain,
    runway: usize,
    controller: &str,
    actor: Option<&[u8]>,
    scenario: Scenario,
    seed: u64,
) -> Run {
    let mut env = Env::new(terrain.clone(), EnvParams::default(), scenario).unwrap();
    let start = *env.info();
    let options = ControllerOptions { k_rid_deg_per_m: None, rrt_seed: seed, actor_onnx: actor };
    let mut built = build_controller(controller, &env, &start, &options).unwrap();
    let out = run_episode(&mut env, built.controller.as_mut(), seed, false).unwrap();
    let end = env.info().front_contact_m;
    Run {
        runway,
        seed,
        completed: out.completed,
        termination: out.termination,
        distance_m: out.distance_m,
        sim_time_s: out.sim_time_s,
        end_x_m: end.x,
        end_y_m: end.y,
        feature: (!out.completed).then(|| feature_at(terrain.spec(), end.x, end.y, &FeatureParams::default())),
    }
}

#[test]
fn a_controller_built_once_per_runway_and_reset_gives_the_runs_of_a_fresh_build_per_seed() {
    let actor = committed_actor();
    // A bend the PID falls off, noise that differs by seed.
    let terrains = [builtin("test1").unwrap(), generate_version(1, 40_000_003, 0.75).unwrap()];
    for c in CONTROLLERS {
        let onnx = c.needs_actor.then_some(&actor[..]);
        for (i, t) in terrains.iter().enumerate() {
            let j = job(c.name, onnx, Scenario::Actuator, 7, 2);
            let ours = evaluate_runway(t, i, &j, &mut sttw_core::eval::NoObserver).unwrap();
            let fresh: Vec<Run> =
                j.seeds.iter().map(|s| fresh_run(t, i, c.name, onnx, Scenario::Actuator, s)).collect();
            assert_eq!(ours, fresh, "{} on runway {i}", c.name);
        }
    }
}

#[test]
fn an_evaluation_gives_the_same_runs_on_one_thread_and_on_three_in_runway_order() {
    let ts: Vec<Terrain> = (0..4).map(|i| generate(7 + i, 0.25 * i as f64)).collect();
    let j = job("ryou", None, Scenario::Actuator, 5, 2);
    let one = evaluate(&ts, &j, 1).unwrap();
    let three = evaluate(&ts, &j, 3).unwrap();
    assert_eq!(one.len(), 8);
    assert_eq!(one, three);
    let order: Vec<(usize, u64)> = one.iter().map(|r| (r.runway, r.seed)).collect();
    assert_eq!(order, [(0, 5), (0, 6), (1, 5), (1, 6), (2, 5), (2, 6), (3, 5), (3, 6)]);
    // Only failed runs name a feature; the end is the front contact, ahead of the rear's d.
    for r in &one {
        assert_eq!(r.feature.is_some(), !r.completed, "{r:?}");
        assert!(r.end_x_m > r.distance_m, "{r:?}");
    }
}

#[test]
fn a_missing_actor_is_the_registrys_one_message_and_bad_seeds_are_refused() {
    let ts = [builtin("straight").unwrap()];
    let e = evaluate(&ts, &job("td3", None, Scenario::None, 0, 1), 1).unwrap_err();
    assert!(matches!(e, EvalError::Controller { error: ControllerError::NoActor, runway: 0, .. }), "{e:?}");
    assert_eq!(e.to_string(), format!("td3 on runway 0: {}", ControllerError::NoActor));
    let e = evaluate(&ts, &job("mpc", None, Scenario::None, 0, 1), 1).unwrap_err().to_string();
    assert!(e.contains("unknown controller `mpc`; known: pid, td3"), "{e}");
    assert!(matches!(Seeds::new(0, 0), Err(EvalError::NoRuns)));
    assert!(matches!(Seeds::new(u64::MAX, 2), Err(EvalError::SeedsOverflow { .. })));
    assert_eq!(Seeds::new(u64::MAX, 1).unwrap().iter().collect::<Vec<_>>(), [u64::MAX]);
}

/// Records what it is told.
#[derive(Default)]
struct Log {
    before: Vec<(usize, u64)>,
    after: Vec<(u64, usize)>,
}

impl RunObserver for Log {
    fn keeps_trace(&self) -> bool {
        true
    }
    fn before_run(&mut self, runway: usize, seed: u64) {
        self.before.push((runway, seed));
    }
    fn after_run(&mut self, run: &Run, trace: &[TraceRow]) {
        assert_eq!(trace.last().map(|r| r.t_s), Some(run.sim_time_s));
        self.after.push((run.seed, trace.len()));
    }
}

#[test]
fn an_observer_sees_every_run_with_its_trace_in_seed_order() {
    let t = builtin("straight").unwrap();
    let mut log = Log::default();
    let runs = evaluate_runway(&t, 4, &job("pid", None, Scenario::Force, 10, 2), &mut log).unwrap();
    assert_eq!(log.before, [(4, 10), (4, 11)]);
    assert_eq!(log.after.iter().map(|a| a.0).collect::<Vec<_>>(), [10, 11]);
    // The trace has the start and every step.
    assert!(log.after.iter().all(|a| a.1 > 100), "{:?}", log.after);
    assert!(runs.iter().all(|r| r.termination == Termination::Finished), "{runs:?}");
}
