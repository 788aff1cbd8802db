//! The frozen benchmark suite (`suites/`) on the command line: reading a
//! split's files (bounded) for [`sttw_core::eval`], which owns the index,
//! the runs and the report, and `sttw suite build`, which writes the
//! splits. The splits are used for one thing each: `validation` chooses
//! checkpoints and recipes, `test` only reports, `paper` holds the paper's
//! five terrains (the last no-noise pass/fail gate).

use crate::files::read_bounded;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use sttw_core::env::Scenario;
use sttw_core::eval::{
    evaluate as evaluate_runs, parse_index, parse_runway, Evaluation, Run, RunwaySource, Seeds, SuiteIndex,
    SuiteReport, SuiteRunway, BASELINES, INDEX_FILE, MAX_INDEX_BYTES, MAX_RUNWAY_BYTES, SUITE_FORMAT_VERSION,
};
pub use sttw_core::eval::{Driver, Suite};
use sttw_core::terrain::generator::GENERATOR_VERSION;
use sttw_core::terrain::{builtin, generate, Terrain};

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

/// Reads the split in `dir` (its index and every runway file, each
/// bounded), refusing anything malformed by name.
pub fn load_suite(dir: &Path) -> Result<Suite> {
    let index_path = dir.join(INDEX_FILE);
    let bytes = read_bounded(&index_path, MAX_INDEX_BYTES, "suite index").with_context(|| {
        format!("--suite {}: a split directory holds {INDEX_FILE} (sttw suite build)", dir.display())
    })?;
    let text = std::str::from_utf8(&bytes).with_context(|| format!("{}: not UTF-8 text", index_path.display()))?;
    // A UTF-8 byte-order mark is not part of the JSON (terrain files take one too).
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let index = parse_index(text, &index_path.display().to_string())?;
    let folder = std::fs::canonicalize(dir).with_context(|| format!("--suite {}", dir.display()))?;
    let mut terrains = Vec::with_capacity(index.runways.len());
    for (i, r) in index.runways.iter().enumerate() {
        let path = dir.join(&r.file);
        inside(&folder, &path).with_context(|| format!("{}: runway {i}", index_path.display()))?;
        let bytes = read_bounded(&path, MAX_RUNWAY_BYTES, "runway file")
            .with_context(|| format!("{}: runway {i}", index_path.display()))?;
        let text = std::str::from_utf8(&bytes).with_context(|| format!("{}: not UTF-8 text", path.display()))?;
        terrains.push(parse_runway(text, i, &path.display().to_string())?);
    }
    Ok(Suite { index, terrains })
}

/// Refuses a runway file that is not a regular file in the split's folder
/// `folder` (canonical): a link out of it (to `/etc/…`, another suite, a
/// device) is never followed.
fn inside(folder: &Path, path: &Path) -> Result<()> {
    let real = std::fs::canonicalize(path).with_context(|| format!("runway file {}", path.display()))?;
    if real.parent() != Some(folder) {
        bail!(
            "runway file {}: a link to {}, outside the split's folder {}; a suite reads only its own files",
            path.display(),
            real.display(),
            folder.display()
        );
    }
    Ok(())
}

/// The terrains of `suite` with their file names and difficulties.
pub fn entries(suite: &Suite) -> Vec<(String, Option<f64>, &Terrain)> {
    suite.index.runways.iter().zip(&suite.terrains).map(|(r, t)| (r.file.clone(), r.difficulty(), t)).collect()
}

/// Runs `driver` on every terrain of `terrains` under `scenario`, `runs`
/// seeded runs each (seeds `seed` … `seed + runs − 1`; at least one), on
/// `threads` threads: [`sttw_core::eval::evaluate`] with the flags' names
/// in its errors. Results come in runway order, whatever the thread count.
pub fn evaluate(
    terrains: &[(String, Option<f64>, &Terrain)],
    driver: &Driver,
    scenario: Scenario,
    runs: u64,
    seed: u64,
    threads: usize,
) -> Result<Vec<Run>> {
    let list: Vec<&Terrain> = terrains.iter().map(|(_, _, t)| *t).collect();
    let job = Evaluation { driver: *driver, scenario, seeds: seeds(seed, runs)? };
    evaluate_runs(&list, &job, threads).map_err(|e| named(e, |i| terrains.get(i).map(|(f, _, _)| f.clone())))
}

