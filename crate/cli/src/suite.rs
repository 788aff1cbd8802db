//! The frozen benchmark suite (`bench/`): runways committed as files, so a
//! later change of the generator cannot move the benchmark, in splits that
//! are used for one thing each — `validation` chooses checkpoints and
//! recipes, `test` only reports, `paper` holds the paper's five terrains
//! (the last no-noise pass/fail gate). Each split is a directory of terrain
//! files and a `suite.json` index recording, per runway, the generator
//! version, seed and difficulty it came from and which baselines pass it
//! (no noise, scenario none).
//!
//! `sttw suite build` writes the splits; [`load_suite`] reads one back,
//! refusing anything malformed by name; [`evaluate`] runs a controller on
//! every runway of a split (across threads; the results do not depend on
//! how many).

use crate::files::read_bounded;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use sttw_core::controllers::{build_controller, ControllerError, ControllerOptions};
use sttw_core::env::{Env, EnvParams, Episode, Scenario, Termination};
use sttw_core::terrain::generator::GENERATOR_VERSION;
use sttw_core::terrain::{builtin, feature_at, generate, FeatureKind, FeatureParams, Terrain, BUILTIN_NAMES};

/// The index file of a split.
pub const INDEX_FILE: &str = "suite.json";
/// The index's own format version.
pub const SUITE_FORMAT_VERSION: u32 = 1;
/// Largest index read, bytes (a 10 000-runway index is about 2 MB).
const MAX_INDEX_BYTES: u64 = 8 * 1024 * 1024;
/// Most runways a split may list.
pub const MAX_RUNWAYS: usize = 10_000;
/// Largest runway file read, bytes (as `--terrain`).
const MAX_RUNWAY_BYTES: u64 = 4 * 1024 * 1024;
/// The classical planners: "some planner passes" means one of these.
pub const PLANNERS: [&str; 3] = ["ryou", "rrt", "apf"];
/// The baselines recorded per runway (the planners and the lean PID).
pub const BASELINES: [&str; 4] = ["ryou", "rrt", "apf", "pid"];

/// What `sttw suite build` generates: seeds reserved per split (far from
/// training's 1 000 000 + i and from the earlier validation sets' N × 10⁶
/// for N ≤ 17), and the difficulties, every one at an equal share.
#[derive(Debug, Clone, PartialEq)]
pub struct SuitePlan {
    pub validation_seed_base: u64,
    pub test_seed_base: u64,
    pub difficulties: Vec<f64>,
}

impl Default for SuitePlan {
    fn default() -> Self {
        Self {
            validation_seed_base: 40_000_000,
            test_seed_base: 50_000_000,
            difficulties: vec![0.0, 0.25, 0.5, 0.75, 1.0],
        }
    }
}

/// A split's index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteIndex {
    pub format_version: u32,
    /// `validation`, `test` or `paper`.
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
    /// Where it came from: `generator` (with version, seed, difficulty) or
    /// `builtin` (a paper terrain by name).
    pub source: RunwaySource,
    /// Baseline name → finishes it (no noise, scenario none, seed 0).
    pub baselines: BTreeMap<String, bool>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RunwaySource {
    Generator { version: u32, seed: u64, difficulty: f64 },
    Builtin { name: String },
}

impl SuiteRunway {
    /// Difficulty for the per-difficulty tables (`None`: a paper terrain).
    pub fn difficulty(&self) -> Option<f64> {
        match self.source {
            RunwaySource::Generator { difficulty, .. } => Some(difficulty),
            RunwaySource::Builtin { .. } => None,
        }
    }

    /// Some classical planner finishes it.
    pub fn planner_passes(&self) -> bool {
        PLANNERS.iter().any(|p| self.baselines.get(*p).copied().unwrap_or(false))
    }
}

/// Why a split could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("{path}: {message}")]
    Index { path: String, message: String },
    #[error("{path}: runway {index} (`{file}`): {message}")]
    Runway { path: String, index: usize, file: String, message: String },
}

