//! `sttw eval --json` (with and without `--suite`) prints what the core's
//! evaluation gives on the same runways and seeds: the CLI is a thin
//! caller of `sttw_core::eval` (the Python package's half of the
//! three-way check is crate/py/tests/test_eval.py).

use std::path::{Path, PathBuf};
use std::process::Command;
use sttw_core::env::Scenario;
use sttw_core::eval::{
    evaluate_runway, evaluate_suite, parse_index, parse_runway, Driver, Evaluation, NoObserver, Seeds, Suite,
    TerrainReport, TerrainRun,
};
use sttw_core::terrain::builtin;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// What `sttw ARGS` prints (one JSON line), as text: compared as text, a
/// number is compared to the last digit (serde_json's parser may round).
fn sttw_json(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_sttw")).current_dir(repo()).args(args).output().unwrap();
    assert!(out.status.success(), "sttw {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().trim_end().to_string()
}

/// `text` without its `"wall_time_s":…` fields (the one thing a clock sets).
fn without_wall_time(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(",\"wall_time_s\":") {
        out += &rest[..i];
        rest = &rest[i + 1..];
        rest = &rest[rest.find(['}', ',']).unwrap()..];
    }
    out + rest
}

fn paper_suite() -> Suite {
    let dir = repo().join("suites/paper");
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
        let core = evaluate_suite(&suite, "suites/paper", policy, &job, 1).unwrap();
        let mut args = vec!["eval", "--suite", "suites/paper", "--controller", controller];
        args.extend(["--scenario", "actuator", "--runs", "2", "--seed", "3", "--threads", "2", "--json"]);
        if let Some(p) = policy {
            args.extend(["--policy", p]);
        }
        assert_eq!(sttw_json(&args), serde_json::to_string(&core).unwrap(), "{controller}");
    }
}

#[test]
fn sttw_eval_json_is_the_cores_runs_but_for_the_wall_clock() {
    let actor = std::fs::read(repo().join("models/td3_actor.onnx")).unwrap();
    let cli = sttw_json(&[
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
    assert_eq!(cli.matches("\"wall_time_s\":").count(), 4, "{cli}");
    let job = Evaluation {
        driver: Driver { controller: "td3", actor_onnx: Some(&actor) },
        scenario: Scenario::Force,
        seeds: Seeds::new(5, 2).unwrap(),
    };
    let mut core = TerrainReport::default();
    for name in ["test1", "test4"] {
        let t = builtin(name).unwrap();
        for r in evaluate_runway(&t, 0, &job, &mut NoObserver).unwrap() {
            core.runs.push(TerrainRun::of(&r, t.name(), Scenario::Force, 0.0));
        }
    }
    assert_eq!(without_wall_time(&cli), without_wall_time(&serde_json::to_string(&core).unwrap()));
}
