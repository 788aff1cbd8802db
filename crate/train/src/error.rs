//! What can go wrong while setting up, training, checkpointing or exporting.

use super::train_config::ConfigError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum TrainError {
    /// A recipe that cannot be read or breaks a rule (names `section.key`).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A run directory whose checkpoint another layout of `state.json`
    /// wrote: refused, never translated.
    #[error("{run} was written by format {found}; this build reads format {wanted}: start a new run")]
    Format { run: String, found: u64, wanted: u64 },
    #[error("{dir} already holds a run; pass --resume (Python: resume=True) to continue it")]
    RunExists { dir: String },
    #[error("a new run needs its recipe (--config, e.g. experiments/paper.toml)")]
    NoRecipe,
    /// A resumed run's recipe changes a key the run keeps for life.
    #[error("resuming {dir}: {reason}")]
    Resume { dir: String, reason: ConfigError },
    #[error("resuming {dir}: the run trains on `{was}`, and run.terrain `{key}` is `{now}`")]
    TerrainChanged { dir: String, was: String, key: String, now: String },
    /// A terrain that `run.terrain` names and that cannot be read.
    #[error("run.terrain `{name}`: {message}")]
    Terrain { name: String, message: String },
    /// A split the selection rule names that cannot be read: refused before
    /// a run that keeps snapshots for `sttw select` trains (not hours later,
    /// when it is chosen from).
    #[error("{key} `{path}`: {message}")]
    Split { key: String, path: String, message: String },
    /// Demonstrations asked for on a terrain the teacher does not finish.
    #[error("schedule.demo_episode_prob = {prob}: the teacher ({teacher}) does not finish the main terrain `{terrain}` ({end} at {distance_m:.1} m){plan}, so it has nothing to demonstrate there; set it to 0 or train on a terrain it passes")]
    Teacher { prob: f64, teacher: String, terrain: String, end: String, distance_m: f64, plan: String },
    #[error("environment: {0}")]
    Env(#[from] sttw_core::env::EnvError),
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    #[error("threads is {threads}; it must be 1 to {max}")]
    Threads { threads: usize, max: usize },
    /// A study that cannot be planned (its name, its arms' directory).
    #[error("{0}")]
    Study(String),
    #[error("training backend: {0}")]
    Backend(String),
    /// An update whose loss or mean Q is NaN or infinite: the run stops
    /// there, before its next checkpoint, so the last good one stays.
    #[error("episode {episode}, update {update}: the update's {what} is {value} (not finite); the run stops and keeps its last checkpoint")]
    NonFinite { episode: u64, update: u64, what: &'static str, value: f32 },
    #[error("{path}: {message}")]
    Json { path: String, message: String },
    /// A checkpoint or snapshot asked of a trainer that has no run
    /// directory ([`crate::Trainer::in_memory`]).
    #[error("this trainer has no run directory: it keeps nothing on disk")]
    NoRunDir,
    /// A critics file ([`crate::critic_file`]) that is not one, or not for
    /// this network.
    #[error("critics file: {0}")]
    Critics(String),
}
