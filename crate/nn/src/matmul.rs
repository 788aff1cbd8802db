//! Matrix products through the `gemm` crate, behind a safe, bounds-checked
//! call: the only `unsafe` of the crate.
//!
//! Why `gemm`: measured on the products of one update at batch 250, one
//! thread (`cargo bench -p sttw-nn --bench gemm`, 2026-12-22, AMD EPYC,
//! AVX2 + FMA), the sum of the twelve products of FC1–FC4 forward and
//! backward took 2.09 ms with `gemm` 0.18 and 2.34 ms with
//! `matrixmultiply` 0.3 (a naive loop: 102 ms); FC1's forward
//! 250×676×128 ran at 82 GFLOP/s against `matrixmultiply`'s 69 and
//! PyTorch's 78 (MKL, one thread, same machine, same hour), and the thin
//! products (FC4, 128 → 1) at 20–30 GFLOP/s against 4–11: `gemm` has
//! kernels for narrow shapes, `matrixmultiply` pads them to its 8×8
//! micro-kernel. Both build for wasm32-unknown-unknown.
#![allow(unsafe_code)]

/// Where a matrix lies in a slice: element `(i, j)` is at
/// `offset + i·row_stride + j·col_stride`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct View {
    pub rows: usize,
    pub cols: usize,
    pub row_stride: usize,
    pub col_stride: usize,
    pub offset: usize,
}

impl View {
    /// A dense row-major `rows × cols` matrix at the start of its slice.
    pub fn rows(rows: usize, cols: usize) -> Self {
        Self { rows, cols, row_stride: cols, col_stride: 1, offset: 0 }
    }

    /// Columns `first .. first + cols` of a row-major matrix whose rows are
    /// `width` long: how one branch's output is a block of the
    /// concatenation.
    pub fn columns(rows: usize, width: usize, first: usize, cols: usize) -> Self {
        Self { rows, cols, row_stride: width, col_stride: 1, offset: first }
    }

    /// The transpose, without moving anything.
    pub fn t(self) -> Self {
        Self { rows: self.cols, cols: self.rows, row_stride: self.col_stride, col_stride: self.row_stride, ..self }
    }

    /// One past the last element's index (0 for an empty matrix).
    fn end(&self) -> usize {
        if self.rows == 0 || self.cols == 0 {
            return 0;
        }
        self.offset + (self.rows - 1) * self.row_stride + (self.cols - 1) * self.col_stride + 1
    }
}

/// `C ← A·B` (`accumulate`: `C ← C + A·B`), one thread.
///
/// # Panics
/// If the shapes do not chain or a view reaches past its slice.
pub fn matmul(c: &mut [f32], cv: View, a: &[f32], av: View, b: &[f32], bv: View, accumulate: bool) {
    assert!(
        av.cols == bv.rows && cv.rows == av.rows && cv.cols == bv.cols,
        "matmul: {}×{} · {}×{} into {}×{}",
        av.rows,
        av.cols,
        bv.rows,
        bv.cols,
        cv.rows,
        cv.cols
    );
    assert!(av.end() <= a.len() && bv.end() <= b.len() && cv.end() <= c.len(), "matmul: a view reaches past its slice");
    if cv.rows == 0 || cv.cols == 0 {
        return;
    }
    if av.cols == 0 {
        if !accumulate {
            for i in 0..cv.rows {
                for j in 0..cv.cols {
                    c[cv.offset + i * cv.row_stride + j * cv.col_stride] = 0.0;
                }
            }
        }
        return;
    }
    // SAFETY: every element the product reads or writes lies inside its
    // slice (the asserts above: the largest index of each view is below
    // its slice's length, and strides are non-negative); `c` is borrowed
    // mutably, so it overlaps neither `a` nor `b`.
    unsafe {
        gemm::gemm(
            cv.rows,
            cv.cols,
            av.cols,
            c.as_mut_ptr().add(cv.offset),
            cv.col_stride as isize,
            cv.row_stride as isize,
            accumulate,
            a.as_ptr().add(av.offset),
            av.col_stride as isize,
            av.row_stride as isize,
            b.as_ptr().add(bv.offset),
            bv.col_stride as isize,
            bv.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(av: View, a: &[f32], bv: View, b: &[f32]) -> Vec<f32> {
        let mut c = vec![0.0; av.rows * bv.cols];
        for i in 0..av.rows {
            for j in 0..bv.cols {
                for p in 0..av.cols {
                    c[i * bv.cols + j] += a[av.offset + i * av.row_stride + p * av.col_stride]
                        * b[bv.offset + p * bv.row_stride + j * bv.col_stride];
                }
            }
        }
        c
    }

    #[test]
    fn transposed_and_column_block_views_multiply_as_the_definition() {
        let a: Vec<f32> = (0..7 * 5).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..5 * 3).map(|i| (i as f32 * 0.11).cos()).collect();
        // A as 7×5 row-major, B stored as 3×5 and read transposed.
        let (av, bv) = (View::rows(7, 5), View::rows(3, 5).t());
        let want = naive(av, &a, bv, &b);
        // Into columns 2..5 of a 7×6 matrix, the other columns untouched.
        let mut c = vec![9.0; 7 * 6];
        matmul(&mut c, View::columns(7, 6, 2, 3), &a, av, &b, bv, false);
        for i in 0..7 {
            for j in 0..6 {
                let got = c[i * 6 + j];
                if (2..5).contains(&j) {
                    assert!((got - want[i * 3 + j - 2]).abs() < 1e-5);
                } else {
                    assert_eq!(got, 9.0);
                }
            }
        }
        // Accumulating adds the product once more.
        matmul(&mut c, View::columns(7, 6, 2, 3), &a, av, &b, bv, true);
        assert!((c[6 + 3] - 2.0 * want[3 + 1]).abs() < 1e-5);
    }

    #[test]
    #[should_panic(expected = "past its slice")]
    fn a_view_past_its_slice_is_refused() {
        let a = vec![0.0; 6];
        let mut c = vec![0.0; 4];
        matmul(&mut c, View::rows(2, 2), &a, View::rows(2, 4), &a, View::rows(4, 2), false);
    }
}
