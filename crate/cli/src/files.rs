//! The files a user names. Reading: regular files only, never more than a
//! bound (a path to /dev/zero or a FIFO must not eat memory or hang).
//! Writing: every output goes to a temporary file beside it and is renamed
//! into place only once whole ([`TempFile`], [`write_bytes`]), and a
//! command refuses an output that is one of its inputs or another of its
//! outputs before it writes anything ([`check_distinct`]).

use anyhow::{bail, Context, Result};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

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

/// Largest CSV a plot command reads (`episodes.csv`, `plot-series`), bytes:
/// about 600 000 episodes of a run's log (100 bytes a row).
pub const MAX_CSV_BYTES: u64 = 64 * 1024 * 1024;

/// The UTF-8 text of the regular file at `path`, read with the bound
/// `max_bytes`; a byte-order mark (what some editors write) is dropped.
pub fn read_text(path: &Path, max_bytes: u64, what: &str) -> Result<String> {
    let bytes = read_bounded(path, max_bytes, what)?;
    let text = String::from_utf8(bytes).map_err(|_| anyhow::anyhow!("{what} {}: not UTF-8 text", path.display()))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// A temporary file beside an output (same folder, same extension, a name
/// starting with `.`), created new; [`TempFile::commit`] renames it over
/// the output, and dropping it uncommitted removes it, so a failed write
/// leaves the output as it was.
#[derive(Debug)]
pub struct TempFile {
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl TempFile {
    /// Creates the temporary file for `target` (its folder must exist).
    pub fn beside(target: &Path) -> std::io::Result<Self> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let name = target.file_name().ok_or_else(|| std::io::Error::other("the path names no file"))?;
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let stem = Path::new(name).file_stem().unwrap_or(name).to_string_lossy().into_owned();
        // The extension is kept: the PNG encoder picks the format by it.
        let ext = Path::new(name).extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
        loop {
            let n = COUNT.fetch_add(1, Ordering::Relaxed);
            let tmp = dir.join(format!(".{stem}.sttw-tmp-{}-{n}{ext}", std::process::id()));
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
                Ok(_) => return Ok(Self { tmp, target: target.to_path_buf(), committed: false }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Renames the written file over the target.
    pub fn commit(mut self) -> std::io::Result<()> {
        std::fs::rename(&self.tmp, &self.target)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Where an output of `path` goes: `Ok(Some(file))` to write through a
/// temporary file renamed onto `file` (the path, or the file a link names);
/// `Ok(None)` when `path` is a device or a FIFO (`/dev/stdout`), written in
/// place since renaming over it would replace the device; an error for a
/// folder.
fn rename_target(path: &Path) -> std::io::Result<Option<PathBuf>> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(std::io::Error::other("that is a folder, not a file")),
        Ok(m) if m.is_file() => Ok(Some(std::fs::canonicalize(path)?)),
        Ok(_) => Ok(None),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Some(path.to_path_buf())),
        Err(e) => Err(e),
    }
}

/// Where a PNG of `path` is renamed to: the path, or the file a link names;
/// a folder, a device or a FIFO is refused (the encoder writes a file).
pub fn png_target(path: &Path) -> std::io::Result<PathBuf> {
    rename_target(path)?.ok_or_else(|| std::io::Error::other("not a regular file"))
}

/// Writes `path` through `write` (given a buffered writer on a temporary
/// file beside it), renamed into place only once `write` and the flush
/// succeed; `what` names the file in errors (`writing the trace X: …`).
/// A device or FIFO (`/dev/stdout`) is written in place.
pub fn write_with(
    path: &Path,
    what: &str,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let context = || format!("writing {what} {}", path.display());
    let Some(target) = rename_target(path).with_context(context)? else {
        let mut w = std::io::BufWriter::new(std::fs::OpenOptions::new().write(true).open(path).with_context(context)?);
        write(&mut w).with_context(context)?;
        return w.flush().with_context(context);
    };
    let tmp = TempFile::beside(&target).with_context(context)?;
    let file = std::fs::OpenOptions::new().write(true).truncate(true).open(tmp.path()).with_context(context)?;
    let mut w = std::io::BufWriter::new(file);
    write(&mut w).with_context(context)?;
    w.into_inner().map_err(|e| e.into_error()).and_then(|f| f.sync_all()).with_context(context)?;
    tmp.commit().with_context(context)
}

/// Writes `bytes` to `path` safely ([`write_with`]).
pub fn write_bytes(path: &Path, bytes: &[u8], what: &str) -> Result<()> {
    write_with(path, what, |w| w.write_all(bytes))
}

/// `path` as a name to compare: the canonical path where it exists (links
/// resolved), else its existing folder's canonical path and its file name,
/// else the path made absolute.
fn identity(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (abs.parent(), abs.file_name()) {
        (Some(dir), Some(name)) => std::fs::canonicalize(dir).map(|d| d.join(name)).unwrap_or(abs),
        _ => abs,
    }
}

/// Refuses, before anything is written, an output (`(flag, path)`) that is
/// one of the inputs (`(what, path)`) or another output of the command.
pub fn check_distinct(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    for (i, (flag, out)) in outputs.iter().enumerate() {
        let id = identity(out);
        for (what, input) in inputs {
            if identity(input) == id {
                bail!(
                    "{flag} {}: that is the {what} {} this command reads; an output never replaces an input",
                    out.display(),
                    input.display()
                );
            }
        }
        for (other, path) in &outputs[..i] {
            if identity(path) == id {
                bail!(
                    "{flag} {} and {other} {} are the same file; give each output its own path",
                    out.display(),
                    path.display()
                );
            }
        }
    }
    Ok(())
}

/// For clap: a path a PNG is written to, refused by name unless it ends in
/// `.png` (the encoder picks the format by the extension; `--plot keep.csv`
/// must not truncate a CSV and then fail).
pub fn png_path(text: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(text);
    check_png(&p)?;
    Ok(p)
}

/// [`png_path`]'s check, for paths that are not flags.
pub fn check_png(path: &Path) -> Result<(), String> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") && path.file_stem().is_some() => Ok(()),
        _ => Err(format!("`{}` does not end in .png: plots are written as PNG only", path.display())),
    }
}

/// Creates the folder `dir` for a command's outputs (`--plot-dir`), saying
/// what is wrong when the path is a file.
pub fn create_output_dir(dir: &Path, flag: &str) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("{flag} {}: that is a file, not a folder; name a folder (it is created if missing)", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("{flag} {}: cannot create the folder", dir.display()))
}

