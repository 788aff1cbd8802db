//! Checkpoints written atomically: everything goes into
//! `RUN/checkpoint.tmp/`, `state.json` last, then the directory is renamed
//! over `RUN/checkpoint/` (the previous one kept as `checkpoint.old` until
//! the rename is done). A run killed at any instant leaves either the old
//! or the new checkpoint whole.

use super::trainer::TrainState;
use super::TrainError;
use std::path::{Path, PathBuf};

pub const CHECKPOINT: &str = "checkpoint";
const TMP: &str = "checkpoint.tmp";
const OLD: &str = "checkpoint.old";
pub const STATE_JSON: &str = "state.json";
pub const REPLAY_BIN: &str = "replay.bin";
/// Other runs' transitions a run draws a fixed share of its mini-batches
/// from (`--seed-replay-share`), apart from its own ring.
pub const FOREIGN_BIN: &str = "foreign.bin";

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

/// Reads a checkpoint's state.
pub fn read_state(checkpoint: &Path) -> Result<TrainState, TrainError> {
    let path = checkpoint.join(STATE_JSON);
    let text = std::fs::read_to_string(&path)?;
    serde_json::from_str(&text).map_err(|e| TrainError::Json { path: path.display().to_string(), message: e.to_string() })
}
