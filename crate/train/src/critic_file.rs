//! A TD3 learner's two critics as one file: what the playground's
//! fine-tuning ("Teach it this runway") starts from beside the committed
//! actor, so that the actor's first updates follow a Q that already knows
//! it (`models/td3_critics.bin`, made by `sttw critics`).
//!
//! The layout, all little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | [`MAGIC`], `sttwQ` and the format's version |
//! | 4 | `u32`: the header's length H, at most [`MAX_HEADER_BYTES`] |
//! | H | JSON [`CriticHeader`]: the net spec, each tensor's name and shape, how it was made |
//! | 4·N·2 | critic 1's N values, then critic 2's, `f32` in the networks' buffer order |
//!
//! No optimiser moments and no targets are kept: a fine-tune starts its
//! targets equal to the critics (as TD3 starts, §3.5) and its Adam
//! afresh. A file that is short, long, of another net, or not one at all
//! is refused by [`read`] with what differs, never half taken.

use crate::net_files::net_tensors;
use crate::net_spec::NetSpec;
use crate::TrainError;
use serde::{Deserialize, Serialize};
use sttw_nn::Layout;

/// The file's first bytes: `sttwQ`, a NUL, and the format (1).
pub const MAGIC: [u8; 8] = *b"sttwQ\0v1";

/// Largest header read, bytes (the header is a few hundred bytes; the cap
/// keeps a damaged length from asking for gigabytes).
pub const MAX_HEADER_BYTES: usize = 64 * 1024;

/// Bytes of one stored value.
const F32_BYTES: usize = 4;

/// Bytes of the header's length field.
const LEN_BYTES: usize = 4;

/// The JSON header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticHeader {
    /// Always `"td3"`: two critics of the TD3 learner.
    pub learner: String,
    /// The networks' sizes (the actor's spec: the critics share it).
    pub net: NetSpec,
    /// One critic's tensors, (name, shape), buffer order.
    pub tensors: Vec<(String, Vec<usize>)>,
    /// How they were made (the command, the run's counters), for people.
    pub made_by: serde_json::Value,
}

/// The file of critics `values` (each in `layout`'s buffer order) of a
/// learner of net `net`.
pub fn write(net: NetSpec, layout: &Layout, values: [&[f32]; 2], made_by: serde_json::Value) -> Vec<u8> {
    let header = CriticHeader { learner: "td3".into(), net, tensors: net_tensors(layout), made_by };
    // A derived Serialize of plain numbers and strings: cannot fail.
    let json = serde_json::to_vec(&header).unwrap_or_default();
    let mut out = Vec::with_capacity(MAGIC.len() + LEN_BYTES + json.len() + F32_BYTES * 2 * values[0].len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    for v in values.iter().flat_map(|c| c.iter()) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The header and both critics of `bytes`, checked against the learner's
/// `net` and critic `layout`.
pub fn read(bytes: &[u8], net: &NetSpec, layout: &Layout) -> Result<(CriticHeader, [Vec<f32>; 2]), TrainError> {
    let bad = TrainError::Critics;
    if bytes.len() < MAGIC.len() + LEN_BYTES || bytes[..MAGIC.len()] != MAGIC {
        return Err(bad("not a critics file (it does not start with `sttwQ`, format 1)".into()));
    }
    let len_at = MAGIC.len();
    let mut len = [0u8; LEN_BYTES];
    len.copy_from_slice(&bytes[len_at..len_at + LEN_BYTES]);
    let header_len = u32::from_le_bytes(len) as usize;
    let header_at = len_at + LEN_BYTES;
    if header_len > MAX_HEADER_BYTES || bytes.len() < header_at + header_len {
        return Err(bad(format!("a header of {header_len} bytes in a file of {} bytes", bytes.len())));
    }
    let header: CriticHeader = serde_json::from_slice(&bytes[header_at..header_at + header_len])
        .map_err(|e| bad(format!("the header is not a critics header: {e}")))?;
    if header.learner != "td3" {
        return Err(bad(format!("critics of the {} learner, not td3", header.learner)));
    }
    if header.net != *net {
        return Err(bad(format!("critics of net {:?}, the actor's is {:?}", header.net, net)));
    }
    let tensors = net_tensors(layout);
    if header.tensors != tensors {
        return Err(bad(format!("the file holds {:?}, the learner's critics {tensors:?}", header.tensors)));
    }
    let n = layout.len();
    let body = &bytes[header_at + header_len..];
    if body.len() != 2 * n * F32_BYTES {
        return Err(bad(format!(
            "{} bytes of values, two critics of {n} values need {}",
            body.len(),
            2 * n * F32_BYTES
        )));
    }
    let values: Vec<f32> = body.chunks_exact(F32_BYTES).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!("value {i} is {} (not finite)", values[i])));
    }
    let (c1, c2) = values.split_at(n);
    Ok((header, [c1.to_vec(), c2.to_vec()]))
}
