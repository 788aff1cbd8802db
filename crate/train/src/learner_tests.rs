//! The learners' checkpoints, the NaN guard and refused shapes. (Their
//! updates are checked against PyTorch's in the Python package's tests,
//! crate/py/tests/test_learner_reference.py, and by finite differences in
//! sttw-nn.)

use crate::backend::{Learner, UpdateStats};
use crate::learners::stats_are_finite;
use crate::replay_buffer::Batch;
use crate::train_config::TuningConfig;
use crate::update_timing::synthetic_batch;
use crate::{LearnerConfig, NetSpec, Td3Learner, TrainError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::path::PathBuf;

/// A fresh, empty directory for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sttw-learner-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small mini-batch, so that the unoptimised test build stays quick.
const K: usize = 32;

fn learner_config() -> LearnerConfig {
    LearnerConfig { batch_size: K, ..LearnerConfig::default() }
}

/// τ large enough that the targets move visibly in a few updates.
fn tuning() -> TuningConfig {
    TuningConfig { tau: 0.05, ..TuningConfig::default() }
}

fn normals(n: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

/// Every parameter and moment of a learner, for bit-for-bit comparison.
fn state_bits(l: &Td3Learner) -> Vec<u32> {
    let t = l.inner();
    let nets = [&t.actor, &t.actor_target, &t.critics[0], &t.critics[1], &t.critic_targets[0], &t.critic_targets[1]];
    let mut out: Vec<u32> = nets.iter().flat_map(|n| n.params.iter().map(|x| x.to_bits())).collect();
    for o in [&t.actor_opt, &t.critic_opts[0], &t.critic_opts[1]] {
        out.extend(o.m.iter().chain(&o.v).map(|x| x.to_bits()));
        out.push(o.steps as u32);
    }
    out
}

fn run_updates(l: &mut Td3Learner, from: u64, n: u64) -> Vec<UpdateStats> {
    let mut rng = ChaCha8Rng::seed_from_u64(from);
    (from..from + n)
        .map(|u| {
            let noise = normals(K, &mut rng);
            l.update(&synthetic_batch(K, u), &noise, u % 2 == 1)
        })
        .collect()
}

#[test]
fn a_saved_and_loaded_td3_continues_bit_for_bit() {
    let mut a = Td3Learner::new(learner_config(), NetSpec::default(), 1).unwrap();
    a.retune(&tuning());
    run_updates(&mut a, 0, 3);
    let dir = tmp("roundtrip");
    a.save(&dir).unwrap();
    let mut b = Td3Learner::new(learner_config(), NetSpec::default(), 2).unwrap();
    b.retune(&tuning());
    assert_ne!(state_bits(&a), state_bits(&b), "two seeds drew the same networks");
    b.load(&dir).unwrap();
    assert_eq!(state_bits(&a), state_bits(&b));
    let (sa, sb) = (run_updates(&mut a, 3, 3), run_updates(&mut b, 3, 3));
    assert_eq!(sa, sb);
    assert_eq!(state_bits(&a), state_bits(&b));
    // A second save of the same state writes the same bytes.
    let dir2 = tmp("roundtrip2");
    a.save(&dir).unwrap();
    b.save(&dir2).unwrap();
    for f in ["native_td3.json", "native_actor.f32", "native_adam_critic2.f32"] {
        assert_eq!(std::fs::read(dir.join(f)).unwrap(), std::fs::read(dir2.join(f)).unwrap(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn a_short_missing_or_foreign_checkpoint_is_an_error_and_changes_nothing() {
    let a = Td3Learner::new(learner_config(), NetSpec::default(), 1).unwrap();
    let dir = tmp("bad");
    a.save(&dir).unwrap();
    let mut b = Td3Learner::new(learner_config(), NetSpec::default(), 2).unwrap();
    let before = state_bits(&b);
    let expect_err = |b: &mut Td3Learner, what: &str, needle: &str| {
        let e = b.load(&dir).expect_err(what);
        assert!(matches!(e, TrainError::Checkpoint(_)), "{what}: {e}");
        assert!(e.to_string().contains(needle), "{what}: {e}");
    };
    // A file cut short (the last file read: nothing may change before it).
    let f = dir.join("native_adam_critic2.f32");
    let bytes = std::fs::read(&f).unwrap();
    std::fs::write(&f, &bytes[..bytes.len() - 3]).unwrap();
    expect_err(&mut b, "a short file", "native_adam_critic2.f32");
    assert_eq!(state_bits(&b), before, "a failed load changed the learner");
    std::fs::write(&f, &bytes).unwrap();
    // Another format version, another learner, no header.
    let h = dir.join("native_td3.json");
    let text = std::fs::read_to_string(&h).unwrap();
    std::fs::write(&h, text.replace("\"format\": 1", "\"format\": 99")).unwrap();
    expect_err(&mut b, "a future format", "format 99");
    std::fs::write(&h, text.replace("\"learner\": \"td3\"", "\"learner\": \"sac\"")).unwrap();
    expect_err(&mut b, "another learner's header", "sac");
    std::fs::write(&h, "{ not json").unwrap();
    expect_err(&mut b, "a broken header", "native header");
    std::fs::remove_file(&h).unwrap();
    expect_err(&mut b, "no header", "native_td3.json");
    // Another network's shape.
    std::fs::write(&h, &text).unwrap();
    let spec = NetSpec { fc1: 64, ..NetSpec::default() };
    let mut c = Td3Learner::new(learner_config(), spec, 2).unwrap();
    let e = c.load(&dir).unwrap_err();
    assert!(e.to_string().contains("fc1.weight"), "{e}");
    assert_eq!(state_bits(&b), before);
    b.load(&dir).unwrap();
    assert_eq!(state_bits(&b), state_bits(&a));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_non_finite_loss_is_detected() {
    let mut l = Td3Learner::new(learner_config(), NetSpec::default(), 1).unwrap();
    let mut batch: Batch = synthetic_batch(K, 1);
    let noise = vec![0.0; K];
    assert!(stats_are_finite(&l.update(&batch, &noise, true)));
    batch.reward[3] = f32::NAN;
    let s = l.update(&batch, &noise, false);
    assert!(!stats_are_finite(&s), "{s:?}");
    batch.reward[3] = f32::INFINITY;
    assert!(!stats_are_finite(&l.update(&batch, &noise, true)));
}

#[test]
fn an_unsupported_network_is_refused_by_field_and_other_batch_sizes_update() {
    let spec = NetSpec { conv_kernel: 9, ..NetSpec::default() };
    let e = Td3Learner::new(learner_config(), spec, 0).unwrap_err();
    assert!(e.to_string().contains("conv_kernel 9"), "{e}");
    let mut l = Td3Learner::new(learner_config(), NetSpec::default(), 0).unwrap();
    let s = l.update(&synthetic_batch(7, 1), &[0.1; 7], true);
    assert!(stats_are_finite(&s) && s.actor_loss.is_some());
}
