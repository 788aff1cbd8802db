//! A training run from its recipe: everything between "train this config
//! in that directory" and the loop. A new run, or the resumption of one
//! (refusing a changed fixed key by name, and a checkpoint of another
//! format by the run's name); the learner; the config the run goes on with,
//! kept in its directory; and the terrains it trains on, each with its
//! start pool and demonstrator, the generated runways rebuilt identically
//! on every resume. The command line parses its arguments, calls
//! [`open_run`] and shows the loop's progress.

use crate::checkpoint;
use crate::start_states::{baseline_start_pool, StartPoolParams};
use crate::train_config::{TrainConfig, GENERATED_DIFFICULTY, RUN_CONFIG_FILE};
use crate::{build_learner, Learner, NetSpec, TrainError, TrainState, Trainer};
use std::path::{Path, PathBuf};
use sttw_core::control::LaneKeeper;
use sttw_core::dynamics::BikeState;
use sttw_core::env::{Env, EnvParams, RewardKind, Scenario, Termination};
use sttw_core::terrain::generator::{generate_counting_gates, GeneratorParams};
use sttw_core::terrain::Terrain;

/// What a training session is asked to do (the command line's arguments).
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The run directory: logs, checkpoints, the config it runs with.
    pub dir: PathBuf,
    /// The recipe file. A resumed run may leave it out: its own config
    /// (the checkpoint's) is used.
    pub config: Option<PathBuf>,
    /// `section.key=value` assignments applied to the recipe, in order.
    pub sets: Vec<String>,
    /// Continue the run in `dir` from its checkpoint (a run with none yet
    /// starts afresh, so a run killed before its first checkpoint resumes).
    pub resume: bool,
    /// Threads one update may use ([`crate::Learner::set_threads`]; the
    /// result is the same bit for bit).
    pub threads: usize,
}

/// Reads the terrain `run.terrain` names (a built-in name or a terrain
/// file): the caller's, which knows where and how files may be read.
pub type TerrainLoader<'a> = &'a dyn Fn(&str) -> Result<Terrain, String>;

/// Seed and difficulty of generated training terrain `index` (of `count`):
/// difficulties spread evenly from [`GENERATED_DIFFICULTY`]'s low end to
/// `max_difficulty`, seeds far from the ones `sttw terrain gen` users pick
/// by hand (and from the benchmark's, `suites/`).
pub fn generated_terrain_seed(index: u32, count: u32, max_difficulty: f64) -> (u64, f64) {
    const SEED_BASE: u64 = 1_000_000;
    let (lo, hi) = (GENERATED_DIFFICULTY.0, max_difficulty);
    let d = if count <= 1 { lo } else { lo + (hi - lo) * index as f64 / (count - 1) as f64 };
    (SEED_BASE + index as u64, d)
}

/// Opens the run `req` asks for, ready to [`Trainer::run`] to its config's
/// `episodes`: a fresh run of the recipe, or the run in `req.dir` resumed
/// with the recipe's (or its own) budget, tuning, schedule and selection
/// rule. Writes the config it goes on with into the directory
/// ([`RUN_CONFIG_FILE`]). `note` receives what the set-up reports (the
/// resumed position, each start pool), a line at a time.
pub fn open_run(
    req: &RunRequest,
    load_terrain: TerrainLoader,
    note: &mut dyn FnMut(&str),
) -> Result<Trainer<Box<dyn Learner>>, TrainError> {
    let dir = req.dir.display().to_string();
    let (mut trainer, terrain) = match (req.resume, checkpoint::find(&req.dir)) {
        (true, Some(ck)) => {
            let state = checkpoint::read_state(&ck)?;
            let was = &state.config;
            let cfg = match &req.config {
                Some(path) => TrainConfig::load(path, &req.sets)?,
                None => was.with_sets(&req.dir.join(RUN_CONFIG_FILE).display().to_string(), &req.sets)?,
            };
            let terrain = read_terrain(load_terrain, &cfg.run.terrain)?;
            if state.terrain != terrain.name() {
                return Err(TrainError::TerrainChanged {
                    dir,
                    was: state.terrain.clone(),
                    key: cfg.run.terrain.clone(),
                    now: terrain.name().to_string(),
                });
            }
            cfg.check_resume(was).map_err(|reason| TrainError::Resume { dir: dir.clone(), reason })?;
            let env = env_for(terrain.clone(), was.run.reward)?;
            let mut learner = build_learner(was, state.net)?;
            learner.set_threads(req.threads);
            let mut t = Trainer::resume(learner, env, &req.dir)?;
            t.go_on_with(cfg)?;
            note(&format!(
                "resuming {dir} at episode {} ({} steps, {} updates, {} transitions in replay)",
                t.state.episodes,
                t.state.total_steps,
                t.state.updates,
                t.replay_len()
            ));
            (t, terrain)
        }
        (false, Some(_)) => return Err(TrainError::RunExists { dir }),
        (_, None) => {
            let Some(path) = &req.config else {
                return Err(TrainError::NoRecipe);
            };
            let cfg = TrainConfig::load(path, &req.sets)?;
            let terrain = read_terrain(load_terrain, &cfg.run.terrain)?;
            let mut learner = build_learner(&cfg, NetSpec::default())?;
            learner.set_threads(req.threads);
            let env = env_for(terrain.clone(), cfg.run.reward)?;
            let state = TrainState::new(cfg, NetSpec::default(), terrain.name());
            (Trainer::new(learner, env, state, &req.dir)?, terrain)
        }
    };
    write_run_config(&req.dir, &trainer.state.config)?;
    add_arenas(&mut trainer, terrain, note)?;
    Ok(trainer)
}

