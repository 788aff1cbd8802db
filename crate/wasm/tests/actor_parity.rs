//! The ONNX actor gives the browser the native torques: tract's outputs for
//! `tests/fixtures/actor_fixture.onnx` (an exported, partly trained TD3
//! actor) on stored observations are a fixture, checked natively and, in
//! WASM (node and headless Chromium), to `TOLERANCE_NM`.
//!
//! The observations: `RANDOM_CASES` pseudo-random ones (ChaCha8, seed
//! `RANDOM_SEED`; lane-like grids with 0–30 % of their cells flipped, `s_B`
//! spread over the ranges of a calm episode) and every `EPISODE_EVERY`-th observation of a
//! real episode (the lane-keeping PID on the training terrain until it falls
//! off). The inputs are stored with the outputs, so a later change to the
//! environment does not change what is compared.
//!
//! Write the fixture (native):
//! `cargo test -p sttw --release --test actor_parity -- --ignored`.
//! Check it natively: `cargo test -p sttw --test actor_parity`; in WASM:
//! `cargo test -p sttw --profile wasm-release --no-default-features --features wasm
//!  --target wasm32-unknown-unknown --test actor_parity` with
//! `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner`
//! (the WASM run also prints the mean inference time, µs).
//!
//! Why a tolerance and not bit equality: tract picks its matrix kernels per
//! CPU (FMA on x86-64, portable ones in WASM), and they sum in different
//! orders; the f32 outputs (|τ| ≤ 10 N m) then differ by a few ulps.

use serde::{Deserialize, Serialize};
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::S_B_LEN;

/// Largest |native − wasm| torque accepted, N m (issue 6).
#[allow(dead_code)]
const TOLERANCE_NM: f32 = 1e-5;
#[allow(dead_code)]
const FIXTURE: &str = "tests/fixtures/actor_parity.json";
#[allow(dead_code)]
const RANDOM_CASES: usize = 8;
#[allow(dead_code)]
const RANDOM_SEED: u64 = 6;
/// Steps between the episode observations taken.
#[allow(dead_code)]
const EPISODE_EVERY: u64 = 10;

/// One observation and the native torque for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Case {
    /// Where it comes from (`random 3`, `training pid step 40`).
    source: String,
    /// s_A row-major, '+' for +1 and '-' for −1.
    grid: String,
    /// s_B as f32 bit patterns (hex).
    s_b: Vec<String>,
    /// The native torque as f32 bits (hex) ...
    torque_bits: String,
    /// ... and as a number, for reading.
    torque_nm: f32,
}

#[allow(dead_code)]
fn grid_of(s: &str) -> Option<Box<[f32; GRID_LEN]>> {
    let v: Vec<f32> = s.chars().map(|c| if c == '+' { 1.0 } else { -1.0 }).collect();
    v.into_boxed_slice().try_into().ok()
}

#[allow(dead_code)]
fn s_b_of(bits: &[String]) -> Option<[f32; S_B_LEN]> {
    let v: Vec<f32> =
        bits.iter().map(|b| u32::from_str_radix(b, 16).ok().map(f32::from_bits)).collect::<Option<_>>()?;
    v.try_into().ok()
}

