//! `sttw select`: a run's model chosen by the rule its recipe wrote down
//! before it ran (`[select]`, [`sttw_train::SelectConfig`]), applied by a
//! command, never by hand. Ranks actor snapshots (and their weight means)
//! on a validation split, then takes the first that passes the no-noise
//! gate (the paper's five terrains). Writes `RUN/selection.json` (every
//! candidate's score) and `RUN/selected.onnx` with its metadata.

use crate::suite::{self, Driver, Suite};
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use sttw_core::env::Scenario;
use sttw_train::net_spec::NetSpec;
use sttw_train::onnx_export::actor_to_onnx;
use sttw_train::onnx_import::actor_from_onnx;
use sttw_train::weight_average::mean_of_weights;
use sttw_train::{SnapshotMeta, TrainConfig, ACTORS_DIR};

#[derive(Debug, Clone, clap::Args)]
pub struct SelectArgs {
    /// The run directory (runs/NAME).
    #[arg(long)]
    pub run: PathBuf,
    /// The split to rank on; default: the recipe's `select.suite`. A test
    /// split is refused: it never chooses anything.
    #[arg(long)]
    pub suite: Option<PathBuf>,
    /// Threads for the evaluations, 1 to 256 (default: every core).
    #[arg(long, value_parser = suite::threads)]
    pub threads: Option<usize>,
    /// Print the selection as JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead of selecting: score every snapshot on the split and write
    /// `RUN/validation_curve.csv` (episode, wall time, passes), reusing the
    /// scores of snapshots already in it: the run's validation milestones.
    #[arg(long)]
    pub curve: bool,
}

/// One candidate and how it did.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// `actor-002500` or `mean of actor-002300 … actor-002500`.
    pub name: String,
    /// The snapshots it is (one, or the averaged ones), oldest first.
    pub snapshots: Vec<String>,
    /// The newest snapshot's episode.
    pub episode: u64,
    /// Runways passed on every split ranked on (`select.suite` and
    /// `select.also`), and how many they hold.
    pub validation_passed: u64,
    pub validation_total: u64,
    /// The same, split by split.
    pub by_split: Vec<SplitScore>,
    /// Gate terrains passed (no noise), where the gate was run on it.
    pub gate_passed: Option<u64>,
    pub gate_total: Option<u64>,
}

/// A candidate's passes on one split.
#[derive(Debug, Clone, Serialize)]
pub struct SplitScore {
    pub suite: String,
    pub passed: u64,
    pub total: u64,
}

/// What `sttw select` decided.
#[derive(Debug, Clone, Serialize)]
pub struct Selection {
    pub run: String,
    pub rule: sttw_train::SelectConfig,
    pub suite: String,
    /// Every candidate, in rank order.
    pub ranked: Vec<Candidate>,
    /// The chosen one's index in `ranked`.
    pub chosen: usize,
    /// Whether the chosen one passed the gate (false: none did, the top
    /// one is chosen).
    pub gate_passed: bool,
    /// The counters of the chosen candidate's newest snapshot.
    pub at: SnapshotMeta,
}

/// The run's actor snapshots, oldest first: (episode, path).
pub fn snapshots(run: &Path) -> Result<Vec<(u64, PathBuf)>> {
    let dir = run.join(ACTORS_DIR);
    let mut out = Vec::new();
    let entries = std::fs::read_dir(&dir)
        .with_context(|| format!("{}: no actor snapshots (schedule.actor_snapshot_every_episodes)", dir.display()))?;
    for e in entries {
        let path = e?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if let Some(ep) =
            name.strip_prefix("actor-").and_then(|r| r.strip_suffix(".onnx")).and_then(|n| n.parse::<u64>().ok())
        {
            out.push((ep, path));
        }
    }
    out.sort();
    Ok(out)
}

fn read_weights(path: &Path) -> Result<sttw_train::ActorWeights> {
    let bytes = crate::files::read_policy(path)?;
    actor_from_onnx(&bytes, NetSpec::default()).with_context(|| format!("reading {}", path.display()))
}

fn passes(s: &Suite, onnx: &[u8], threads: usize) -> Result<u64> {
    let runs = suite::evaluate(
        &suite::entries(s),
        &Driver { controller: "td3", actor_onnx: Some(onnx) },
        Scenario::None,
        1,
        0,
        threads,
    )?;
    Ok(runs.iter().filter(|r| r.completed).count() as u64)
}