/// For clap's value parsers of float flags: `text` as a finite number in
/// `[min, max]` (`unit` names what it measures), or why not, with the
/// range (clap adds the flag: `invalid value 'NaN' for '--lookahead-m'`).
pub fn finite_in(text: &str, min: f64, max: f64, unit: &str) -> Result<f64, String> {
    let range = || format!("a finite number in [{min}, {max}] {unit}");
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (min..=max).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is not {}", range())),
        Err(_) => Err(format!("`{text}` is not a number; expected {}", range())),
    }
}

/// For clap's value parsers of count flags: `text` as a whole number in
/// `[min, max]` (`unit` names what it counts), or why not, with the range
/// (a number past u64 too: clap's own parser says only "too large").
pub fn count_in(text: &str, min: u64, max: u64, unit: &str) -> Result<u64, String> {
    match text.trim().parse::<u64>() {
        Ok(n) if (min..=max).contains(&n) => Ok(n),
        _ => Err(format!("`{text}` is not a whole number of {unit} from {min} to {max}")),
    }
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

    #[test]
    fn an_output_equal_to_an_input_or_another_output_is_refused() {
        let dir = crate::scratch("distinct");
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let t = dir.join("t.json");
        std::fs::write(&t, "{}").unwrap();
        let again = dir.join("sub/../t.json");
        let e = check_distinct(&[("terrain file", &t)], &[("--png", &again)]).unwrap_err().to_string();
        assert!(e.contains("--png") && e.contains("an output never replaces an input"), "{e}");
        #[cfg(unix)]
        {
            let link = dir.join("link.json");
            std::os::unix::fs::symlink(&t, &link).unwrap();
            assert!(check_distinct(&[("terrain file", &t)], &[("--trace", &link)]).is_err());
        }
        // Two outputs that do not exist yet, named two ways.
        let (a, b) = (dir.join("s.png"), dir.join("sub/../s.png"));
        let e = check_distinct(&[], &[("--trace", &a), ("--plot", &b)]).unwrap_err().to_string();
        assert!(e.contains("--plot") && e.contains("--trace") && e.contains("are the same file"), "{e}");
        check_distinct(&[("terrain file", &t)], &[("--trace", &a), ("--plot", &dir.join("p.png"))]).unwrap();
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_write_is_renamed_into_place_whole_or_not_at_all() {
        let dir = crate::scratch("write");
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("out.csv");
        std::fs::write(&f, "old").unwrap();
        let e = write_with(&f, "the trace", |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert!(format!("{e:#}").contains("writing the trace") && format!("{e:#}").contains("disk on fire"));
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        write_bytes(&f, b"new", "the trace").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file is left");
        // A folder is refused; a device is written in place, not replaced.
        let e = format!("{:#}", write_bytes(&dir, b"x", "the trace").unwrap_err());
        assert!(e.contains("a folder"), "{e}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            write_bytes(Path::new("/dev/null"), b"x", "the trace").unwrap();
            assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn numbers_outside_a_flags_range_say_the_range() {
        assert_eq!(count_in("7", 1, 10, "runs"), Ok(7));
        for bad in ["0", "11", "-1", "18446744073709551616", "1e3", ""] {
            assert!(count_in(bad, 1, 10, "runs").unwrap_err().contains("from 1 to 10"), "{bad}");
        }
        assert_eq!(finite_in("0.5", 0.0, 1.0, "m"), Ok(0.5));
        for bad in ["NaN", "inf", "-inf", "1.5", "-0.1", "x", "1e309"] {
            assert!(finite_in(bad, 0.0, 1.0, "m").unwrap_err().contains("[0, 1] m"), "{bad}");
        }
        assert!(png_path("a.PNG").is_ok() && png_path("a.csv").is_err() && png_path(".png").is_err());
    }
}