/// A split read back: its index and its terrains, in the index's order.
pub struct Suite {
    pub dir: PathBuf,
    pub index: SuiteIndex,
    pub terrains: Vec<Terrain>,
}

/// Checks an index's text (no files read): the loader's pure half, which
/// the property tests feed arbitrary bytes.
pub fn parse_index(text: &str, origin: &str) -> Result<SuiteIndex, SuiteError> {
    let bad = |message: String| SuiteError::Index { path: origin.to_string(), message };
    let index: SuiteIndex = serde_json::from_str(text).map_err(|e| bad(format!("not a suite index: {e}")))?;
    if index.format_version != SUITE_FORMAT_VERSION {
        return Err(bad(format!("format_version {} (this build reads {SUITE_FORMAT_VERSION})", index.format_version)));
    }
    if index.runways.is_empty() || index.runways.len() > MAX_RUNWAYS {
        return Err(bad(format!("{} runways (1 to {MAX_RUNWAYS} are read)", index.runways.len())));
    }
    let mut seen = std::collections::BTreeSet::new();
    for (i, r) in index.runways.iter().enumerate() {
        let rbad = |message: String| SuiteError::Runway {
            path: origin.to_string(),
            index: i,
            file: r.file.chars().take(80).collect(),
            message,
        };
        let plain = !r.file.is_empty()
            && r.file.len() <= 128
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

/// Reads the split in `dir` (its index and every runway file).
pub fn load_suite(dir: &Path) -> Result<Suite> {
    let index_path = dir.join(INDEX_FILE);
    let bytes = read_bounded(&index_path, MAX_INDEX_BYTES, "suite index").with_context(|| {
        format!("--suite {}: a split directory holds {INDEX_FILE} (sttw suite build)", dir.display())
    })?;
    let text = std::str::from_utf8(&bytes).with_context(|| format!("{}: not UTF-8 text", index_path.display()))?;
    let index = parse_index(text, &index_path.display().to_string())?;
    let mut terrains = Vec::with_capacity(index.runways.len());
    for (i, r) in index.runways.iter().enumerate() {
        let path = dir.join(&r.file);
        let bytes = read_bounded(&path, MAX_RUNWAY_BYTES, "runway file")
            .with_context(|| format!("{}: runway {i}", index_path.display()))?;
        let text = std::str::from_utf8(&bytes).with_context(|| format!("{}: not UTF-8 text", path.display()))?;
        terrains.push(Terrain::from_json(text).with_context(|| format!("{}: runway {i}", path.display()))?);
    }
    Ok(Suite { dir: dir.to_path_buf(), index, terrains })
}

/// What drives in an evaluation: a registry name, with the actor's bytes
/// for `td3`.
#[derive(Clone)]
pub struct Driver<'a> {
    pub controller: &'a str,
    pub actor_onnx: Option<&'a [u8]>,
}

/// One run on one runway.
#[derive(Debug, Clone, Serialize)]
pub struct SuiteRun {
    pub runway: usize,
    pub file: String,
    pub difficulty: Option<f64>,
    pub seed: u64,
    pub completed: bool,
    pub termination: &'static str,
    pub distance_m: f64,
    /// Front-wheel contact at the end, m.
    pub end_x_m: f64,
    pub end_y_m: f64,
    /// The feature the end is put down to (failed runs only).
    pub feature: Option<FeatureKind>,
}

/// Runs `driver` on every terrain of `terrains` under `scenario`, `runs`
/// seeded runs each (seeds `seed` … `seed + runs − 1`), on `threads`
/// threads. Results come in runway order, whatever the thread count.
pub fn evaluate(
    terrains: &[(String, Option<f64>, &Terrain)],
    driver: &Driver,
    scenario: Scenario,
    runs: u64,
    seed: u64,
    threads: usize,
) -> Result<Vec<SuiteRun>> {
    if seed.checked_add(runs.max(1) - 1).is_none() {
        bail!("--seed {seed} with --runs {runs}: the seeds would pass {} (u64's largest)", u64::MAX);
    }
    let threads = threads.clamp(1, terrains.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<Vec<(usize, Vec<SuiteRun>)>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| -> Result<Vec<(usize, Vec<SuiteRun>)>> {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some((file, difficulty, terrain)) = terrains.get(i) else { return Ok(out) };
                        let runs = runs_on(i, file, *difficulty, terrain, driver, scenario, runs, seed)
                            .with_context(|| format!("{} on {file}", driver.controller))?;
                        out.push((i, runs));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err(anyhow::anyhow!("an evaluation thread panicked"))))
            .collect()
    });
    let mut all = Vec::new();
    for r in results {
        all.extend(r?);
    }
    all.sort_by_key(|(i, _)| *i);
    Ok(all.into_iter().flat_map(|(_, r)| r).collect())
}

