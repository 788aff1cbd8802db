//! The native half of `sttw.evaluate` and `sttw.eval_suite`: the core's
//! evaluation ([`sttw_core::eval`], the same as `sttw eval`'s) run with the
//! GIL released, its report handed back as the JSON `sttw eval --json`
//! prints (the Python half parses it into dicts). Files are read by the
//! Python half, bounded; here only text comes in.

use crate::errors::{eval_error, EnvConfigError, SuiteError};
use crate::policy::PyPolicy;
use crate::terrain::PyTerrain;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::time::Instant;
use sttw_core::env::{Scenario, TraceRow};
use sttw_core::eval::{
    evaluate_runway, evaluate_suite, parse_index, parse_runway, Driver, EvalError, Evaluation, Run, RunObserver, Seeds,
    Suite, TerrainReport, TerrainRun,
};

fn scenario_of(name: &str) -> PyResult<Scenario> {
    name.parse::<Scenario>().map_err(|e| EnvConfigError::new_err(e.to_string()))
}

/// Times each run (the core has no clock).
#[derive(Default)]
struct Timer {
    started: Option<Instant>,
    wall_s: Vec<f64>,
}

impl RunObserver for Timer {
    fn before_run(&mut self, _runway: usize, _seed: u64) {
        self.started = Some(Instant::now());
    }

    fn after_run(&mut self, _run: &Run, _trace: &[TraceRow]) {
        self.wall_s.push(self.started.take().map_or(0.0, |t| t.elapsed().as_secs_f64()));
    }
}

/// `controller` (a registry name; `td3` with `policy`) on each of
/// `terrains`, `runs` runs from `seed`, under `scenario`: the JSON of
/// `sttw eval --json` (`{"runs": [...]}`).
#[pyfunction]
#[pyo3(signature = (controller, policy, terrains, scenario, seed, runs))]
pub fn evaluate_terrains(
    py: Python<'_>,
    controller: &str,
    policy: Option<PyRef<'_, PyPolicy>>,
    terrains: Vec<PyRef<'_, PyTerrain>>,
    scenario: &str,
    seed: u64,
    runs: u64,
) -> PyResult<String> {
    let scenario = scenario_of(scenario)?;
    let seeds = Seeds::new(seed, runs).map_err(eval_error)?;
    let onnx: Option<Vec<u8>> = policy.map(|p| p.onnx().to_vec());
    let terrains: Vec<_> = terrains.iter().map(|t| t.inner.clone()).collect();
    let controller = controller.to_string();
    let report = py.detach(|| -> Result<TerrainReport, EvalError> {
        let job =
            Evaluation { driver: Driver { controller: &controller, actor_onnx: onnx.as_deref() }, scenario, seeds };
        let mut report = TerrainReport::default();
        for (i, terrain) in terrains.iter().enumerate() {
            let mut timer = Timer::default();
            let runs = evaluate_runway(terrain, i, &job, &mut timer)?;
            for (run, wall_s) in runs.iter().zip(&timer.wall_s) {
                report.runs.push(TerrainRun::of(run, terrain.name(), scenario, *wall_s));
            }
        }
        Ok(report)
    });
    serde_json::to_string(&report.map_err(eval_error)?).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The runway files a suite index names, in its order (checked: bare
/// names beside the index); `origin` names the index in errors.
#[pyfunction]
pub fn suite_runway_files(index_text: &str, origin: &str) -> PyResult<Vec<String>> {
    let index = parse_index(index_text, origin).map_err(|e| SuiteError::new_err(e.to_string()))?;
    Ok(index.runways.into_iter().map(|r| r.file).collect())
}

/// A suite from its index's text and its runway files' texts (with the
/// paths that name them in errors), evaluated on `threads` threads: the
/// JSON of `sttw eval --suite DIR --json`. `suite` and `policy_label`
/// are recorded as given.
#[pyfunction]
#[pyo3(signature = (index_text, origin, runway_texts, runway_origins, suite, controller, policy, policy_label, scenario, seed, runs, threads))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_suite_texts(
    py: Python<'_>,
    index_text: &str,
    origin: &str,
    runway_texts: Vec<String>,
    runway_origins: Vec<String>,
    suite: &str,
    controller: &str,
    policy: Option<PyRef<'_, PyPolicy>>,
    policy_label: Option<String>,
    scenario: &str,
    seed: u64,
    runs: u64,
    threads: usize,
) -> PyResult<String> {
    let scenario = scenario_of(scenario)?;
    let seeds = Seeds::new(seed, runs).map_err(eval_error)?;
    let index = parse_index(index_text, origin).map_err(|e| SuiteError::new_err(e.to_string()))?;
    if runway_texts.len() != index.runways.len() || runway_origins.len() != index.runways.len() {
        return Err(SuiteError::new_err(format!(
            "{origin}: the index lists {} runways; {} texts and {} names were given",
            index.runways.len(),
            runway_texts.len(),
            runway_origins.len()
        )));
    }
    let onnx: Option<Vec<u8>> = policy.map(|p| p.onnx().to_vec());
    let controller = controller.to_string();
    let report = py.detach(|| -> PyResult<String> {
        let terrains = runway_texts
            .iter()
            .zip(&runway_origins)
            .enumerate()
            .map(|(i, (text, name))| parse_runway(text, i, name))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| SuiteError::new_err(e.to_string()))?;
        let s = Suite { index, terrains };
        let job =
            Evaluation { driver: Driver { controller: &controller, actor_onnx: onnx.as_deref() }, scenario, seeds };
        let report = evaluate_suite(&s, suite, policy_label.as_deref(), &job, threads).map_err(eval_error)?;
        serde_json::to_string(&report).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    });
    report
}
