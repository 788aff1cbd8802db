//! Property tests ("fuzzing" on stable Rust, with proptest) of every loader
//! and of the environment's step: whatever the input, an answer or a named
//! error, never a panic or a hang. `npm test` runs a bounded number of
//! cases (seconds); `STTW_FUZZ_CASES=100000 cargo test -p sttw-core --release
//! --test fuzz` runs a long one (docs/limits.md). Cases that ever failed are
//! kept in `tests/fuzz.proptest-regressions` and replayed first.

use proptest::prelude::*;
use sttw_core::control::OnnxActor;
use sttw_core::dynamics::BikeState;
use sttw_core::env::{Env, EnvError, EnvParams, Scenario};
use sttw_core::terrain::{builtin, Terrain, BUILTIN_NAMES};

fn cases(default: u32) -> ProptestConfig {
    let cases = std::env::var("STTW_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..ProptestConfig::default()
    }
}

const ACTOR: &[u8] = include_bytes!("../../wasm/tests/fixtures/actor_fixture.onnx");

/// A built-in terrain's JSON with `edits` applied: (position, byte) writes,
/// and a truncation.
fn mutated(name_index: usize, edits: &[(usize, u8)], cut: usize) -> Vec<u8> {
    let mut bytes = builtin(BUILTIN_NAMES[name_index % BUILTIN_NAMES.len()]).unwrap().to_json().into_bytes();
    for &(at, b) in edits {
        let n = bytes.len();
        bytes[at % n] = b;
    }
    bytes.truncate(bytes.len().saturating_sub(cut));
    bytes
}

proptest! {
    #![proptest_config(cases(64))]

    #[test]
    fn the_terrain_loader_answers_any_mutation(name in 0usize..8, edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..8), cut in 0usize..64) {
        let bytes = mutated(name, &edits, cut);
        if let Ok(text) = std::str::from_utf8(&bytes) {
            if let Err(e) = Terrain::from_json(text) {
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }

    #[test]
    fn the_onnx_loader_answers_any_mutation_of_the_actor(edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..6), cut in 0usize..4096) {
        let mut bytes = ACTOR.to_vec();
        for &(at, b) in &edits {
            let n = bytes.len();
            bytes[at % n] = b;
        }
        bytes.truncate(bytes.len().saturating_sub(cut));
        if let Ok(mut actor) = OnnxActor::from_bytes(&bytes) {
            // Loaded: it runs, or says why.
            let _ = actor.torque_nm(&[1.0; 41 * 41], &[0.1; 10]);
        }
    }

    #[test]
    fn the_onnx_loader_answers_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        let _ = OnnxActor::from_bytes(&bytes);
    }

    #[test]
    fn the_environment_answers_any_action_from_any_start(
        name in 0usize..8,
        actions in prop::collection::vec(prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(1e308), Just(-1e308), -20.0f64..20.0], 1..40),
        roll in -1.5f64..1.5, steer in -1.5f64..1.5, speed in -50.0f64..50.0, dx in -5.0f64..5.0, dy in -2.0f64..2.0, yaw in -3.2f64..3.2,
        scenario in 0usize..4, seed in any::<u64>(),
    ) {
        let terrain = builtin(BUILTIN_NAMES[name % BUILTIN_NAMES.len()]).unwrap();
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::ALL[scenario]).unwrap();
        let start = *env.info();
        let state = BikeState::upright(env.bike(), speed, start.rear_contact_m.x + dx, -(start.rear_contact_m.y + dy), yaw)
            .with_lean_steer(env.bike(), roll, steer, 0.0, 0.0);
        match state {
            Ok(s) => { env.reset_to(seed, s); }
            Err(_) => { env.reset(seed); }
        }
        for a in actions {
            match env.step(a) {
                Ok(r) => {
                    prop_assert!(r.reward.is_finite());
                    prop_assert!(r.obs.grid.iter().all(|v| v.is_finite()) && r.obs.s_b.iter().all(|v| v.is_finite()));
                    if r.terminated || r.truncated { break; }
                }
                Err(EnvError::BadAction { value }) => prop_assert!(!value.is_finite()),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