/// The config the run in `dir` goes on with (its [`RUN_CONFIG_FILE`]), if
/// it keeps one; a run whose checkpoint another format wrote is refused by
/// name.
pub fn run_config(dir: &Path) -> Result<Option<TrainConfig>, TrainError> {
    if let Some(ck) = checkpoint::find(dir) {
        checkpoint::read_state(&ck)?;
    }
    let path = dir.join(RUN_CONFIG_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    Ok(Some(TrainConfig::load(&path, &[])?))
}

/// Episodes finished by the run in `dir` as of its checkpoint (0: none, or
/// none this build reads).
pub fn episodes_done(dir: &Path) -> u64 {
    checkpoint::find(dir).and_then(|ck| checkpoint::read_state(&ck).ok()).map(|s| s.episodes).unwrap_or(0)
}

fn read_terrain(load: TerrainLoader, name: &str) -> Result<Terrain, TrainError> {
    load(name).map_err(|message| TrainError::Terrain { name: name.into(), message })
}

fn env_for(terrain: Terrain, reward: RewardKind) -> Result<Env, TrainError> {
    Ok(Env::new(terrain, EnvParams { reward, ..EnvParams::default() }, Scenario::None)?)
}

/// Writes the config a run goes on with into its directory (atomically:
/// a killed write leaves the old file).
fn write_run_config(dir: &Path, cfg: &TrainConfig) -> Result<(), TrainError> {
    let tmp = dir.join(format!("{RUN_CONFIG_FILE}.tmp"));
    let text = format!(
        "# The config this run goes on with (sttw train writes it at every start and resume).\n{}",
        cfg.to_toml()
    );
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, dir.join(RUN_CONFIG_FILE))?;
    Ok(())
}

/// Start pools (for exploring starts), demonstrators, and the generated
/// terrains the schedule asks for, rebuilt identically on every resume.
fn add_arenas(
    trainer: &mut Trainer<Box<dyn Learner>>,
    main_terrain: Terrain,
    note: &mut dyn FnMut(&str),
) -> Result<(), TrainError> {
    let sched = trainer.state.config.schedule;
    let reward = trainer.state.config.run.reward;
    let pool_params = StartPoolParams::default();
    // The start states, and the baseline where it finishes and
    // demonstrations are asked for.
    let mut pool_for = |env: &mut Env| -> Result<(Vec<BikeState>, Option<LaneKeeper>), TrainError> {
        if sched.explore_start_prob <= 0.0 && sched.demo_episode_prob <= 0.0 {
            return Ok((Vec::new(), None));
        }
        let pool = baseline_start_pool(env, &pool_params)?;
        note(&format!(
            "  start pool on {}: {} states (baseline {} at {:.1} m)",
            env.terrain().name(),
            pool.states.len(),
            pool.baseline_end.as_str(),
            pool.baseline_distance_m
        ));
        let demonstrator =
            (sched.demo_episode_prob > 0.0 && pool.baseline_end == Termination::Finished).then_some(pool.controller);
        let states = if sched.explore_start_prob > 0.0 { pool.states } else { Vec::new() };
        Ok((states, demonstrator))
    };
    let mut main_env = env_for(main_terrain, reward)?;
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
        let mut env = env_for(terrain, reward)?;
        let (pool, demo) = pool_for(&mut env)?;
        trainer.add_arena(env, pool);
        trainer.set_gates(trainer.arenas() - 1, gates);
        gated += usize::from(gates > 0);
        if let Some(d) = demo {
            trainer.set_demonstrator(trainer.arenas() - 1, d);
        }
    }
    if sched.generated_terrain_gate_prob > 0.0 {
        note(&format!(
            "  {gated} of {} generated terrains have a gate; {:.0} % of generated draws keep to them",
            sched.generated_terrains,
            100.0 * sched.generated_terrain_gate_prob
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_run_needs_a_recipe_and_a_readable_terrain() {
        let dir = crate::tests::scratch("setup-refusals");
        let builtin = |name: &str| sttw_core::terrain::builtin(name).map_err(|e| e.to_string());
        let req = RunRequest { dir: dir.clone(), config: None, sets: Vec::new(), resume: false, threads: 1 };
        let e = open_run(&req, &builtin, &mut |_| {}).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("a new run needs its recipe"), "{e}");
        std::fs::create_dir_all(&dir).unwrap();
        let recipe = dir.join("r.toml");
        std::fs::write(&recipe, "episodes = 1\n[run]\nterrain = \"nowhere\"\n").unwrap();
        let req = RunRequest { config: Some(recipe), ..req };
        let e = open_run(&req, &builtin, &mut |_| {}).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.starts_with("run.terrain `nowhere`:"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
