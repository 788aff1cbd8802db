//! `sttw train --config experiments/NAME.toml --out runs/NAME`: a training
//! run from a recipe file ([`TrainConfig`], docs/training.md), with a
//! progress bar, CSV logs, periodic deterministic evaluation and atomic
//! checkpoints; `--resume` continues a killed run, refusing a change to a
//! key the run cannot change ("key learner.gamma differs: was …, now …").
//! The session is sttw-train's ([`sttw_train::session`], the one Python's
//! `sttw.train` runs); this module parses the command line and shows
//! progress.

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::PathBuf;
use sttw_train::session::summary;
use sttw_train::{RunRequest, Session, TrainState};

#[derive(Debug, Clone, clap::Args)]
pub struct TrainArgs {
    /// The recipe: a TOML file (experiments/*.toml; docs/training.md lists
    /// every key). With --resume it may be left out: the run's own
    /// config is used.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Replace one key of the recipe, `section.key=value` (repeatable; the
    /// value as TOML, or a bare string), e.g. `--set tuning.tau=0.002`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Run directory (logs, checkpoints, the config it ran with).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the run in --out from its checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// The recipe's run.seed, replaced.
    #[arg(long)]
    pub seed: Option<u64>,
    /// The recipe's episodes (the budget, resumed episodes included), replaced:
    /// 1 to 500000.
    #[arg(long, value_parser = episodes)]
    pub episodes: Option<u64>,
    /// Threads per update: 2 runs TD3's two critics side by side (the same
    /// result bit for bit; the other algorithms use 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=sttw_train::session::MAX_THREADS as i64))]
    pub threads: u32,
}

impl TrainArgs {
    /// A run of `config` in `out` with the command line's defaults (what
    /// `sttw study` and the tests start from).
    pub fn of(config: impl Into<PathBuf>, out: impl Into<PathBuf>) -> Self {
        Self {
            config: Some(config.into()),
            sets: Vec::new(),
            out: out.into(),
            resume: false,
            seed: None,
            episodes: None,
            threads: 1,
        }
    }

    /// `--set`s with `--seed` and `--episodes` as the keys they replace.
    fn assignments(&self) -> Vec<String> {
        let mut sets = self.sets.clone();
        if let Some(s) = self.seed {
            sets.push(format!("run.seed={s}"));
        }
        if let Some(n) = self.episodes {
            sets.push(format!("episodes={n}"));
        }
        sets
    }

    /// What sttw-train's set-up is asked to do.
    fn request(&self) -> RunRequest {
        RunRequest {
            dir: self.out.clone(),
            config: self.config.clone(),
            sets: self.assignments(),
            resume: self.resume,
            threads: self.threads as usize,
        }
    }
}

/// Most episodes a run may be given on the command line (sttw-train's
/// limit, which `sttw.train` in Python checks too).
pub const MAX_EPISODES: u64 = sttw_train::session::MAX_EPISODES;

/// `--episodes`: 1 to [`MAX_EPISODES`].
pub fn episodes(text: &str) -> Result<u64, String> {
    crate::files::count_in(text, 1, MAX_EPISODES, "episodes")
}

pub fn run(args: &TrainArgs) -> Result<()> {
    train(args, true).map(|_| ())
}

