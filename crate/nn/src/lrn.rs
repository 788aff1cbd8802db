//! Cross-channel (local response) normalisation, eq. (3), with ONNX
//! `LRN` semantics:
//!
//! `y_c = x_c / (K + α/n · Σ_{c' ∈ W(c)} x_{c'}²)^β`, the window
//! `W(c) = c − ⌊(n−1)/2⌋ … c + ⌈(n−1)/2⌉`, zero-padded at the ends.
//!
//! α is divided by the window size `n`, as ONNX, MATLAB's
//! `crossChannelNormalizationLayer` and PyTorch's `local_response_norm`
//! (an average pool of x²) all do. PyTorch pads its window ⌊n/2⌋ channels
//! before and ⌊(n−1)/2⌋ after: the same as ONNX for odd n (ours: 3), the
//! mirror image for even n; crate/train's tch net and its ONNX export
//! follow ONNX, and so does this.
//!
//! Layout: `[B, C, P]` (P positions per channel plane, contiguous), the
//! convolution's output. One fused pass forward keeps `s^−β` and
//! s (the denominator's base) for one fused pass backward.

/// The normalisation's constants and sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lrn {
    pub channels: usize,
    /// Positions per channel plane.
    pub plane: usize,
    /// Window size n.
    pub size: usize,
    pub alpha: f32,
    pub beta: f32,
    pub k: f32,
}

impl Lrn {
    /// Channels before and after `c` in its window.
    #[inline(always)]
    fn reach(&self) -> (usize, usize) {
        ((self.size - 1) / 2, self.size / 2)
    }

    /// Window of channel `c`, clipped to the channels there are.
    #[inline(always)]
    fn window(&self, c: usize) -> std::ops::Range<usize> {
        let (lo, hi) = self.reach();
        c.saturating_sub(lo)..(c + hi + 1).min(self.channels)
    }

    #[inline(always)]
    fn sample_len(&self) -> usize {
        self.channels * self.plane
    }

    /// `y ← lrn(x)`; keeps `inv = s^−β` and the base `q = s` for
    /// [`backward`](Self::backward) (which divides by s: forward passes
    /// outnumber backward ones 6.5 to 2.5 in a TD3 update). All
    /// `[B, C, P]`.
    pub fn forward(&self, x: &[f32], y: &mut [f32], inv: &mut [f32], q: &mut [f32], batch: usize) {
        pulp::Arch::new().dispatch(LrnForward { lrn: self, x, y, kept: Some((inv, q)), batch });
    }

    /// `y ← lrn(x)` keeping nothing, for a pass no backward pass follows
    /// (target networks; 5 of a TD3 update's 6.5 forward passes through
    /// the LRN).
    pub fn infer(&self, x: &[f32], y: &mut [f32], batch: usize) {
        pulp::Arch::new().dispatch(LrnForward { lrn: self, x, y, kept: None, batch });
    }

    /// The loops, inlined into the dispatcher's vector-extension function.
    #[inline(always)]
    fn forward_loops(&self, x: &[f32], y: &mut [f32], mut kept: Option<(&mut [f32], &mut [f32])>, batch: usize) {
        let (n, p) = (batch * self.sample_len(), self.plane);
        assert!(x.len() >= n && y.len() >= n, "lrn: batch {batch} does not fit");
        if let Some((inv, q)) = &kept {
            assert!(inv.len() >= n && q.len() >= n, "lrn: batch {batch} does not fit its kept values");
        }
        let scale = self.alpha / self.size as f32;
        // s^−β for η = 0.75 as two square roots (exact to rounding, and
        // vector instructions where `powf` is a library call per element).
        let three_quarters = self.beta == 0.75;
        let inv_pow = |base: f32| {
            if three_quarters {
                let r = base.sqrt();
                1.0 / (r * r.sqrt())
            } else {
                base.powf(-self.beta)
            }
        };
        for s in 0..batch {
            let o = s * self.sample_len();
            for c in 0..self.channels {
                let at = o + c * p;
                // s = K + α/n Σ x², accumulated plane-wise in y.
                let acc = &mut y[at..at + p];
                acc.fill(0.0);
                for c2 in self.window(c) {
                    let xc2 = &x[o + c2 * p..o + (c2 + 1) * p];
                    for (a, &v) in acc.iter_mut().zip(xc2) {
                        *a += v * v;
                    }
                }
                let (xc, yc) = (&x[at..at + p], &mut y[at..at + p]);
                match &mut kept {
                    Some((inv, q)) => {
                        let (ic, qc) = (&mut inv[at..at + p], &mut q[at..at + p]);
                        for i in 0..p {
                            let base = self.k + scale * yc[i];
                            let r = inv_pow(base);
                            (ic[i], qc[i], yc[i]) = (r, base, xc[i] * r);
                        }
                    }
                    None => {
                        for i in 0..p {
                            yc[i] = xc[i] * inv_pow(self.k + scale * yc[i]);
                        }
                    }
                }
            }
        }
    }

