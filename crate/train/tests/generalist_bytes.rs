//! The generalist recipe trains, for one seed, the bytes the last build
//! with libtorch beside the native learner (commit aec12a7) trained on the
//! native learner: checkpoint tensors, replay, snapshots and both logs. So
//! removing libtorch changed nothing the recipe trains, and a later change
//! that does shows here. (The bytes are those of an x86-64 CPU with AVX2,
//! the machines this project runs on: sttw-nn picks its vector width at
//! run time, and another width rounds differently.)

use std::path::Path;
use sttw_train::{open_run, RunRequest};

/// The generalist recipe, small: 6 episodes, 3 generated runways (of
/// 1000), batches of 16 after 60 warm-up steps, a checkpoint, an
/// evaluation and a snapshot every 3 episodes. Everything else is the
/// recipe's: τ, OU noise, half an update per step, exploring starts,
/// mirrored samples, demonstrations, runways up to difficulty 1.
const SMALL: [&str; 7] = [
    "schedule.generated_terrains=3",
    "learner.warmup_steps=60",
    "learner.batch_size=16",
    "tuning.replay_capacity=5000",
    "schedule.checkpoint_every_episodes=3",
    "schedule.actor_snapshot_every_episodes=3",
    "schedule.eval_every_episodes=3",
];

/// FNV-1a, 64 bits: a fingerprint of a file's bytes (no hash crate for
/// one test).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ *b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// A CSV log without its wall-clock column.
fn without_clock(text: &str) -> String {
    let header: Vec<&str> = text.lines().next().unwrap_or_default().split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_time_s");
    let rows = text.lines().map(|l| {
        l.split(',').enumerate().filter(|(i, _)| Some(*i) != wall).map(|(_, c)| c).collect::<Vec<_>>().join(",")
    });
    rows.map(|r| r + "\n").collect()
}

#[test]
fn the_generalist_recipe_trains_the_bytes_the_last_build_with_libtorch_trained_natively() {
    // Recorded with the build of commit aec12a7, `sttw train --config
    // experiments/generalist.toml --seed 7 --episodes 6 --threads 1 --set …`
    // with the sets above and `learner.backend=native`. A change here is a
    // change of what the recipe trains.
    const EXPECTED: [(&str, u64); 13] = [
        ("checkpoint/native_actor.f32", 0xc21c7ff3f8f795a7),
        ("checkpoint/native_actor_target.f32", 0x57a1e007e19eb80b),
        ("checkpoint/native_adam_actor.f32", 0x1792134ebc09b4a5),
        ("checkpoint/native_adam_critic1.f32", 0x3385d1e5d74b14f4),
        ("checkpoint/native_adam_critic2.f32", 0x81f2a32d27858fa9),
        ("checkpoint/native_critic1.f32", 0x41c48f415a1f5d3d),
        ("checkpoint/native_critic1_target.f32", 0x93fdcc1dc4f7e23f),
        ("checkpoint/native_critic2.f32", 0x1216ce0c7193df86),
        ("checkpoint/native_critic2_target.f32", 0xe2d87e9aa1b402d9),
        ("checkpoint/native_td3.json", 0x3e47a87f4941c907),
        ("checkpoint/replay.bin", 0x630fe4700b8932f5),
        ("actors/actor-000003.onnx", 0xb7ee09d502744aca),
        ("actors/actor-000006.onnx", 0x69161a9c398d8081),
    ];
    let dir = std::env::temp_dir().join(format!("sttw-generalist-bytes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sets: Vec<String> = SMALL.iter().map(|s| s.to_string()).collect();
    sets.extend(["run.seed=7".to_string(), "episodes=6".to_string()]);
    // The recipe's selection splits, found from here (a run that keeps
    // snapshots has them checked before it trains); they train nothing.
    let suites = root.join("../../suites");
    sets.extend([
        format!("select.suite={:?}", suites.join("validation").display().to_string()),
        format!("select.gate={:?}", suites.join("paper").display().to_string()),
    ]);
    let req = RunRequest {
        dir: dir.clone(),
        config: Some(root.join("../../experiments/generalist.toml")),
        sets,
        resume: false,
        threads: 1,
    };
    let builtin = |name: &str| sttw_core::terrain::builtin(name).map_err(|e| e.to_string());
    let mut lines = Vec::new();
    let mut trainer = open_run(&req, &builtin, &mut |l| lines.push(l.to_string())).unwrap();
    assert_eq!(lines.len(), 4, "a start pool on the main terrain and each generated one: {lines:?}");
    trainer.run(trainer.state.config.episodes, &mut |_, _, _| {}).unwrap();
    let fixtures = root.join("tests/fixtures");
    for log in ["episodes.csv", "eval.csv"] {
        let got = without_clock(&std::fs::read_to_string(dir.join(log)).unwrap());
        let want = std::fs::read_to_string(fixtures.join(format!("generalist-small-{log}"))).unwrap();
        assert_eq!(got, want, "{log} differs from the recorded build's");
    }
    for (file, want) in EXPECTED {
        let got = fnv1a(&std::fs::read(dir.join(file)).unwrap());
        assert_eq!(got, want, "{file}: fingerprint {got:#018x}, the recorded build's {want:#018x}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
