//! Checkpoints written atomically: everything goes into
//! `RUN/checkpoint.tmp/`, `state.json` last, then the directory is renamed
//! over `RUN/checkpoint/` (the previous one kept as `checkpoint.old` until
//! the rename is done). A run killed at any instant leaves either the old
//! or the new checkpoint whole.
//!
//! `state.json` carries a `format_version` ([`STATE_FORMAT_VERSION`]); a
//! checkpoint of any other layout is refused by name rather than
//! translated, so a run never goes on under settings it did not have.

use super::trainer::TrainState;
use super::TrainError;
use std::path::{Path, PathBuf};

pub const CHECKPOINT: &str = "checkpoint";
const TMP: &str = "checkpoint.tmp";
const OLD: &str = "checkpoint.old";
pub const STATE_JSON: &str = "state.json";
pub const REPLAY_BIN: &str = "replay.bin";
/// The layout of `state.json` this build reads and writes. 1: every
/// checkpoint before the state held the run's whole config (no
/// `format_version` key; its learner and schedule in their own layouts);
/// 2: the state holds the [`crate::TrainConfig`] as `config`.
pub const STATE_FORMAT_VERSION: u64 = 2;

/// Writes a checkpoint of `run` through `write`, which fills the directory
/// it is given (the state file is written after it).
pub fn write_atomically(
    run: &Path,
    state: &TrainState,
    write: impl FnOnce(&Path) -> Result<(), TrainError>,
) -> Result<(), TrainError> {
    let tmp = run.join(TMP);
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    std::fs::create_dir_all(&tmp)?;
    write(&tmp)?;
    let json = serde_json::to_string_pretty(state).map_err(|e| TrainError::Checkpoint(e.to_string()))?;
    std::fs::write(tmp.join(STATE_JSON), json)?;
    let (cur, old) = (run.join(CHECKPOINT), run.join(OLD));
    if old.exists() {
        std::fs::remove_dir_all(&old)?;
    }
    if cur.exists() {
        std::fs::rename(&cur, &old)?;
    }
    std::fs::rename(&tmp, &cur)?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// The newest complete checkpoint of `run`, if any.
pub fn find(run: &Path) -> Option<PathBuf> {
    [run.join(CHECKPOINT), run.join(OLD)].into_iter().find(|d| d.join(STATE_JSON).is_file())
}

/// Reads a checkpoint's state, refusing one of another format by the name
/// of its run.
pub fn read_state(checkpoint: &Path) -> Result<TrainState, TrainError> {
    let path = checkpoint.join(STATE_JSON);
    let text = std::fs::read_to_string(&path)?;
    let json = |e: serde_json::Error| TrainError::Json { path: path.display().to_string(), message: e.to_string() };
    let raw: serde_json::Value = serde_json::from_str(&text).map_err(json)?;
    // No key: the layout before versions, format 1.
    let found = raw.get("format_version").map_or(Some(1), serde_json::Value::as_u64).unwrap_or(0);
    if found != STATE_FORMAT_VERSION {
        return Err(TrainError::Format {
            run: run_of(checkpoint).display().to_string(),
            found,
            wanted: STATE_FORMAT_VERSION,
        });
    }
    serde_json::from_value(raw).map_err(json)
}

/// The run directory a checkpoint directory belongs to (itself when it is
/// not one of a run's: an averaged actor's scratch checkpoint).
fn run_of(checkpoint: &Path) -> &Path {
    match (checkpoint.file_name().and_then(|n| n.to_str()), checkpoint.parent()) {
        (Some(CHECKPOINT | OLD), Some(run)) => run,
        _ => checkpoint,
    }
}

#[cfg(test)]
mod format_tests {
    use super::*;

    #[test]
    fn a_checkpoint_of_another_format_is_refused_by_the_name_of_its_run() {
        let run = std::env::temp_dir().join(format!("sttw-format-{}", std::process::id()));
        let ck = run.join(CHECKPOINT);
        std::fs::create_dir_all(&ck).unwrap();
        // The layout before versions (the old chain's states): no key.
        let v1 = r#"{"config": {"gamma": 0.998, "foreign_share": 0.5}, "schedule": {"actor_frozen_updates": 0}, "seed": 53, "terrain": "training", "episodes": 2131}"#;
        std::fs::write(ck.join(STATE_JSON), v1).unwrap();
        let e = read_state(&ck).unwrap_err().to_string();
        assert_eq!(e, format!("{} was written by format 1; this build reads format 2: start a new run", run.display()));
        std::fs::write(ck.join(STATE_JSON), r#"{"format_version": 3}"#).unwrap();
        let e = read_state(&ck).unwrap_err().to_string();
        assert!(e.contains("written by format 3; this build reads format 2"), "{e}");
        let _ = std::fs::remove_dir_all(run);
    }
}
