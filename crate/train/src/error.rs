//! What can go wrong while training, checkpointing or exporting.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum TrainError {
    #[error("bad training setting `{field}` = {value}: {rule}")]
    BadConfig { field: &'static str, value: f64, rule: &'static str },
    #[error("environment: {0}")]
    Env(#[from] sttw_core::env::EnvError),
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    #[error("training backend: {0}")]
    Backend(String),
    #[error("{path}: {message}")]
    Json { path: String, message: String },
}
