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
use crate::train_config::{SelectConfig, TrainConfig, GENERATED_DIFFICULTY, RUN_CONFIG_FILE};
use crate::{build_learner, Learner, NetSpec, TrainError, TrainState, Trainer};
use std::path::{Path, PathBuf};
use sttw_core::control::LaneKeeper;
use sttw_core::dynamics::BikeState;
use sttw_core::env::{Env, EnvParams, RewardKind, Scenario, Termination};
use sttw_core::eval::{parse_index, INDEX_FILE, MAX_INDEX_BYTES};
use sttw_core::planning::{plan_baseline, Planner, PlannerParams};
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
    if trainer.state.config.schedule.actor_snapshot_every_episodes > 0 {
        check_select_splits(&trainer.state.config.select)?;
    }
    write_run_config(&req.dir, &trainer.state.config)?;
    add_arenas(&mut trainer, terrain, note)?;
    Ok(trainer)
}

/// Refuses, by key and path, a split of the selection rule (`select.suite`,
/// `select.also`, `select.gate`; paths as `sttw select` reads them, from
/// where the command runs) whose index or runway files are missing or
/// malformed, or a `test` split where one chooses.
pub fn check_select_splits(rule: &SelectConfig) -> Result<(), TrainError> {
    for (key, path) in rule.splits() {
        let bad = |message: String| TrainError::Split { key: key.clone(), path: path.to_string(), message };
        let dir = Path::new(path);
        let index_path = dir.join(INDEX_FILE);
        let text = read_small(&index_path, MAX_INDEX_BYTES)
            .map_err(|e| bad(format!("{}: {e} (a split directory holds {INDEX_FILE})", index_path.display())))?;
        let index = parse_index(&text, &index_path.display().to_string()).map_err(|e| bad(e.to_string()))?;
        if index.split == "test" && key != "select.gate" {
            return Err(bad("a test split only reports; it never chooses".into()));
        }
        if let Some(r) = index.runways.iter().find(|r| !dir.join(&r.file).is_file()) {
            return Err(bad(format!("runway file {} is missing", dir.join(&r.file).display())));
        }
    }
    Ok(())
}