/// `--seed S --runs N` as the core's seeds (`--runs 0` is refused: the
/// flag's parser already refuses it).
pub fn seeds(seed: u64, runs: u64) -> Result<Seeds> {
    if runs == 0 {
        bail!("--runs 0: at least one run per runway (1 to {MAX_RUNS})");
    }
    Seeds::new(seed, runs).map_err(|e| match e {
        sttw_core::eval::EvalError::SeedsOverflow { .. } => {
            anyhow::anyhow!("--seed {seed} with --runs {runs}: the seeds would pass {} (u64's largest)", u64::MAX)
        }
        e => e.into(),
    })
}

/// An evaluation error with the runway's file named (`file_of(index)`).
pub fn named(e: sttw_core::eval::EvalError, file_of: impl Fn(usize) -> Option<String>) -> anyhow::Error {
    use sttw_core::eval::EvalError;
    let runway = match &e {
        EvalError::Controller { runway, .. }
        | EvalError::PlannerBudget { runway, .. }
        | EvalError::Env { runway, .. } => Some(*runway),
        _ => None,
    };
    match runway.and_then(file_of) {
        Some(file) => anyhow::Error::new(e).context(file),
        None => e.into(),
    }
}

/// The report as a table people read.
pub fn print_report(r: &SuiteReport) {
    print!("{}", r.table());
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
    /// The suite's folder (a split per subfolder).
    #[arg(long, default_value = "suites")]
    pub out: PathBuf,
    /// Generated runways in the validation split (an equal share per
    /// difficulty), 1 to 10000: a split of none is one `eval --suite`
    /// refuses, and each runway is four baseline episodes to build.
    #[arg(long, default_value_t = 150, value_parser = split_size)]
    pub validation: usize,
    /// Generated runways in the test split, 1 to 10000 (as --validation).
    #[arg(long, default_value_t = 300, value_parser = split_size)]
    pub test: usize,
    /// Threads for the baselines' runs, 1 to 256 (default: every core).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
}

/// Most runways of a generated split (`suite build --validation/--test`):
/// as many as an index may list (`sttw_core::eval::MAX_RUNWAYS`), so what
/// is written is read back.
pub const MAX_SPLIT_RUNWAYS: usize = sttw_core::eval::MAX_RUNWAYS;

/// Most `--threads` (eval, select, suite build): past the cores it gains
/// nothing, and each thread holds an environment.
pub const MAX_THREADS: usize = 256;

/// Most `--runs` of `sttw eval`.
pub const MAX_RUNS: u64 = 10_000;

/// `--validation`/`--test`: 1 to [`MAX_SPLIT_RUNWAYS`] runways.
pub fn split_size(text: &str) -> Result<usize, String> {
    crate::files::count_in(text, 1, MAX_SPLIT_RUNWAYS as u64, "runways").map(|n| n as usize)
}

/// `--runs`: 1 to [`MAX_RUNS`].
pub fn runs(text: &str) -> Result<u64, String> {
    crate::files::count_in(text, 1, MAX_RUNS, "runs per runway")
}

