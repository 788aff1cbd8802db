//! The generalist recipe trains, for one seed, the bytes the build before
//! the one-schema change (commit 7d7ae96) trained: checkpoint tensors,
//! replay, snapshots and both logs. In a test binary of its own, because
//! the networks' initialisation draws from libtorch's one global generator,
//! which tests running beside it in one process would draw from too.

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
fn the_generalist_recipe_trains_the_bytes_the_build_before_the_one_schema_trained() {
    // Recorded with the build of commit 7d7ae96 (two schemas, the set-up
    // in the command line), `sttw train --config experiments/generalist.toml
    // --seed 7 --episodes 6 --set …` with the sets above, one libtorch
    // thread. A change here is a change of what the recipe trains.
    const EXPECTED: [(&str, u64); 12] = [
        ("checkpoint/actor.ot", 0x403fdfb65711d39b),
        ("checkpoint/actor_target.ot", 0xcdbe8bc2db2d462d),
        ("checkpoint/adam_actor.ot", 0xcf9f05f24b200c60),
        ("checkpoint/adam_critic1.ot", 0xfac80ceeee698c14),
        ("checkpoint/adam_critic2.ot", 0x13804953ea8156a3),
        ("checkpoint/critic1.ot", 0xa9fe46f4de1ae73d),
        ("checkpoint/critic1_target.ot", 0xc6c741635f1c4190),
        ("checkpoint/critic2.ot", 0x9efc7497503e5ae7),
        ("checkpoint/critic2_target.ot", 0x8c8966057f773e42),
        ("checkpoint/replay.bin", 0x25fcc48ef87cd233),
        ("actors/actor-000003.onnx", 0x3d69390a7abff626),
        ("actors/actor-000006.onnx", 0xf4297c904a492f94),
    ];
    tch::set_num_threads(1);
    let dir = std::env::temp_dir().join(format!("sttw-generalist-bytes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sets: Vec<String> = SMALL.iter().map(|s| s.to_string()).collect();
    sets.extend(["run.seed=7".to_string(), "episodes=6".to_string()]);
    let req = RunRequest {
        dir: dir.clone(),
        config: Some(root.join("../../experiments/generalist.toml")),
        sets,
        resume: false,
        device: tch::Device::Cpu,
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
        assert_eq!(got, want, "{log} differs from the build before's");
    }
    for (file, want) in EXPECTED {
        let got = fnv1a(&std::fs::read(dir.join(file)).unwrap());
        assert_eq!(got, want, "{file}: fingerprint {got:#018x}, the build before's {want:#018x}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
