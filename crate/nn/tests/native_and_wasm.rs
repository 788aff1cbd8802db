//! One TD3 learner's first updates, natively and in WebAssembly: the
//! statistics of four updates (batch 8, fixed seed) and a few weights
//! after them, against the values a native run gave (x86-64, AVX2 + FMA),
//! within 1e-5 relative. The wasm32 build runs the same loops with one
//! lane and no FMA, so its rounding differs: the tolerance says how
//! much may.
//!
//! Natively: `cargo test -p sttw-nn --test native_and_wasm`. In node:
//! `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner
//!  cargo test -p sttw-nn --target wasm32-unknown-unknown --test native_and_wasm`
//! (headless Chromium: the same with `WASM_BINDGEN_USE_BROWSER=1`).
//! `STTW_NN_PRINT=1` (native) prints the values to pin.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sttw_nn::td3::{BatchRef, Td3, Td3Params};
use sttw_nn::{NetShape, Tensor, GRID_LEN, STATE_LEN};
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

/// Critic loss, mean Q, actor loss (0 when none) of each update, then
/// actor and critic-1 weights.
const PINNED: [f32; 18] = [
    0.37998435,
    0.0020202803,
    0.0,
    0.3465951,
    -0.04212644,
    0.1084688,
    0.30909237,
    -0.08885052,
    0.0,
    0.2640941,
    -0.14041248,
    0.26665124,
    0.1262897,
    0.022625986,
    0.0016321997,
    0.0008224558,
    0.4527413,
    -0.0047764885,
];

fn run() -> Vec<f32> {
    let k = 8;
    let mut rng = ChaCha8Rng::seed_from_u64(37);
    let mut l = Td3::new(Td3Params::default(), NetShape::default(), k, &mut rng);
    let grid = |r: &mut ChaCha8Rng| -> Vec<f32> {
        (0..k * GRID_LEN).map(|_| if r.random_bool(0.3) { 1.0 } else { -1.0 }).collect()
    };
    let uni = |r: &mut ChaCha8Rng, n: usize| -> Vec<f32> { (0..n).map(|_| r.random_range(-1.0..1.0)).collect() };
    let (g, g2) = (grid(&mut rng), grid(&mut rng));
    let (s, s2) = (uni(&mut rng, k * STATE_LEN), uni(&mut rng, k * STATE_LEN));
    let (a, r, noise) = (uni(&mut rng, k), uni(&mut rng, k), uni(&mut rng, k));
    let (done, own) = (vec![0.0; k], vec![1.0; k]);
    let batch =
        BatchRef { grid: &g, s_b: &s, action: &a, reward: &r, next_grid: &g2, next_s_b: &s2, done: &done, own: &own };
    let mut out = Vec::new();
    for u in 0..4 {
        let st = l.update(&batch, &noise, l.params.actor_turn(u));
        out.extend([st.critic_loss, st.mean_q, st.actor_loss.unwrap_or(0.0)]);
    }
    for t in [Tensor::ConvW, Tensor::Fc1W, Tensor::Fc4B] {
        out.push(l.actor.tensor(t)[0]);
    }
    for t in [Tensor::ConvB, Tensor::Fc2W, Tensor::Fc4W] {
        out.push(l.critics[0].tensor(t)[1]);
    }
    out
}

#[test]
fn four_td3_updates_give_the_native_values() {
    let got = run();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("STTW_NN_PRINT").is_some() {
        println!("{got:?}");
    }
    for (i, (g, want)) in got.iter().zip(PINNED).enumerate() {
        assert!((g - want).abs() <= 1e-5 * want.abs().max(1e-3), "value {i}: {g} against the native {want}");
    }
}

/// How long one TD3 update at the paper's batch of 250 takes in
/// WebAssembly (printed with `-- --nocapture`; nothing asserted): what
/// training in the page would cost per update. Measured in node on the
/// 2-core machine while other builds ran (2026-12-22): 395–727 ms, and
/// no faster built with `+simd128` (the `gemm` crate has no wasm SIMD
/// kernels: its products run scalar there), against ≈ 15 ms natively.
#[cfg(target_arch = "wasm32")]
#[test]
fn a_td3_update_at_batch_250_in_webassembly_takes() {
    let k = 250;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut l = Td3::new(Td3Params::default(), NetShape::default(), k, &mut rng);
    let g: Vec<f32> = (0..k * GRID_LEN).map(|_| if rng.random_bool(0.3) { 1.0 } else { -1.0 }).collect();
    let v: Vec<f32> = (0..k * STATE_LEN).map(|_| rng.random_range(-1.0..1.0)).collect();
    let a: Vec<f32> = (0..k).map(|_| rng.random_range(-1.0..1.0)).collect();
    let (done, own) = (vec![0.0; k], vec![1.0; k]);
    let batch =
        BatchRef { grid: &g, s_b: &v, action: &a, reward: &a, next_grid: &g, next_s_b: &v, done: &done, own: &own };
    l.update(&batch, &a, false);
    let t0 = js_sys::Date::now();
    for u in 0..4 {
        l.update(&batch, &a, u % 2 == 1);
    }
    let ms = (js_sys::Date::now() - t0) / 4.0;
    wasm_bindgen_test::console_log!("TD3 update, batch 250, WebAssembly (one thread, no SIMD): {ms:.1} ms");
}
