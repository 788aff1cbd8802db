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
    SuiteReport, SuiteRunway, BASELINES, INDEX_FILE, MAX_INDEX_BYTES, MAX_RUNWAY_BYTES, PLANNERS, SUITE_FORMAT_VERSION,
};
pub use sttw_core::eval::{Driver, Suite};
use sttw_core::terrain::generator::{generate_with, GeneratorParams, GENERATOR_VERSION};
use sttw_core::terrain::{builtin, families, Family, FamilyParams, Terrain};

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
    /// Record the baselines of a hand-made split (suites/handmade): its
    /// index lists hand-written runway files; each must have the families
    /// the index claims and be passed by some planner.
    Record(RecordArgs),
    /// How often the generator builds each feature family, by difficulty.
    Coverage(CoverageArgs),
    /// A split's runways by feature family: the planners' recorded passes
    /// and, with --policy, an actor's (no noise, one run each).
    Families(FamiliesArgs),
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
    /// The generator's version, 1 to the newest (the default); 1 rebuilds
    /// the committed splits byte for byte.
    #[arg(long, default_value_t = GENERATOR_VERSION, value_parser = crate::terrain_cmd::generator_version)]
    pub generator_version: u32,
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
        SuiteCommand::Record(a) => record(a),
        SuiteCommand::Coverage(a) => print_coverage(a),
        SuiteCommand::Families(a) => print_families(a),
    }
}

