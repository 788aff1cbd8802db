//! The replay buffer β of §3.5: a ring of transitions (s, a, r, s', done).
//!
//! `s_A` is a ±1 grid (§3.1), so each grid is stored as 1681 bits (211
//! bytes) instead of 1681 f32: a transition with both grids takes 478
//! bytes, and 10⁶ of them fit in ≈ 480 MB and checkpoint quickly. Any
//! value > 0 is stored as +1, anything else as −1.

use super::net_spec::STATE_LEN;
use super::TrainError;
use rand::Rng;
use std::io::{Read, Write};
use sttw_core::env::observation::GRID_LEN;

/// Bytes of one bit-packed grid.
pub const GRID_BYTES: usize = GRID_LEN.div_ceil(8);
/// Version 2 marks demonstrations in the end byte; a version-1 file (end
/// byte 0 / 1 only) reads as all the actor's own. A new header, so that an
/// older binary refuses a version-2 file rather than read bit 1 as an end.
const MAGIC: &[u8; 8] = b"STTWRB02";
const MAGIC_V1: &[u8; 8] = b"STTWRB01";

/// One stored transition, as the caller hands it over.
pub struct Transition<'a> {
    pub grid: &'a [f32; GRID_LEN],
    pub s_b: &'a [f32; STATE_LEN],
    /// Normalised action in [−1, 1].
    pub action: f32,
    pub reward: f32,
    pub next_grid: &'a [f32; GRID_LEN],
    pub next_s_b: &'a [f32; STATE_LEN],
    /// A real end (`terminated`): no bootstrapping from `s'`. Time-limit
    /// ends are stored with `done = false`.
    pub done: bool,
    /// Acted by a demonstrator, not the actor (TD3+BC anchors the actor to
    /// its own transitions only).
    pub demo: bool,
}

/// A mini-batch in flat row-major arrays, ready for any tensor library.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    pub len: usize,
    /// `[len, 41·41]`, ±1.
    pub grid: Vec<f32>,
    /// `[len, 10]`, raw SI.
    pub s_b: Vec<f32>,
    /// `[len]`, normalised.
    pub action: Vec<f32>,
    pub reward: Vec<f32>,
    pub next_grid: Vec<f32>,
    pub next_s_b: Vec<f32>,
    /// `[len]`, 1.0 for a real end.
    pub done: Vec<f32>,
    /// `[len]`, 1.0 where the actor acted (0.0 for a demonstration).
    pub own: Vec<f32>,
}

impl Batch {
    /// Sizes every array for `k` samples.
    pub fn resize(&mut self, k: usize) {
        self.len = k;
        self.grid.resize(k * GRID_LEN, 0.0);
        self.next_grid.resize(k * GRID_LEN, 0.0);
        self.s_b.resize(k * STATE_LEN, 0.0);
        self.next_s_b.resize(k * STATE_LEN, 0.0);
        self.action.resize(k, 0.0);
        self.reward.resize(k, 0.0);
        self.done.resize(k, 0.0);
        self.own.resize(k, 1.0);
    }

    /// Replaces sample `b` by its left ↔ right mirror (grids, `s_B`s and
    /// action; reward and end are symmetric).
    pub fn mirror_sample(&mut self, b: usize) {
        use sttw_core::env::observation::{mirror_grid, mirror_s_b};
        mirror_grid(&mut self.grid[b * GRID_LEN..(b + 1) * GRID_LEN]);
        mirror_grid(&mut self.next_grid[b * GRID_LEN..(b + 1) * GRID_LEN]);
        mirror_s_b(&mut self.s_b[b * STATE_LEN..(b + 1) * STATE_LEN]);
        mirror_s_b(&mut self.next_s_b[b * STATE_LEN..(b + 1) * STATE_LEN]);
        self.action[b] = -self.action[b];
    }
}

/// The ring.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    capacity: usize,
    len: usize,
    next: usize,
    grid: Vec<u8>,
    next_grid: Vec<u8>,
    s_b: Vec<f32>,
    next_s_b: Vec<f32>,
    action: Vec<f32>,
    reward: Vec<f32>,
    /// Bit 0: a real end; bit 1: a demonstration (files written before
    /// demonstrations hold 0 / 1, i.e. all the actor's own).
    end_flags: Vec<u8>,
}

const DONE_BIT: u8 = 1;
const DEMO_BIT: u8 = 2;

fn pack(grid: &[f32; GRID_LEN], out: &mut [u8]) {
    out.fill(0);
    for (i, v) in grid.iter().enumerate() {
        if *v > 0.0 {
            out[i / 8] |= 1 << (i % 8);
        }
    }
}

