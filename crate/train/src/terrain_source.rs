//! What `run.terrain` (and the command line's `--terrain`) names: a
//! built-in terrain, or a terrain file (the JSON of docs/terrain-format.md).
//! One reader for `sttw train`, `sttw.train` in Python and the other
//! commands, so a name reads as the same terrain everywhere.

use std::io::Read;
use std::path::Path;
use sttw_core::terrain::{builtin, Terrain, TerrainError, BUILTIN_NAMES};
use thiserror::Error;

/// Largest terrain file read, bytes (the format's own limits are checked
/// too): regular files only, read with this bound, so a name like
/// `/dev/zero` or a FIFO is refused instead of read forever.
pub const MAX_TERRAIN_FILE_BYTES: u64 = 4 * 1024 * 1024;

/// Why a terrain name could not be read (each message names it; the
/// reasons are in the message, not chained, so `{:#}` says them once).
#[derive(Debug, Error)]
pub enum TerrainSourceError {
    #[error("built-in terrain `{name}`: {reason}")]
    Builtin { name: String, reason: TerrainError },
    #[error("`{name}` is neither a built-in terrain ({builtins}) nor a file")]
    Unknown { name: String, builtins: String },
    #[error("terrain file {path}: not a regular file")]
    NotAFile { path: String },
    #[error("terrain file {path}: {bytes} bytes; at most {max_bytes} are read")]
    TooLarge { path: String, bytes: u64, max_bytes: u64 },
    #[error("terrain file {path}: {reason}")]
    Io { path: String, reason: std::io::Error },
    #[error("terrain file {path}: not UTF-8 text")]
    NotUtf8 { path: String },
    #[error("terrain file {path}: {reason}")]
    Invalid { path: String, reason: TerrainError },
}

/// An I/O error reading `path`, named by it.
fn io(path: &Path) -> impl Fn(std::io::Error) -> TerrainSourceError + '_ {
    move |reason| TerrainSourceError::Io { path: path.display().to_string(), reason }
}

/// Loads a built-in terrain by name, or the terrain file at `name_or_path`.
pub fn load_terrain(name_or_path: &str) -> Result<Terrain, TerrainSourceError> {
    if BUILTIN_NAMES.contains(&name_or_path) {
        return builtin(name_or_path)
            .map_err(|reason| TerrainSourceError::Builtin { name: name_or_path.into(), reason });
    }
    let path = Path::new(name_or_path);
    if !path.exists() {
        return Err(TerrainSourceError::Unknown { name: name_or_path.into(), builtins: BUILTIN_NAMES.join(", ") });
    }
    let shown = || path.display().to_string();
    let meta = std::fs::metadata(path).map_err(io(path))?;
    if !meta.is_file() {
        return Err(TerrainSourceError::NotAFile { path: shown() });
    }
    if meta.len() > MAX_TERRAIN_FILE_BYTES {
        return Err(TerrainSourceError::TooLarge {
            path: shown(),
            bytes: meta.len(),
            max_bytes: MAX_TERRAIN_FILE_BYTES,
        });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .map_err(io(path))?
        .take(MAX_TERRAIN_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io(path))?;
    if bytes.len() as u64 > MAX_TERRAIN_FILE_BYTES {
        // It grew between the size check and the read.
        return Err(TerrainSourceError::TooLarge {
            path: shown(),
            bytes: bytes.len() as u64,
            max_bytes: MAX_TERRAIN_FILE_BYTES,
        });
    }
    let text = std::str::from_utf8(&bytes).map_err(|_| TerrainSourceError::NotUtf8 { path: shown() })?;
    // A UTF-8 byte-order mark (what some editors write) is not part of the JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    Terrain::from_json(text).map_err(|reason| TerrainSourceError::Invalid { path: shown(), reason })
}
