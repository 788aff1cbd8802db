//! The page's evaluation ("Evaluate this terrain", `Playground.evaluate`
//! in the worker) gives the runs of `sttw_core::eval`, the one evaluation
//! path `sttw eval` and the Python package call: the same seeds, ends,
//! distances and end points, for the PID, a planner, RRT* (planned again
//! from each seed) and the ONNX actor, under a scenario with noise.
//! Natively: `cargo test -p sttw-wasm --test eval_parity`.

#![cfg(not(target_arch = "wasm32"))]

use sttw::Playground;
use sttw_core::controllers::{build_controller, ControllerOptions};
use sttw_core::env::{run_episode, Env, EnvParams, Scenario};
use sttw_core::eval::{evaluate, Driver, Evaluation, Seeds};
use sttw_core::terrain::builtin;

const ACTOR: &[u8] = include_bytes!("fixtures/actor_fixture.onnx");
const FIRST_SEED: u64 = 7;
const RUNS: u64 = 3;

#[test]
fn the_pages_evaluation_gives_the_runs_of_sttw_core_eval() {
    let terrain = builtin("test4").unwrap();
    let mut pg = Playground::with_terrain(terrain.clone()).unwrap();
    pg.session_mut().load_actor(ACTOR).unwrap();
    for controller in ["pid", "apf", "rrt", "td3"] {
        for scenario in [Scenario::None, Scenario::Force] {
            let cell = pg.session().evaluate(controller, scenario, RUNS, FIRST_SEED).unwrap();
            let page = &cell.runs;
            let job = Evaluation {
                driver: Driver { controller, actor_onnx: Some(ACTOR) },
                scenario,
                seeds: Seeds::new(FIRST_SEED, RUNS).unwrap(),
            };
            let core = evaluate(&[&terrain], &job, 1).unwrap();
            let what = format!("{controller} {}", scenario.as_str());
            // A deterministic cell runs once: every seed of the core's drives that run.
            assert_eq!(cell.deterministic, scenario == Scenario::None && controller != "rrt", "{what}");
            assert_eq!(page.len(), if cell.deterministic { 1 } else { core.len() }, "{what}");
            if cell.deterministic {
                let end = |c: &sttw_core::eval::Run| (c.termination, c.distance_m, c.end_x_m, c.end_y_m);
                assert!(core.iter().all(|c| end(c) == end(&core[0])), "{what}: the core's seeds drive one run");
            }
            for (p, c) in page.iter().zip(&core) {
                assert_eq!(
                    (p.seed, p.completed, p.termination, p.distance_m, p.sim_time_s, p.x_m, p.y_m, p.feature),
                    (
                        c.seed,
                        c.completed,
                        c.termination.as_str(),
                        c.distance_m,
                        c.sim_time_s,
                        c.end_x_m,
                        c.end_y_m,
                        c.feature
                    ),
                    "{what} seed {}",
                    c.seed
                );
            }
        }
    }
}

/// What the page's evaluation gave before it called the core: one
/// environment, `run_episode` per seed, RRT* built again from each seed,
/// the end at the rear contact. The ends and distances are the same; the
/// end point is now the front wheel's contact.
#[test]
fn the_pages_runs_end_where_they_ended_before_with_the_end_point_at_the_front_wheel() {
    let terrain = builtin("test4").unwrap();
    let pg = Playground::with_terrain(terrain.clone()).unwrap();
    for controller in ["ryou", "rrt"] {
        let page = pg.session().evaluate(controller, Scenario::Actuator, RUNS, FIRST_SEED).unwrap().runs;
        let mut env = Env::new(terrain.clone(), EnvParams::default(), Scenario::Actuator).unwrap();
        let start = *env.info();
        for r in &page {
            let options = ControllerOptions { rrt_seed: r.seed, ..Default::default() };
            let mut built = build_controller(controller, &env, &start, &options).unwrap();
            let out = run_episode(&mut env, built.controller.as_mut(), r.seed, false).unwrap();
            assert_eq!(
                (r.termination, r.distance_m),
                (out.termination.as_str(), out.distance_m),
                "{controller} {}",
                r.seed
            );
            let (front, rear) = (env.info().front_contact_m, env.info().rear_contact_m);
            assert_eq!((r.x_m, r.y_m), (front.x, front.y));
            assert_ne!((r.x_m, r.y_m), (rear.x, rear.y), "the front contact is not the rear one");
        }
    }
}
