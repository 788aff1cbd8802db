//! A fully connected layer `y = x·Wᵀ + b` on a batch.
//!
//! Layouts (PyTorch's `nn.Linear`, so weights copy one to one): `W`
//! `[out, in]` row-major, `b` `[out]`; inputs `[B, in]` and outputs
//! `[B, out]` are batch-major, given as [`View`]s so that a layer can read
//! or write a block of columns of a wider matrix (the concatenation of the
//! two branches is FC1 and FC2 writing side by side into one `[B, 192]`
//! buffer: no copy forward, none backward).

use crate::matmul::{matmul, View};

/// Sizes of one layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Linear {
    pub inputs: usize,
    pub outputs: usize,
}

impl Linear {
    pub fn weight_len(&self) -> usize {
        self.inputs * self.outputs
    }

    fn w_view(&self) -> View {
        View::rows(self.outputs, self.inputs)
    }

    /// `y ← x·Wᵀ + b`.
    pub fn forward(&self, w: &[f32], b: &[f32], x: &[f32], xv: View, y: &mut [f32], yv: View) {
        assert!(xv.cols == self.inputs && yv.cols == self.outputs && b.len() == self.outputs, "linear: shapes");
        for i in 0..yv.rows {
            let row = yv.offset + i * yv.row_stride;
            if yv.col_stride == 1 {
                y[row..row + self.outputs].copy_from_slice(b);
            } else {
                for (j, &bj) in b.iter().enumerate() {
                    y[row + j * yv.col_stride] = bj;
                }
            }
        }
        matmul(y, yv, x, xv, w, self.w_view().t(), true);
    }

    /// From `dy` (`∂L/∂y`): `dw ← dyᵀ·x`, `db ← Σ_batch dy` (both
    /// overwritten), and, if asked, `dx ← dy·W` (overwritten).
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        w: &[f32],
        x: &[f32],
        xv: View,
        dy: &[f32],
        dyv: View,
        params: Option<(&mut [f32], &mut [f32])>,
        dx: Option<(&mut [f32], View)>,
    ) {
        assert!(xv.cols == self.inputs && dyv.cols == self.outputs && xv.rows == dyv.rows, "linear backward: shapes");
        if let Some((dw, db)) = params {
            matmul(dw, self.w_view(), dy, dyv.t(), x, xv, false);
            db.fill(0.0);
            for i in 0..dyv.rows {
                let row = dyv.offset + i * dyv.row_stride;
                if dyv.col_stride == 1 {
                    for (d, &g) in db.iter_mut().zip(&dy[row..row + self.outputs]) {
                        *d += g;
                    }
                } else {
                    for (j, d) in db.iter_mut().enumerate() {
                        *d += dy[row + j * dyv.col_stride];
                    }
                }
            }
        }
        if let Some((dx, dxv)) = dx {
            matmul(dx, dxv, dy, dyv, w, self.w_view(), false);
        }
    }
}
