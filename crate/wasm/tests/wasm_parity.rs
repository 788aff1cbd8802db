//! The browser runs the same episodes as native: a fixture of native
//! episodes (every step's pose and angles, the sensor grid every 10 steps)
//! is checked natively, and in WASM against the playground's bindings.
//!
//! Natively: `cargo test -p sttw --test wasm_parity` (writes the fixture if
//! it is missing or `STTW_WRITE_FIXTURE` is set, else compares bit for bit).
//! In WASM (node or headless Chromium):
//! `cargo test -p sttw --profile wasm-release --no-default-features --features wasm
//!  --target wasm32-unknown-unknown --test wasm_parity`
//! with `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner`.
//!
//! Values are stored as f64 bit patterns, so "equal" means bit-identical.
//! Native libm and the wasm build's `sin`/`cos`/`ln`/`exp` differ in the
//! last bit now and then (measured: the first difference in the straight
//! episode is ~1e-9 N m in the noisy torque at step 126), and the
//! closed-loop episode amplifies such differences: the WASM check prints
//! the first differing step and the largest difference, and requires the
//! same episode length, the same end and the same sensor grids, with the
//! trace within `TRACE_TOLERANCE`.

use serde::{Deserialize, Serialize};

/// The episodes of the fixture: (terrain, scenario, seed).
#[allow(dead_code)]
const EPISODES: [(&str, &str, u64); 3] =
    [("straight", "actuator", 3), ("training", "force", 5), ("test2", "perception", 11)];
/// Steps between stored grids.
const GRID_EVERY: usize = 10;
/// Largest |native − wasm| accepted in any trace column (SI units).
#[allow(dead_code)]
const TRACE_TOLERANCE: f64 = 1e-6;
#[allow(dead_code)]
const FIXTURE: &str = "tests/fixtures/wasm_parity.json";

/// One step: t, x, y, heading, roll, steer, yaw, torque, distance (f64 bits).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Episode {
    terrain: String,
    scenario: String,
    seed: u64,
    termination: String,
    rows: Vec<[String; 9]>,
    /// (step, grid as '+'/'-' per cell).
    grids: Vec<(usize, String)>,
}

#[allow(dead_code)]
fn bits(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

#[allow(dead_code)]
fn unbits(s: &str) -> f64 {
    f64::from_bits(u64::from_str_radix(s, 16).expect("hex f64 bits"))
}

#[allow(dead_code)]
fn row(info: &sttw_core::env::StepInfo) -> [String; 9] {
    let b = &info.bike;
    [
        info.t_s,
        info.rear_contact_m.x,
        info.rear_contact_m.y,
        info.heading_rad,
        b.roll_rad,
        b.steer_rad,
        b.yaw_rad,
        info.applied_steer_torque_nm,
        info.distance_m,
    ]
    .map(bits)
}

#[allow(dead_code)]
fn grid_string(grid: &[f32]) -> String {
    grid.iter().map(|v| if *v > 0.0 { '+' } else { '-' }).collect()
}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use super::*;
    use sttw_core::control::{Controller, LaneKeeper, LeanPid};
    use sttw_core::env::{Env, EnvParams, Scenario};
    use sttw_core::terrain::builtin;

    fn scenario(name: &str) -> Scenario {
        match name {
            "actuator" => Scenario::Actuator,
            "force" => Scenario::Force,
            "perception" => Scenario::Perception,
            _ => Scenario::None,
        }
    }

    /// The episode as `run_episode` runs it, recorded.
    fn native_episode(terrain: &str, scen: &str, seed: u64) -> Episode {
        let mut env = Env::new(builtin(terrain).unwrap(), EnvParams::default(), scenario(scen)).unwrap();
        let mut c = LaneKeeper::from_start(env.info(), LeanPid::new(Default::default()));
        let (mut obs, mut info) = env.reset(seed);
        c.reset();
        let mut rows = vec![row(&info)];
        let mut grids = vec![(0, grid_string(&obs.grid[..]))];
        let mut step = 0;
        while info.termination.is_none() {
            let a = c.act(&obs, &info);
            let r = env.step(if a.is_finite() { a } else { 0.0 }).unwrap();
            step += 1;
            obs = r.obs;
            info = r.info;
            rows.push(row(&info));
            if step % GRID_EVERY == 0 {
                grids.push((step, grid_string(&obs.grid[..])));
            }
        }
        Episode {
            terrain: terrain.into(),
            scenario: scen.into(),
            seed,
            termination: info.termination.unwrap().as_str().into(),
            rows,
            grids,
        }
    }

    #[test]
    fn native_episodes_equal_the_stored_fixture() {
        let now: Vec<Episode> = EPISODES.iter().map(|(t, s, seed)| native_episode(t, s, *seed)).collect();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(FIXTURE);
        if std::env::var_os("STTW_WRITE_FIXTURE").is_some() || !path.exists() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, serde_json::to_string(&now).unwrap()).unwrap();
            eprintln!("wrote {}", path.display());
            return;
        }
        let stored: Vec<Episode> = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(stored.len(), now.len());
        for (a, b) in stored.iter().zip(&now) {
            assert_eq!(a.termination, b.termination, "{} {}", a.terrain, a.scenario);
            assert_eq!(a.rows.len(), b.rows.len(), "{} {}", a.terrain, a.scenario);
            for (i, (ra, rb)) in a.rows.iter().zip(&b.rows).enumerate() {
                let (ra, rb): (Vec<f64>, Vec<f64>) =
                    (ra.iter().map(|s| unbits(s)).collect(), rb.iter().map(|s| unbits(s)).collect());
                assert_eq!(ra, rb, "{} {} step {i}", a.terrain, a.scenario);
            }
            assert_eq!(a.grids, b.grids, "{} {}", a.terrain, a.scenario);
        }
        // The episodes exercise the ends and the noise.
        assert!(now.iter().any(|e| e.termination == "finished"));
        assert!(now.iter().any(|e| e.grids.iter().any(|(_, g)| g.contains('+') && g.contains('-'))));
    }
}