fn unpack(bits: &[u8], out: &mut [f32]) {
    for (i, o) in out.iter_mut().enumerate().take(GRID_LEN) {
        *o = if bits[i / 8] >> (i % 8) & 1 == 1 { 1.0 } else { -1.0 };
    }
}

impl ReplayBuffer {
    /// An empty buffer; memory grows as it fills.
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            len: 0,
            next: 0,
            grid: Vec::new(),
            next_grid: Vec::new(),
            s_b: Vec::new(),
            next_s_b: Vec::new(),
            action: Vec::new(),
            reward: Vec::new(),
            end_flags: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Stores `t`, overwriting the oldest transition once full.
    pub fn push(&mut self, t: &Transition) {
        let i = self.take_slot();
        pack(t.grid, &mut self.grid[i * GRID_BYTES..(i + 1) * GRID_BYTES]);
        pack(t.next_grid, &mut self.next_grid[i * GRID_BYTES..(i + 1) * GRID_BYTES]);
        self.s_b[i * STATE_LEN..(i + 1) * STATE_LEN].copy_from_slice(t.s_b);
        self.next_s_b[i * STATE_LEN..(i + 1) * STATE_LEN].copy_from_slice(t.next_s_b);
        self.action[i] = t.action;
        self.reward[i] = t.reward;
        self.end_flags[i] = if t.done { DONE_BIT } else { 0 } | if t.demo { DEMO_BIT } else { 0 };
    }

    /// The index the next transition goes to (grown into while the ring
    /// is not yet full, else the oldest's), with `next` moved past it.
    fn take_slot(&mut self) -> usize {
        let i = self.next;
        if self.len < self.capacity && i == self.len {
            self.grid.resize((i + 1) * GRID_BYTES, 0);
            self.next_grid.resize((i + 1) * GRID_BYTES, 0);
            self.s_b.resize((i + 1) * STATE_LEN, 0.0);
            self.next_s_b.resize((i + 1) * STATE_LEN, 0.0);
            self.action.push(0.0);
            self.reward.push(0.0);
            self.end_flags.push(0);
            self.len += 1;
        }
        self.next = (i + 1) % self.capacity;
        i
    }

    /// Changes the capacity, keeping the newest transitions that fit, in
    /// order (a resumed run may want its mini-batches drawn from recent
    /// experience only).
    pub fn set_capacity_keep_newest(&mut self, capacity: usize) {
        let capacity = capacity.max(1);
        let keep = self.len.min(capacity);
        // Chronological order: oldest at `next` once wrapped, else at 0.
        let oldest = if self.len == self.capacity { self.next } else { 0 };
        let order: Vec<usize> = (self.len - keep..self.len).map(|k| (oldest + k) % self.len.max(1)).collect();
        fn take<T: Copy>(v: &[T], width: usize, order: &[usize]) -> Vec<T> {
            order.iter().flat_map(|i| v[i * width..(i + 1) * width].iter().copied()).collect()
        }
        self.grid = take(&self.grid, GRID_BYTES, &order);
        self.next_grid = take(&self.next_grid, GRID_BYTES, &order);
        self.end_flags = take(&self.end_flags, 1, &order);
        self.s_b = take(&self.s_b, STATE_LEN, &order);
        self.next_s_b = take(&self.next_s_b, STATE_LEN, &order);
        self.action = take(&self.action, 1, &order);
        self.reward = take(&self.reward, 1, &order);
        self.capacity = capacity;
        self.len = keep;
        self.next = keep % capacity;
    }

    /// `k` transitions drawn uniformly with replacement (§3.5 step 4).
    pub fn sample(&self, k: usize, rng: &mut impl Rng, out: &mut Batch) {
        out.resize(k);
        if self.len == 0 {
            return;
        }
        for b in 0..k {
            let i = rng.random_range(0..self.len);
            unpack(&self.grid[i * GRID_BYTES..], &mut out.grid[b * GRID_LEN..(b + 1) * GRID_LEN]);
            unpack(&self.next_grid[i * GRID_BYTES..], &mut out.next_grid[b * GRID_LEN..(b + 1) * GRID_LEN]);
            out.s_b[b * STATE_LEN..(b + 1) * STATE_LEN].copy_from_slice(&self.s_b[i * STATE_LEN..(i + 1) * STATE_LEN]);
            out.next_s_b[b * STATE_LEN..(b + 1) * STATE_LEN]
                .copy_from_slice(&self.next_s_b[i * STATE_LEN..(i + 1) * STATE_LEN]);
            out.action[b] = self.action[i];
            out.reward[b] = self.reward[i];
            out.done[b] = (self.end_flags[i] & DONE_BIT) as f32;
            out.own[b] = if self.end_flags[i] & DEMO_BIT == 0 { 1.0 } else { 0.0 };
        }
    }