#[allow(clippy::too_many_arguments)]
fn runs_on(
    i: usize,
    file: &str,
    difficulty: Option<f64>,
    terrain: &Terrain,
    driver: &Driver,
    scenario: Scenario,
    runs: u64,
    seed: u64,
) -> Result<Vec<SuiteRun>> {
    let mut env = Env::new(terrain.clone(), EnvParams::default(), scenario)?;
    let features = FeatureParams::default();
    let mut out = Vec::new();
    for k in 0..runs.max(1) {
        let s = seed + k;
        // Built per run, as `sttw run` does: RRT* draws from the run's seed,
        // and a planner plans from the start state that seed gives.
        // (One reset: a freshly built controller has nothing to reset.)
        let mut ep = Episode::start(&mut env, None, s);
        let options = ControllerOptions { k_rid_deg_per_m: None, rrt_seed: s, actor_onnx: driver.actor_onnx };
        let mut built = build_controller(driver.controller, &env, &ep.info, &options).map_err(|e| match e {
            ControllerError::NoActor => anyhow::anyhow!("--controller td3 needs --policy FILE.onnx"),
            e => e.into(),
        })?;
        while ep.step(&mut env, built.controller.as_mut())? {}
        let end = ep.end.unwrap_or(Termination::TimeLimit);
        let completed = end == Termination::Finished;
        let (x, y) = (ep.info.front_contact_m.x, ep.info.front_contact_m.y);
        out.push(SuiteRun {
            runway: i,
            file: file.to_string(),
            difficulty,
            seed: s,
            completed,
            termination: end.as_str(),
            distance_m: ep.info.distance_m,
            end_x_m: x,
            end_y_m: y,
            feature: (!completed).then(|| feature_at(terrain.spec(), x, y, &features)),
        });
    }
    Ok(out)
}

/// The Wilson score interval for `k` successes of `n` at 95% (z = 1.96):
/// unlike the normal approximation it stays inside [0, 1] and is honest at
/// 0 or n of a small n (Wilson 1927; Brown, Cai & DasGupta 2001).
pub fn wilson_95(k: u64, n: u64) -> (f64, f64) {
    const Z: f64 = 1.959_963_984_540_054;
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// A pass rate with its 95% Wilson interval.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Rate {
    pub passed: u64,
    pub total: u64,
    pub rate: f64,
    pub lo95: f64,
    pub hi95: f64,
}

impl Rate {
    pub fn of(passed: u64, total: u64) -> Self {
        let (lo95, hi95) = wilson_95(passed, total);
        Self { passed, total, rate: if total == 0 { 0.0 } else { passed as f64 / total as f64 }, lo95, hi95 }
    }

    pub fn text(&self) -> String {
        format!(
            "{:>4}/{:<4} {:5.1}% [{:4.1}, {:5.1}]",
            self.passed,
            self.total,
            100.0 * self.rate,
            100.0 * self.lo95,
            100.0 * self.hi95
        )
    }
}