#[allow(dead_code)]
fn stored_cases(text: &str) -> Vec<(Case, Box<[f32; GRID_LEN]>, [f32; S_B_LEN])> {
    let cases: Vec<Case> = serde_json::from_str(text).expect("actor_parity.json parses");
    cases
        .into_iter()
        .map(|c| {
            let g = grid_of(&c.grid).unwrap_or_else(|| panic!("{}: grid of GRID_LEN cells", c.source));
            let s = s_b_of(&c.s_b).unwrap_or_else(|| panic!("{}: s_B of 10 f32", c.source));
            (c, g, s)
        })
        .collect()
}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use sttw_core::control::{Controller, LaneKeeper, LeanPid, OnnxActor};
    use sttw_core::env::{Env, EnvParams, Observation, Scenario};
    use sttw_core::terrain::builtin;

    fn fixture_path() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(FIXTURE)
    }

    fn actor() -> OnnxActor {
        let bytes =
            std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/actor_fixture.onnx"))
                .unwrap();
        OnnxActor::from_bytes(&bytes).unwrap()
    }

    fn case(actor: &mut OnnxActor, source: String, grid: &[f32; GRID_LEN], s_b: &[f32; S_B_LEN]) -> Case {
        let t = actor.torque_nm(grid, s_b).unwrap();
        Case {
            source,
            grid: grid.iter().map(|v| if *v > 0.0 { '+' } else { '-' }).collect(),
            s_b: s_b.iter().map(|v| format!("{:08x}", v.to_bits())).collect(),
            torque_bits: format!("{:08x}", t.to_bits()),
            torque_nm: t,
        }
    }

    /// `s_B` drawn over the ranges an episode visits: previous action (N m),
    /// speed (m/s), steer, steer rate, yaw, roll, yaw rate, roll rate, yaw
    /// acc., roll acc. (rad, rad/s, rad/s²).
    fn random_s_b(rng: &mut ChaCha8Rng) -> [f32; S_B_LEN] {
        const HALF_RANGE: [f32; S_B_LEN] = [2.0, 0.0, 0.05, 0.3, 0.1, 0.05, 0.2, 0.3, 1.0, 2.0];
        let mut s = HALF_RANGE.map(|h| rng.random_range(-1.0f32..=1.0) * h);
        s[1] = rng.random_range(6.0f32..7.5);
        s
    }

    /// A lane-like grid (what the sensor sees of a road: a band of +1 with
    /// a random offset, width and angle) with a fraction `flip` of its cells
    /// flipped, so every weight of the convolution is exercised.
    fn random_grid(rng: &mut ChaCha8Rng, flip: f64) -> Box<[f32; GRID_LEN]> {
        let (offset_m, width_m, slope) =
            (rng.random_range(-1.0..1.0), rng.random_range(0.4..2.0), rng.random_range(-0.2..0.2));
        let mut g = Box::new([-1.0f32; GRID_LEN]);
        for (k, v) in g.iter_mut().enumerate() {
            let (ahead_m, left_m) = (0.25 * (k / 41) as f64, 2.5 - 0.125 * (k % 41) as f64);
            let inside = (left_m - offset_m - slope * ahead_m).abs() <= width_m / 2.0;
            if inside != rng.random_bool(flip) {
                *v = 1.0;
            }
        }
        g
    }

    fn episode_observations() -> Vec<(u64, Observation)> {
        let mut env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::None).unwrap();
        let (mut obs, mut info) = env.reset(0);
        let mut c = LaneKeeper::from_start(&info, LeanPid::new(Default::default()));
        c.reset();
        let mut out = vec![(0, obs.clone())];
        while info.termination.is_none() {
            let r = env.step(c.act(&obs, &info)).unwrap();
            (obs, info) = (r.obs, r.info);
            if info.steps % EPISODE_EVERY == 0 {
                out.push((info.steps, obs.clone()));
            }
        }
        out
    }

    /// Writes the fixture from the native actor (run on purpose, never by
    /// `cargo test` alone: `-- --ignored`).
    #[test]
    #[ignore]
    fn write_actor_parity_fixture() {
        let mut actor = actor();
        let mut rng = ChaCha8Rng::seed_from_u64(RANDOM_SEED);
        let mut cases = Vec::new();
        for k in 0..RANDOM_CASES {
            let flip = 0.3 * k as f64 / (RANDOM_CASES - 1) as f64;
            let g = random_grid(&mut rng, flip);
            let s = random_s_b(&mut rng);
            cases.push(case(&mut actor, format!("random {k} (lane, {:.0}% of cells flipped)", flip * 100.0), &g, &s));
        }
        for (step, obs) in episode_observations() {
            cases.push(case(&mut actor, format!("training pid step {step}"), &obs.grid, &obs.s_b));
        }
        std::fs::write(fixture_path(), format!("{}\n", serde_json::to_string_pretty(&cases).unwrap())).unwrap();
        eprintln!("wrote {} cases to {}", cases.len(), fixture_path().display());
    }

    #[test]
    fn native_actor_outputs_equal_the_stored_fixture() {
        let text = std::fs::read_to_string(fixture_path())
            .expect("the fixture exists (write it: cargo test --test actor_parity -- --ignored)");
        let cases = stored_cases(&text);
        assert!(cases.len() > RANDOM_CASES, "random and episode observations");
        let mut actor = actor();
        let mut worst = 0.0f32;
        for (c, g, s) in &cases {
            let t = actor.torque_nm(g, s).unwrap();
            let stored = f32::from_bits(u32::from_str_radix(&c.torque_bits, 16).unwrap());
            assert_eq!(stored, c.torque_nm, "{}: bits and number agree", c.source);
            worst = worst.max((t - stored).abs());
            assert!((t - stored).abs() <= TOLERANCE_NM, "{}: native {t} vs stored {stored}", c.source);
        }
        // The cases exercise the actor: not one saturated constant.
        let spread = cases.iter().map(|(c, ..)| c.torque_nm).fold(f32::MIN, f32::max)
            - cases.iter().map(|(c, ..)| c.torque_nm).fold(f32::MAX, f32::min);
        assert!(spread > 0.1, "outputs spread {spread} N m");
        eprintln!("native vs fixture: largest difference {worst:e} N m over {} cases", cases.len());
    }
}

#[cfg(target_arch = "wasm32")]
mod wasm {
    use super::*;
    use sttw_core::control::OnnxActor;
    use wasm_bindgen_test::*;

    const STORED: &str = include_str!("fixtures/actor_parity.json");
    const ONNX: &[u8] = include_bytes!("fixtures/actor_fixture.onnx");
    /// Inferences timed for the mean, and untimed before them.
    const TIMED_RUNS: u32 = 2000;
    const WARM_UP_RUNS: u32 = 3000;

    #[wasm_bindgen_test]
    fn wasm_actor_gives_the_native_torques() {
        let cases = stored_cases(STORED);
        let mut actor = OnnxActor::from_bytes(ONNX).unwrap();
        let (mut worst, mut exact) = (0.0f32, true);
        for (c, g, s) in &cases {
            let t = actor.torque_nm(g, s).unwrap();
            let native = f32::from_bits(u32::from_str_radix(&c.torque_bits, 16).unwrap());
            exact &= t.to_bits() == native.to_bits();
            worst = worst.max((t - native).abs());
            assert!((t - native).abs() <= TOLERANCE_NM, "{}: wasm {t} vs native {native} N m", c.source);
        }
        // A benchmark, not an assertion: the mean time of one inference,
        // after untimed ones (V8 runs the first ~2000 calls in its baseline
        // tier, at about 3× the time).
        let (_, g, s) = &cases[cases.len() - 1];
        for _ in 0..WARM_UP_RUNS {
            actor.torque_nm(g, s).unwrap();
        }
        let t0 = js_sys::Date::now();
        for _ in 0..TIMED_RUNS {
            actor.torque_nm(g, s).unwrap();
        }
        let us = (js_sys::Date::now() - t0) * 1000.0 / f64::from(TIMED_RUNS);
        console_log!("actor wasm vs native: {} cases, bit-identical = {exact}, largest difference = {worst:e} N m; inference {us:.1} µs (mean of {TIMED_RUNS})", cases.len());
    }
}
