//! A split of the frozen benchmark (`suites/validation`, `suites/test`,
//! `suites/paper`): a directory of terrain files and a `suite.json` index
//! recording, per runway, the generator version, seed and difficulty it
//! came from and which baselines pass it (no noise, scenario none).
//!
//! The core reads text only: the caller reads the index and each runway
//! file it names (bounded by [`MAX_INDEX_BYTES`] and [`MAX_RUNWAY_BYTES`])
//! and hands them to [`parse_index`] and [`parse_runway`], which refuse
//! anything malformed by name.

use super::error::SuiteError;
use crate::terrain::{Family, Terrain, BUILTIN_NAMES};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// The index file of a split.
pub const INDEX_FILE: &str = "suite.json";
/// The index's own format version.
pub const SUITE_FORMAT_VERSION: u32 = 1;
/// Largest index a reader reads, bytes (a 10 000-runway index is about 2 MB).
pub const MAX_INDEX_BYTES: u64 = 8 * 1024 * 1024;
/// Largest runway file a reader reads, bytes (as `--terrain`).
pub const MAX_RUNWAY_BYTES: u64 = 4 * 1024 * 1024;
/// Most runways a split may list.
pub const MAX_RUNWAYS: usize = 10_000;
/// Longest runway file name, bytes.
const MAX_FILE_NAME_BYTES: usize = 128;
/// The classical planners: "some planner passes" means one of these.
pub const PLANNERS: [&str; 3] = ["ryou", "rrt", "apf"];
/// The baselines recorded per runway (the planners and the lean PID).
pub const BASELINES: [&str; 4] = ["ryou", "rrt", "apf", "pid"];

/// A split's index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteIndex {
    pub format_version: u32,
    /// `validation`, `test`, `paper` or `handmade`.
    pub split: String,
    /// What the split is for (read by people).
    pub purpose: String,
    pub runways: Vec<SuiteRunway>,
}

/// One runway of a split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteRunway {
    /// The terrain file, beside the index (a bare file name).
    pub file: String,
    /// Where it came from: `generator` (with version, seed, difficulty),
    /// `builtin` (a paper terrain by name) or `handmade`.
    pub source: RunwaySource,
    /// Baseline name → finishes it (no noise, scenario none, seed 0).
    pub baselines: BTreeMap<String, bool>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RunwaySource {
    Generator {
        version: u32,
        seed: u64,
        difficulty: f64,
    },
    Builtin {
        name: String,
    },
    /// Written by hand in the terrain format (`suites/handmade`), with the
    /// feature families its author built it to test
    /// ([`crate::terrain::Family`] names; the classifier must find them).
    Handmade {
        families: Vec<String>,
    },
}

impl SuiteRunway {
    /// Difficulty for the per-difficulty tables (`None`: a paper terrain).
    pub fn difficulty(&self) -> Option<f64> {
        match self.source {
            RunwaySource::Generator { difficulty, .. } => Some(difficulty),
            RunwaySource::Builtin { .. } | RunwaySource::Handmade { .. } => None,
        }
    }

    /// The group its results are summed up in: its difficulty
    /// (`difficulty 0.25`), `paper` or `handmade`.
    pub fn group(&self) -> String {
        match self.source {
            RunwaySource::Generator { difficulty, .. } => format!("difficulty {difficulty:.2}"),
            RunwaySource::Builtin { .. } => "paper".into(),
            RunwaySource::Handmade { .. } => "handmade".into(),
        }
    }

    /// Some classical planner finishes it.
    pub fn planner_passes(&self) -> bool {
        PLANNERS.iter().any(|p| self.baselines.get(*p).copied().unwrap_or(false))
    }
}

/// A split read: its index and its terrains, in the index's order (the
/// caller reads each file the index names and parses it with
/// [`parse_runway`]).
#[derive(Debug, Clone)]
pub struct Suite {
    pub index: SuiteIndex,
    pub terrains: Vec<Terrain>,
}

/// Checks an index's text; `origin` (the index's path) names it in errors.
pub fn parse_index(text: &str, origin: &str) -> Result<SuiteIndex, SuiteError> {
    let bad = |message: String| SuiteError::Index { origin: origin.to_string(), message };
    let index: SuiteIndex = serde_json::from_str(text).map_err(|e| bad(format!("not a suite index: {e}")))?;
    if index.format_version != SUITE_FORMAT_VERSION {
        return Err(bad(format!("format_version {} (this build reads {SUITE_FORMAT_VERSION})", index.format_version)));
    }
    if index.runways.is_empty() || index.runways.len() > MAX_RUNWAYS {
        return Err(bad(format!("{} runways (1 to {MAX_RUNWAYS} are read)", index.runways.len())));
    }
    let mut seen = BTreeSet::new();
    for (i, r) in index.runways.iter().enumerate() {
        let rbad = |message: String| SuiteError::Runway {
            origin: origin.to_string(),
            index: i,
            file: r.file.chars().take(80).collect(),
            message,
        };
        let plain = !r.file.is_empty()
            && r.file.len() <= MAX_FILE_NAME_BYTES
            && r.file.ends_with(".json")
            && r.file.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            && !r.file.starts_with('.');
        if !plain {
            return Err(rbad(
                "the file must be a bare name (letters, digits, - _ .) ending in .json, beside the index".into(),
            ));
        }
        if !seen.insert(r.file.clone()) {
            return Err(rbad("listed twice".into()));
        }
        match &r.source {
            RunwaySource::Generator { difficulty, .. }
                if !(difficulty.is_finite() && (0.0..=1.0).contains(difficulty)) =>
            {
                return Err(rbad(format!("difficulty {difficulty} is not in [0, 1]")));
            }
            RunwaySource::Builtin { name } if !BUILTIN_NAMES.contains(&name.as_str()) => {
                return Err(rbad(format!("`{}` is not a built-in terrain", name.chars().take(64).collect::<String>())));
            }
            RunwaySource::Handmade { families } => {
                if let Some(f) = families.iter().find(|f| Family::from_name(f).is_none()) {
                    return Err(rbad(format!(
                        "family `{}` is not one of {}",
                        f.chars().take(64).collect::<String>(),
                        Family::ALL.map(Family::as_str).join(", ")
                    )));
                }
            }
            _ => {}
        }
        if let Some(k) = r.baselines.keys().find(|k| !BASELINES.contains(&k.as_str())) {
            return Err(rbad(format!(
                "baseline `{}` is not one of {}",
                k.chars().take(64).collect::<String>(),
                BASELINES.join(", ")
            )));
        }
    }
    Ok(index)
}

/// Runway `index`'s terrain from its file's text; `origin` (the file's
/// path) names it in errors.
pub fn parse_runway(text: &str, index: usize, origin: &str) -> Result<Terrain, SuiteError> {
    Terrain::from_json(text).map_err(|error| SuiteError::Terrain { origin: origin.to_string(), index, error })
}