/// Pass rates on one group of runways.
#[derive(Debug, Clone, Serialize)]
pub struct GroupReport {
    /// `all`, a difficulty, or `paper`.
    pub group: String,
    /// Every run.
    pub all: Rate,
    /// Runs on runways some planner passes (the bar's denominator).
    pub planner_passable: Rate,
    /// Runways no planner passes that this controller passed in every run.
    pub passed_where_planners_fail: u64,
    pub planners_fail: u64,
    /// Each recorded baseline's own no-noise pass rate on the group.
    pub baselines: BTreeMap<String, Rate>,
    /// Failed runs by the feature at their end.
    pub failures_by_feature: BTreeMap<&'static str, u64>,
}

/// The whole report of `sttw eval --suite`.
#[derive(Debug, Clone, Serialize)]
pub struct SuiteReport {
    pub suite: String,
    pub split: String,
    pub controller: String,
    pub policy: Option<String>,
    pub scenario: &'static str,
    pub runs_per_runway: u64,
    pub seed: u64,
    pub groups: Vec<GroupReport>,
    pub runs: Vec<SuiteRun>,
}

/// Groups `runs` of `index` by difficulty (and all together).
pub fn summarise(index: &SuiteIndex, runs: &[SuiteRun]) -> Vec<GroupReport> {
    let mut keys: Vec<String> = vec!["all".into()];
    for r in &index.runways {
        let k = group_key(r.difficulty());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys[1..].sort();
    keys.into_iter()
        .map(|key| {
            let in_group = |d: Option<f64>| key == "all" || group_key(d) == key;
            let runways: Vec<(usize, &SuiteRunway)> =
                index.runways.iter().enumerate().filter(|(_, r)| in_group(r.difficulty())).collect();
            let mine: Vec<&SuiteRun> = runs.iter().filter(|r| in_group(r.difficulty)).collect();
            let passable = |i: usize| index.runways[i].planner_passes();
            let all = Rate::of(mine.iter().filter(|r| r.completed).count() as u64, mine.len() as u64);
            let pp: Vec<&&SuiteRun> = mine.iter().filter(|r| passable(r.runway)).collect();
            let planner_passable = Rate::of(pp.iter().filter(|r| r.completed).count() as u64, pp.len() as u64);
            let fail_runways: Vec<usize> =
                runways.iter().filter(|(_, r)| !r.planner_passes()).map(|(i, _)| *i).collect();
            let passed_where_planners_fail = fail_runways
                .iter()
                .filter(|&&i| {
                    let of_it: Vec<&&SuiteRun> = mine.iter().filter(|r| r.runway == i).collect();
                    !of_it.is_empty() && of_it.iter().all(|r| r.completed)
                })
                .count() as u64;
            let mut baselines = BTreeMap::new();
            for b in BASELINES {
                let recorded: Vec<bool> = runways.iter().filter_map(|(_, r)| r.baselines.get(b).copied()).collect();
                if !recorded.is_empty() {
                    baselines.insert(
                        b.to_string(),
                        Rate::of(recorded.iter().filter(|&&p| p).count() as u64, recorded.len() as u64),
                    );
                }
            }
            let any: Vec<bool> = runways.iter().map(|(_, r)| r.planner_passes()).collect();
            baselines
                .insert("any_planner".into(), Rate::of(any.iter().filter(|&&p| p).count() as u64, any.len() as u64));
            let mut failures_by_feature = BTreeMap::new();
            for r in mine.iter().filter(|r| !r.completed) {
                *failures_by_feature.entry(r.feature.map(FeatureKind::as_str).unwrap_or("straight")).or_insert(0) += 1;
            }
            GroupReport {
                group: key,
                all,
                planner_passable,
                passed_where_planners_fail,
                planners_fail: fail_runways.len() as u64,
                baselines,
                failures_by_feature,
            }
        })
        .collect()
}

fn group_key(d: Option<f64>) -> String {
    match d {
        Some(d) => format!("difficulty {d:.2}"),
        None => "paper".into(),
    }
}

/// The report as a table people read.
pub fn print_report(r: &SuiteReport) {
    println!(
        "{} on {} ({}), scenario {}, {} run(s) per runway from seed {}{}",
        r.controller,
        r.suite,
        r.split,
        r.scenario,
        r.runs_per_runway,
        r.seed,
        r.policy.as_ref().map(|p| format!(", policy {p}")).unwrap_or_default()
    );
    println!("pass rates with 95% Wilson intervals (%); baselines as recorded in the suite (no noise)");
    println!(
        "{:<16} {:<28} {:<28} {:<28} {:>9}",
        "group", "all runs", "where a planner passes", "best planner (recorded)", "beat all"
    );
    for g in &r.groups {
        let best = PLANNERS
            .iter()
            .filter_map(|p| g.baselines.get(*p).map(|rate| (*p, *rate)))
            .max_by(|a, b| a.1.rate.total_cmp(&b.1.rate));
        let best = best.map(|(p, rate)| format!("{p} {}", rate.text())).unwrap_or_else(|| "-".into());
        println!(
            "{:<16} {:<28} {:<28} {:<28} {:>4}/{:<4}",
            g.group,
            g.all.text(),
            g.planner_passable.text(),
            best,
            g.passed_where_planners_fail,
            g.planners_fail
        );
    }
    let all = &r.groups[0];
    if !all.failures_by_feature.is_empty() {
        let parts: Vec<String> = all.failures_by_feature.iter().map(|(k, v)| format!("{k} {v}")).collect();
        println!("failed runs by the feature at their end: {}", parts.join(", "));
    }
}

/// The terrains of `suite` with their file names and difficulties.
pub fn entries(suite: &Suite) -> Vec<(String, Option<f64>, &Terrain)> {
    suite.index.runways.iter().zip(&suite.terrains).map(|(r, t)| (r.file.clone(), r.difficulty(), t)).collect()
}

/// `sttw suite …`.
#[derive(Debug, clap::Subcommand)]
pub enum SuiteCommand {
    /// Generate the splits (validation, test, paper) into --out, with each
    /// runway's baseline results. Refuses to overwrite a split.
    Build(BuildArgs),
}

#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    #[arg(long, default_value = "bench")]
    pub out: PathBuf,
    /// Generated runways in the validation split (an equal share per difficulty).
    #[arg(long, default_value_t = 150)]
    pub validation: usize,
    /// Generated runways in the test split.
    #[arg(long, default_value_t = 300)]
    pub test: usize,
    /// Threads for the baselines' runs (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
}