/// The number of threads to use when none is asked for.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// A runway `sttw suite build` writes: its file name, where it came from,
/// the terrain.
pub type NewRunway = (String, RunwaySource, Terrain);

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
            generated(a.generator_version, plan.validation_seed_base, a.validation, &plan.difficulties)?,
        ),
        (
            "test",
            "reporting only: never used to choose anything",
            generated(a.generator_version, plan.test_seed_base, a.test, &plan.difficulties)?,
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

/// `count` runways of generator `version` from `seed_base` up, the
/// difficulties in turn, as `sttw suite build` names and writes them.
pub fn generated(version: u32, seed_base: u64, count: usize, difficulties: &[f64]) -> Result<Vec<NewRunway>> {
    if difficulties.is_empty() {
        bail!("no difficulties to generate at");
    }
    let params = GeneratorParams::of_version(version)
        .with_context(|| format!("--generator-version {version}: this build has 1 to {GENERATOR_VERSION}"))?;
    Ok((0..count)
        .map(|i| {
            let seed = seed_base + i as u64;
            let difficulty = difficulties[i % difficulties.len()];
            let t = generate_with(&params, seed, difficulty);
            (format!("gen-{seed}.json"), RunwaySource::Generator { version, seed, difficulty }, t)
        })
        .collect())
}

fn paper() -> Result<Vec<NewRunway>> {
    ["training", "test1", "test2", "test3", "test4"]
        .into_iter()
        .map(|n| Ok((format!("{n}.json"), RunwaySource::Builtin { name: n.into() }, builtin(n)?)))
        .collect()
}

/// `sttw suite record`: a hand-made split's baselines.
#[derive(Debug, clap::Args)]
pub struct RecordArgs {
    /// The split's folder: its `suite.json` lists the hand-written runway
    /// files, each with `"source": {"kind": "handmade", "families": […]}`.
    pub dir: PathBuf,
    /// Threads for the baselines' runs, 1 to 256 (default: every core).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
}

/// `sttw suite coverage`: what the generator builds, by family.
#[derive(Debug, clap::Args)]
pub struct CoverageArgs {
    /// Runways generated at each difficulty, 1 to 10000.
    #[arg(long, default_value_t = 200, value_parser = split_size)]
    pub count: usize,
    /// The generator's version, 1 to the newest (the default).
    #[arg(long, default_value_t = GENERATOR_VERSION, value_parser = crate::terrain_cmd::generator_version)]
    pub generator_version: u32,
    /// The first seed (seeds `seed` … `seed + count − 1` at every
    /// difficulty); the default is far from training's and the splits'.
    #[arg(long, default_value_t = COVERAGE_SEED_BASE)]
    pub seed: u64,
    /// Print the counts as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `sttw suite families`: a split's runways by family, and who passes them.
#[derive(Debug, clap::Args)]
pub struct FamiliesArgs {
    /// The split's folder.
    #[arg(long)]
    pub suite: PathBuf,
    /// An exported actor to drive (one run per runway, no noise, seed 0);
    /// without it only the recorded planners' passes are counted.
    #[arg(long)]
    pub policy: Option<PathBuf>,
    /// Threads for the runs, 1 to 256 (default: every core).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `sttw suite coverage`'s first seed: far from training (10⁶ + i), the
/// old validation sets (N × 10⁶, N ≤ 17) and the splits (40 and 50 × 10⁶).
pub const COVERAGE_SEED_BASE: u64 = 70_000_000;

/// The difficulties `sttw suite coverage` generates at.
pub const COVERAGE_DIFFICULTIES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// How many of `count` runways of generator `version` at each of
/// `difficulties` (seeds `seed_base + i`) contain each family, in
/// [`Family::ALL`]'s order; on `threads` threads.
pub fn coverage(
    version: u32,
    seed_base: u64,
    count: usize,
    difficulties: &[f64],
    threads: usize,
) -> Result<Vec<(f64, [usize; Family::ALL.len()])>> {
    let params = GeneratorParams::of_version(version)
        .with_context(|| format!("--generator-version {version}: this build has 1 to {GENERATOR_VERSION}"))?;
    let threads = threads.clamp(1, MAX_THREADS);
    let mut out = Vec::new();
    for &d in difficulties {
        let chunk = count.div_ceil(threads).max(1);
        let counts: Vec<[usize; Family::ALL.len()]> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..count)
                .step_by(chunk)
                .map(|from| {
                    let params = &params;
                    s.spawn(move || {
                        let mut c = [0usize; Family::ALL.len()];
                        for i in from..(from + chunk).min(count) {
                            let t = generate_with(params, seed_base + i as u64, d);
                            for f in families(t.spec(), &FamilyParams::default()) {
                                c[family_index(f)] += 1;
                            }
                        }
                        c
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap_or([0; Family::ALL.len()])).collect()
        });
        let mut total = [0usize; Family::ALL.len()];
        for c in counts {
            for (t, v) in total.iter_mut().zip(c) {
                *t += v;
            }
        }
        out.push((d, total));
    }
    Ok(out)
}

fn family_index(f: Family) -> usize {
    Family::ALL.iter().position(|&g| g == f).unwrap_or(0)
}

fn print_coverage(a: &CoverageArgs) -> Result<()> {
    let rows = coverage(a.generator_version, a.seed, a.count, &COVERAGE_DIFFICULTIES, default_threads())?;
    if a.json {
        let j: Vec<serde_json::Value> = rows
            .iter()
            .map(|(d, c)| {
                let by: BTreeMap<&str, usize> = Family::ALL.iter().map(|f| (f.as_str(), c[family_index(*f)])).collect();
                serde_json::json!({ "difficulty": d, "runways": a.count, "families": by })
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({ "generator_version": a.generator_version, "seed": a.seed, "by_difficulty": j })
        );
        return Ok(());
    }
    println!(
        "generator version {}: runways (of {} per difficulty, seeds {} up) with each family",
        a.generator_version, a.count, a.seed
    );
    print!("| family |");
    for (d, _) in &rows {
        print!(" {d} |");
    }
    println!();
    println!("|---|{}", "---|".repeat(rows.len()));
    for f in Family::ALL {
        print!("| {} |", f.as_str());
        for (_, c) in &rows {
            let n = c[family_index(f)];
            print!(" {n} ({:.0} %) |", 100.0 * n as f64 / a.count as f64);
        }
        println!();
    }
    Ok(())
}

/// One row of `sttw suite families`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FamilyRow {
    /// A family's name, or `none` (runways with no family) or `all`.
    pub family: String,
    pub runways: usize,
    /// Runways some planner passes.
    pub planner_passable: usize,
    /// The best single planner's passes among them (and its name).
    pub best_planner: Option<String>,
    pub best_planner_passed: usize,
    /// The driven controller's passes among the planner-passable ones, and
    /// overall (with `--policy`).
    pub passed_of_planner_passable: Option<usize>,
    pub passed: Option<usize>,
}

/// Which runways of a split a row of [`family_rows`] counts.
type RunwayFilter = Box<dyn Fn(usize) -> bool>;

/// The split's runways by family: `passed[i]`, where given, says whether
/// the controller passed runway `i`.
pub fn family_rows(s: &Suite, passed: Option<&[bool]>) -> Vec<FamilyRow> {
    let fams: Vec<Vec<Family>> = s.terrains.iter().map(|t| families(t.spec(), &FamilyParams::default())).collect();
    let groups: Vec<(String, RunwayFilter)> =
        std::iter::once(("all".to_string(), Box::new(|_: usize| true) as Box<dyn Fn(usize) -> bool>))
            .chain(Family::ALL.into_iter().map(|f| {
                let fams = fams.clone();
                (f.as_str().to_string(), Box::new(move |i: usize| fams[i].contains(&f)) as Box<dyn Fn(usize) -> bool>)
            }))
            .chain(std::iter::once({
                let fams = fams.clone();
                ("none".to_string(), Box::new(move |i: usize| fams[i].is_empty()) as Box<dyn Fn(usize) -> bool>)
            }))
            .collect();
    groups
        .into_iter()
        .map(|(family, member)| {
            let ids: Vec<usize> = (0..s.index.runways.len()).filter(|&i| member(i)).collect();
            let passable: Vec<usize> = ids.iter().copied().filter(|&i| s.index.runways[i].planner_passes()).collect();
            // Ties go to the first planner of PLANNERS (max_by_key keeps the last).
            let best = PLANNERS
                .iter()
                .rev()
                .map(|p| {
                    let n = passable
                        .iter()
                        .filter(|&&i| s.index.runways[i].baselines.get(*p).copied().unwrap_or(false))
                        .count();
                    (n, *p)
                })
                .max_by_key(|(n, _)| *n);
            FamilyRow {
                family,
                runways: ids.len(),
                planner_passable: passable.len(),
                best_planner: best.filter(|(n, _)| *n > 0).map(|(_, p)| p.to_string()),
                best_planner_passed: best.map(|(n, _)| n).unwrap_or(0),
                passed_of_planner_passable: passed.map(|ok| passable.iter().filter(|&&i| ok[i]).count()),
                passed: passed.map(|ok| ids.iter().filter(|&&i| ok[i]).count()),
            }
        })
        .collect()
}

fn print_families(a: &FamiliesArgs) -> Result<()> {
    let s = load_suite(&a.suite)?;
    let threads = a.threads.unwrap_or_else(default_threads);
    let passed: Option<Vec<bool>> = match &a.policy {
        Some(p) => {
            let bytes = crate::files::read_policy(p)?;
            let runs = evaluate(
                &entries(&s),
                &Driver { controller: "td3", actor_onnx: Some(&bytes) },
                Scenario::None,
                1,
                0,
                threads,
            )?;
            let mut ok = vec![false; s.terrains.len()];
            for r in runs {
                ok[r.runway] = r.completed;
            }
            Some(ok)
        }
        None => None,
    };
    let rows = family_rows(&s, passed.as_deref());
    if a.json {
        println!("{}", serde_json::to_string(&rows)?);
        return Ok(());
    }
    println!(
        "{} ({} runways){}",
        a.suite.display(),
        s.terrains.len(),
        match &a.policy {
            Some(p) => format!(", {} (no noise, seed 0)", p.display()),
            None => String::new(),
        }
    );
    println!("| family | runways | some planner passes | best planner | TD3 on those | TD3 all |");
    println!("|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.runways > 0) {
        let opt = |v: Option<usize>| v.map(|v| v.to_string()).unwrap_or_else(|| "–".into());
        println!(
            "| {} | {} | {} | {} {} | {} | {} |",
            r.family,
            r.runways,
            r.planner_passable,
            r.best_planner.as_deref().unwrap_or("–"),
            r.best_planner_passed,
            opt(r.passed_of_planner_passable),
            opt(r.passed)
        );
    }
    Ok(())
}

/// Records the baselines of the hand-made split in `a.dir` (see
/// [`RecordArgs`]), refusing by name a runway that is not hand-made, that
/// lacks a family its index claims, or that no planner passes (a
/// validation runway no planner passes measures nothing the goal asks).
pub fn record(a: &RecordArgs) -> Result<()> {
    let s = load_suite(&a.dir)?;
    let index_path = a.dir.join(INDEX_FILE);
    for (r, t) in s.index.runways.iter().zip(&s.terrains) {
        let RunwaySource::Handmade { families: claimed } = &r.source else {
            bail!(
                "{}: {} is not hand-made; generated and paper splits are written by `sttw suite build`",
                index_path.display(),
                r.file
            );
        };
        let found = families(t.spec(), &FamilyParams::default());
        if let Some(f) = claimed.iter().find(|f| !Family::from_name(f).is_some_and(|f| found.contains(&f))) {
            let found: Vec<&str> = found.iter().map(|f| f.as_str()).collect();
            bail!("{}: the index says it has family {f}, the classifier finds {}", r.file, found.join(", "));
        }
    }
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let list: Vec<&Terrain> = s.terrains.iter().collect();
    let mut index = s.index.clone();
    for b in BASELINES {
        let job = Evaluation {
            driver: Driver { controller: b, actor_onnx: None },
            scenario: Scenario::None,
            seeds: seeds(0, 1)?,
        };
        let runs = evaluate_runs(&list, &job, threads)
            .map_err(|e| named(e, |i| index.runways.get(i).map(|r| r.file.clone())))?;
        for r in runs {
            index.runways[r.runway].baselines.insert(b.to_string(), r.completed);
        }
    }
    let unpassed: Vec<&str> = index.runways.iter().filter(|r| !r.planner_passes()).map(|r| r.file.as_str()).collect();
    if !unpassed.is_empty() {
        bail!("no planner passes {}: fix or drop them (nothing written)", unpassed.join(", "));
    }
    let json = serde_json::to_string_pretty(&index)? + "\n";
    crate::files::write_bytes(&index_path, json.as_bytes(), "the suite index")?;
    for r in &index.runways {
        let passes: Vec<&str> = r.baselines.iter().filter(|(_, &p)| p).map(|(b, _)| b.as_str()).collect();
        println!("{:<32} {}", r.file, passes.join(" "));
    }
    println!("{}: {} runways recorded", index_path.display(), index.runways.len());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::terrain::generate;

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
        let a = BuildArgs { out: dir.clone(), validation: 0, test: 0, threads: Some(1), generator_version: 1 };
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
    /// A scratch split of the given (file, terrain, claimed families) runways.
    fn handmade_split(name: &str, runways: &[(&str, Terrain, &[&str])]) -> PathBuf {
        let dir = crate::scratch(name);
        std::fs::create_dir_all(&dir).unwrap();
        let mut index = SuiteIndex {
            format_version: SUITE_FORMAT_VERSION,
            split: "handmade".into(),
            purpose: String::new(),
            runways: Vec::new(),
        };
        for (file, t, fams) in runways {
            std::fs::write(dir.join(file), t.to_json()).unwrap();
            index.runways.push(SuiteRunway {
                file: file.to_string(),
                source: RunwaySource::Handmade { families: fams.iter().map(|f| f.to_string()).collect() },
                baselines: BTreeMap::new(),
            });
        }
        std::fs::write(dir.join(INDEX_FILE), serde_json::to_string(&index).unwrap()).unwrap();
        dir
    }

    #[test]
    fn record_writes_a_handmade_splits_baselines_and_refuses_a_runway_no_planner_passes_or_a_claimed_family_it_lacks() {
        let straight = builtin("straight").unwrap();
        let dir = handmade_split("record-ok", &[("s.json", straight.clone(), &[])]);
        record(&RecordArgs { dir: dir.clone(), threads: Some(1) }).unwrap();
        let s = load_suite(&dir).unwrap();
        assert_eq!(s.index.runways[0].baselines.len(), BASELINES.len());
        assert!(s.index.runways[0].planner_passes());
        // Test 3: no planner passes it (Table 2).
        let dir = handmade_split(
            "record-unpassed",
            &[("s.json", straight.clone(), &[]), ("t3.json", builtin("test3").unwrap(), &[])],
        );
        let e = record(&RecordArgs { dir: dir.clone(), threads: Some(1) }).unwrap_err().to_string();
        assert_eq!(e, "no planner passes t3.json: fix or drop them (nothing written)");
        assert!(load_suite(&dir).unwrap().index.runways[0].baselines.is_empty(), "nothing written");
        let dir = handmade_split("record-claim", &[("s.json", straight, &["slalom"])]);
        let e = record(&RecordArgs { dir, threads: Some(1) }).unwrap_err().to_string();
        assert!(e.starts_with("s.json: the index says it has family slalom"), "{e}");
        let e = record(&RecordArgs { dir: PathBuf::from("suites/nowhere"), threads: Some(1) }).unwrap_err();
        assert!(format!("{e:#}").contains("a split directory holds suite.json"), "{e:#}");
    }

    #[test]
    fn the_handmade_split_is_hand_made_and_each_runway_has_its_families_and_a_planner_that_passes_it() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suites/handmade");
        let s = load_suite(&dir).unwrap();
        assert_eq!(s.index.split, "handmade");
        assert!(s.index.runways.len() >= 12, "{}", s.index.runways.len());
        let mut covered = std::collections::BTreeSet::new();
        for (r, t) in s.index.runways.iter().zip(&s.terrains) {
            let RunwaySource::Handmade { families: claimed } = &r.source else { panic!("{}: not hand-made", r.file) };
            assert!(r.planner_passes(), "{}: no planner passes it", r.file);
            assert_eq!(r.baselines.len(), BASELINES.len(), "{}: every baseline recorded", r.file);
            let found = families(t.spec(), &FamilyParams::default());
            for f in claimed {
                let f = Family::from_name(f).unwrap();
                assert!(found.contains(&f), "{}: {f:?} not in {found:?}", r.file);
                covered.insert(f);
            }
            assert!(!t.notes().contains("Procedural runway"), "{}: the generator's", r.file);
        }
        assert_eq!(covered.len(), Family::ALL.len(), "every family by some hand-made runway: {covered:?}");
    }

    #[test]
    fn coverage_counts_families_by_difficulty_the_same_on_any_thread_count() {
        let one = coverage(1, COVERAGE_SEED_BASE, 12, &[0.0, 1.0], 1).unwrap();
        let three = coverage(1, COVERAGE_SEED_BASE, 12, &[0.0, 1.0], 3).unwrap();
        assert_eq!(one, three);
        let (slalom, curve) = (family_index(Family::Slalom), family_index(Family::Curve));
        assert_eq!((one[1].1[slalom], one[1].1[curve]), (0, 0), "version 1 builds neither");
        let two = coverage(2, COVERAGE_SEED_BASE, 12, &[1.0], 2).unwrap();
        assert!(two[0].1[slalom] > 0 && two[0].1[curve] > 0, "{two:?}");
        // Counted by hand: each runway's families, generated one by one.
        let bank = family_index(Family::Bank);
        let by_hand = (0..12u64)
            .filter(|i| {
                let t = sttw_core::terrain::generator::generate_version(1, COVERAGE_SEED_BASE + i, 1.0).unwrap();
                families(t.spec(), &FamilyParams::default()).contains(&Family::Bank)
            })
            .count();
        assert_eq!(one[1].1[bank], by_hand);
        assert!(coverage(9, 0, 1, &[0.0], 1).is_err());
    }

    #[test]
    fn family_rows_count_runways_planner_passes_and_the_controllers_passes_per_family() {
        let mut banked = builtin("straight").unwrap().spec().clone();
        if let sttw_core::terrain::PieceSpec::Road(r) = &mut banked.pieces[0] {
            r.bank_deg = 5.0;
        }
        let runways = [
            ("a.json", builtin("straight").unwrap(), &[][..]),
            ("b.json", Terrain::from_spec(banked).unwrap(), &["bank"][..]),
            ("c.json", builtin("test2").unwrap(), &["blind_exit"][..]),
        ];
        let dir = handmade_split("family-rows", &runways);
        let mut s = load_suite(&dir).unwrap();
        for (i, r) in s.index.runways.iter_mut().enumerate() {
            r.baselines.insert("ryou".into(), i != 1);
            r.baselines.insert("rrt".into(), i == 1);
        }
        let rows = family_rows(&s, Some(&[true, true, false]));
        let row = |f: &str| rows.iter().find(|r| r.family == f).unwrap().clone();
        assert_eq!((row("all").runways, row("all").planner_passable, row("all").passed), (3, 3, Some(2)));
        assert_eq!((row("all").best_planner.as_deref(), row("all").best_planner_passed), (Some("ryou"), 2));
        let bank = row("bank");
        assert_eq!(
            (bank.runways, bank.best_planner.as_deref(), bank.passed_of_planner_passable),
            (1, Some("rrt"), Some(1))
        );
        assert_eq!((row("blind_exit").runways, row("blind_exit").passed), (1, Some(0)));
        assert_eq!(row("none").runways, 1);
        assert_eq!(family_rows(&s, None)[0].passed, None);
    }
}
