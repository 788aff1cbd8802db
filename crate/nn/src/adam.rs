//! Adam (Kingma & Ba) on one flat parameter buffer, with PyTorch's update
//! formula and bias correction, as crate/train's adam.rs writes it on
//! tch tensors:
//!
//! ```text
//! m ← m + (1 − β1)(g − m);   v ← v + (1 − β2)(g² − v)
//! p ← p − (lr / (1 − β1ᵗ)) · m / (√(v / (1 − β2ᵗ)) + ε)
//! ```
//!
//! The moments have the parameters' layout, so a checkpoint can store
//! them as tensors beside the network's.

/// β1, β2, ε (PyTorch's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamConfig {
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self { beta1: 0.9, beta2: 0.999, eps: 1e-8 }
    }
}

/// Adam's state for one network.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    pub cfg: AdamConfig,
    pub lr: f64,
    /// First and second moment estimates, the parameters' layout.
    pub m: Vec<f32>,
    pub v: Vec<f32>,
    /// Steps taken (the bias correction's t).
    pub steps: u64,
}

impl Adam {
    /// Zero moments for `len` parameters.
    pub fn new(len: usize, lr: f64, cfg: AdamConfig) -> Self {
        Self { cfg, lr, m: vec![0.0; len], v: vec![0.0; len], steps: 0 }
    }

    /// One step of `params` along `grads`.
    ///
    /// # Panics
    /// If the lengths differ from the moments'.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert!(params.len() == self.m.len() && grads.len() == self.m.len(), "adam: buffer lengths");
        self.steps += 1;
        let t = self.steps as i32;
        let bc1 = 1.0 - self.cfg.beta1.powi(t);
        let bc2 = 1.0 - self.cfg.beta2.powi(t);
        let (w1, w2) = ((1.0 - self.cfg.beta1) as f32, (1.0 - self.cfg.beta2) as f32);
        let (inv_bc2, eps, step) = ((1.0 / bc2) as f32, self.cfg.eps as f32, (-self.lr / bc1) as f32);
        let k = AdamKernel { params, grads, m: &mut self.m, v: &mut self.v, w1, w2, inv_bc2, eps, step };
        pulp::Arch::new().dispatch(k);
    }
}

/// One Adam step's buffers and scalars, for `pulp`'s dispatcher (the
/// loop compiled for the CPU's vector extension; see crate::conv's
/// `ConvForward`).
struct AdamKernel<'a> {
    params: &'a mut [f32],
    grads: &'a [f32],
    m: &'a mut [f32],
    v: &'a mut [f32],
    w1: f32,
    w2: f32,
    inv_bc2: f32,
    eps: f32,
    step: f32,
}

impl pulp::WithSimd for AdamKernel<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        let (w1, w2, inv_bc2, eps, step) = (self.w1, self.w2, self.inv_bc2, self.eps, self.step);
        for (((p, &g), m), v) in self.params.iter_mut().zip(self.grads).zip(self.m.iter_mut()).zip(self.v.iter_mut()) {
            *m += w1 * (g - *m);
            *v += w2 * (g * g - *v);
            *p += step * *m / ((*v * inv_bc2).sqrt() + eps);
        }
    }
}

/// `target ← target + τ (source − target)` (eqs. 7–8), PyTorch's `lerp_`
/// (which, for τ ≥ ½, computes `source − (source − target)(1 − τ)`).
pub fn soft_update(target: &mut [f32], source: &[f32], tau: f64) {
    assert_eq!(target.len(), source.len(), "soft_update: buffer lengths");
    let w = tau as f32;
    if w < 0.5 {
        for (t, &s) in target.iter_mut().zip(source) {
            *t += w * (s - *t);
        }
    } else {
        for (t, &s) in target.iter_mut().zip(source) {
            *t = s - (s - *t) * (1.0 - w);
        }
    }
}