pub fn run(c: &SuiteCommand) -> Result<()> {
    match c {
        SuiteCommand::Build(a) => build(a, &SuitePlan::default()),
    }
}

/// The number of threads to use when none is asked for.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// Writes the three splits (see [`BuildArgs`]).
pub fn build(a: &BuildArgs, plan: &SuitePlan) -> Result<()> {
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let splits: [(&str, &str, Vec<(String, RunwaySource, Terrain)>); 3] = [
        (
            "validation",
            "choosing checkpoints and recipes (sttw select)",
            generated(plan.validation_seed_base, a.validation, &plan.difficulties)?,
        ),
        (
            "test",
            "reporting only: never used to choose anything",
            generated(plan.test_seed_base, a.test, &plan.difficulties)?,
        ),
        ("paper", "the paper's five terrains: a last no-noise pass/fail gate, and reports", paper()?),
    ];
    for (split, _, _) in &splits {
        if a.out.join(split).join(INDEX_FILE).exists() {
            bail!(
                "{} already holds a {split} split: a frozen suite is not rewritten (remove it to rebuild)",
                a.out.display()
            );
        }
    }
    for (split, purpose, runways) in splits {
        let dir = a.out.join(split);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let list: Vec<(String, Option<f64>, &Terrain)> = runways
            .iter()
            .map(|(f, s, t)| {
                (
                    f.clone(),
                    match s {
                        RunwaySource::Generator { difficulty, .. } => Some(*difficulty),
                        RunwaySource::Builtin { .. } => None,
                    },
                    t,
                )
            })
            .collect();
        let mut passes: Vec<BTreeMap<String, bool>> = vec![BTreeMap::new(); runways.len()];
        for b in BASELINES {
            let runs = evaluate(&list, &Driver { controller: b, actor_onnx: None }, Scenario::None, 1, 0, threads)?;
            for r in runs {
                passes[r.runway].insert(b.to_string(), r.completed);
            }
        }
        let mut index = SuiteIndex {
            format_version: SUITE_FORMAT_VERSION,
            split: split.into(),
            purpose: purpose.into(),
            runways: Vec::new(),
        };
        for ((file, source, terrain), baselines) in runways.into_iter().zip(passes) {
            std::fs::write(dir.join(&file), terrain.to_json() + "\n")
                .with_context(|| format!("writing {}", dir.join(&file).display()))?;
            index.runways.push(SuiteRunway { file, source, baselines });
        }
        let any = index.runways.iter().filter(|r| r.planner_passes()).count();
        std::fs::write(dir.join(INDEX_FILE), serde_json::to_string_pretty(&index)? + "\n")?;
        println!("{split}: {} runways in {} ({any} passed by some planner)", index.runways.len(), dir.display());
    }
    Ok(())
}