    /// `dx ← ∂L/∂x` from `dy`:
    /// `dx_c' = dy_c'·s_c'^−β − (2αβ/n)·x_c'·Σ_{c: c' ∈ W(c)} dy_c·x_c·s_c^−β−1`.
    /// `u` is scratch of one sample's length (`C·P`).
    #[allow(clippy::too_many_arguments)]
    pub fn backward(&self, x: &[f32], inv: &[f32], q: &[f32], dy: &[f32], dx: &mut [f32], u: &mut [f32], batch: usize) {
        pulp::Arch::new().dispatch(LrnBackward { lrn: self, x, inv, q, dy, dx, u, batch });
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn backward_loops(
        &self,
        x: &[f32],
        inv: &[f32],
        q: &[f32],
        dy: &[f32],
        dx: &mut [f32],
        u: &mut [f32],
        batch: usize,
    ) {
        let (len, p) = (self.sample_len(), self.plane);
        let n = batch * len;
        assert!(x.len() >= n && dy.len() >= n && dx.len() >= n && u.len() >= len, "lrn backward: sizes");
        let coef = 2.0 * self.alpha * self.beta / self.size as f32;
        for s in 0..batch {
            let o = s * len;
            for i in 0..len {
                u[i] = dy[o + i] * x[o + i] * inv[o + i] / q[o + i];
            }
            for c2 in 0..self.channels {
                let d = &mut dx[o + c2 * p..o + (c2 + 1) * p];
                // Σ over the channels c whose window holds c2, plane-wise.
                d.fill(0.0);
                for c in 0..self.channels {
                    if self.window(c).contains(&c2) {
                        for (a, &v) in d.iter_mut().zip(&u[c * p..(c + 1) * p]) {
                            *a += v;
                        }
                    }
                }
                let r = o + c2 * p;
                for i in 0..p {
                    d[i] = dy[r + i] * inv[r + i] - coef * x[r + i] * d[i];
                }
            }
        }
    }
}

/// [`Lrn::forward`]'s arguments, for `pulp`'s dispatcher (see
/// crate::conv's `ConvForward`: the loops compiled for AVX2 + FMA).
struct LrnForward<'a> {
    lrn: &'a Lrn,
    x: &'a [f32],
    y: &'a mut [f32],
    kept: Option<(&'a mut [f32], &'a mut [f32])>,
    batch: usize,
}

impl pulp::WithSimd for LrnForward<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        self.lrn.forward_loops(self.x, self.y, self.kept, self.batch)
    }
}

/// [`Lrn::backward`]'s arguments.
struct LrnBackward<'a> {
    lrn: &'a Lrn,
    x: &'a [f32],
    inv: &'a [f32],
    q: &'a [f32],
    dy: &'a [f32],
    dx: &'a mut [f32],
    u: &'a mut [f32],
    batch: usize,
}

impl pulp::WithSimd for LrnBackward<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        self.lrn.backward_loops(self.x, self.inv, self.q, self.dy, self.dx, self.u, self.batch)
    }
}
