//! Element-wise activations, in place, with their backward passes written
//! from the outputs (what the forward pass keeps). ReLU's loops run in
//! `pulp`'s dispatcher, compiled for the CPU's vector extension.

/// `x ← max(x, 0)`.
pub fn relu(x: &mut [f32]) {
    pulp::Arch::new().dispatch(Relu(x));
}

/// [`relu`]'s slice, for `pulp`'s dispatcher (see crate::conv's
/// `ConvForward`).
struct Relu<'a>(&'a mut [f32]);

impl pulp::WithSimd for Relu<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        for v in self.0 {
            *v = v.max(0.0);
        }
    }
}

/// [`relu_backward`]'s slices.
struct ReluBackward<'a>(&'a mut [f32], &'a [f32]);

impl pulp::WithSimd for ReluBackward<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        for (d, &v) in self.0.iter_mut().zip(self.1) {
            *d = if v > 0.0 { *d } else { 0.0 };
        }
    }
}

/// `dy ← dy · [y > 0]` for `y = relu(x)` (PyTorch's choice at 0: no
/// gradient).
pub fn relu_backward(dy: &mut [f32], y: &[f32]) {
    assert_eq!(dy.len(), y.len(), "relu_backward: {} gradients for {} outputs", dy.len(), y.len());
    pulp::Arch::new().dispatch(ReluBackward(dy, y));
}

/// `x ← tanh(x)`.
pub fn tanh(x: &mut [f32]) {
    for v in x {
        *v = v.tanh();
    }
}

/// `dy ← dy · (1 − y²)` for `y = tanh(x)`.
pub fn tanh_backward(dy: &mut [f32], y: &[f32]) {
    assert_eq!(dy.len(), y.len(), "tanh_backward: {} gradients for {} outputs", dy.len(), y.len());
    for (d, &v) in dy.iter_mut().zip(y) {
        *d *= 1.0 - v * v;
    }
}
