//! `--terrain NAME|FILE`: a built-in terrain by name, or a JSON file.

use sttw_core::terrain::{builtin, Terrain, BUILTIN_NAMES};
use anyhow::{bail, Context, Result};
use std::path::Path;

/// Largest terrain file read, bytes (the format's own limit is checked too).
const MAX_FILE_BYTES: u64 = 4 * 1024 * 1024;

/// Loads a built-in terrain or a terrain file.
pub fn load_terrain(name_or_path: &str) -> Result<Terrain> {
    if BUILTIN_NAMES.contains(&name_or_path) {
        return builtin(name_or_path).with_context(|| format!("built-in terrain `{name_or_path}`"));
    }
    let path = Path::new(name_or_path);
    if !path.exists() {
        bail!("`{name_or_path}` is neither a built-in terrain ({}) nor a file", BUILTIN_NAMES.join(", "));
    }
    let size = std::fs::metadata(path).with_context(|| format!("reading {}", path.display()))?.len();
    if size > MAX_FILE_BYTES {
        bail!("{} is {size} bytes; terrain files are at most {MAX_FILE_BYTES} bytes", path.display());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Terrain::from_json(&text).with_context(|| format!("terrain file {}", path.display()))
}