/// `--threads`: 1 to [`MAX_THREADS`].
pub fn threads(text: &str) -> Result<usize, String> {
    crate::files::count_in(text, 1, MAX_THREADS as u64, "threads").map(|n| n as usize)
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

/// A runway `sttw suite build` writes: its file name, where it came from,
/// the terrain.
type NewRunway = (String, RunwaySource, Terrain);

/// Writes the three splits (see [`BuildArgs`]).
pub fn build(a: &BuildArgs, plan: &SuitePlan) -> Result<()> {
    // The flags' parsers refuse these too; a caller that skips them must not
    // write a split that `eval --suite` would then refuse.
    for (flag, n) in [("--validation", a.validation), ("--test", a.test)] {
        split_size(&n.to_string()).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
    }
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let splits: [(&str, &str, Vec<NewRunway>); 3] = [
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
        crate::files::create_output_dir(&dir, "--out")?;
        let list: Vec<&Terrain> = runways.iter().map(|(_, _, t)| t).collect();
        let mut passes: Vec<BTreeMap<String, bool>> = vec![BTreeMap::new(); runways.len()];
        for b in BASELINES {
            // No noise, one run from seed 0: what the index records.
            let job = Evaluation {
                driver: Driver { controller: b, actor_onnx: None },
                scenario: Scenario::None,
                seeds: seeds(0, 1)?,
            };
            let runs = evaluate_runs(&list, &job, threads)
                .map_err(|e| named(e, |i| runways.get(i).map(|(f, _, _)| f.clone())))?;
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
            crate::files::write_bytes(&dir.join(&file), (terrain.to_json() + "\n").as_bytes(), "the runway")?;
            index.runways.push(SuiteRunway { file, source, baselines });
        }
        let any = index.runways.iter().filter(|r| r.planner_passes()).count();
        // The index last: a split without one is no split (and is rebuilt).
        let json = serde_json::to_string_pretty(&index)? + "\n";
        crate::files::write_bytes(&dir.join(INDEX_FILE), json.as_bytes(), "the suite index")?;
        println!("{split}: {} runways in {} ({any} passed by some planner)", index.runways.len(), dir.display());
    }
    Ok(())
}

fn generated(seed_base: u64, count: usize, difficulties: &[f64]) -> Result<Vec<NewRunway>> {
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

fn paper() -> Result<Vec<NewRunway>> {
    ["training", "test1", "test2", "test3", "test4"]
        .into_iter()
        .map(|n| Ok((format!("{n}.json"), RunwaySource::Builtin { name: n.into() }, builtin(n)?)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_evaluation_names_the_runway_file_and_the_flags_in_its_errors() {
        let ts: Vec<Terrain> = (0..2).map(|i| generate(7 + i, 0.0)).collect();
        let list: Vec<(String, Option<f64>, &Terrain)> =
            ts.iter().enumerate().map(|(i, t)| (format!("g{i}.json"), Some(0.0), t)).collect();
        let td3 = Driver { controller: "td3", actor_onnx: None };
        let e = format!("{:#}", evaluate(&list, &td3, Scenario::None, 1, 0, 2).unwrap_err());
        assert!(e.starts_with("g0.json: td3 on runway 0: "), "{e}");
        assert!(e.contains("needs an exported actor"), "{e}");
        let ryou = Driver { controller: "ryou", actor_onnx: None };
        let e = evaluate(&list, &ryou, Scenario::None, 2, u64::MAX, 1).unwrap_err().to_string();
        assert!(e.starts_with("--seed 18446744073709551615 with --runs 2: the seeds would pass"), "{e}");
        // `--runs 0` is refused, not one run that reports "passed 1 of 1".
        let e = evaluate(&list, &ryou, Scenario::None, 0, 3, 1).unwrap_err().to_string();
        assert!(e.contains("--runs 0: at least one run"), "{e}");
    }

    #[test]
    fn a_split_of_no_runways_is_refused_where_it_is_written() {
        let dir = crate::scratch("suite-empty");
        let a = BuildArgs { out: dir.clone(), validation: 0, test: 0, threads: Some(1) };
        let e = build(&a, &SuitePlan::default()).unwrap_err().to_string();
        assert!(e.starts_with("--validation: ") && e.contains("from 1 to 10000"), "{e}");
        assert!(!dir.exists(), "nothing is written");
        assert!(split_size("10001").is_err() && split_size("1").is_ok());
    }

    #[test]
    fn a_split_that_is_missing_or_lists_a_broken_runway_is_refused_by_name() {
        let dir = crate::scratch("suite-load");
        std::fs::create_dir_all(&dir).unwrap();
        let e = format!("{:#}", load_suite(&dir).err().unwrap());
        assert!(e.contains("a split directory holds suite.json"), "{e}");
        let index = SuiteIndex {
            format_version: SUITE_FORMAT_VERSION,
            split: "t".into(),
            purpose: String::new(),
            runways: vec![SuiteRunway {
                file: "a.json".into(),
                source: RunwaySource::Builtin { name: "test1".into() },
                baselines: BTreeMap::new(),
            }],
        };
        std::fs::write(dir.join(INDEX_FILE), serde_json::to_string(&index).unwrap()).unwrap();
        std::fs::write(dir.join("a.json"), "{}").unwrap();
        let e = format!("{:#}", load_suite(&dir).err().unwrap());
        assert!(e.contains("a.json: runway 0: "), "{e}");
        std::fs::write(dir.join("a.json"), builtin("test1").unwrap().to_json()).unwrap();
        let s = load_suite(&dir).unwrap();
        assert_eq!((s.terrains.len(), s.terrains[0].name()), (1, builtin("test1").unwrap().name()));
        let _ = std::fs::remove_dir_all(dir);
    }
}
