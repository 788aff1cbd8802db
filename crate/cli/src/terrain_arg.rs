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
    // Regular files only, read with a bound (never /dev/zero or a FIFO).
    let bytes = super::files::read_bounded(path, MAX_FILE_BYTES, "terrain file")?;
    let text = std::str::from_utf8(&bytes).with_context(|| format!("terrain file {}: not UTF-8 text", path.display()))?;
    // A UTF-8 byte-order mark (what some editors write) is not part of the JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    Terrain::from_json(text).with_context(|| format!("terrain file {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