#[cfg(target_arch = "wasm32")]
mod wasm {
    use super::*;
    use sttw::Playground;
    use wasm_bindgen_test::*;

    const STORED: &str = include_str!("fixtures/wasm_parity.json");

    #[wasm_bindgen_test]
    fn wasm_playground_replays_the_native_episodes() {
        let stored: Vec<Episode> = serde_json::from_str(STORED).unwrap();
        let mut worst = 0.0f64;
        let mut exact = true;
        for e in &stored {
            let mut pg = Playground::new().unwrap();
            pg.load_builtin(&e.terrain).unwrap();
            pg.set_scenario(&e.scenario).unwrap();
            pg.set_controller("pid").unwrap();
            pg.reset(e.seed);
            let mut grids = vec![(0usize, grid_string(&pg.grid()))];
            let mut rows = vec![row(pg.info())];
            let mut step = 0;
            while pg.step(1).unwrap() == 1 {
                step += 1;
                rows.push(row(pg.info()));
                if step % GRID_EVERY == 0 {
                    grids.push((step, grid_string(&pg.grid())));
                }
            }
            assert_eq!(rows.len(), e.rows.len(), "{} {}: episode length", e.terrain, e.scenario);
            let mut first_diff = None;
            let mut worst_here = 0.0f64;
            for (i, (ra, rb)) in e.rows.iter().zip(&rows).enumerate() {
                for (k, (a, b)) in ra.iter().zip(rb).enumerate() {
                    let (a, b) = (unbits(a), unbits(b));
                    if a.to_bits() != b.to_bits() {
                        exact = false;
                        first_diff.get_or_insert((i, k));
                    }
                    worst_here = worst_here.max((a - b).abs());
                }
            }
            worst = worst.max(worst_here);
            console_log!(
                "{} {}: {} steps, first difference at (step, column) {:?}, largest {:e}",
                e.terrain,
                e.scenario,
                rows.len(),
                first_diff,
                worst_here
            );
            assert!(worst_here <= TRACE_TOLERANCE, "{} {}: largest difference {worst_here:e}", e.terrain, e.scenario);
            assert_eq!(pg.session().readout().termination, Some(e.termination.as_str()));
            assert_eq!(grids, e.grids, "{} {}: sensor grids", e.terrain, e.scenario);
        }
        console_log!("wasm vs native: bit-identical = {exact}, largest difference = {worst:e}");
    }
}