/// Trains as `args` say (fresh or resumed), with a progress bar when
/// `show_progress` and stderr is a terminal; returns the final state. The
/// session is sttw-train's ([`Session`]), the one `sttw.train` runs.
pub fn train(args: &TrainArgs, show_progress: bool) -> Result<TrainState> {
    let mut session = Session::open(&args.request(), &mut |line| eprintln!("{line}"))?;
    let episodes = session.state().config.episodes;

    let interactive = show_progress && std::io::stderr().is_terminal();
    let bar = if interactive { ProgressBar::new(episodes) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} ep | {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(session.state().episodes);
    session.run(&mut |ev| {
        bar.set_position(ev.state.episodes);
        bar.set_message(ev.message.clone());
        if let (true, false, Some(line)) = (show_progress, interactive, &ev.line) {
            println!("{line}");
        }
        ControlFlow::Continue(())
    })?;
    bar.finish();
    eprintln!("{}", summary(session.state()));
    Ok(session.state().clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;
    use sttw_train::checkpoint;
    use sttw_train::setup::run_config;

    /// A recipe of one episode on the straight runway, written to a file
    /// in `dir`, plus `extra` TOML.
    fn recipe(dir: &Path, extra: &str) -> PathBuf {
        std::fs::create_dir_all(dir).unwrap();
        let path = dir.join("recipe.toml");
        std::fs::write(&path, format!("episodes = 1\n[run]\nterrain = \"straight\"\n{extra}")).unwrap();
        path
    }

    fn one_episode(name: &str, seed: u64) -> (TrainArgs, PathBuf) {
        let base = crate::scratch(name);
        let args = TrainArgs { seed: Some(seed), ..TrainArgs::of(recipe(&base.join("cfg"), ""), base.join("run")) };
        (args, base)
    }

    fn resumed(args: &TrainArgs, episodes: u64) -> TrainArgs {
        TrainArgs { resume: true, episodes: Some(episodes), ..args.clone() }
    }

    /// Every file of a run directory, by relative path, with `state.json`'s
    /// wall times and the CSVs' wall-time column dropped (they are clocks).
    fn run_files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
        let mut out = std::collections::BTreeMap::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                    continue;
                }
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                let bytes = std::fs::read(&p).unwrap();
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                let kept = if name.ends_with(".json") {
                    let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                    for k in ["wall_time_s", "first_pass_wall_time_s", "update_wall_s", "learner_update_wall_s"] {
                        v.as_object_mut().unwrap().remove(k);
                    }
                    v.to_string().into_bytes()
                } else if name.ends_with(".csv") {
                    let text = String::from_utf8(bytes).unwrap();
                    let header: Vec<&str> = text.lines().next().unwrap_or_default().split(',').collect();
                    let wall = header.iter().position(|h| *h == "wall_time_s");
                    text.lines()
                        .map(|l| {
                            l.split(',')
                                .enumerate()
                                .filter(|(i, _)| Some(*i) != wall)
                                .map(|(_, c)| c)
                                .collect::<Vec<_>>()
                                .join(",")
                        })
                        .collect::<Vec<_>>()
                        .join("\n")
                        .into_bytes()
                } else {
                    bytes
                };
                out.insert(rel, kept);
            }
        }
        out
    }

    #[test]
    fn the_same_recipe_seed_and_threads_give_the_same_checkpoint_bytes() {
        // The generalist recipe's moving parts, small: generated runways,
        // exploring starts, demonstrations, mirrored samples, OU noise,
        // actor snapshots.
        let base = crate::scratch("determinism");
        let extra = "[learner]\nwarmup_steps = 40\nbatch_size = 16\n[tuning]\nnoise_ou_theta = 0.1\nnoise_std_nm = 1.0\n[schedule]\nactor_snapshot_every_episodes = 1\ncheckpoint_every_episodes = 1\nexplore_start_prob = 0.5\nexplore_start_offset_m = 0.3\ngenerated_terrains = 3\ngenerated_terrain_prob = 0.5\ngenerated_terrain_max_difficulty = 1.0\nmirror_prob = 0.5\ndemo_episode_prob = 0.3\n";
        // A run that keeps snapshots has its selection splits checked before it trains.
        let suites = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suites");
        let extra =
            format!("{extra}[select]\nsuite = {:?}\ngate = {:?}\n", suites.join("validation"), suites.join("paper"));
        let cfg = recipe(&base.join("cfg"), &extra);
        let runs: Vec<_> = ["a", "b"]
            .iter()
            .map(|n| {
                let args = TrainArgs { seed: Some(11), episodes: Some(4), ..TrainArgs::of(cfg.clone(), base.join(n)) };
                train(&args, false).unwrap();
                run_files(&args.out)
            })
            .collect();
        assert!(
            runs[0].contains_key("checkpoint/native_actor.f32") && runs[0].contains_key("actors/actor-000004.onnx"),
            "{:?}",
            runs[0].keys()
        );
        assert_eq!(runs[0].keys().collect::<Vec<_>>(), runs[1].keys().collect::<Vec<_>>());
        for (k, v) in &runs[0] {
            assert!(v == &runs[1][k], "{k} differs between two runs of one recipe, seed and thread count");
        }
        let _ = std::fs::remove_dir_all(base);
    }

    #[test]
    fn a_run_keeps_its_config_and_a_resume_refuses_a_changed_fixed_key_by_name() {
        let (args, base) = one_episode("cfg-resume", 3);
        let st = train(&args, false).unwrap();
        assert_eq!((st.episodes, st.config.run.seed, st.terrain.as_str()), (1, 3, "straight"));
        let kept = run_config(&args.out).unwrap().expect("the run keeps its config");
        assert_eq!((kept.run.seed, kept.episodes, kept.run.terrain.as_str()), (3, 1, "straight"));
        let e = train(&TrainArgs { sets: vec!["learner.gamma=0.99".into()], ..resumed(&args, 2) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("key learner.gamma differs: was 0.998, now 0.99"), "{e:#}");
        let e = train(&TrainArgs { seed: Some(4), ..resumed(&args, 2) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("key run.seed differs: was 3, now 4"), "{e:#}");
        // What a run may change, it does; without --config the run's own file is read.
        let st = train(
            &TrainArgs {
                sets: vec!["tuning.tau=0.004".into(), "schedule.mirror_prob=0.5".into()],
                ..resumed(&args, 2)
            },
            false,
        )
        .unwrap();
        assert_eq!((st.episodes, st.config.tuning.tau, st.config.schedule.mirror_prob), (2, 0.004, 0.5));
        let st = train(&TrainArgs { config: None, ..resumed(&args, 3) }, false).unwrap();
        assert_eq!(
            (st.episodes, st.config.tuning.tau),
            (3, 0.004),
            "the run's own config holds the last resume's tuning"
        );
        let e = train(&args, false).unwrap_err();
        assert!(format!("{e:#}").contains("pass --resume"), "{e:#}");
        let e = train(&TrainArgs { config: None, ..TrainArgs::of("x", base.join("new")) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("a new run needs its recipe"), "{e:#}");
        let _ = std::fs::remove_dir_all(base);
    }

    #[test]
    fn a_run_folder_of_another_format_is_refused_by_name_not_translated() {
        let (args, base) = one_episode("format", 5);
        train(&args, false).unwrap();
        // What every checkpoint before the format version held: no key.
        let state = checkpoint::find(&args.out).unwrap().join(checkpoint::STATE_JSON);
        let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("format_version");
        std::fs::write(&state, v.to_string()).unwrap();
        let want =
            format!("{} was written by format 1; this build reads format 2: start a new run", args.out.display());
        let e = train(&TrainArgs { config: None, ..resumed(&args, 2) }, false).unwrap_err();
        assert_eq!(format!("{e:#}"), want);
        assert_eq!(format!("{:#}", run_config(&args.out).unwrap_err()), want, "sttw select and export refuse it too");
        let _ = std::fs::remove_dir_all(base);
    }
}
