//! The GEMM candidates on the shapes of one update, one thread:
//! `matrixmultiply`, `gemm` and a naive loop (a floor). Prints ms per
//! product and GFLOP/s. `cargo bench -p sttw-nn --bench gemm`.
//!
//! Layouts as the layers use them: activations `[B, in]` row-major,
//! weights `[out, in]` row-major (PyTorch's). Forward `Y = X·Wᵀ`
//! (`Wᵀ` read with swapped strides), backward `dW = dYᵀ·X` and `dX = dY·W`.
#![allow(unsafe_code)]

use std::hint::black_box;
use std::time::Instant;

/// One product `C[m,n] = A[m,k]·B[k,n]` with element strides (row, column).
#[derive(Clone, Copy)]
struct Shape {
    name: &'static str,
    m: usize,
    k: usize,
    n: usize,
    a: (isize, isize),
    b: (isize, isize),
}

fn shapes(batch: usize) -> Vec<Shape> {
    let mut v = Vec::new();
    for (layer, inp, out) in [("fc1", 676, 128), ("fc3", 192, 128), ("fc2", 11, 64), ("fc4", 128, 1)] {
        let (i, o) = (inp as isize, out as isize);
        // Y[B,out] = X[B,in] · Wᵀ: X rows stride in; Wᵀ(k=in, n=out) = W[n, k].
        v.push(Shape { name: leak(format!("{layer} fwd  X·Wᵀ")), m: batch, k: inp, n: out, a: (i, 1), b: (1, i) });
        // dW[out,in] = dYᵀ[out,B] · X[B,in].
        v.push(Shape { name: leak(format!("{layer} bwd dYᵀ·X")), m: out, k: batch, n: inp, a: (1, o), b: (i, 1) });
        // dX[B,in] = dY[B,out] · W[out,in].
        v.push(Shape { name: leak(format!("{layer} bwd dY·W ")), m: batch, k: out, n: inp, a: (o, 1), b: (i, 1) });
    }
    v
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn run_mm(s: &Shape, a: &[f32], b: &[f32], c: &mut [f32]) {
    unsafe {
        matrixmultiply::sgemm(
            s.m,
            s.k,
            s.n,
            1.0,
            a.as_ptr(),
            s.a.0,
            s.a.1,
            b.as_ptr(),
            s.b.0,
            s.b.1,
            0.0,
            c.as_mut_ptr(),
            s.n as isize,
            1,
        )
    }
}

fn run_gemm(s: &Shape, a: &[f32], b: &[f32], c: &mut [f32]) {
    unsafe {
        gemm::gemm(
            s.m,
            s.n,
            s.k,
            c.as_mut_ptr(),
            1,
            s.n as isize,
            false,
            a.as_ptr(),
            s.a.1,
            s.a.0,
            b.as_ptr(),
            s.b.1,
            s.b.0,
            0.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        )
    }
}

/// The floor: i-k-j loops over the operands as they lie (the j loop is
/// contiguous only where B's rows are).
fn run_naive(s: &Shape, a: &[f32], b: &[f32], c: &mut [f32]) {
    c.fill(0.0);
    for i in 0..s.m {
        for p in 0..s.k {
            let x = a[i * s.a.0 as usize + p * s.a.1 as usize];
            let row = &mut c[i * s.n..(i + 1) * s.n];
            for (j, cj) in row.iter_mut().enumerate() {
                *cj += x * b[p * s.b.0 as usize + j * s.b.1 as usize];
            }
        }
    }
}

/// Median ms of `reps` calls (after a warm-up).
fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[t.len() / 2]
}

fn main() {
    let batch = 250;
    println!("{:<18} {:>15} {:>22} {:>22} {:>22}", "product", "m×k×n", "matrixmultiply", "gemm", "naive");
    let mut totals = [0.0f64; 3];
    for s in shapes(batch) {
        let a: Vec<f32> = (0..s.m * s.k).map(|i| ((i * 7919) % 1000) as f32 / 1000.0 - 0.5).collect();
        let b: Vec<f32> = (0..s.k * s.n).map(|i| ((i * 104729) % 1000) as f32 / 1000.0 - 0.5).collect();
        let mut c = vec![0.0f32; s.m * s.n];
        let mut c2 = c.clone();
        let flop = 2.0 * (s.m * s.k * s.n) as f64;
        let reps = (2e10 / flop).clamp(20.0, 2000.0) as usize;
        let t_mm = time(reps, || run_mm(&s, black_box(&a), black_box(&b), black_box(&mut c)));
        let t_gemm = time(reps, || run_gemm(&s, black_box(&a), black_box(&b), black_box(&mut c2)));
        let err = c.iter().zip(&c2).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(err < 1e-3, "{}: the candidates disagree by {err}", s.name);
        // The same product computed as Cᵀ = Bᵀ·Aᵀ (the kernels' edge
        // cases fall on the other side).
        let st = Shape { name: s.name, m: s.n, k: s.k, n: s.m, a: (s.b.1, s.b.0), b: (s.a.1, s.a.0) };
        let t_mm_t = time(reps, || run_mm(&st, black_box(&b), black_box(&a), black_box(&mut c2)));
        let t_gemm_t = time(reps, || run_gemm(&st, black_box(&b), black_box(&a), black_box(&mut c2)));
        let t_naive = time(reps.min(50), || run_naive(&s, black_box(&a), black_box(&b), black_box(&mut c2)));
        let err = c.iter().zip(&c2).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(err < 1e-3, "{}: the naive loop disagrees by {err}", s.name);
        let g = |t: f64| flop / t / 1e6;
        println!(
            "{:<18} {:>15} {:>9.4} ms {:>5.1} GF/s {:>9.4} ms {:>5.1} GF/s {:>9.4} ms {:>5.1} GF/s",
            s.name,
            format!("{}×{}×{}", s.m, s.k, s.n),
            t_mm,
            g(t_mm),
            t_gemm,
            g(t_gemm),
            t_naive,
            g(t_naive)
        );
        println!(
            "{:<18} {:>15} {:>9.4} ms {:>5.1} GF/s {:>9.4} ms {:>5.1} GF/s",
            "  as Cᵀ = Bᵀ·Aᵀ",
            "",
            t_mm_t,
            g(t_mm_t),
            t_gemm_t,
            g(t_gemm_t)
        );
        for (tot, t) in totals.iter_mut().zip([t_mm, t_gemm, t_naive]) {
            *tot += t;
        }
    }
    println!("{:<34} {:>9.4} ms {:>15.4} ms {:>15.4} ms", "sum of the products above", totals[0], totals[1], totals[2]);
}