pub fn run(args: &SelectArgs) -> Result<()> {
    let Some(cfg) = sttw_train::setup::run_config(&args.run)? else {
        bail!("{}: no config.toml (a run of `sttw train --config`)", args.run.display());
    };
    let rule = cfg.select.clone();
    let suite_dir = args.suite.clone().unwrap_or_else(|| PathBuf::from(&rule.suite));
    if args.suite.as_ref().is_some_and(|s| s != Path::new(&rule.suite)) {
        eprintln!("note: --suite {} is not the recipe's select.suite ({})", suite_dir.display(), rule.suite);
    }
    let validation = suite::load_suite(&suite_dir)?;
    if validation.index.split == "test" {
        bail!("--suite {}: a test split only reports; it never chooses (use suites/validation)", suite_dir.display());
    }
    if args.curve {
        return write_curve(args, &validation);
    }
    // The other validation splits the rule ranks on (`select.also`).
    let mut also = Vec::new();
    for (i, dir) in rule.also.iter().enumerate() {
        let s = suite::load_suite(Path::new(dir)).with_context(|| format!("select.also[{i}]"))?;
        if s.index.split == "test" {
            bail!("select.also[{i}] {dir}: a test split only reports; it never chooses");
        }
        also.push((dir.clone(), s));
    }
    let total_runways = (validation.terrains.len() + also.iter().map(|(_, s)| s.terrains.len()).sum::<usize>()) as u64;
    let gate = if rule.gate.trim().is_empty() { None } else { Some(suite::load_suite(Path::new(&rule.gate))?) };
    let threads = args.threads.unwrap_or_else(suite::default_threads);
    let all = snapshots(&args.run)?;
    if all.is_empty() {
        bail!("{}: no actor snapshots yet", args.run.join(ACTORS_DIR).display());
    }
    let first = all.len().saturating_sub(rule.last_snapshots);
    // Every snapshot a candidate needs, read once: the averaged ones reach
    // `average_of − 1` snapshots back from the first candidate.
    let reach = if rule.average_of > 1 { first.saturating_sub(rule.average_of - 1) } else { first };
    let weights: Vec<Option<sttw_train::ActorWeights>> = (0..all.len())
        .map(|i| if i >= reach && rule.average_of > 1 { read_weights(&all[i].1).map(Some) } else { Ok(None) })
        .collect::<Result<_>>()?;
    let mut candidates: Vec<(Candidate, Vec<u8>)> = Vec::new();
    for k in first..all.len() {
        let (ep, path) = &all[k];
        let stem = |p: &Path| p.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
        let bytes = crate::files::read_policy(path)?;
        let c = |name: String, snaps: Vec<String>| Candidate {
            name,
            snapshots: snaps,
            episode: *ep,
            validation_passed: 0,
            validation_total: total_runways,
            by_split: Vec::new(),
            gate_passed: None,
            gate_total: None,
        };
        candidates.push((c(stem(path), vec![stem(path)]), bytes));
        if rule.average_of > 1 && k + 1 >= rule.average_of {
            let group = &all[k + 1 - rule.average_of..=k];
            let members: Vec<sttw_train::ActorWeights> =
                weights[k + 1 - rule.average_of..=k].iter().flatten().cloned().collect();
            let mean = actor_to_onnx(&mean_of_weights(&members)?);
            let names: Vec<String> = group.iter().map(|(_, p)| stem(p)).collect();
            candidates.push((c(format!("mean of {} … {}", names[0], names[names.len() - 1]), names), mean));
        }
    }
    let mut splits: Vec<(String, &Suite)> = vec![(suite_dir.display().to_string(), &validation)];
    splits.extend(also.iter().map(|(d, s)| (d.clone(), s)));
    let names: Vec<&str> = splits.iter().map(|(d, _)| d.as_str()).collect();
    eprintln!("ranking {} candidates on {} ({total_runways} runways)", candidates.len(), names.join(" + "));
    for (c, bytes) in &mut candidates {
        for (dir, s) in &splits {
            let p = passes(s, bytes, threads).with_context(|| c.name.clone())?;
            c.by_split.push(SplitScore { suite: dir.clone(), passed: p, total: s.terrains.len() as u64 });
            c.validation_passed += p;
        }
        eprintln!("  {:<40} {}/{}", c.name, c.validation_passed, c.validation_total);
    }
    // Rank: passes, then the later episode, then the single snapshot.
    candidates.sort_by(|(a, _), (b, _)| {
        b.validation_passed
            .cmp(&a.validation_passed)
            .then(b.episode.cmp(&a.episode))
            .then(a.snapshots.len().cmp(&b.snapshots.len()))
    });
    let mut chosen = None;
    if let Some(g) = &gate {
        for (i, (c, bytes)) in candidates.iter_mut().enumerate() {
            let p = passes(g, bytes, threads)?;
            c.gate_passed = Some(p);
            c.gate_total = Some(g.terrains.len() as u64);
            if p == g.terrains.len() as u64 {
                chosen = Some(i);
                break;
            }
        }
    }
    let gate_passed = gate.is_none() || chosen.is_some();
    let chosen = chosen.unwrap_or(0);
    let (pick, bytes) = &candidates[chosen];
    let meta_path = args.run.join(ACTORS_DIR).join(format!("actor-{:06}.json", pick.episode));
    let at: SnapshotMeta =
        serde_json::from_str(&crate::files::read_text(&meta_path, MAX_META_BYTES, "snapshot metadata")?)?;
    let selection = Selection {
        run: args.run.display().to_string(),
        rule,
        suite: suite_dir.display().to_string(),
        ranked: candidates.iter().map(|(c, _)| c.clone()).collect(),
        chosen,
        gate_passed,
        at,
    };
    let json = serde_json::to_string_pretty(&selection)? + "\n";
    crate::files::write_bytes(&args.run.join("selection.json"), json.as_bytes(), "the selection")?;
    crate::files::write_bytes(&args.run.join("selected.onnx"), bytes, "the selected actor")?;
    write_selected_meta(&args.run, &cfg, &selection)?;
    if args.json {
        println!("{}", serde_json::to_string(&selection)?);
    } else {
        println!(
            "chosen: {} ({}/{} on {}; gate {}) -> {}",
            pick.name,
            pick.validation_passed,
            pick.validation_total,
            selection.suite,
            match (pick.gate_passed, pick.gate_total) {
                (Some(p), Some(t)) => format!(
                    "{p}/{t}{}",
                    if gate_passed { "" } else { ": no candidate passed it, the top-ranked is chosen" }
                ),
                _ => "none".into(),
            },
            args.run.join("selected.onnx").display()
        );
    }
    Ok(())
}