    /// Writes the buffer (little-endian, with a header).
    pub fn write_to(&self, w: &mut impl Write) -> Result<(), TrainError> {
        w.write_all(MAGIC)?;
        for n in [self.capacity, self.len, self.next] {
            w.write_all(&(n as u64).to_le_bytes())?;
        }
        w.write_all(&self.grid)?;
        w.write_all(&self.next_grid)?;
        for part in [&self.s_b, &self.next_s_b, &self.action, &self.reward] {
            write_f32s(w, part)?;
        }
        w.write_all(&self.end_flags)?;
        Ok(())
    }

    /// Reads what [`write_to`](Self::write_to) wrote.
    pub fn read_from(r: &mut impl Read) -> Result<Self, TrainError> {
        let corrupt = |why: &str| TrainError::Checkpoint(format!("replay buffer: {why}"));
        let mut magic = [0u8; 8];
        r.read_exact(&mut magic)?;
        if &magic != MAGIC && &magic != MAGIC_V1 {
            return Err(corrupt("not a replay buffer file"));
        }
        let mut n = [0u64; 3];
        for v in n.iter_mut() {
            let mut b = [0u8; 8];
            r.read_exact(&mut b)?;
            *v = u64::from_le_bytes(b);
        }
        let [capacity, len, next] = n.map(|v| v as usize);
        if capacity == 0 || len > capacity || next >= capacity || (len < capacity && next != len) {
            return Err(corrupt("inconsistent header"));
        }
        let mut buf = Self::new(capacity);
        buf.len = len;
        buf.next = next;
        buf.grid = read_bytes(r, len * GRID_BYTES)?;
        buf.next_grid = read_bytes(r, len * GRID_BYTES)?;
        buf.s_b = read_f32s(r, len * STATE_LEN)?;
        buf.next_s_b = read_f32s(r, len * STATE_LEN)?;
        buf.action = read_f32s(r, len)?;
        buf.reward = read_f32s(r, len)?;
        buf.end_flags = read_bytes(r, len)?;
        Ok(buf)
    }
}

