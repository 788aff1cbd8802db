//! The convolution of §3.4: one input channel (the grid `s_A`) to a few
//! output planes, a square kernel, a stride, no padding.
//!
//! Layouts (PyTorch's `nn.Conv2d`): weights `[channels, 1, k, k]`, bias
//! `[channels]`; input `[B, side, side]` row-major, first *prepared*
//! ([`Conv::prepare`]); output `[B, channels, out, out]` (the flattening
//! FC1 reads). The grid is an input, never trained, so the backward pass
//! gives the weights' gradients only.
//!
//! Why direct loops and not an im2col GEMM: the product would be
//! `[B·169, 25]·[25, 4]`, four columns wide, where GEMM kernels run far
//! below their rate. Instead each sample's input is split once by column
//! phase (x mod stride), so that the cells one tap reads along an output
//! row are contiguous; each tap is then two 8-lane FMAs per channel over
//! a block of 16 output columns (the 13 of a row), with the input cells
//! loaded once for four channels. The loops run in `pulp`'s dispatcher,
//! compiled for the CPU's vector extension (AVX2 + FMA here; one lane on
//! wasm32). One batch of grids is prepared once and read by every net
//! of an update.

/// Largest input side the column table of [`Conv::prepare`] holds.
pub const MAX_SIDE: usize = 256;
/// Largest kernel (taps = side²) the tap tables hold.
pub const MAX_TAPS: usize = 64;
/// Channels computed together: each tap's input cells are loaded once
/// for all of them.
const GROUP: usize = 4;
/// Most channel groups the tap tables hold.
const MAX_GROUPS: usize = 4;
/// Most output channels (the tap tables' groups).
pub const MAX_CHANNELS: usize = GROUP * MAX_GROUPS;
/// Output columns computed together: two 256-bit vectors (the paper's
/// 13-wide rows in one block).
const BLOCK: usize = 16;

/// Sizes of the convolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Conv {
    /// Side of the square input.
    pub side: usize,
    pub channels: usize,
    pub kernel: usize,
    pub stride: usize,
}

impl Conv {
    /// # Panics
    /// If the kernel does not fit the input or has more than
    /// [`MAX_TAPS`] taps, the side is above [`MAX_SIDE`], or there are more
    /// than 16 channels.
    pub fn new(side: usize, channels: usize, kernel: usize, stride: usize) -> Self {
        assert!(kernel >= 1 && kernel <= side && stride >= 1, "conv: kernel {kernel}, stride {stride}, side {side}");
        assert!(side <= MAX_SIDE, "conv: side {side} above {MAX_SIDE}");
        assert!(kernel * kernel <= MAX_TAPS, "conv: a {kernel}×{kernel} kernel has more than {MAX_TAPS} taps");
        assert!(channels <= GROUP * MAX_GROUPS, "conv: {channels} channels, more than {}", GROUP * MAX_GROUPS);
        Self { side, channels, kernel, stride }
    }

    #[inline(always)]
    pub fn out_side(&self) -> usize {
        (self.side - self.kernel) / self.stride + 1
    }

    /// Output positions per channel.
    #[inline(always)]
    pub fn plane(&self) -> usize {
        self.out_side() * self.out_side()
    }

    /// Values per sample out.
    #[inline(always)]
    pub fn out_len(&self) -> usize {
        self.channels * self.plane()
    }

    #[inline(always)]
    pub fn weight_len(&self) -> usize {
        self.channels * self.kernel * self.kernel
    }

    /// Length of one phase row of a prepared sample: the cells of one
    /// column phase, and zeros up to the end of the last block read.
    #[inline(always)]
    fn phase_len(&self) -> usize {
        let last_block = (self.out_side() - 1) / BLOCK * BLOCK;
        self.side.div_ceil(self.stride).max((self.kernel - 1) / self.stride + last_block + BLOCK)
    }

    /// Values per prepared sample.
    #[inline(always)]
    pub fn prepared_len(&self) -> usize {
        self.side * self.stride * self.phase_len()
    }

    /// Channel groups of [`GROUP`].
    #[inline(always)]
    fn groups(&self) -> usize {
        self.channels.div_ceil(GROUP)
    }