/// Largest snapshot metadata read, bytes (a snapshot's JSON is under 1 KB).
const MAX_META_BYTES: u64 = 1024 * 1024;

/// The file `--curve` writes in the run directory.
pub const CURVE_FILE: &str = "validation_curve.csv";

/// `sttw select --curve`: every snapshot's no-noise passes on the split.
fn write_curve(args: &SelectArgs, validation: &Suite) -> Result<()> {
    let path = args.run.join(CURVE_FILE);
    let header = "episode,wall_time_s,total_steps,passed,total";
    // Scores already in the file (the same split: the total must match).
    let mut known = std::collections::BTreeMap::new();
    if let Ok(text) = crate::files::read_text(&path, crate::files::MAX_CSV_BYTES, "CSV") {
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            if let (Some(Ok(ep)), Some(Ok(total))) =
                (f.first().map(|v| v.parse::<u64>()), f.get(4).map(|v| v.parse::<usize>()))
            {
                if total == validation.terrains.len() {
                    known.insert(ep, line.to_string());
                }
            }
        }
    }
    let threads = args.threads.unwrap_or_else(suite::default_threads);
    let mut lines = vec![header.to_string()];
    for (ep, snap) in snapshots(&args.run)? {
        let line = match known.get(&ep) {
            Some(l) => l.clone(),
            None => {
                let meta: SnapshotMeta = serde_json::from_str(&crate::files::read_text(
                    &snap.with_extension("json"),
                    MAX_META_BYTES,
                    "snapshot metadata",
                )?)?;
                let p = passes(validation, &crate::files::read_policy(&snap)?, threads)?;
                eprintln!("  episode {ep}: {p}/{}", validation.terrains.len());
                format!("{ep},{:.1},{},{p},{}", meta.wall_time_s, meta.total_steps, validation.terrains.len())
            }
        };
        lines.push(line);
    }
    crate::files::write_bytes(&path, (lines.join("\n") + "\n").as_bytes(), "the validation curve")?;
    println!("{} snapshots scored -> {}", lines.len() - 1, path.display());
    Ok(())
}