/// A file's text, refusing one larger than `max_bytes`.
fn read_small(path: &Path, max_bytes: u64) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if meta.len() > max_bytes {
        return Err(format!("{} bytes; at most {max_bytes} are read", meta.len()));
    }
    std::fs::read_to_string(path).map_err(|e| e.to_string())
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
    // Demonstrations asked for where the teacher cannot give one: refused
    // before any training (on the generated runways, those it does not
    // finish simply get none, and the note above names its end on each).
    if sched.demo_episode_prob > 0.0 && main_demo.is_none() {
        let pool = baseline_start_pool(&mut main_env, &pool_params)?;
        let plan = plan_baseline(Planner::PolygonDecomposition, main_env.terrain(), &PlannerParams::default());
        return Err(TrainError::Teacher {
            prob: sched.demo_episode_prob,
            teacher: Planner::PolygonDecomposition.as_str().to_string(),
            terrain: main_env.terrain().name().to_string(),
            end: pool.baseline_end.as_str().to_string(),
            distance_m: pool.baseline_distance_m,
            plan: match plan.result {
                Ok(_) => String::new(),
                Err(e) => format!("; its planner found no path: {e}"),
            },
        });
    }
    trainer.set_main_starts(main_pool);
    if let Some(d) = main_demo {
        trainer.set_demonstrator(0, d);
    }
    let mut gated = 0;
    for i in 0..sched.generated_terrains {
        let (seed, difficulty) =
            generated_terrain_seed(i, sched.generated_terrains, sched.generated_terrain_max_difficulty);
        // The config's checks hold the version to one this build has.
        let params = GeneratorParams::of_version(sched.generator_version).unwrap_or_default();
        let (terrain, gates) = generate_counting_gates(&params, seed, difficulty);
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

    /// `open_run`'s error for the recipe `text` in a fresh run directory.
    fn refusal(name: &str, text: &str) -> (String, PathBuf) {
        let base = crate::tests::scratch(name);
        std::fs::create_dir_all(&base).unwrap();
        let recipe = base.join("r.toml");
        std::fs::write(&recipe, text).unwrap();
        let dir = base.join("run");
        let req = RunRequest { dir: dir.clone(), config: Some(recipe), sets: Vec::new(), resume: false, threads: 1 };
        let builtin = |name: &str| sttw_core::terrain::builtin(name).map_err(|e| e.to_string());
        let e = open_run(&req, &builtin, &mut |_| {}).err().map(|e| e.to_string()).unwrap_or_default();
        (e, dir)
    }

    #[test]
    fn a_recipe_key_the_trainer_does_not_know_is_refused_by_name_before_the_run_starts() {
        let (e, dir) = refusal("setup-unknown-key", "episodes = 1\n[schedule]\nteacher = \"ryou\"\n");
        assert!(e.contains("unknown key schedule.teacher"), "{e}");
        assert!(!dir.exists(), "nothing written: {}", dir.display());
        let (e, _) = refusal("setup-generator-version", "episodes = 1\n[schedule]\ngenerator_version = 9\n");
        assert!(e.contains("schedule.generator_version = 9"), "{e}");
    }

    #[test]
    fn demonstrations_on_a_terrain_the_teacher_does_not_finish_are_refused_before_training() {
        // The straight road with a 0.4 m post in its middle at 40 m: the
        // gaps beside it (0.3 m) are narrower than any bike passes, so the
        // teacher cannot finish (test 3 was tried first, but the start
        // pool's Ryou, with its own pure-pursuit tuning, finishes it where
        // Table 2's does not; a wall across the road is refused by the
        // terrain's own check that the finish can be reached).
        let posted = |name: &str| -> Result<Terrain, String> {
            let text = sttw_core::terrain::builtin("straight").map_err(|e| e.to_string())?.to_json();
            let mut v: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
            v["name"] = name.into();
            v["obstacles"] = serde_json::json!([
                {"polygon_m": [[40.0, -0.2], [40.4, -0.2], [40.4, 0.2], [40.0, 0.2]], "height_m": 1.0, "occludes": false}
            ]);
            Terrain::from_json(&v.to_string()).map_err(|e| e.to_string())
        };
        let base = crate::tests::scratch("setup-teacher");
        std::fs::create_dir_all(&base).unwrap();
        let ask = |terrain: &str, tag: &str| {
            let recipe = base.join(format!("{tag}.toml"));
            let text = format!("episodes = 1\n[run]\nterrain = \"{terrain}\"\n[schedule]\ndemo_episode_prob = 0.5\n");
            std::fs::write(&recipe, text).unwrap();
            let dir = base.join(tag);
            let req =
                RunRequest { dir: dir.clone(), config: Some(recipe), sets: Vec::new(), resume: false, threads: 1 };
            let load = |name: &str| {
                if name == "posted" {
                    posted(name)
                } else {
                    sttw_core::terrain::builtin(name).map_err(|e| e.to_string())
                }
            };
            (open_run(&req, &load, &mut |_| {}).err().map(|e| e.to_string()).unwrap_or_default(), dir)
        };
        let (e, dir) = ask("posted", "posted");
        assert!(
            e.starts_with(
                "schedule.demo_episode_prob = 0.5: the teacher (ryou) does not finish the main terrain `posted`"
            ),
            "{e}"
        );
        assert!(!dir.join("checkpoint").exists(), "no training happened");
        // Where the teacher finishes, the same ask is fine.
        let (e, _) = ask("straight", "straight");
        assert_eq!(e, "", "ryou finishes the straight");
        let _ = std::fs::remove_dir_all(base);
    }

    #[test]
    fn a_selection_split_that_is_missing_is_refused_by_key_before_a_run_that_keeps_snapshots() {
        let snap = "episodes = 1\n[run]\nterrain = \"straight\"\n[schedule]\nactor_snapshot_every_episodes = 1\n";
        let (e, dir) = refusal("setup-split-missing", &format!("{snap}[select]\nsuite = \"nowhere\"\ngate = \"\"\n"));
        assert!(e.starts_with("select.suite `nowhere`: nowhere/suite.json: "), "{e}");
        assert!(!dir.join("checkpoint").exists() && !dir.join(RUN_CONFIG_FILE).exists(), "refused before the run");
        // A split whose index lists a runway file that is not there.
        let split = crate::tests::scratch("setup-split-file");
        std::fs::create_dir_all(&split).unwrap();
        let index = r#"{"format_version": 1, "split": "handmade", "purpose": "", "runways": [{"file": "gone.json", "source": {"kind": "builtin", "name": "straight"}, "baselines": {}}]}"#;
        std::fs::write(split.join("suite.json"), index).unwrap();
        let text = format!("{snap}[select]\nsuite = {:?}\nalso = [{:?}]\ngate = \"\"\n", split, split);
        let (e, _) = refusal("setup-split-also", &text);
        assert!(e.starts_with("select.suite `") && e.contains("gone.json is missing"), "{e}");
        // A test split never chooses.
        let test_index = index.replace("\"handmade\"", "\"test\"");
        std::fs::write(split.join("suite.json"), test_index).unwrap();
        std::fs::write(split.join("gone.json"), "{}").unwrap();
        let (e, _) = refusal("setup-split-test", &text);
        assert!(e.contains("a test split only reports"), "{e}");
        // Without snapshots there is nothing to select from: no split is read.
        let (e, _) = refusal(
            "setup-split-unused",
            "episodes = 1\n[run]\nterrain = \"straight\"\n[select]\nsuite = \"nowhere\"\n",
        );
        assert_eq!(e, "");
        let _ = std::fs::remove_dir_all(split);
    }
}