    /// Length of the weight gradients' lane accumulators.
    #[inline(always)]
    fn lanes_len(&self) -> usize {
        self.groups() * self.kernel * self.kernel * GROUP * BLOCK
    }

    /// Length of the scratch buffer [`backward`](Self::backward) takes:
    /// the weight gradients' lane accumulators and one block of output
    /// gradients.
    pub fn scratch_len(&self) -> usize {
        self.lanes_len() + self.out_side() * GROUP * BLOCK
    }

    /// Writes `batch` samples of `x` (`[B, side, side]`) into `prepared`
    /// (`[B, prepared_len]`) by column phase:
    /// `prepared[s][row][x mod stride][x / stride] = x[s][row][x]`, so that
    /// the cells a tap reads along an output row are contiguous. The
    /// padding past each phase row is never written: `prepared` must start
    /// zeroed (as [`crate::two_branch::Grids`] does) and keeps its zeros.
    pub fn prepare(&self, x: &[f32], prepared: &mut [f32], batch: usize) {
        let (input, plen, pl, st) = (self.side * self.side, self.prepared_len(), self.phase_len(), self.stride);
        assert!(x.len() >= batch * input && prepared.len() >= batch * plen, "conv prepare: batch {batch}");
        // Where column x goes within a row's phase rows.
        let mut to = [0usize; MAX_SIDE];
        for (x, t) in to.iter_mut().enumerate().take(self.side) {
            *t = (x % st) * pl + x / st;
        }
        for s in 0..batch {
            let (xs, d) = (&x[s * input..(s + 1) * input], &mut prepared[s * plen..(s + 1) * plen]);
            for (src, dst) in xs.chunks_exact(self.side).zip(d.chunks_exact_mut(st * pl)) {
                for (&v, &t) in src.iter().zip(&to) {
                    dst[t] = v;
                }
            }
        }
    }

    /// Where tap `(ky, kx)` (index `ky·k + kx`) starts reading, from the
    /// start of an output row's first input row in a prepared sample; an
    /// output row `oy` starts at `oy · stride² · phase_len`.
    #[inline(always)]
    fn tap_offsets(&self) -> [usize; MAX_TAPS] {
        let (k, st, pl) = (self.kernel, self.stride, self.phase_len());
        let mut off = [0; MAX_TAPS];
        for ky in 0..k {
            for kx in 0..k {
                off[ky * k + kx] = (ky * st + kx % st) * pl + kx / st;
            }
        }
        off
    }

    /// The weights tap-major, [`GROUP`] channels per tap, zero past the
    /// last channel: `[groups][taps][GROUP]`.
    #[inline(always)]
    fn weights_by_tap(&self, w: &[f32]) -> [[[f32; GROUP]; MAX_TAPS]; MAX_GROUPS] {
        let taps = self.kernel * self.kernel;
        let mut wt = [[[0.0; GROUP]; MAX_TAPS]; MAX_GROUPS];
        for c in 0..self.channels {
            for t in 0..taps {
                wt[c / GROUP][t][c % GROUP] = w[c * taps + t];
            }
        }
        wt
    }

    /// `z ← conv(x) + bias` for `batch` samples, `xp` the prepared input
    /// ([`prepare`](Self::prepare)).
    pub fn forward(&self, w: &[f32], bias: &[f32], xp: &[f32], z: &mut [f32], batch: usize) {
        pulp::Arch::new().dispatch(ConvForward { conv: self, w, bias, xp, z, batch });
    }

