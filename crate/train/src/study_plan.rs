//! A study's grid (§5.4–5.6: algorithms, rewards, discount factors): its
//! arms (one recipe file each, `experiments/study-NAME/NN-arm.toml`, in
//! file-name order), the run of each arm × seed and where it lives, and
//! the study record the report reads. `sttw study` trains the grid one run
//! after another; `python -m sttw.study` runs the same trials on Ray Tune.
//! Both plan it here, so they train the same runs into the same folders.

use crate::train_config::TrainConfig;
use crate::TrainError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The studies, by the names `--name` takes.
pub const STUDY_NAMES: [&str; 3] = ["algorithms", "rewards", "gamma"];

/// One arm, as its config file says (what the report needs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyArm {
    pub name: String,
    pub algo: String,
    pub reward: String,
    pub gamma: f64,
}

/// One training run of the grid: an arm at a seed.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyTrial {
    pub arm: String,
    /// The arm's recipe file.
    pub config: PathBuf,
    pub seed: u64,
    /// Its run folder ([`run_dir`]).
    pub dir: PathBuf,
}

/// A study planned: its arms read and checked, its trials listed.
#[derive(Debug, Clone)]
pub struct StudyPlan {
    pub name: String,
    pub episodes: u64,
    pub seeds: u64,
    pub out: PathBuf,
    /// The `--set`s every run gets: the caller's, then `episodes=N`.
    pub sets: Vec<String>,
    pub arms: Vec<StudyArm>,
    configs: Vec<(PathBuf, TrainConfig)>,
}

/// The default directory of a study's arms.
pub fn default_arms_dir(name: &str) -> PathBuf {
    PathBuf::from(format!("experiments/study-{name}"))
}

/// A run's folder, named by its configuration rather than its arm, so
/// studies sharing an `--out` train a shared arm (TD3, r0, γ 0.998 is in
/// all three) once.
pub fn run_dir(out: &Path, arm: &StudyArm, seed: u64) -> PathBuf {
    out.join(format!("{}-{}-g{}", arm.algo, arm.reward, arm.gamma)).join(format!("seed-{seed}"))
}

/// The study's record of its arms in `out` (written when it trains, read by
/// the report).
pub fn record_path(out: &Path, name: &str) -> PathBuf {
    out.join(format!("study-{name}.json"))
}

/// The arm's name from its file name: `02-ddpg.toml` is `ddpg`.
pub fn arm_name(path: &Path) -> String {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    match stem.split_once('-') {
        Some((n, rest)) if n.chars().all(|c| c.is_ascii_digit()) => rest.to_string(),
        _ => stem,
    }
}

/// The arms' config files in `dir`, in file-name order.
pub fn arm_files(dir: &Path) -> Result<Vec<PathBuf>, TrainError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| TrainError::Study(format!("--arms {}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(TrainError::Study(format!("--arms {}: no .toml arm configs", dir.display())));
    }
    Ok(files)
}

impl StudyPlan {
    /// The study `name` with the arms in `arms_dir` (default
    /// [`default_arms_dir`]), `episodes` per run and seeds `0..seeds`, each
    /// arm's recipe read with `sets` (then `episodes=N`) and checked.
    pub fn new(
        name: &str,
        arms_dir: Option<&Path>,
        episodes: u64,
        seeds: u64,
        sets: &[String],
        out: &Path,
    ) -> Result<Self, TrainError> {
        if !STUDY_NAMES.contains(&name) {
            return Err(TrainError::Study(format!("study `{name}` is not one of {}", STUDY_NAMES.join(", "))));
        }
        if seeds == 0 || episodes == 0 {
            return Err(TrainError::Study("seeds and episodes must be at least 1".into()));
        }
        let mut sets = sets.to_vec();
        sets.push(format!("episodes={episodes}"));
        let dir = arms_dir.map(Path::to_path_buf).unwrap_or_else(|| default_arms_dir(name));
        let mut arms = Vec::new();
        let mut configs = Vec::new();
        for path in arm_files(&dir)? {
            let cfg = TrainConfig::load(&path, &sets)
                .map_err(|e| TrainError::Study(format!("arm {}: {e}", path.display())))?;
            arms.push(StudyArm {
                name: arm_name(&path),
                algo: cfg.run.algo.as_str().into(),
                reward: cfg.run.reward.as_str().into(),
                gamma: cfg.learner.gamma,
            });
            configs.push((path, cfg));
        }
        Ok(Self { name: name.into(), episodes, seeds, out: out.to_path_buf(), sets, arms, configs })
    }

    /// Every arm × seed, seed-major (every arm's seed 0, then every arm's
    /// seed 1, …), so a study stopped early still compares every arm.
    pub fn trials(&self) -> Vec<StudyTrial> {
        (0..self.seeds)
            .flat_map(|seed| {
                self.arms.iter().zip(&self.configs).map(move |(arm, (path, _))| StudyTrial {
                    arm: arm.name.clone(),
                    config: path.clone(),
                    seed,
                    dir: run_dir(&self.out, arm, seed),
                })
            })
            .collect()
    }

    /// The study record (`study-NAME.json`): the arms, the budget, every
    /// arm's config as it runs.
    pub fn record(&self) -> serde_json::Value {
        serde_json::json!({
            "name": self.name, "episodes": self.episodes, "seeds": self.seeds, "arms": self.arms,
            "configs": self.configs.iter().map(|(p, c)| serde_json::json!({"file": p.display().to_string(), "config": c})).collect::<Vec<_>>(),
        })
    }

    /// Writes [`StudyPlan::record`] to [`record_path`] (atomically), the
    /// study folder created if missing.
    pub fn write_record(&self) -> Result<PathBuf, TrainError> {
        std::fs::create_dir_all(&self.out)?;
        let path = record_path(&self.out, &self.name);
        let text = serde_json::to_string_pretty(&self.record())
            .map_err(|e| TrainError::Json { path: path.display().to_string(), message: e.to_string() })?;
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, &path)?;
        Ok(path)
    }
}
