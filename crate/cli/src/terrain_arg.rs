//! `--terrain NAME|FILE`: a built-in terrain by name, or a JSON file.

use anyhow::Result;
use std::collections::HashSet;
use std::io::Write;
use std::path::Path;
use sttw_core::terrain::{Terrain, BUILTIN_NAMES};

/// The file `--terrain` reads, `None` for a built-in name (what a
/// command's outputs are checked against: an output named `training` is
/// no input of `--terrain training`).
pub fn terrain_file(name_or_path: &str) -> Option<&Path> {
    (!BUILTIN_NAMES.contains(&name_or_path)).then(|| Path::new(name_or_path))
}

/// Loads a built-in terrain or a terrain file (sttw-train's reader, the
/// one `run.terrain` goes through).
pub fn load_terrain(name_or_path: &str) -> Result<Terrain> {
    Ok(sttw_train::terrain_source::load_terrain(name_or_path)?)
}

/// The terrain's height-step warnings ([`Terrain::height_steps`] at the
/// environment's `max_step_m`), one line each: `warning: <file>: <message>`.
pub fn step_warnings(name_or_path: &str, terrain: &Terrain, max_step_m: f64) -> Vec<String> {
    terrain.height_steps(max_step_m).iter().map(|s| format!("warning: {name_or_path}: {}", s.message())).collect()
}

/// Says each terrain's height-step warnings once: a file named again (two
/// entries of `--terrain a.json,a.json`) is not warned about twice.
#[derive(Debug, Default)]
pub struct StepWarner {
    warned: HashSet<String>,
}

impl StepWarner {
    /// Writes the warnings of `terrain`, read from `name_or_path`, to `out`
    /// unless that name was warned about already; returns how many it wrote.
    pub fn warn(&mut self, out: &mut impl Write, name_or_path: &str, terrain: &Terrain, max_step_m: f64) -> usize {
        if !self.warned.insert(name_or_path.to_string()) {
            return 0;
        }
        let lines = step_warnings(name_or_path, terrain, max_step_m);
        for line in &lines {
            // A closed stderr is no reason to stop the run.
            let _ = writeln!(out, "{line}");
        }
        lines.len()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use sttw_core::terrain::builtin;

    #[test]
    fn a_terrain_file_with_a_byte_order_mark_loads_and_a_device_is_refused() {
        let dir = crate::scratch("terrain-arg");
        std::fs::create_dir_all(&dir).unwrap();
        let json = builtin("straight").unwrap().to_json();
        let f = dir.join("bom.json");
        std::fs::write(&f, format!("\u{feff}{json}")).unwrap();
        assert_eq!(load_terrain(f.to_str().unwrap()).unwrap().name(), "straight");
        let e = format!("{:#}", load_terrain("/dev/zero").unwrap_err());
        assert!(e.contains("not a regular file"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }

    /// Writes the training terrain with its second piece raised to 50 m (a
    /// step where it meets its neighbours) as `dir/raised.json`.
    pub(crate) fn write_raised_terrain(dir: &Path) -> std::path::PathBuf {
        use sttw_core::terrain::edit::{self, Edit};
        std::fs::create_dir_all(dir).unwrap();
        let raise: Edit =
            serde_json::from_str(r#"{"op": "set", "kind": "piece", "index": 1, "field": "z_m", "value": 50}"#).unwrap();
        let raised = edit::apply(&builtin("training").unwrap(), &raise).unwrap();
        let f = dir.join("raised.json");
        std::fs::write(&f, raised.to_json()).unwrap();
        f
    }

    #[test]
    fn a_terrain_file_with_a_height_step_warns_once_naming_the_file() {
        use sttw_core::env::EnvParams;
        let dir = crate::scratch("terrain-steps");
        let f = write_raised_terrain(&dir);
        let flat = builtin("training").unwrap();
        let name = f.to_str().unwrap();
        let max_step_m = EnvParams::default().max_step_m;
        let t = load_terrain(name).unwrap();
        let mut warner = StepWarner::default();
        let mut out = Vec::new();
        let n = warner.warn(&mut out, name, &t, max_step_m);
        let text = String::from_utf8(out).unwrap();
        assert!(n >= 1, "{text}");
        assert_eq!(text.lines().count(), n);
        for line in text.lines() {
            assert!(line.starts_with(&format!("warning: {name}: piece #")) && line.contains("hit_step"), "{line}");
        }
        // The same file again (`--terrain a.json,a.json`): nothing more.
        let mut again = Vec::new();
        assert_eq!(warner.warn(&mut again, name, &t, max_step_m), 0);
        assert!(again.is_empty());
        // A terrain with no step says nothing.
        let mut quiet = Vec::new();
        assert_eq!(StepWarner::default().warn(&mut quiet, "training", &flat, max_step_m), 0);
        assert!(quiet.is_empty());
        let _ = std::fs::remove_dir_all(dir);
    }
}