/// `selected.json`: the recipe, the seed, the counters and the selection,
/// beside `selected.onnx` (what the model card reads).
fn write_selected_meta(run: &Path, cfg: &TrainConfig, s: &Selection) -> Result<()> {
    let pick = &s.ranked[s.chosen];
    let meta = serde_json::json!({
        "model": "selected.onnx",
        "inputs": {"grid": [1, 1, 41, 41], "state": [1, 10]},
        "output": {"torque_nm": [1, 1]},
        "state_scale": sttw_train::net_spec::STATE_SCALE,
        "net": NetSpec::default(),
        "recipe": cfg,
        "seed": cfg.run.seed,
        "episodes": s.at.episodes,
        "total_steps": s.at.total_steps,
        "updates": s.at.updates,
        "wall_time_s": s.at.wall_time_s,
        "selected": pick.name,
        "averaged_snapshots": pick.snapshots,
        "selection_file": "selection.json",
    });
    let json = serde_json::to_string_pretty(&meta)? + "\n";
    crate::files::write_bytes(&run.join("selected.json"), json.as_bytes(), "the selected actor's metadata")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::{train, TrainArgs};

    #[test]
    fn select_ranks_snapshots_and_their_means_on_validation_and_refuses_a_test_split() {
        let base = crate::scratch("select");
        let bench = base.join("suites");
        suite::build(
            &suite::BuildArgs {
                out: bench.clone(),
                validation: 3,
                test: 1,
                threads: Some(2),
                generator_version: sttw_core::terrain::GENERATOR_VERSION,
            },
            &suite::SuitePlan::default(),
        )
        .unwrap();
        std::fs::create_dir_all(&base).unwrap();
        let cfg = base.join("recipe.toml");
        let rule = format!(
            "episodes = 3\n[run]\nterrain = \"straight\"\n[learner]\nwarmup_steps = 20\nbatch_size = 8\n[schedule]\nactor_snapshot_every_episodes = 1\n[select]\nsuite = {:?}\nlast_snapshots = 2\naverage_of = 2\ngate = {:?}\nalso = [{:?}]\n",
            bench.join("validation"),
            bench.join("paper"),
            bench.join("paper"),
        );
        std::fs::write(&cfg, rule).unwrap();
        let run_dir = base.join("run");
        train(&TrainArgs::of(cfg, run_dir.clone()), false).unwrap();
        let args = SelectArgs { run: run_dir.clone(), suite: None, threads: Some(2), json: true, curve: false };
        run(&args).unwrap();
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run_dir.join("selection.json")).unwrap()).unwrap();
        let names: Vec<&str> = s["ranked"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
        assert_eq!(
            names.len(),
            4,
            "the last two snapshots and, for each, the mean of it and the one before: {names:?}"
        );
        assert!(names.contains(&"mean of actor-000002 … actor-000003"), "{names:?}");
        let ranked = s["ranked"].as_array().unwrap();
        // Ranked on the validation split and, beside it, `select.also`'s.
        assert_eq!(ranked[0]["validation_total"], 3 + 5);
        let by: Vec<u64> =
            ranked[0]["by_split"].as_array().unwrap().iter().map(|b| b["passed"].as_u64().unwrap()).collect();
        assert_eq!((by.len() as u64, by.iter().sum::<u64>()), (2, ranked[0]["validation_passed"].as_u64().unwrap()));
        assert!(
            ranked.windows(2).all(|w| w[0]["validation_passed"].as_u64() >= w[1]["validation_passed"].as_u64()),
            "in rank order"
        );
        let bytes = std::fs::read(run_dir.join("selected.onnx")).unwrap();
        sttw_core::control::OnnxActor::from_bytes(&bytes).unwrap();
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run_dir.join("selected.json")).unwrap()).unwrap();
        assert_eq!(meta["recipe"]["select"]["last_snapshots"], 2);
        run(&SelectArgs { curve: true, ..args.clone() }).unwrap();
        let curve = std::fs::read_to_string(run_dir.join(CURVE_FILE)).unwrap();
        assert_eq!(curve.lines().count(), 4, "a header and the three snapshots: {curve}");
        assert!(curve.lines().nth(3).unwrap().starts_with("3,"), "{curve}");
        let e = format!("{:#}", run(&SelectArgs { suite: Some(bench.join("test")), ..args.clone() }).unwrap_err());
        assert!(e.contains("never chooses"), "{e}");
        // A test split in `select.also` is refused too (the run's own config names it).
        let kept = run_dir.join(sttw_train::RUN_CONFIG_FILE);
        let mut cfg = TrainConfig::load(&kept, &[]).unwrap();
        assert_eq!(cfg.select.also, [bench.join("paper").display().to_string()]);
        cfg.select.also = vec![bench.join("test").display().to_string()];
        std::fs::write(&kept, cfg.to_toml()).unwrap();
        let e = format!("{:#}", run(&args).unwrap_err());
        assert!(e.contains("select.also[0]") && e.contains("never chooses"), "{e}");
        let _ = std::fs::remove_dir_all(base);
    }
}