    /// [`forward`](Self::forward)'s loops in `simd`'s vectors, inlined
    /// into the dispatcher's function compiled for that extension.
    #[inline(always)]
    fn forward_simd<S: pulp::Simd>(&self, simd: S, w: &[f32], bias: &[f32], xp: &[f32], z: &mut [f32], batch: usize) {
        let (k, o, plen, plane) = (self.kernel, self.out_side(), self.prepared_len(), self.plane());
        assert!(w.len() == self.weight_len() && bias.len() == self.channels, "conv: weight shapes");
        assert!(xp.len() >= batch * plen && z.len() >= batch * self.out_len(), "conv: batch {batch} does not fit");
        let nv = vectors_per_block::<S>();
        let (off, taps, row_step) = (self.tap_offsets(), k * k, self.stride * self.stride * self.phase_len());
        let wt = self.weights_by_tap(w);
        let zero = simd.splat_f32s(0.0);
        for s in 0..batch {
            let d = &xp[s * plen..(s + 1) * plen];
            let zs = &mut z[s * self.out_len()..(s + 1) * self.out_len()];
            for (g, wg) in wt.iter().enumerate().take(self.groups()) {
                let used = GROUP.min(self.channels - g * GROUP);
                for oy in 0..o {
                    for ox0 in (0..o).step_by(BLOCK) {
                        let mut acc = [[zero; BLOCK]; GROUP];
                        for (l, a) in acc.iter_mut().enumerate().take(used) {
                            *a = [simd.splat_f32s(bias[g * GROUP + l]); BLOCK];
                        }
                        let rows = &d[oy * row_step + ox0..];
                        for (wl, &at) in wg.iter().zip(&off[..taps]) {
                            let (src, _) = S::as_simd_f32s(&rows[at..at + BLOCK]);
                            for l in 0..GROUP {
                                let wv = simd.splat_f32s(wl[l]);
                                for v in 0..nv {
                                    acc[l][v] = simd.mul_add_f32s(wv, src[v], acc[l][v]);
                                }
                            }
                        }
                        // A whole block's store runs past the row into
                        // cells written later (the next block or row of
                        // the plane); only at a plane's end is it cut.
                        let n = BLOCK.min(o - ox0);
                        let whole = oy * o + ox0 + BLOCK <= plane;
                        for (l, a) in acc.iter().enumerate().take(used) {
                            let at = (g * GROUP + l) * plane + oy * o + ox0;
                            if whole {
                                let (dst, _) = S::as_mut_simd_f32s(&mut zs[at..at + BLOCK]);
                                dst.copy_from_slice(&a[..nv]);
                            } else {
                                let mut out = [0.0f32; BLOCK];
                                S::as_mut_simd_f32s(&mut out).0.copy_from_slice(&a[..nv]);
                                zs[at..at + n].copy_from_slice(&out[..n]);
                            }
                        }
                    }
                }
            }
        }
    }

    /// `dw ← ∂L/∂w`, `db ← ∂L/∂bias` (overwritten) from `dz = ∂L/∂z`;
    /// `xp` as for [`forward`](Self::forward), `scratch` of
    /// [`scratch_len`](Self::scratch_len).
    pub fn backward(&self, xp: &[f32], dz: &[f32], dw: &mut [f32], db: &mut [f32], batch: usize, scratch: &mut [f32]) {
        pulp::Arch::new().dispatch(ConvBackward { conv: self, xp, dz, dw, db, batch, scratch });
    }