fn write_f32s(w: &mut impl Write, v: &[f32]) -> Result<(), TrainError> {
    let mut bytes = Vec::with_capacity(v.len() * 4);
    for x in v {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    w.write_all(&bytes)?;
    Ok(())
}

fn read_bytes(r: &mut impl Read, n: usize) -> Result<Vec<u8>, TrainError> {
    let mut v = vec![0u8; n];
    r.read_exact(&mut v)?;
    Ok(v)
}

fn read_f32s(r: &mut impl Read, n: usize) -> Result<Vec<f32>, TrainError> {
    let bytes = read_bytes(r, n * 4)?;
    Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn grid_with(seed: usize) -> Box<[f32; GRID_LEN]> {
        let mut g = Box::new([-1.0f32; GRID_LEN]);
        for (i, v) in g.iter_mut().enumerate() {
            if (i * 7 + seed).is_multiple_of(3) {
                *v = 1.0;
            }
        }
        g
    }

    fn push_n(buf: &mut ReplayBuffer, n: usize) {
        for k in 0..n {
            let g = grid_with(k);
            let g2 = grid_with(k + 1);
            let s = [k as f32; STATE_LEN];
            buf.push(&Transition {
                grid: &g,
                s_b: &s,
                action: k as f32 * 0.01,
                reward: k as f32,
                next_grid: &g2,
                next_s_b: &s,
                done: k % 2 == 0,
                demo: k % 3 == 0,
            });
        }
    }

    #[test]
    fn grids_come_back_exactly_after_bit_packing() {
        let mut buf = ReplayBuffer::new(4);
        push_n(&mut buf, 1);
        let mut batch = Batch::default();
        buf.sample(3, &mut ChaCha8Rng::seed_from_u64(1), &mut batch);
        assert_eq!(&batch.grid[..GRID_LEN], &grid_with(0)[..]);
        assert_eq!(&batch.next_grid[GRID_LEN..2 * GRID_LEN], &grid_with(1)[..]);
        assert_eq!(batch.done, vec![1.0; 3]);
        // Transition 0 is also a demonstration: the flag shares the byte.
        assert_eq!(batch.own, vec![0.0; 3]);
        let mut own = ReplayBuffer::new(4);
        push_n(&mut own, 2);
        let mut b = Batch::default();
        own.sample(16, &mut ChaCha8Rng::seed_from_u64(3), &mut b);
        for k in 0..16 {
            // Transition 1: the actor's, not a real end.
            if b.reward[k] == 1.0 {
                assert_eq!((b.done[k], b.own[k]), (0.0, 1.0));
            }
        }
        assert!(b.reward.contains(&1.0));
    }

    #[test]
    fn mirroring_a_sample_flips_only_that_sample() {
        let mut buf = ReplayBuffer::new(4);
        push_n(&mut buf, 4);
        let mut batch = Batch::default();
        buf.sample(3, &mut ChaCha8Rng::seed_from_u64(2), &mut batch);
        let orig = batch.clone();
        batch.mirror_sample(1);
        assert_eq!(&batch.grid[..GRID_LEN], &orig.grid[..GRID_LEN]);
        assert_eq!(&batch.grid[2 * GRID_LEN..], &orig.grid[2 * GRID_LEN..]);
        let cols = sttw_core::env::observation::GRID_COLS;
        for (i, v) in batch.grid[GRID_LEN..2 * GRID_LEN].iter().enumerate() {
            let (r, c) = (i / cols, i % cols);
            assert_eq!(*v, orig.grid[GRID_LEN + r * cols + cols - 1 - c]);
        }
        assert_eq!(batch.action[1], -orig.action[1]);
        assert_eq!(batch.s_b[STATE_LEN + 1], orig.s_b[STATE_LEN + 1], "speed keeps its sign");
        assert_eq!(batch.next_s_b[STATE_LEN + 5], -orig.next_s_b[STATE_LEN + 5], "roll flips");
        assert_eq!((batch.reward.clone(), batch.done.clone()), (orig.reward.clone(), orig.done.clone()));
        batch.mirror_sample(1);
        assert_eq!(batch, orig);
    }

    #[test]
    fn the_ring_overwrites_the_oldest_when_full() {
        let mut buf = ReplayBuffer::new(3);
        push_n(&mut buf, 5);
        assert_eq!(buf.len(), 3);
        let mut rewards = buf.reward.clone();
        rewards.sort_by(f32::total_cmp);
        assert_eq!(rewards, vec![2.0, 3.0, 4.0]);
    }

    #[test]
    fn a_written_buffer_reads_back_equal() {
        let mut buf = ReplayBuffer::new(5);
        push_n(&mut buf, 7);
        let mut bytes = Vec::new();
        buf.write_to(&mut bytes).unwrap();
        let back = ReplayBuffer::read_from(&mut bytes.as_slice()).unwrap();
        assert_eq!(back, buf);
        assert!(ReplayBuffer::read_from(&mut &b"garbage!and more"[..]).is_err());
        // A version-1 file (no demonstrations then) still reads.
        let mut v1 = ReplayBuffer::new(5);
        for k in 0..3 {
            let g = grid_with(k);
            let s = [k as f32; STATE_LEN];
            v1.push(&Transition {
                grid: &g,
                s_b: &s,
                action: 0.1,
                reward: 1.0,
                next_grid: &g,
                next_s_b: &s,
                done: k == 1,
                demo: false,
            });
        }
        let mut bytes = Vec::new();
        v1.write_to(&mut bytes).unwrap();
        assert_eq!(&bytes[..8], MAGIC);
        bytes[..8].copy_from_slice(MAGIC_V1);
        assert_eq!(ReplayBuffer::read_from(&mut bytes.as_slice()).unwrap(), v1);
    }

    #[test]
    fn shrinking_keeps_the_newest_in_order() {
        let g = [1.0f32; GRID_LEN];
        let sb = [0.0f32; STATE_LEN];
        let mut b = ReplayBuffer::new(5);
        for k in 0..7 {
            b.push(&Transition {
                grid: &g,
                s_b: &sb,
                action: k as f32,
                reward: 0.0,
                next_grid: &g,
                next_s_b: &sb,
                done: false,
                demo: false,
            });
        }
        // Holds 2..=6 with the oldest (2) at `next`.
        b.set_capacity_keep_newest(3);
        assert_eq!((b.len(), b.capacity()), (3, 3));
        assert_eq!(b.action, vec![4.0, 5.0, 6.0]);
        b.push(&Transition {
            grid: &g,
            s_b: &sb,
            action: 7.0,
            reward: 0.0,
            next_grid: &g,
            next_s_b: &sb,
            done: false,
            demo: false,
        });
        assert_eq!(b.action, vec![7.0, 5.0, 6.0], "the oldest (4) is overwritten first");
        let mut c = ReplayBuffer::new(10);
        for k in 0..4 {
            c.push(&Transition {
                grid: &g,
                s_b: &sb,
                action: k as f32,
                reward: 0.0,
                next_grid: &g,
                next_s_b: &sb,
                done: false,
                demo: false,
            });
        }
        c.set_capacity_keep_newest(8);
        assert_eq!((c.len(), c.capacity(), c.action.clone()), (4, 8, vec![0.0, 1.0, 2.0, 3.0]));
    }
}
