//! The report of a controller on named terrains (`sttw eval` without a
//! suite, `sttw.evaluate`): one row a run, as the CLI prints it.

use super::runs::Run;
use crate::env::{Scenario, Termination};
use serde::Serialize;

/// One run on one terrain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TerrainRun {
    /// The terrain's own name (its `name` field).
    pub terrain: String,
    pub scenario: &'static str,
    pub seed: u64,
    pub completed: bool,
    pub termination: Termination,
    pub distance_m: f64,
    pub sim_time_s: f64,
    /// The run's wall time, s, as the caller measured it (the core has no
    /// clock).
    pub wall_time_s: f64,
}

impl TerrainRun {
    pub fn of(run: &Run, terrain: &str, scenario: Scenario, wall_time_s: f64) -> Self {
        Self {
            terrain: terrain.to_string(),
            scenario: scenario.as_str(),
            seed: run.seed,
            completed: run.completed,
            termination: run.termination,
            distance_m: run.distance_m,
            sim_time_s: run.sim_time_s,
            wall_time_s,
        }
    }
}

/// Every run, terrain by terrain, seed by seed.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TerrainReport {
    pub runs: Vec<TerrainRun>,
}

impl TerrainReport {
    /// One line a run and the count passed, as `sttw eval` prints them.
    pub fn table(&self) -> String {
        let mut t = String::new();
        for r in &self.runs {
            t += &format!(
                "{:<10} {:<10} seed {:<3} {:<10} x = {:6.1} m after {:5.2} s ({:.0} ms wall)\n",
                r.terrain,
                r.scenario,
                r.seed,
                r.termination.as_str(),
                r.distance_m,
                r.sim_time_s,
                r.wall_time_s * 1e3
            );
        }
        let passed = self.runs.iter().filter(|r| r.completed).count();
        t += &format!("passed {passed} of {}\n", self.runs.len());
        t
    }
}