    /// Per sample, channel group and block of output columns: for each
    /// tap, the products over the output rows summed in `simd`'s
    /// registers, then added once into that weight's lane accumulators.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn backward_simd<S: pulp::Simd>(
        &self,
        simd: S,
        xp: &[f32],
        dz: &[f32],
        dw: &mut [f32],
        db: &mut [f32],
        batch: usize,
        scratch: &mut [f32],
    ) {
        let (k, o, plen, plane) = (self.kernel, self.out_side(), self.prepared_len(), self.plane());
        assert!(dw.len() == self.weight_len() && db.len() == self.channels, "conv backward: weight shapes");
        assert!(xp.len() >= batch * plen && dz.len() >= batch * self.out_len(), "conv backward: batch");
        let nv = vectors_per_block::<S>();
        let (lanes, gbuf) = scratch[..self.scratch_len()].split_at_mut(self.lanes_len());
        lanes.fill(0.0);
        db.fill(0.0);
        let (off, taps, row_step) = (self.tap_offsets(), k * k, self.stride * self.stride * self.phase_len());
        let zero = simd.splat_f32s(0.0);
        for s in 0..batch {
            let d = &xp[s * plen..(s + 1) * plen];
            let dzs = &dz[s * self.out_len()..(s + 1) * self.out_len()];
            for g in 0..self.groups() {
                let used = GROUP.min(self.channels - g * GROUP);
                let lg = &mut lanes[g * taps * GROUP * BLOCK..(g + 1) * taps * GROUP * BLOCK];
                for ox0 in (0..o).step_by(BLOCK) {
                    // The block's output gradients `[oy][GROUP][BLOCK]`,
                    // zero past the row's end and the last channel.
                    let n = BLOCK.min(o - ox0);
                    if used < GROUP {
                        gbuf.fill(0.0);
                    }
                    let mut keep = [0.0f32; BLOCK];
                    keep[..n].fill(1.0);
                    let (keep, _) = S::as_simd_f32s(&keep);
                    for oy in 0..o {
                        let whole = oy * o + ox0 + BLOCK <= plane;
                        for l in 0..used {
                            let at = (g * GROUP + l) * plane + oy * o + ox0;
                            db[g * GROUP + l] += dzs[at..at + n].iter().sum::<f32>();
                            let dst = &mut gbuf[(oy * GROUP + l) * BLOCK..][..BLOCK];
                            if whole {
                                // A whole block, the cells past the row
                                // zeroed by `keep`.
                                let (src, _) = S::as_simd_f32s(&dzs[at..at + BLOCK]);
                                let (dst, _) = S::as_mut_simd_f32s(dst);
                                for v in 0..nv {
                                    dst[v] = simd.mul_f32s(src[v], keep[v]);
                                }
                            } else {
                                dst[..n].copy_from_slice(&dzs[at..at + n]);
                                dst[n..].fill(0.0);
                            }
                        }
                    }
                    for (t, &at) in off[..taps].iter().enumerate() {
                        let mut acc = [[zero; BLOCK]; GROUP];
                        for oy in 0..o {
                            let from = oy * row_step + ox0 + at;
                            let (src, _) = S::as_simd_f32s(&d[from..from + BLOCK]);
                            for (l, a) in acc.iter_mut().enumerate() {
                                let (gy, _) = S::as_simd_f32s(&gbuf[(oy * GROUP + l) * BLOCK..][..BLOCK]);
                                for v in 0..nv {
                                    a[v] = simd.mul_add_f32s(gy[v], src[v], a[v]);
                                }
                            }
                        }
                        for (l, a) in acc.iter().enumerate() {
                            let at = (t * GROUP + l) * BLOCK;
                            let (lt, _) = S::as_mut_simd_f32s(&mut lg[at..at + BLOCK]);
                            for v in 0..nv {
                                lt[v] = simd.add_f32s(lt[v], a[v]);
                            }
                        }
                    }
                }
            }
        }
        for c in 0..self.channels {
            let (g, l) = (c / GROUP, c % GROUP);
            for t in 0..taps {
                let at = ((g * taps + t) * GROUP + l) * BLOCK;
                dw[c * taps + t] = lanes[at..at + BLOCK].iter().sum();
            }
        }
    }
}

/// Vectors of `S` in one block of [`BLOCK`] columns.
///
/// # Panics
/// If a vector is wider than a block or does not divide it.
#[inline(always)]
fn vectors_per_block<S: pulp::Simd>() -> usize {
    let lanes = core::mem::size_of::<S::f32s>() / core::mem::size_of::<f32>();
    assert!(lanes <= BLOCK && BLOCK.is_multiple_of(lanes), "conv: {lanes}-lane vectors do not tile a block of {BLOCK}");
    BLOCK / lanes
}

/// [`Conv::forward`]'s arguments, for `pulp`'s dispatcher: its
/// `with_simd`, inlined into a function compiled for AVX2 + FMA (or
/// another extension), inlines the loops (a closure would be compiled
/// apart, for the baseline).
struct ConvForward<'a> {
    conv: &'a Conv,
    w: &'a [f32],
    bias: &'a [f32],
    xp: &'a [f32],
    z: &'a mut [f32],
    batch: usize,
}

impl pulp::WithSimd for ConvForward<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        self.conv.forward_simd(simd, self.w, self.bias, self.xp, self.z, self.batch)
    }
}

/// [`Conv::backward`]'s arguments (see [`ConvForward`]).
struct ConvBackward<'a> {
    conv: &'a Conv,
    xp: &'a [f32],
    dz: &'a [f32],
    dw: &'a mut [f32],
    db: &'a mut [f32],
    batch: usize,
    scratch: &'a mut [f32],
}

impl pulp::WithSimd for ConvBackward<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        self.conv.backward_simd(simd, self.xp, self.dz, self.dw, self.db, self.batch, self.scratch)
    }
}
