//! Reading the files a user names: regular files only, never more than a
//! bound (a path to /dev/zero or a FIFO must not eat memory or hang).

use anyhow::{bail, Context, Result};
use std::io::Read;
use std::path::Path;

/// Largest exported actor read, bytes (the committed one is 0.45 MB).
pub const MAX_POLICY_BYTES: u64 = 16 * 1024 * 1024;

/// The bytes of the regular file at `path` (links followed), refused past
/// `max_bytes`; `what` names it in errors.
pub fn read_bounded(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>> {
    let meta = std::fs::metadata(path).with_context(|| format!("{what} {}", path.display()))?;
    if !meta.is_file() {
        bail!("{what} {}: not a regular file", path.display());
    }
    if meta.len() > max_bytes {
        bail!("{what} {}: {} bytes; at most {max_bytes} are read", path.display(), meta.len());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .with_context(|| format!("{what} {}", path.display()))?
        .take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("{what} {}", path.display()))?;
    if bytes.len() as u64 > max_bytes {
        bail!("{what} {}: more than {max_bytes} bytes", path.display());
    }
    Ok(bytes)
}

/// An exported actor's bytes (`--policy`).
pub fn read_policy(path: &Path) -> Result<Vec<u8>> {
    read_bounded(path, MAX_POLICY_BYTES, "--policy")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_within_the_bound_are_read() {
        let dir = crate::scratch("files");
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.onnx");
        std::fs::write(&f, [1u8; 100]).unwrap();
        assert_eq!(read_bounded(&f, 100, "--policy").unwrap().len(), 100);
        let e = read_bounded(&f, 99, "--policy").unwrap_err().to_string();
        assert!(e.contains("100 bytes; at most 99"), "{e}");
        let e = read_bounded(&dir, 100, "--policy").unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let e = read_bounded(Path::new("/dev/zero"), 100, "--policy").unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let e = read_bounded(&dir.join("missing"), 100, "--policy").unwrap_err();
        assert!(format!("{e:#}").contains("missing"), "{e:#}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
