//! The report of a controller on a suite (`sttw eval --suite`,
//! `sttw.eval_suite`): every run, and the summary by difficulty, as JSON
//! or as a table people read.

use super::error::EvalError;
use super::runs::{evaluate, Evaluation, Run};
use super::suite_index::{Suite, SuiteIndex, PLANNERS};
use super::summary::{summarise, GroupReport};
use crate::env::Termination;
use crate::terrain::FeatureKind;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// One run on one runway of a suite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteRun {
    pub runway: usize,
    /// The runway's file, as the index names it.
    pub file: String,
    pub difficulty: Option<f64>,
    pub seed: u64,
    pub completed: bool,
    pub termination: Termination,
    pub distance_m: f64,
    /// Front-wheel contact at the end, m.
    pub end_x_m: f64,
    pub end_y_m: f64,
    /// The feature the end is put down to (failed runs only).
    pub feature: Option<FeatureKind>,
}

impl SuiteRun {
    /// `run` on a runway of `index`.
    pub fn of(run: &Run, index: &SuiteIndex) -> Self {
        let runway = index.runways.get(run.runway);
        Self {
            runway: run.runway,
            file: runway.map(|r| r.file.clone()).unwrap_or_default(),
            difficulty: runway.and_then(|r| r.difficulty()),
            seed: run.seed,
            completed: run.completed,
            termination: run.termination,
            distance_m: run.distance_m,
            end_x_m: run.end_x_m,
            end_y_m: run.end_y_m,
            feature: run.feature,
        }
    }
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct SuiteReport {
    /// Where the suite was read from (the caller's name for it).
    pub suite: String,
    pub split: String,
    pub controller: String,
    /// Where the actor came from, for `td3`.
    pub policy: Option<String>,
    pub scenario: &'static str,
    pub runs_per_runway: u64,
    pub seed: u64,
    pub groups: Vec<GroupReport>,
    pub runs: Vec<SuiteRun>,
}

/// Runs `job` on every runway of `suite` on `threads` threads and sums it
/// up; `suite_name` and `policy` are recorded as given.
pub fn evaluate_suite(
    suite: &Suite,
    suite_name: &str,
    policy: Option<&str>,
    job: &Evaluation,
    threads: usize,
) -> Result<SuiteReport, EvalError> {
    let runs = evaluate(&suite.terrains, job, threads)?;
    Ok(SuiteReport {
        suite: suite_name.to_string(),
        split: suite.index.split.clone(),
        controller: job.driver.controller.to_string(),
        policy: policy.map(str::to_string),
        scenario: job.scenario.as_str(),
        runs_per_runway: job.seeds.runs(),
        seed: job.seeds.first(),
        groups: summarise(&suite.index, &runs),
        runs: runs.iter().map(|r| SuiteRun::of(r, &suite.index)).collect(),
    })
}

impl SuiteReport {
    /// The report as a table people read (lines ending in `\n`).
    pub fn table(&self) -> String {
        let mut t = String::new();
        let _ = self.write_table(&mut t);
        t
    }

    fn write_table(&self, t: &mut String) -> std::fmt::Result {
        writeln!(
            t,
            "{} on {} ({}), scenario {}, {} run(s) per runway from seed {}{}",
            self.controller,
            self.suite,
            self.split,
            self.scenario,
            self.runs_per_runway,
            self.seed,
            self.policy.as_ref().map(|p| format!(", policy {p}")).unwrap_or_default()
        )?;
        writeln!(t, "pass rates with 95% Wilson intervals (%); baselines as recorded in the suite (no noise)")?;
        writeln!(
            t,
            "{:<16} {:<28} {:<28} {:<28} {:>9}",
            "group", "all runs", "where a planner passes", "best planner (recorded)", "beat all"
        )?;
        for g in &self.groups {
            let best = PLANNERS
                .iter()
                .filter_map(|p| g.baselines.get(*p).map(|rate| (*p, *rate)))
                .max_by(|a, b| a.1.rate.total_cmp(&b.1.rate));
            let best = best.map(|(p, rate)| format!("{p} {}", rate.text())).unwrap_or_else(|| "-".into());
            writeln!(
                t,
                "{:<16} {:<28} {:<28} {:<28} {:>4}/{:<4}",
                g.group,
                g.all.text(),
                g.planner_passable.text(),
                best,
                g.passed_where_planners_fail,
                g.planners_fail
            )?;
        }
        if let Some(all) = self.groups.first().filter(|g| !g.failures_by_feature.is_empty()) {
            let parts: Vec<String> = all.failures_by_feature.iter().map(|(k, v)| format!("{k} {v}")).collect();
            writeln!(t, "failed runs by the feature at their end: {}", parts.join(", "))?;
        }
        let mut ends: BTreeMap<&str, u64> = BTreeMap::new();
        for r in self.runs.iter().filter(|r| !r.completed) {
            *ends.entry(r.termination.as_str()).or_insert(0) += 1;
        }
        if !ends.is_empty() {
            let parts: Vec<String> = ends.iter().map(|(k, v)| format!("{k} {v}")).collect();
            writeln!(t, "failed runs by their end: {}", parts.join(", "))?;
        }
        Ok(())
    }
}
