//! Checks of the fine-tune (the playground's "Teach it this runway") and
//! the critics file it starts from, sized for seconds on one thread.

use crate::critic_file;
use crate::tests::scratch;
use crate::{FineTune, FineTuneParams, Learner, NetSpec, Td3Learner, TrainConfig, TrainError, TrainState, Trainer};
use sttw_core::control::OnnxActor;
use sttw_core::env::{Env, EnvParams, Scenario};
use sttw_core::terrain::builtin;

/// The committed model (models/td3_actor.onnx).
fn committed() -> Vec<u8> {
    std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/td3_actor.onnx")).unwrap()
}

/// Two short episodes on the straight road with mini-batches of 32.
fn small(actor_frozen_episodes: u64) -> FineTuneParams {
    FineTuneParams {
        episodes: 2,
        actor_frozen_episodes,
        batch_size: 32,
        updates_per_step: 1.0,
        ..FineTuneParams::default()
    }
}

fn straight() -> sttw_core::terrain::Terrain {
    builtin("straight").unwrap()
}

#[test]
fn an_untaught_actor_exports_as_the_committed_file_byte_for_byte() {
    let bytes = committed();
    let ft = FineTune::new(straight(), &bytes, None, small(0)).unwrap();
    assert_eq!(ft.actor_change(), 0.0);
    assert!(ft.actor_onnx().unwrap() == bytes, "import then export changed the committed model");
}

#[test]
fn with_the_actor_frozen_only_the_critics_learn() {
    let mut ft = FineTune::new(straight(), &committed(), None, small(2)).unwrap();
    let critics0: Vec<Vec<f32>> = ft.learner().critic_params().iter().map(|c| c.to_vec()).collect();
    while !ft.finished() {
        let e = ft.episode().unwrap();
        assert!(e.actor_frozen);
    }
    assert!(ft.state().updates > 0, "no update ran");
    assert_eq!(ft.actor_change(), 0.0);
    assert!(ft.actor_onnx().unwrap() == committed());
    let critics1 = ft.learner().critic_params();
    assert!(critics0[0] != critics1[0] && critics0[1] != critics1[1], "the critics did not move");
}

#[test]
fn a_fine_tune_moves_the_actor_and_its_export_drives_as_the_learner() {
    let critics = {
        let ft = FineTune::new(straight(), &committed(), None, small(0)).unwrap();
        ft.critics_file(serde_json::json!({"test": true}))
    };
    let mut ft = FineTune::new(straight(), &committed(), Some(&critics), small(0)).unwrap();
    let mut last = None;
    while !ft.finished() {
        last = Some(ft.episode().unwrap());
    }
    let last = last.unwrap();
    assert!(last.updates > 0 && last.actor_loss.is_some(), "{last:?}");
    assert!(last.actor_change > 0.0 && last.actor_change == ft.actor_change(), "{last:?}");
    let onnx = ft.actor_onnx().unwrap();
    assert!(onnx != committed());
    let mut actor = OnnxActor::from_bytes(&onnx).unwrap();
    let (grid, s_b) = (Box::new([1.0f32; sttw_core::env::observation::GRID_LEN]), [0.1f32; 10]);
    let want = ft.learner().act(&grid, &s_b) * NetSpec::default().max_torque_nm as f32;
    assert!((actor.torque_nm(&grid, &s_b).unwrap() - want).abs() < 1e-4);
}

#[test]
fn the_critics_file_round_trips_and_refuses_what_is_not_one() {
    let ft = FineTune::new(straight(), &committed(), None, small(0)).unwrap();
    let bytes = ft.critics_file(serde_json::json!({"how": "a test"}));
    let l = ft.learner();
    let layout = &l.inner().critics[0].layout;
    let spec = NetSpec::default();
    let (header, values) = critic_file::read(&bytes, &spec, layout).unwrap();
    assert_eq!(header.made_by["how"], "a test");
    assert_eq!(values[0].as_slice(), l.critic_params()[0]);
    assert_eq!(values[1].as_slice(), l.critic_params()[1]);
    let refused = |b: &[u8], spec: &NetSpec| match critic_file::read(b, spec, layout) {
        Err(TrainError::Critics(m)) => m,
        other => panic!("accepted or another error: {:?}", other.map(|(h, _)| h)),
    };
    assert!(refused(&bytes[..bytes.len() - 4], &spec).contains("bytes of values"));
    assert!(refused(&[bytes.as_slice(), &[0; 4]].concat(), &spec).contains("bytes of values"));
    assert!(refused(b"not a critics file", &spec).contains("not a critics file"));
    assert!(refused(&committed(), &spec).contains("not a critics file"));
    let mut long_header = bytes.clone();
    long_header[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(refused(&long_header, &spec).contains("header of"));
    let other = NetSpec { fc1: 64, ..spec };
    assert!(refused(&bytes, &other).contains("critics of net"));
    let mut nan = bytes.clone();
    let at = nan.len() - 4;
    nan[at..].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(refused(&nan, &spec).contains("not finite"));
    // A fine-tune refuses it too, before anything runs.
    let e = FineTune::new(straight(), &committed(), Some(&bytes[..100]), small(0)).err().unwrap();
    assert!(matches!(e, TrainError::Critics(_)), "{e}");
}

#[test]
fn a_trainer_in_memory_trains_as_one_with_a_directory_and_keeps_no_files() {
    let mut cfg = TrainConfig::default();
    cfg.run.terrain = "straight".into();
    (cfg.learner.batch_size, cfg.learner.warmup_steps, cfg.tuning.replay_capacity) = (32, 100, 5_000);
    let make = || {
        let env = Env::new(straight(), EnvParams::default(), Scenario::None).unwrap();
        let learner = Td3Learner::new(cfg.learner, NetSpec::default(), 3).unwrap();
        (learner, env, TrainState::new(cfg.clone(), NetSpec::default(), "straight"))
    };
    let dir = scratch("in-memory-vs-dir");
    let (l, e, s) = make();
    let mut on_disk = Trainer::new(l, e, s, &dir).unwrap();
    let (l, e, s) = make();
    let mut in_memory = Trainer::in_memory(l, e, s).unwrap();
    for _ in 0..2 {
        let (a, b) = (on_disk.train_episode().unwrap(), in_memory.train_episode().unwrap());
        assert_eq!((a.episode_return, a.length, a.critic_loss), (b.episode_return, b.length, b.critic_loss));
    }
    assert_eq!(on_disk.learner.inner().actor.params, in_memory.learner.inner().actor.params);
    assert!(matches!(in_memory.checkpoint(), Err(TrainError::NoRunDir)));
    assert!(matches!(in_memory.snapshot_actor(), Err(TrainError::NoRunDir)));
    let _ = std::fs::remove_dir_all(dir);
}
