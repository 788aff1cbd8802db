//! `sttw eval --json` (with and without `--suite`) prints what the core's
//! evaluation gives on the same runways and seeds: the CLI is a thin
//! caller of `sttw_core::eval` (the Python package's half of the
//! three-way check is crate/py/tests/test_eval.py).

use std::path::{Path, PathBuf};
use std::process::Command;
use sttw_core::env::Scenario;
use sttw_core::eval::{
    evaluate_runway, evaluate_suite, parse_index, parse_runway, Driver, Evaluation, NoObserver, Seeds, Suite,
};
use sttw_core::terrain::builtin;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sttw_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_sttw")).current_dir(repo()).args(args).output().unwrap();
    assert!(out.status.success(), "sttw {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn paper_suite() -> Suite {
    let dir = repo().join("bench/paper");
    let index = parse_index(&std::fs::read_to_string(dir.join("suite.json")).unwrap(), "suite.json").unwrap();
    let terrains = index
        .runways
        .iter()
        .enumerate()
        .map(|(i, r)| parse_runway(&std::fs::read_to_string(dir.join(&r.file)).unwrap(), i, &r.file).unwrap())
        .collect();
    Suite { index, terrains }
}

#[test]
fn sttw_eval_suite_json_is_the_cores_report_on_the_same_runways_and_seeds() {
    let actor = std::fs::read(repo().join("models/td3_actor.onnx")).unwrap();
    let suite = paper_suite();
    for (controller, onnx, policy) in [("td3", Some(&actor[..]), Some("models/td3_actor.onnx")), ("ryou", None, None)] {
        let job = Evaluation {
            driver: Driver { controller, actor_onnx: onnx },
            scenario: Scenario::Actuator,
            seeds: Seeds::new(3, 2).unwrap(),
        };
        let core = evaluate_suite(&suite, "bench/paper", policy, &job, 1).unwrap();
        let mut args = vec!["eval", "--suite", "bench/paper", "--controller", controller];
        args.extend(["--scenario", "actuator", "--runs", "2", "--seed", "3", "--threads", "2", "--json"]);
        if let Some(p) = policy {
            args.extend(["--policy", p]);
        }
        assert_eq!(sttw_json(&args), serde_json::to_value(&core).unwrap(), "{controller}");
    }
}

#[test]
fn sttw_eval_json_is_the_cores_runs_but_for_the_wall_clock() {
    let actor = std::fs::read(repo().join("models/td3_actor.onnx")).unwrap();
    let mut cli = sttw_json(&[
        "eval",
        "--policy",
        "models/td3_actor.onnx",
        "--terrain",
        "test1,test4",
        "--scenario",
        "force",
        "--runs",
        "2",
        "--seed",
        "5",
        "--json",
    ]);
    let runs = cli["runs"].as_array_mut().unwrap();
    assert_eq!(runs.len(), 4);
    let job = Evaluation {
        driver: Driver { controller: "td3", actor_onnx: Some(&actor) },
        scenario: Scenario::Force,
        seeds: Seeds::new(5, 2).unwrap(),
    };
    let mut core = Vec::new();
    for name in ["test1", "test4"] {
        let t = builtin(name).unwrap();
        core.extend(
            evaluate_runway(&t, 0, &job, &mut NoObserver).unwrap().into_iter().map(|r| (t.name().to_string(), r)),
        );
    }
    for (c, (terrain, r)) in runs.iter_mut().zip(&core) {
        assert!(c["wall_time_s"].as_f64().unwrap() > 0.0);
        c.as_object_mut().unwrap().remove("wall_time_s");
        let want = serde_json::json!({
            "terrain": terrain, "scenario": "force", "seed": r.seed, "completed": r.completed,
            "termination": r.termination, "distance_m": r.distance_m, "sim_time_s": r.sim_time_s,
        });
        assert_eq!(*c, want);
    }
}
