//! `sttw train --config experiments/NAME.toml --out runs/NAME`: a training
//! run from a recipe file ([`TrainConfig`], docs/training.md), with a
//! progress bar, CSV logs, periodic deterministic evaluation and atomic
//! checkpoints; `--resume` continues a killed run, refusing a change to a
//! key the run cannot change ("key learner.gamma differs: was …, now …").

use super::terrain_arg::load_terrain;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;
use sttw_core::control::LaneKeeper;
use sttw_core::env::{Env, EnvParams, RewardKind, Scenario, Termination};
use sttw_core::terrain::generator::{generate_counting_gates, GeneratorParams};
use sttw_train::checkpoint;
use sttw_train::config::generated_terrain_seed;
use sttw_train::onnx_import::actor_from_onnx;
use sttw_train::{
    baseline_start_pool, build_learner, Learner, NetSpec, StartPoolParams, TrainConfig, TrainState, Trainer,
    RUN_CONFIG_FILE,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeviceArg {
    Cpu,
    Cuda,
}

#[derive(Debug, Clone, clap::Args)]
pub struct TrainArgs {
    /// The recipe: a TOML file (experiments/*.toml; docs/training.md lists
    /// every key). With --resume it may be left out: the run's own
    /// config.toml is used.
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
    /// The recipe's episodes (the budget, resumed episodes included), replaced.
    #[arg(long)]
    pub episodes: Option<u64>,
    #[arg(long, value_enum, default_value = "cpu")]
    pub device: DeviceArg,
    /// libtorch intra-op threads (1 when the CPU is shared: OpenMP spins).
    #[arg(long, default_value_t = 1)]
    pub threads: i32,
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
            device: DeviceArg::Cpu,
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
}

/// The config a run in `dir` started (or last resumed) with, if it keeps
/// one (runs from before config files do not).
pub fn run_config(dir: &Path) -> Result<Option<TrainConfig>> {
    let path = dir.join(RUN_CONFIG_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    Ok(Some(TrainConfig::load(&path, &[])?))
}

/// Writes the config a run goes on with into its directory (atomically:
/// a killed write leaves the old file).
fn write_run_config(dir: &Path, cfg: &TrainConfig) -> Result<()> {
    let tmp = dir.join(format!("{RUN_CONFIG_FILE}.tmp"));
    let text = format!(
        "# The config this run goes on with (sttw train writes it at every start and resume).\n{}",
        cfg.to_toml()
    );
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, dir.join(RUN_CONFIG_FILE))
        .with_context(|| format!("writing {}", dir.join(RUN_CONFIG_FILE).display()))?;
    Ok(())
}

pub fn run(args: &TrainArgs) -> Result<()> {
    train(args, true).map(|_| ())
}

/// Trains as `args` say (fresh or resumed), with a progress bar when
/// `show_progress` and stderr is a terminal; returns the final state.
pub fn train(args: &TrainArgs, show_progress: bool) -> Result<TrainState> {
    tch::set_num_threads(args.threads.max(1));
    let device = match args.device {
        DeviceArg::Cpu => tch::Device::Cpu,
        DeviceArg::Cuda => {
            if !tch::Cuda::is_available() {
                bail!("--device cuda: libtorch sees no CUDA device");
            }
            tch::Device::Cuda(0)
        }
    };
    let sets = args.assignments();
    let existing = checkpoint::find(&args.out);
    let (mut trainer, cfg) = match (args.resume, existing) {
        (true, Some(ck)) => {
            let state = checkpoint::read_state(&ck)?;
            // What the run was: its own config file, else (a run from
            // before config files) what its state records.
            let kept = run_config(&args.out)?;
            let has_init = kept.is_some();
            let mut was = kept.unwrap_or_else(|| TrainConfig::from_state(&state));
            let mut cfg = match &args.config {
                Some(path) => TrainConfig::load(path, &sets)?,
                None => {
                    let text = was.to_toml();
                    TrainConfig::parse(&text, &args.out.join(RUN_CONFIG_FILE).display().to_string(), &sets)?
                }
            };
            let terrain = load_terrain(&cfg.run.terrain)?;
            if state.terrain != terrain.name() {
                bail!(
                    "resuming {}: the run trains on `{}`, and run.terrain `{}` is `{}`",
                    args.out.display(),
                    state.terrain,
                    cfg.run.terrain,
                    terrain.name()
                );
            }
            if !has_init {
                // A run from before config files: its state knows the
                // terrain's name, not the file it was read from, nor how
                // the run started (its seeded share is its state's).
                was.run.terrain = cfg.run.terrain.clone();
                cfg.init.seed_replay_share = state.config.foreign_share;
            }
            cfg.check_resume(&was, has_init).with_context(|| format!("resuming {}", args.out.display()))?;
            let env = env_for(terrain, state.reward)?;
            let learner = build_learner(state.algo, state.config, state.algo_config, state.net, device);
            let mut t = Trainer::resume(learner, env, &args.out)?;
            // The keys a run may change: tuning and schedule.
            // (The replay is resized below, by the trainer.)
            let before = t.state.config;
            t.state.config = sttw_train::Td3Config {
                replay_capacity: before.replay_capacity,
                foreign_share: before.foreign_share,
                ..cfg.td3_config()
            };
            t.state.schedule = cfg.schedule;
            let capacity = cfg.tuning.replay_capacity;
            t.state.config.validate()?;
            t.state.schedule.validate()?;
            if capacity != t.state.config.replay_capacity {
                t.set_replay_capacity(capacity);
            }
            t.learner.set_tau(t.state.config.tau);
            t.learner.set_actor_lr(t.state.config.actor_lr);
            t.learner.set_bc_alpha(t.state.config.bc_alpha);
            eprintln!(
                "resuming {} at episode {} ({} steps, {} updates, {} transitions in replay{})",
                args.out.display(),
                t.state.episodes,
                t.state.total_steps,
                t.state.updates,
                t.replay_len(),
                match t.foreign_len() {
                    0 => String::new(),
                    n => format!(", {n} seeded held apart"),
                }
            );
            (t, cfg)
        }
        (false, Some(_)) => bail!("{} already holds a run; pass --resume to continue it", args.out.display()),
        (_, None) => {
            let Some(path) = &args.config else {
                bail!("--config: a new run needs its recipe (e.g. experiments/paper.toml)");
            };
            let cfg = TrainConfig::load(path, &sets)?;
            let terrain = load_terrain(&cfg.run.terrain)?;
            let td3 = cfg.td3_config();
            tch::manual_seed(cfg.run.seed as i64);
            let mut state = TrainState::new(td3, NetSpec::default(), cfg.schedule, cfg.run.seed, terrain.name());
            state.algo = cfg.run.algo;
            state.reward = cfg.run.reward;
            state.algo_config = cfg.learner.algo;
            let mut learner = build_learner(state.algo, td3, state.algo_config, NetSpec::default(), device);
            if let Some(path) = &cfg.init.actor {
                learner.init_actor(&read_exported_actor("init.actor", path)?)?;
                state.init_actor = Some(describe_init_actor(path));
                eprintln!(
                    "starting from the actor of {}; actor held for {} updates",
                    path.display(),
                    cfg.schedule.actor_frozen_updates
                );
            }
            // Held apart, the seeded transitions need not fit in the ring.
            let room = if td3.foreign_share > 0.0 { usize::MAX } else { td3.replay_capacity };
            let (names, seeds): (Vec<String>, Vec<_>) =
                read_seed_replays(&cfg.init.seed_replays, room)?.into_iter().unzip();
            state.seed_replay = names;
            let env = env_for(terrain, state.reward)?;
            let mut t = Trainer::new(learner, env, state, &args.out)?;
            if !seeds.is_empty() {
                t.seed_replay(&seeds);
                for what in &t.state.seed_replay {
                    eprintln!("replay seeded with {what}");
                }
                if td3.foreign_share > 0.0 {
                    eprintln!(
                        "{} seeded transitions held apart, drawn as {} of each mini-batch",
                        t.foreign_len(),
                        td3.foreign_share
                    );
                }
            }
            (t, cfg)
        }
    };
    write_run_config(&args.out, &cfg)?;

    add_arenas(&mut trainer)?;

    let interactive = show_progress && std::io::stderr().is_terminal();
    let bar = if interactive { ProgressBar::new(cfg.episodes) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} ep | {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(trainer.state.episodes);
    let t0 = Instant::now();
    let steps0 = trainer.state.total_steps;
    // The update shares are of this session (a resumed run's earlier
    // sessions ran before the counters existed, or on another machine).
    let (wall0, update0, learner0) =
        (trainer.state.wall_time_s, trainer.state.update_wall_s, trainer.state.learner_update_wall_s);
    let mut last_eval = String::from("-");
    trainer.run(cfg.episodes, &mut |rec, eval, st| {
        let sps = (st.total_steps - steps0) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        if let Some(e) = eval {
            last_eval = format!("{:.1} m {}", e.max_distance_m, e.termination.as_str());
        }
        let msg = format!(
            "{sps:.0} steps/s | avg30 return {:.1} | avg30 max dist {:.1} m | eval {last_eval} | noise {:.3} N m",
            st.avg_return(),
            st.avg_max_distance_m(),
            rec.noise_std_nm
        );
        bar.set_position(st.episodes);
        bar.set_message(msg.clone());
        if show_progress && !interactive && (st.episodes.is_multiple_of(10) || eval.is_some()) {
            println!(
                "ep {} | steps {} | updates {} | {:.0} s, {:.0}% in updates ({:.0}% in libtorch's) | {msg} | first pass {:?}",
                st.episodes,
                st.total_steps,
                st.updates,
                st.wall_time_s,
                100.0 * (st.update_wall_s - update0) / (st.wall_time_s - wall0).max(1e-9),
                100.0 * (st.learner_update_wall_s - learner0) / (st.wall_time_s - wall0).max(1e-9),
                st.first_pass_episode
            );
        }
    })?;
    bar.finish();
    let st = &trainer.state;
    eprintln!(
        "done: {} episodes, {} steps, {} updates, {:.0} s; avg30 max distance {:.1} m; first full pass: {}",
        st.episodes,
        st.total_steps,
        st.updates,
        st.wall_time_s,
        st.avg_max_distance_m(),
        st.first_pass_episode.map(|e| format!("episode {e}")).unwrap_or_else(|| "not yet".into())
    );
    Ok(trainer.state.clone())
}

/// The actor of an exported ONNX file of this build's net, for the
/// command-line `flag` that named it (in its errors).
fn read_exported_actor(flag: &str, path: &std::path::Path) -> Result<sttw_train::ActorWeights> {
    let bytes = std::fs::read(path).with_context(|| format!("{flag}: reading {}", path.display()))?;
    actor_from_onnx(&bytes, NetSpec::default()).with_context(|| format!("{flag} {}", path.display()))
}

/// The initial actor's path and, from the metadata `sttw export` writes
/// beside it, what it is.
fn describe_init_actor(path: &std::path::Path) -> String {
    let meta = std::fs::read_to_string(path.with_extension("json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    match meta {
        Some(m) => format!(
            "{} ({} episode {}, seed {})",
            path.display(),
            m.get("algo").and_then(|v| v.as_str()).unwrap_or("?"),
            m.get("episodes").map(|v| v.to_string()).unwrap_or_else(|| "?".into()),
            m.get("seed").map(|v| v.to_string()).unwrap_or_else(|| "?".into())
        ),
        None => path.display().to_string(),
    }
}

fn env_for(terrain: sttw_core::terrain::Terrain, reward: RewardKind) -> Result<Env> {
    Env::new(terrain, EnvParams { reward, ..EnvParams::default() }, Scenario::None)
        .context("setting up the environment")
}

/// Reads `init.seed_replays`'s files (a run or checkpoint directory means its
/// replay.bin), each named with its transition count, refusing a set that
/// does not fit in `capacity` (the oldest would be overwritten unseen).
fn read_seed_replays(paths: &[PathBuf], capacity: usize) -> Result<Vec<(String, sttw_train::ReplayBuffer)>> {
    let mut out = Vec::new();
    let mut total = 0usize;
    for path in paths {
        // A run's directory means its newest checkpoint's.
        let file = match (path.is_dir(), checkpoint::find(path)) {
            (true, Some(ck)) if !path.join(checkpoint::REPLAY_BIN).is_file() => ck.join(checkpoint::REPLAY_BIN),
            (true, _) => path.join(checkpoint::REPLAY_BIN),
            (false, _) => path.clone(),
        };
        let f = std::fs::File::open(&file).with_context(|| format!("init.seed_replays {}", file.display()))?;
        let buffer = sttw_train::ReplayBuffer::read_from(&mut std::io::BufReader::new(f))
            .with_context(|| format!("init.seed_replays {}", file.display()))?;
        total += buffer.len();
        out.push((format!("{} ({} transitions)", file.display(), buffer.len()), buffer));
    }
    if total > capacity {
        bail!(
            "init.seed_replays: {total} transitions do not fit in a replay of {capacity}; raise tuning.replay_capacity"
        );
    }
    Ok(out)
}

/// Episodes finished by the run in `dir` as of its checkpoint (0: none).
pub fn episodes_done(dir: &std::path::Path) -> u64 {
    checkpoint::find(dir).and_then(|ck| checkpoint::read_state(&ck).ok()).map(|s| s.episodes).unwrap_or(0)
}

/// Start pools (for exploring starts) and the generated terrains the
/// schedule asks for, rebuilt identically on every resume.
fn add_arenas(trainer: &mut Trainer<Box<dyn Learner>>) -> Result<()> {
    let sched = trainer.state.schedule;
    let pool_params = StartPoolParams::default();
    let main_terrain = load_terrain(&trainer.state.terrain)?;
    // The start states, and the baseline where it finishes and
    // demonstrations are asked for.
    type Pool = (Vec<sttw_core::dynamics::BikeState>, Option<LaneKeeper>);
    let pool_for = |env: &mut Env| -> Result<Pool> {
        if sched.explore_start_prob <= 0.0 && sched.demo_episode_prob <= 0.0 {
            return Ok((Vec::new(), None));
        }
        let pool = baseline_start_pool(env, &pool_params)?;
        eprintln!(
            "  start pool on {}: {} states (baseline {} at {:.1} m)",
            env.terrain().name(),
            pool.states.len(),
            pool.baseline_end.as_str(),
            pool.baseline_distance_m
        );
        let demonstrator =
            (sched.demo_episode_prob > 0.0 && pool.baseline_end == Termination::Finished).then_some(pool.controller);
        let states = if sched.explore_start_prob > 0.0 { pool.states } else { Vec::new() };
        Ok((states, demonstrator))
    };
    let mut main_env = env_for(main_terrain, trainer.state.reward)?;
    let (main_pool, main_demo) = pool_for(&mut main_env)?;
    trainer.set_main_starts(main_pool);
    if let Some(d) = main_demo {
        trainer.set_demonstrator(0, d);
    }
    let mut gated = 0;
    for i in 0..sched.generated_terrains {
        let (seed, difficulty) =
            generated_terrain_seed(i, sched.generated_terrains, sched.generated_terrain_max_difficulty);
        let (terrain, gates) = generate_counting_gates(&GeneratorParams::default(), seed, difficulty);
        let mut env = env_for(terrain, trainer.state.reward).with_context(|| format!("generated terrain {i}"))?;
        let (pool, demo) = pool_for(&mut env)?;
        trainer.add_arena(env, pool);
        trainer.set_gates(trainer.arenas() - 1, gates);
        gated += usize::from(gates > 0);
        if let Some(d) = demo {
            trainer.set_demonstrator(trainer.arenas() - 1, d);
        }
    }
    if sched.generated_terrain_gate_prob > 0.0 {
        eprintln!(
            "  {gated} of {} generated terrains have a gate; {:.0} % of generated draws keep to them",
            sched.generated_terrains,
            100.0 * sched.generated_terrain_gate_prob
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_train::ReplayBuffer;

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

    fn read(file: PathBuf) -> ReplayBuffer {
        ReplayBuffer::read_from(&mut std::io::BufReader::new(std::fs::File::open(file).unwrap())).unwrap()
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
        let cfg = recipe(&base.join("cfg"), extra);
        let runs: Vec<_> = ["a", "b"]
            .iter()
            .map(|n| {
                let args = TrainArgs { seed: Some(11), episodes: Some(4), ..TrainArgs::of(cfg.clone(), base.join(n)) };
                train(&args, false).unwrap();
                run_files(&args.out)
            })
            .collect();
        assert!(
            runs[0].contains_key("checkpoint/actor.ot") && runs[0].contains_key("actors/actor-000004.onnx"),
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
        assert_eq!((st.episodes, st.seed, st.terrain.as_str()), (1, 3, "straight"));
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
        assert_eq!((st.episodes, st.config.tau, st.schedule.mirror_prob), (2, 0.004, 0.5));
        let st = train(&TrainArgs { config: None, ..resumed(&args, 3) }, false).unwrap();
        assert_eq!((st.episodes, st.config.tau), (3, 0.004), "the kept config holds the last resume's tuning");
        let e = train(&args, false).unwrap_err();
        assert!(format!("{e:#}").contains("pass --resume"), "{e:#}");
        let e = train(&TrainArgs { config: None, ..TrainArgs::of("x", base.join("new")) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("a new run needs its recipe"), "{e:#}");
        let _ = std::fs::remove_dir_all(base);
    }

    #[test]
    fn a_run_from_before_config_files_resumes_from_its_state() {
        // Such a run has a checkpoint and no config.toml; its state.json has
        // the layout of every checkpoint before (the fixture is the
        // committed model's last checkpoint's, written by that build).
        let old: TrainState =
            serde_json::from_str(include_str!("../tests/fixtures/state-before-config-files.json")).unwrap();
        let c = TrainConfig::from_state(&old);
        assert_eq!(
            (
                c.tuning.tau,
                c.tuning.updates_per_step,
                c.tuning.bc_alpha,
                c.init.seed_replay_share,
                c.schedule.mirror_prob
            ),
            (0.005, 0.5, 0.1, 0.5, 0.5)
        );
        assert_eq!(c.td3_config(), old.config, "the config maps back onto the run's learner settings exactly");
        let (args, base) = one_episode("cfg-old", 5);
        train(&args, false).unwrap();
        std::fs::remove_file(args.out.join(RUN_CONFIG_FILE)).unwrap();
        let st = train(&TrainArgs { config: None, ..resumed(&args, 2) }, false).unwrap();
        assert_eq!(st.episodes, 2);
        assert!(args.out.join(RUN_CONFIG_FILE).is_file(), "a resumed run writes the config it goes on with");
        std::fs::remove_file(args.out.join(RUN_CONFIG_FILE)).unwrap();
        let e =
            train(&TrainArgs { sets: vec!["learner.batch_size=64".into()], ..resumed(&args, 3) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("key learner.batch_size differs: was 250, now 64"), "{e:#}");
        let _ = std::fs::remove_dir_all(base);
    }

    #[test]
    fn a_new_run_starts_from_other_runs_replays_and_refuses_them_past_capacity() {
        let (a, base_a) = one_episode("seed-a", 3);
        let (b, base_b) = one_episode("seed-b", 4);
        train(&TrainArgs { episodes: Some(6), ..a.clone() }, false).unwrap();
        train(&TrainArgs { episodes: Some(6), ..b.clone() }, false).unwrap();
        let (na, nb) = (
            read(checkpoint::find(&a.out).unwrap().join(checkpoint::REPLAY_BIN)).len(),
            read(checkpoint::find(&b.out).unwrap().join(checkpoint::REPLAY_BIN)).len(),
        );
        assert!(na > 0 && nb > 0 && na + nb > 260, "{na} + {nb}");
        // A checkpoint directory and a replay file alike.
        let b_file = checkpoint::find(&b.out).unwrap().join(checkpoint::REPLAY_BIN);
        let run = crate::scratch("seed-run");
        let init = format!("[init]\nseed_replays = [{:?}, {:?}]\n", checkpoint::find(&a.out).unwrap(), b_file);
        let cfg = recipe(&run.join("cfg"), &init);
        let st = train(&TrainArgs { seed: Some(5), ..TrainArgs::of(&cfg, run.join("run")) }, false).unwrap();
        assert_eq!(st.seed_replay.len(), 2);
        assert!(st.seed_replay[0].contains(&format!("({na} transitions)")), "{:?}", st.seed_replay);
        assert_eq!(
            read(checkpoint::find(&run.join("run")).unwrap().join(checkpoint::REPLAY_BIN)).len() as u64,
            (na + nb) as u64 + st.total_steps,
            "the seeded transitions and the run's own"
        );
        let e = train(
            &TrainArgs {
                sets: vec![format!("tuning.replay_capacity={}", na + nb - 1)],
                ..TrainArgs::of(&cfg, run.join("small"))
            },
            false,
        )
        .unwrap_err();
        assert!(format!("{e:#}").contains("do not fit"), "{e:#}");
        let e = train(
            &TrainArgs {
                sets: vec![format!("init.seed_replays=[{:?}]", run.join("nothing.bin"))],
                ..TrainArgs::of(&cfg, run.join("none"))
            },
            false,
        )
        .unwrap_err();
        assert!(format!("{e:#}").contains("nothing.bin"), "{e:#}");
        for d in [base_a, base_b, run] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn seeded_transitions_held_apart_stay_with_their_run_and_a_bad_share_is_refused() {
        let (a, base_a) = one_episode("share-a", 3);
        train(&TrainArgs { episodes: Some(6), ..a.clone() }, false).unwrap();
        let na = read(checkpoint::find(&a.out).unwrap().join(checkpoint::REPLAY_BIN)).len();
        let run = crate::scratch("share-run");
        // Apart from the ring, they need not fit in it.
        let cfg = recipe(
            &run.join("cfg"),
            &format!(
                "[init]\nseed_replays = [{:?}]\nseed_replay_share = 0.5\n[tuning]\nreplay_capacity = 250\n",
                a.out
            ),
        );
        let args = TrainArgs { seed: Some(5), ..TrainArgs::of(&cfg, run.join("run")) };
        let st = train(&args, false).unwrap();
        assert_eq!(st.config.foreign_share, 0.5);
        let ck = checkpoint::find(&args.out).unwrap();
        assert_eq!(read(ck.join(checkpoint::FOREIGN_BIN)).len(), na);
        assert_eq!(
            read(ck.join(checkpoint::REPLAY_BIN)).len() as u64,
            st.total_steps.min(250),
            "the ring holds the run's own only"
        );
        // Resumed, the run keeps them; without them it refuses to go on.
        let st = train(&resumed(&args, 2), false).unwrap();
        assert_eq!(st.config.foreign_share, 0.5);
        assert_eq!(read(checkpoint::find(&args.out).unwrap().join(checkpoint::FOREIGN_BIN)).len(), na);
        std::fs::remove_file(checkpoint::find(&args.out).unwrap().join(checkpoint::FOREIGN_BIN)).unwrap();
        let e = train(&resumed(&args, 3), false).unwrap_err();
        assert!(format!("{e:#}").contains("foreign.bin is missing"), "{e:#}");
        let e = train(
            &TrainArgs { sets: vec!["init.seed_replay_share=1.0".into()], ..TrainArgs::of(&cfg, run.join("bad")) },
            false,
        )
        .unwrap_err();
        assert!(format!("{e:#}").contains("init.seed_replay_share"), "{e:#}");
        for d in [base_a, run] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn a_run_starts_from_an_exported_actor() {
        let (src, base) = one_episode("init-src", 3);
        train(&src, false).unwrap();
        let actor = sttw_train::td3::load_actor(&checkpoint::find(&src.out).unwrap(), NetSpec::default()).unwrap();
        let onnx = base.join("actor.onnx");
        std::fs::write(&onnx, sttw_train::onnx_export::actor_to_onnx(&actor)).unwrap();
        // Held for every update of the run, it is still the run's actor at its end.
        let cfg = recipe(
            &base.join("cfg2"),
            &format!(
                "[init]\nactor = {:?}\n[learner]\nwarmup_steps = 0\n[schedule]\nactor_frozen_updates = 1000000\n",
                onnx
            ),
        );
        let st = train(&TrainArgs { seed: Some(6), ..TrainArgs::of(&cfg, base.join("held")) }, false).unwrap();
        assert!(st.init_actor.as_deref().is_some_and(|s| s.contains("actor.onnx")), "{:?}", st.init_actor);
        assert!(
            sttw_train::td3::load_actor(&checkpoint::find(&base.join("held")).unwrap(), NetSpec::default()).unwrap()
                == actor
        );
        let e = train(&TrainArgs { sets: vec!["run.algo=sac".into()], ..TrainArgs::of(&cfg, base.join("sac")) }, false)
            .unwrap_err();
        assert!(format!("{e:#}").contains("init.actor") && format!("{e:#}").contains("only a TD3 run"), "{e:#}");
        let _ = std::fs::remove_dir_all(base);
    }
}
