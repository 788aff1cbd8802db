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
    let json = |e: serde_json::Error| TrainError::Json { path: path.display().to_string(), message: e.to_string() };
    let raw: serde_json::Value = serde_json::from_str(&text).map_err(json)?;
    if let Some(what) = removed_setting(&raw, checkpoint) {
        return Err(TrainError::Checkpoint(format!(
            "{} was trained with {what}, which this build no longer has (docs/log/2026-12-18-flags-removed.md); resume it with the build before the removal (commit 45c03b6)",
            checkpoint.display()
        )));
    }
    serde_json::from_value(raw).map_err(json)
}

/// A setting of earlier builds, since removed, that a checkpoint's state
/// (`raw`) uses: resuming without it would silently train another run
/// (other critics, another anchor, other draws). `None` where it uses none.
fn removed_setting(raw: &serde_json::Value, checkpoint: &Path) -> Option<String> {
    let (config, schedule) = (&raw["config"], &raw["schedule"]);
    if let Some(n) = config["critic_count"].as_u64().filter(|&n| n != 2) {
        return Some(format!("{n} critics (--critics)"));
    }
    if config["critic_min"].as_str().is_some_and(|m| m != "all") {
        return Some("--critic-min halves".into());
    }
    if config["critic_layer_norm"].as_bool() == Some(true) {
        return Some("layer-normalised critics (--critic-layer-norm)".into());
    }
    if schedule["generated_terrain_priority_floor"].as_f64().is_some_and(|f| f > 0.0) {
        return Some("prioritised generated terrains (--generated-terrain-priority)".into());
    }
    if !schedule["explore_start_min_x_m"].is_null() {
        return Some("an exploring-start floor (--explore-start-min-x-m)".into());
    }
    if !raw["bc_reference"].is_null() || checkpoint.join(super::td3::BC_REFERENCE_FILE).is_file() {
        return Some("a fixed TD3+BC anchor (--bc-reference)".into());
    }
    None
}

#[cfg(test)]
mod removed_settings_tests {
    use super::*;

    #[test]
    fn a_checkpoint_that_used_a_removed_setting_is_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("sttw-removed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // The committed model's last checkpoint's state: none of them.
        let ok: serde_json::Value =
            serde_json::from_str(include_str!("../../cli/tests/fixtures/state-before-config-files.json")).unwrap();
        let write = |v: &serde_json::Value| std::fs::write(dir.join(STATE_JSON), v.to_string()).unwrap();
        write(&ok);
        assert!(read_state(&dir).is_ok());
        for (section, key, value, named) in [
            ("config", "critic_count", serde_json::json!(4), "4 critics"),
            ("config", "critic_min", serde_json::json!("halves"), "--critic-min"),
            ("config", "critic_layer_norm", serde_json::json!(true), "layer-normalised"),
            ("schedule", "generated_terrain_priority_floor", serde_json::json!(0.05), "prioritised"),
            ("schedule", "explore_start_min_x_m", serde_json::json!(45.0), "exploring-start floor"),
        ] {
            let mut v = ok.clone();
            v[section][key] = value;
            write(&v);
            let e = read_state(&dir).unwrap_err().to_string();
            assert!(e.contains(named) && e.contains("no longer has"), "{key}: {e}");
        }
        let mut v = ok.clone();
        v["bc_reference"] = serde_json::json!("models/x.onnx");
        write(&v);
        assert!(read_state(&dir).unwrap_err().to_string().contains("fixed TD3+BC anchor"));
        let _ = std::fs::remove_dir_all(dir);
    }
}
