//! The convolution of §3.4: one input channel (the grid `s_A`) to a few
//! output planes, a square kernel, a stride, no padding.
//!
//! Layouts (PyTorch's `nn.Conv2d`): weights `[channels, 1, k, k]`, bias
//! `[channels]`; input `[B, side, side]` row-major; output
//! `[B, channels, out, out]` (the flattening FC1 reads). The grid is an
//! input, never trained, so the backward pass gives the weights'
//! gradients only.
//!
//! Why direct loops and not an im2col GEMM: the product would be
//! `[B·169, 25]·[25, 4]`, four columns wide, where GEMM kernels run far
//! below their rate. Here each output position loads its 25 input cells
//! once and updates four channels at a time (one SIMD FMA per tap).

/// Channels computed together: one 128-bit lane group.
const LANES: usize = 4;
/// Largest kernel (taps = side²) the stack buffers hold.
pub const MAX_TAPS: usize = 64;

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
    /// [`MAX_TAPS`] taps.
    pub fn new(side: usize, channels: usize, kernel: usize, stride: usize) -> Self {
        assert!(kernel >= 1 && kernel <= side && stride >= 1, "conv: kernel {kernel}, stride {stride}, side {side}");
        assert!(kernel * kernel <= MAX_TAPS, "conv: a {kernel}×{kernel} kernel has more than {MAX_TAPS} taps");
        Self { side, channels, kernel, stride }
    }

    pub fn out_side(&self) -> usize {
        (self.side - self.kernel) / self.stride + 1
    }

    /// Output positions per channel.
    pub fn plane(&self) -> usize {
        self.out_side() * self.out_side()
    }

    /// Values per sample out.
    pub fn out_len(&self) -> usize {
        self.channels * self.plane()
    }

    pub fn weight_len(&self) -> usize {
        self.channels * self.kernel * self.kernel
    }

    fn taps(&self) -> usize {
        self.kernel * self.kernel
    }

    /// Offset of each tap from a window's top-left cell.
    fn tap_offsets(&self) -> [usize; MAX_TAPS] {
        let mut off = [0; MAX_TAPS];
        for ky in 0..self.kernel {
            for kx in 0..self.kernel {
                off[ky * self.kernel + kx] = ky * self.side + kx;
            }
        }
        off
    }

    /// Top-left input cell of output position `p` (row-major in the plane).
    fn window(&self, p: usize) -> usize {
        let o = self.out_side();
        (p / o) * self.stride * self.side + (p % o) * self.stride
    }

    /// `z ← conv(x) + bias` for `batch` samples.
    pub fn forward(&self, w: &[f32], bias: &[f32], x: &[f32], z: &mut [f32], batch: usize) {
        let (taps, plane, input) = (self.taps(), self.plane(), self.side * self.side);
        assert!(w.len() == self.weight_len() && bias.len() == self.channels, "conv: weight shapes");
        assert!(x.len() >= batch * input && z.len() >= batch * self.out_len(), "conv: batch {batch} does not fit");
        let off = self.tap_offsets();
        for c0 in (0..self.channels).step_by(LANES) {
            let lanes = LANES.min(self.channels - c0);
            // Weights tap-major, LANES channels per tap (zeros past the last).
            let mut wt = [[0.0f32; LANES]; MAX_TAPS];
            let mut b0 = [0.0f32; LANES];
            for l in 0..lanes {
                b0[l] = bias[c0 + l];
                for t in 0..taps {
                    wt[t][l] = w[(c0 + l) * taps + t];
                }
            }
            for s in 0..batch {
                let xs = &x[s * input..(s + 1) * input];
                let zs = &mut z[s * self.out_len()..(s + 1) * self.out_len()];
                for p in 0..plane {
                    let base = self.window(p);
                    let mut acc = b0;
                    for t in 0..taps {
                        let v = xs[base + off[t]];
                        for l in 0..LANES {
                            acc[l] += wt[t][l] * v;
                        }
                    }
                    for l in 0..lanes {
                        zs[(c0 + l) * plane + p] = acc[l];
                    }
                }
            }
        }
    }

    /// `dw ← ∂L/∂w`, `db ← ∂L/∂bias` (overwritten) from `dz = ∂L/∂z`.
    pub fn backward(&self, x: &[f32], dz: &[f32], dw: &mut [f32], db: &mut [f32], batch: usize) {
        let (taps, plane, input) = (self.taps(), self.plane(), self.side * self.side);
        assert!(dw.len() == self.weight_len() && db.len() == self.channels, "conv backward: weight shapes");
        assert!(x.len() >= batch * input && dz.len() >= batch * self.out_len(), "conv backward: batch");
        let off = self.tap_offsets();
        for c0 in (0..self.channels).step_by(LANES) {
            let lanes = LANES.min(self.channels - c0);
            let mut gw = [[0.0f32; LANES]; MAX_TAPS];
            let mut gb = [0.0f32; LANES];
            for s in 0..batch {
                let xs = &x[s * input..(s + 1) * input];
                let dzs = &dz[s * self.out_len()..(s + 1) * self.out_len()];
                for p in 0..plane {
                    let mut d = [0.0f32; LANES];
                    for l in 0..lanes {
                        d[l] = dzs[(c0 + l) * plane + p];
                    }
                    for l in 0..LANES {
                        gb[l] += d[l];
                    }
                    let base = self.window(p);
                    for t in 0..taps {
                        let v = xs[base + off[t]];
                        for l in 0..LANES {
                            gw[t][l] += d[l] * v;
                        }
                    }
                }
            }
            for l in 0..lanes {
                db[c0 + l] = gb[l];
                for t in 0..taps {
                    dw[(c0 + l) * taps + t] = gw[t][l];
                }
            }
        }
    }
}
