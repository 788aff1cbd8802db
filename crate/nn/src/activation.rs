//! Element-wise activations, in place, with their backward passes written
//! from the outputs (what the forward pass keeps).

/// `x ← max(x, 0)`.
pub fn relu(x: &mut [f32]) {
    for v in x {
        *v = v.max(0.0);
    }
}

/// `dy ← dy · [y > 0]` for `y = relu(x)` (PyTorch's choice at 0: no
/// gradient).
pub fn relu_backward(dy: &mut [f32], y: &[f32]) {
    assert_eq!(dy.len(), y.len(), "relu_backward: {} gradients for {} outputs", dy.len(), y.len());
    for (d, &v) in dy.iter_mut().zip(y) {
        if v <= 0.0 {
            *d = 0.0;
        }
    }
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