fn generated(seed_base: u64, count: usize, difficulties: &[f64]) -> Result<Vec<(String, RunwaySource, Terrain)>> {
    if difficulties.is_empty() {
        bail!("no difficulties to generate at");
    }
    Ok((0..count)
        .map(|i| {
            let seed = seed_base + i as u64;
            let difficulty = difficulties[i % difficulties.len()];
            let t = generate(seed, difficulty);
            (format!("gen-{seed}.json"), RunwaySource::Generator { version: GENERATOR_VERSION, seed, difficulty }, t)
        })
        .collect())
}

fn paper() -> Result<Vec<(String, RunwaySource, Terrain)>> {
    ["training", "test1", "test2", "test3", "test4"]
        .into_iter()
        .map(|n| Ok((format!("{n}.json"), RunwaySource::Builtin { name: n.into() }, builtin(n)?)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_wilson_interval_matches_published_values_and_stays_in_range() {
        // Brown, Cai & DasGupta's example and the edge cases.
        let (lo, hi) = wilson_95(81, 263);
        assert!((lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4, "{lo} {hi}");
        let (lo, hi) = wilson_95(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.2775).abs() < 5e-4, "{hi}");
        let (lo, hi) = wilson_95(10, 10);
        assert!((lo - 0.7225).abs() < 5e-4 && (hi - 1.0).abs() < 1e-12, "{lo} {hi}");
        assert_eq!(wilson_95(0, 0), (0.0, 1.0));
    }

    fn small_index() -> SuiteIndex {
        SuiteIndex {
            format_version: SUITE_FORMAT_VERSION,
            split: "t".into(),
            purpose: String::new(),
            runways: vec![
                SuiteRunway {
                    file: "gen-1.json".into(),
                    source: RunwaySource::Generator { version: 1, seed: 1, difficulty: 0.0 },
                    baselines: BTreeMap::from([("ryou".into(), true)]),
                },
                SuiteRunway {
                    file: "gen-2.json".into(),
                    source: RunwaySource::Generator { version: 1, seed: 2, difficulty: 1.0 },
                    baselines: BTreeMap::from([("ryou".into(), false)]),
                },
            ],
        }
    }

    #[test]
    fn an_index_that_escapes_its_directory_or_names_an_unknown_baseline_is_refused_by_field() {
        let ok = serde_json::to_string(&small_index()).unwrap();
        assert!(parse_index(&ok, "i").is_ok());
        for (from, to, says) in [
            ("gen-1.json", "../x.json", "bare name"),
            ("gen-2.json", "gen-1.json", "listed twice"),
            ("\"ryou\":false", "\"dqn\":false", "baseline `dqn`"),
            ("\"difficulty\":1.0", "\"difficulty\":7.0", "not in [0, 1]"),
            ("\"format_version\":1", "\"format_version\":9", "format_version 9"),
        ] {
            let e = parse_index(&ok.replace(from, to), "i").unwrap_err().to_string();
            assert!(e.contains(says), "{from} -> {to}: {e}");
        }
    }

    #[test]
    fn the_summary_counts_planner_passable_runways_and_wins_where_planners_fail() {
        let index = small_index();
        let run = |runway: usize, completed: bool| SuiteRun {
            runway,
            file: index.runways[runway].file.clone(),
            difficulty: index.runways[runway].difficulty(),
            seed: 0,
            completed,
            termination: if completed { "finished" } else { "fell_off" },
            distance_m: 0.0,
            end_x_m: 0.0,
            end_y_m: 0.0,
            feature: (!completed).then_some(FeatureKind::Gate),
        };
        let groups = summarise(&index, &[run(0, false), run(1, true)]);
        let all = &groups[0];
        assert_eq!(all.group, "all");
        assert_eq!((all.all.passed, all.all.total), (1, 2));
        assert_eq!((all.planner_passable.passed, all.planner_passable.total), (0, 1));
        assert_eq!((all.passed_where_planners_fail, all.planners_fail), (1, 1));
        assert_eq!(all.failures_by_feature.get("gate"), Some(&1));
        assert_eq!(
            groups.iter().map(|g| g.group.as_str()).collect::<Vec<_>>(),
            ["all", "difficulty 0.00", "difficulty 1.00"]
        );
    }

    #[test]
    fn an_evaluation_gives_the_same_runs_on_one_thread_and_on_three() {
        let ts: Vec<Terrain> = (0..4).map(|i| generate(7 + i, 0.25 * i as f64)).collect();
        let list: Vec<(String, Option<f64>, &Terrain)> =
            ts.iter().enumerate().map(|(i, t)| (format!("g{i}.json"), Some(0.0), t)).collect();
        let d = Driver { controller: "ryou", actor_onnx: None };
        let one = evaluate(&list, &d, Scenario::Actuator, 2, 5, 1).unwrap();
        let three = evaluate(&list, &d, Scenario::Actuator, 2, 5, 3).unwrap();
        assert_eq!(one.len(), 8);
        assert_eq!(serde_json::to_string(&one).unwrap(), serde_json::to_string(&three).unwrap());
        let e = format!(
            "{:#}",
            evaluate(&list, &Driver { controller: "td3", actor_onnx: None }, Scenario::None, 1, 0, 1).unwrap_err()
        );
        assert!(e.contains("needs --policy"), "{e}");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: crate::fuzz_cases(256), ..ProptestConfig::default() })]
        /// Any text is either an index or an error, never a panic.
        #[test]
        fn any_text_is_an_index_or_a_named_error(text in ".{0,400}") {
            let _ = parse_index(&text, "fuzz");
        }

        /// A valid index with one field mutated to arbitrary JSON still
        /// parses or fails with a message.
        #[test]
        fn a_mutated_index_never_panics(field in 0usize..6, value in prop_oneof![Just("null".to_string()), Just("-1".to_string()), Just("1e400".to_string()), "[a-z./]{0,12}".prop_map(|s| format!("\"{s}\"")), any::<i64>().prop_map(|v| v.to_string())]) {
            let mut v: serde_json::Value = serde_json::to_value(small_index()).unwrap();
            let key = ["format_version", "split", "runways", "purpose", "file", "difficulty"][field];
            match key {
                "file" => v["runways"][0]["file"] = serde_json::from_str(&value).unwrap_or(serde_json::Value::Null),
                "difficulty" => v["runways"][0]["source"]["difficulty"] = serde_json::from_str(&value).unwrap_or(serde_json::Value::Null),
                k => v[k] = serde_json::from_str(&value).unwrap_or(serde_json::Value::Null),
            }
            let _ = parse_index(&v.to_string(), "fuzz");
        }
    }
}
