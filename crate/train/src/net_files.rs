//! The learners' checkpoint files: each tensor set (a network's
//! parameter buffer, an optimiser's moments) as one file of little-endian
//! `f32`, and one small JSON header naming the format version, the
//! learner, each file with its length and the shapes of the tensors it
//! holds, and the optimisers' step counts. No libtorch is needed to read
//! or write them, and every byte is the value itself, so a saved and
//! reloaded learner continues bit for bit.
//!
//! A missing, short, oversized or mis-shaped file is a
//! [`TrainError::Checkpoint`] naming it; nothing is overwritten in the
//! learner until every file has been read and checked.

use crate::TrainError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use sttw_nn::{Layout, Tensor};

/// Version of the header's layout and of the files it lists.
pub const FORMAT: u64 = 1;

/// Bytes of one stored value.
const F32_BYTES: usize = 4;

/// One tensor set's file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileEntry {
    pub file: String,
    /// Values in the file.
    pub len: usize,
    /// The tensors it holds, in order: (PyTorch name, shape).
    pub tensors: Vec<(String, Vec<usize>)>,
}

/// What the JSON header holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: u64,
    /// Which learner wrote it (`td3`, …): another's files are refused.
    pub learner: String,
    /// By set name (`actor`, `adam_actor`, …).
    pub sets: BTreeMap<String, FileEntry>,
    /// Each optimiser's steps taken (Adam's bias correction), by set name.
    pub steps: BTreeMap<String, u64>,
}

/// The tensors of a network `layout`, (name, shape), buffer order.
pub fn net_tensors(layout: &Layout) -> Vec<(String, Vec<usize>)> {
    Tensor::ALL.iter().map(|t| (t.name().to_string(), layout.shape(*t))).collect()
}

/// Adam's moments of a network `layout`: first every `m.<name>`, then
/// every `v.<name>` (the buffer [`adam_values`] writes).
pub fn adam_tensors(layout: &Layout) -> Vec<(String, Vec<usize>)> {
    let nets = net_tensors(layout);
    let m = nets.iter().map(|(n, s)| (format!("m.{n}"), s.clone()));
    let v = nets.iter().map(|(n, s)| (format!("v.{n}"), s.clone()));
    m.chain(v).collect()
}

/// A checkpoint being written: the files go out as they are added, the
/// header last (so a header never names a file not yet written).
#[derive(Debug)]
pub struct Writer<'a> {
    dir: &'a Path,
    header: Header,
}

impl<'a> Writer<'a> {
    pub fn new(dir: &'a Path, learner: &str) -> Self {
        let header =
            Header { format: FORMAT, learner: learner.to_string(), sets: BTreeMap::new(), steps: BTreeMap::new() };
        Self { dir, header }
    }

    /// Writes set `name` (`values`, holding `tensors`) to `native_<name>.f32`.
    pub fn set(&mut self, name: &str, values: &[f32], tensors: Vec<(String, Vec<usize>)>) -> Result<(), TrainError> {
        let file = format!("native_{name}.f32");
        write_values(&self.dir.join(&file), values)?;
        self.header.sets.insert(name.to_string(), FileEntry { file, len: values.len(), tensors });
        Ok(())
    }

    pub fn steps(&mut self, name: &str, steps: u64) {
        self.header.steps.insert(name.to_string(), steps);
    }

    /// Writes the header, `native_<learner>.json`.
    pub fn finish(self) -> Result<(), TrainError> {
        let path = self.dir.join(header_file(&self.header.learner));
        let text = serde_json::to_string_pretty(&self.header)
            .map_err(|e| TrainError::Checkpoint(format!("{}: {e}", path.display())))?;
        std::fs::write(path, text)?;
        Ok(())
    }
}

/// The header's file name for `learner`.
pub fn header_file(learner: &str) -> String {
    format!("native_{learner}.json")
}

/// A checkpoint being read.
#[derive(Debug)]
pub struct Reader<'a> {
    dir: &'a Path,
    header: Header,
}

impl<'a> Reader<'a> {
    /// Reads and checks the header of `learner` in `dir`.
    pub fn open(dir: &'a Path, learner: &str) -> Result<Self, TrainError> {
        let path = dir.join(header_file(learner));
        let bad = |m: String| TrainError::Checkpoint(format!("{}: {m}", path.display()));
        let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
        let header: Header = serde_json::from_str(&text).map_err(|e| bad(format!("not a native header: {e}")))?;
        if header.format != FORMAT {
            return Err(bad(format!("format {}; this build reads format {FORMAT}", header.format)));
        }
        if header.learner != learner {
            return Err(bad(format!("written by the {} learner, not {learner}", header.learner)));
        }
        Ok(Self { dir, header })
    }

    /// Set `name`'s values, checked against the `tensors` it must hold.
    pub fn set(&self, name: &str, tensors: &[(String, Vec<usize>)]) -> Result<Vec<f32>, TrainError> {
        let dir = self.dir.display();
        let entry = self.entry(name)?;
        if entry.tensors != tensors {
            return Err(TrainError::Checkpoint(format!(
                "{dir}/{}: holds {:?}, this learner needs {tensors:?}",
                entry.file, entry.tensors
            )));
        }
        let len: usize = tensors.iter().map(|(_, s)| s.iter().product::<usize>()).sum();
        let path = self.dir.join(&entry.file);
        let bytes = std::fs::read(&path).map_err(|e| TrainError::Checkpoint(format!("{}: {e}", path.display())))?;
        if entry.len != len || bytes.len() != len * F32_BYTES {
            return Err(TrainError::Checkpoint(format!(
                "{}: {} bytes (header: {} values), {len} values of {F32_BYTES} bytes expected",
                path.display(),
                bytes.len(),
                entry.len
            )));
        }
        Ok(bytes.chunks_exact(F32_BYTES).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
    }

    /// The tensors set `name` holds, as its header lists them.
    pub fn tensors(&self, name: &str) -> Result<Vec<(String, Vec<usize>)>, TrainError> {
        Ok(self.entry(name)?.tensors.clone())
    }

    /// The file (in the checkpoint) that holds set `name`.
    pub fn file(&self, name: &str) -> Result<String, TrainError> {
        Ok(self.entry(name)?.file.clone())
    }

    fn entry(&self, name: &str) -> Result<&FileEntry, TrainError> {
        self.header
            .sets
            .get(name)
            .ok_or_else(|| TrainError::Checkpoint(format!("{}: the header lists no set `{name}`", self.dir.display())))
    }

    pub fn steps(&self, name: &str) -> Result<u64, TrainError> {
        self.header.steps.get(name).copied().ok_or_else(|| {
            TrainError::Checkpoint(format!("{}: the header has no step count for `{name}`", self.dir.display()))
        })
    }
}

/// Writes `values` to `path` as little-endian `f32`s.
pub fn write_values(path: &Path, values: &[f32]) -> Result<(), TrainError> {
    let mut bytes = Vec::with_capacity(values.len() * F32_BYTES);
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, bytes)?;
    Ok(())
}

/// Adam's moments as one buffer: m, then v.
pub fn adam_values(opt: &sttw_nn::Adam) -> Vec<f32> {
    let mut out = Vec::with_capacity(opt.m.len() * 2);
    out.extend_from_slice(&opt.m);
    out.extend_from_slice(&opt.v);
    out
}
