//! The layers other than the matrix products at batch 250, one thread:
//! ms per call (this thread's CPU time, see benches/update.rs) and
//! GFLOP/s. `cargo bench -p sttw-nn --bench layers`.

use std::hint::black_box;
use sttw_nn::conv::Conv;
use sttw_nn::lrn::Lrn;

fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    let rest = stat.rfind(')').map(|i| &stat[i + 2..]).unwrap_or("");
    let f: Vec<f64> = rest.split_whitespace().filter_map(|v| v.parse().ok()).collect();
    f.get(10).zip(f.get(11)).map(|(u, s)| (u + s) / 100.0).unwrap_or(0.0)
}

/// ms per call of `f`, over about 1 s of CPU time.
fn time(mut f: impl FnMut()) -> f64 {
    f();
    let (t0, mut n) = (cpu_seconds(), 0);
    while cpu_seconds() - t0 < 1.0 {
        f();
        n += 1;
    }
    (cpu_seconds() - t0) * 1e3 / n as f64
}

fn main() {
    let b = 250;
    let conv = Conv::new(41, 4, 5, 3);
    let x: Vec<f32> = (0..b * 41 * 41).map(|i| if (i * 7919) % 10 < 3 { 1.0 } else { -1.0 }).collect();
    let w: Vec<f32> = (0..100).map(|i| (i as f32 * 0.37).sin() * 0.4).collect();
    let bias = vec![0.1; 4];
    let mut z = vec![0.0; b * 676];
    let mut scratch = vec![0.0; conv.scratch_len()];
    let mut xp = vec![0.0; b * conv.prepared_len()];
    let t = time(|| conv.prepare(black_box(&x), &mut xp, b));
    println!("conv prepare   {t:7.3} ms  (once per batch of grids)");
    let flop = 2.0 * (b * 676 * 25) as f64;
    let t = time(|| conv.forward(&w, &bias, black_box(&xp), &mut z, b));
    println!("conv forward   {t:7.3} ms  {:5.1} GFLOP/s", flop / t / 1e6);
    let (mut dw, mut db) = (vec![0.0; 100], vec![0.0; 4]);
    let t = time(|| conv.backward(black_box(&xp), &z, &mut dw, &mut db, b, &mut scratch));
    println!("conv backward  {t:7.3} ms  {:5.1} GFLOP/s", flop / t / 1e6);
    let lrn = Lrn { channels: 4, plane: 169, size: 3, alpha: 1e-4, beta: 0.75, k: 2.0 };
    let r: Vec<f32> = z.iter().map(|v| v.max(0.0)).collect();
    let (mut y, mut inv, mut q, mut dx, mut u) =
        (vec![0.0; r.len()], vec![0.0; r.len()], vec![0.0; r.len()], vec![0.0; r.len()], vec![0.0; 676]);
    let t = time(|| lrn.forward(black_box(&r), &mut y, &mut inv, &mut q, b));
    println!("lrn forward    {t:7.3} ms");
    let t = time(|| lrn.backward(black_box(&r), &inv, &q, &y, &mut dx, &mut u, b));
    println!("lrn backward   {t:7.3} ms");
}
