//! The native learners against the libtorch ones on the same weights,
//! batch and noise; their checkpoints; the NaN guard.

use super::*;
use crate::backend::{ExploreDraw, Learner};
use crate::replay_buffer::Batch;
use crate::td3::TchTd3;
use crate::train_config::TuningConfig;
use crate::update_timing::synthetic_batch;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::path::{Path, PathBuf};

/// A fresh, empty directory for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sttw-native-test-{}-{name}", std::process::id()));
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

/// The named tensors of a tch checkpoint file, as (name, shape, values).
fn tch_file(path: &Path) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let named = tch::Tensor::load_multi(path).unwrap();
    named
        .into_iter()
        .map(|(n, t)| {
            let shape = t.size().iter().map(|d| *d as usize).collect();
            let t = t.to_kind(tch::Kind::Float).contiguous().flatten(0, -1);
            (n, shape, Vec::<f32>::try_from(&t).unwrap())
        })
        .collect()
}

fn find<'a>(file: &'a [(String, Vec<usize>, Vec<f32>)], name: &str) -> &'a (String, Vec<usize>, Vec<f32>) {
    file.iter().find(|(n, ..)| n == name).unwrap_or_else(|| panic!("no tensor {name}"))
}

/// The six tch network files, in `NativeTd3`'s checkpoint order.
const TCH_NETS: [&str; 6] =
    ["actor.ot", "actor_target.ot", "critic1.ot", "critic2.ot", "critic1_target.ot", "critic2_target.ot"];

fn native_nets(t: &sttw_nn::td3::Td3) -> [&TwoBranchNet; 6] {
    [&t.actor, &t.actor_target, &t.critics[0], &t.critics[1], &t.critic_targets[0], &t.critic_targets[1]]
}

/// Copies every tch network of checkpoint `dir` into `native`, tensor by
/// tensor by name.
fn copy_tch_weights(dir: &Path, native: &mut NativeTd3) {
    let t = native.inner_mut();
    let [c1, c2] = &mut t.critics;
    let [t1, t2] = &mut t.critic_targets;
    for (file, net) in TCH_NETS.iter().zip([&mut t.actor, &mut t.actor_target, c1, c2, t1, t2]) {
        let named = tch_file(&dir.join(file));
        for tensor in Tensor::ALL {
            let (_, shape, values) = find(&named, tensor.name());
            assert_eq!(shape, &net.layout.shape(tensor), "{file} {}", tensor.name());
            net.set_tensor(tensor, values).unwrap();
        }
    }
}

/// Largest |a − b| relative to the larger magnitude of the two tensors
/// (max |b|): the comparison's measure.
fn rel_diff(a: &[f32], b: &[f32]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().chain(a).map(|x| x.abs() as f64).fold(0.0, f64::max).max(1e-30);
    a.iter().zip(b).map(|(x, y)| (*x as f64 - *y as f64).abs()).fold(0.0, f64::max) / scale
}

/// Adam's moment `m{i}`/`v{i}` of tch (its variables' creation order,
/// layer by layer, weight and bias in tch's order: told apart by shape)
/// as sttw-nn's tensor of the same net.
fn adam_tensor_of(i: usize, shape: &[usize], layout: &sttw_nn::Layout) -> Tensor {
    let (w, b) = (Tensor::ALL[2 * (i / 2)], Tensor::ALL[2 * (i / 2) + 1]);
    if layout.shape(w) == shape {
        w
    } else {
        assert_eq!(layout.shape(b), shape, "moment {i}");
        b
    }
}

/// Every weight and Adam moment of tch's checkpoint `dir` against
/// `native`'s: the largest relative difference of any tensor, with where.
fn compare_all(dir: &Path, native: &NativeTd3) -> (f64, String) {
    let t = native.inner();
    let nets: Vec<_> = TCH_NETS.iter().copied().zip(native_nets(t)).collect();
    let opts = [
        ("adam_actor.ot", &t.actor_opt, &t.actor),
        ("adam_critic1.ot", &t.critic_opts[0], &t.critics[0]),
        ("adam_critic2.ot", &t.critic_opts[1], &t.critics[1]),
    ];
    compare_files(dir, &nets, &opts)
}

/// The networks `nets` and optimisers `opts` against tch's files of
/// those names in `dir`: the largest relative difference, with where.
fn compare_files(
    dir: &Path,
    nets: &[(&str, &TwoBranchNet)],
    opts: &[(&str, &sttw_nn::Adam, &TwoBranchNet)],
) -> (f64, String) {
    let mut worst = (0.0, String::new());
    let mut note = |d: f64, what: String| {
        if d > worst.0 {
            worst = (d, what);
        }
    };
    for (file, net) in nets {
        let named = tch_file(&dir.join(file));
        for tensor in Tensor::ALL {
            let (_, _, values) = find(&named, tensor.name());
            note(rel_diff(net.tensor(tensor), values), format!("{file} {}", tensor.name()));
        }
    }
    for (file, opt, net) in opts {
        let named = tch_file(&dir.join(file));
        let steps = find(&named, "steps").2[0];
        assert_eq!(steps as u64, opt.steps, "{file}: step counts");
        for i in 0..Tensor::ALL.len() {
            for (moment, buf) in [("m", &opt.m), ("v", &opt.v)] {
                let (_, shape, values) = find(&named, &format!("{moment}{i}"));
                let tensor = adam_tensor_of(i, shape, &net.layout);
                let r = net.layout.range(tensor);
                note(rel_diff(&buf[r], values), format!("{file} {moment} of {}", tensor.name()));
            }
        }
    }
    worst
}

/// Relative difference of two scalars.
fn rel(a: f32, b: f32) -> f64 {
    (a as f64 - b as f64).abs() / (a.abs().max(b.abs()) as f64).max(1e-30)
}

#[test]
fn native_td3_equals_libtorch_td3_on_the_same_weights_batch_and_noise() {
    equivalence("equiv", tuning(), false);
}

#[test]
fn native_td3_bc_equals_libtorch_td3_bc_with_demonstrations_in_the_batch() {
    equivalence("equiv-bc", TuningConfig { bc_alpha: 2.5, ..tuning() }, true);
}

/// TchTd3 and NativeTd3 from the same weights, fed the same batches and
/// noise for seven updates (critic-only and the actor's): every
/// statistic, weight and Adam moment within 1e-5 relative; `demos`
/// marks every third sample a demonstration (TD3+BC's anchor skips it).
fn equivalence(name: &str, tuning: TuningConfig, demos: bool) {
    tch::set_num_threads(1);
    tch::manual_seed(11);
    let mut torch = TchTd3::new(learner_config(), NetSpec::default(), tch::Device::Cpu);
    torch.retune(&tuning);
    let mut native = NativeTd3::new(learner_config(), NetSpec::default(), 5).unwrap();
    native.retune(&tuning);
    let dir = tmp(name);
    torch.save(&dir).unwrap();
    copy_tch_weights(&dir, &mut native);
    let (d0, at0) = compare_all(&dir, &native);
    assert_eq!(d0, 0.0, "copied weights differ: {at0}");

    // The deterministic action on one observation.
    let batch = synthetic_batch(K, 3);
    let grid: &[f32; sttw_core::env::observation::GRID_LEN] = batch.grid[..1681].try_into().unwrap();
    let s_b: &[f32; STATE_LEN] = batch.s_b[..STATE_LEN].try_into().unwrap();
    let (a_tch, a_nat) = (torch.act(grid, s_b), native.act(grid, s_b));
    let mut worst_stat = rel(a_tch, a_nat);
    assert!(worst_stat < 1e-5, "act: libtorch {a_tch}, native {a_nat}");

    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut worst_weight = (0.0, String::new());
    // Critic-only updates and the actor's, as the policy delay of 2
    // alternates them, then two actor updates in a row.
    for (u, update_actor) in [false, true, false, true, true, false, true].into_iter().enumerate() {
        let mut batch = synthetic_batch(K, 100 + u as u64);
        if demos {
            batch.own.iter_mut().step_by(3).for_each(|o| *o = 0.0);
        }
        let noise = normals(K, &mut rng);
        let st = torch.update(&batch, &noise, update_actor);
        let sn = native.update(&batch, &noise, update_actor);
        assert_eq!(st.actor_loss.is_some(), sn.actor_loss.is_some());
        let mut stats = vec![("critic loss", st.critic_loss, sn.critic_loss), ("mean Q", st.mean_q, sn.mean_q)];
        if let (Some(a), Some(b)) = (st.actor_loss, sn.actor_loss) {
            stats.push(("actor loss", a, b));
        }
        for (what, a, b) in stats {
            let r = rel(a, b);
            eprintln!("update {u}: {what}: libtorch {a:e}, native {b:e}, relative difference {r:.2e}");
            worst_stat = worst_stat.max(r);
            assert!(r < 1e-5, "update {u}: {what}: libtorch {a}, native {b}");
        }
        torch.save(&dir).unwrap();
        let (d, at) = compare_all(&dir, &native);
        eprintln!("update {u}: largest relative difference of a tensor: {d:.2e} ({at})");
        if d > worst_weight.0 {
            worst_weight = (d, format!("update {u}, {at}"));
        }
    }
    eprintln!("{name}: largest: statistics {worst_stat:.2e}; tensors {:.2e} at {}", worst_weight.0, worst_weight.1);
    assert!(worst_weight.0 < 1e-5, "{worst_weight:?}");

    // The export's weights: the same arrays, the same shapes.
    let (wt, wn) = (torch.actor_weights().unwrap(), native.actor_weights().unwrap());
    assert_eq!(wt.spec, wn.spec);
    for (a, b) in [(&wt.conv_w, &wn.conv_w), (&wt.fc1_w, &wn.fc1_w), (&wt.fc4_w, &wn.fc4_w), (&wt.fc4_b, &wn.fc4_b)] {
        assert_eq!(a.shape, b.shape);
        assert!(rel_diff(&a.values, &b.values) < 1e-5);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every parameter and moment of a learner, for bit-for-bit comparison.
fn state_bits(l: &NativeTd3) -> Vec<u32> {
    let t = l.inner();
    let mut out: Vec<u32> = native_nets(t).iter().flat_map(|n| n.params.iter().map(|x| x.to_bits())).collect();
    for o in [&t.actor_opt, &t.critic_opts[0], &t.critic_opts[1]] {
        out.extend(o.m.iter().chain(&o.v).map(|x| x.to_bits()));
        out.push(o.steps as u32);
    }
    out
}

fn run_updates(l: &mut NativeTd3, from: u64, n: u64) -> Vec<UpdateStats> {
    let mut rng = ChaCha8Rng::seed_from_u64(from);
    (from..from + n)
        .map(|u| {
            let noise = normals(K, &mut rng);
            l.update(&synthetic_batch(K, u), &noise, u % 2 == 1)
        })
        .collect()
}

#[test]
fn a_saved_and_loaded_native_td3_continues_bit_for_bit() {
    let mut a = NativeTd3::new(learner_config(), NetSpec::default(), 1).unwrap();
    a.retune(&tuning());
    run_updates(&mut a, 0, 3);
    let dir = tmp("roundtrip");
    a.save(&dir).unwrap();
    let mut b = NativeTd3::new(learner_config(), NetSpec::default(), 2).unwrap();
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
    let a = NativeTd3::new(learner_config(), NetSpec::default(), 1).unwrap();
    let dir = tmp("bad");
    a.save(&dir).unwrap();
    let mut b = NativeTd3::new(learner_config(), NetSpec::default(), 2).unwrap();
    let before = state_bits(&b);
    let expect_err = |b: &mut NativeTd3, what: &str, needle: &str| {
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
    let mut c = NativeTd3::new(learner_config(), spec, 2).unwrap();
    let e = c.load(&dir).unwrap_err();
    assert!(e.to_string().contains("fc1.weight"), "{e}");
    assert_eq!(state_bits(&b), before);
    b.load(&dir).unwrap();
    assert_eq!(state_bits(&b), state_bits(&a));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_non_finite_loss_is_detected() {
    let mut l = NativeTd3::new(learner_config(), NetSpec::default(), 1).unwrap();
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
    let e = NativeTd3::new(learner_config(), spec, 0).unwrap_err();
    assert!(e.to_string().contains("conv_kernel 9"), "{e}");
    let mut l = NativeTd3::new(learner_config(), NetSpec::default(), 0).unwrap();
    let s = l.update(&synthetic_batch(7, 1), &[0.1; 7], true);
    assert!(stats_are_finite(&s) && s.actor_loss.is_some());
}

#[test]
fn native_ddpg_equals_libtorch_ddpg_on_the_same_weights_batch_and_noise() {
    use crate::ddpg::TchDdpg;
    tch::set_num_threads(1);
    tch::manual_seed(12);
    let mut torch = TchDdpg::new(learner_config(), NetSpec::default(), tch::Device::Cpu);
    torch.retune(&tuning());
    let mut native = NativeDdpg::new(learner_config(), NetSpec::default(), 5).unwrap();
    native.retune(&tuning());
    let dir = tmp("equiv-ddpg");
    torch.save(&dir).unwrap();
    let files = ["actor.ot", "actor_target.ot", "critic1.ot", "critic1_target.ot"];
    {
        let d = native.inner_mut();
        for (file, net) in files.iter().zip([&mut d.actor, &mut d.actor_target, &mut d.critic, &mut d.critic_target]) {
            let named = tch_file(&dir.join(file));
            for tensor in Tensor::ALL {
                net.set_tensor(tensor, &find(&named, tensor.name()).2).unwrap();
            }
        }
    }
    let batch = synthetic_batch(K, 4);
    let grid: &[f32; sttw_core::env::observation::GRID_LEN] = batch.grid[..1681].try_into().unwrap();
    let s_b: &[f32; STATE_LEN] = batch.s_b[..STATE_LEN].try_into().unwrap();
    let mut worst_stat = rel(torch.act(grid, s_b), native.act(grid, s_b));
    let mut worst_weight = (0.0, String::new());
    for (u, update_actor) in [false, true, true, true].into_iter().enumerate() {
        let batch = synthetic_batch(K, 200 + u as u64);
        let (st, sn) = (torch.update(&batch, &[], update_actor), native.update(&batch, &[], update_actor));
        assert_eq!(st.actor_loss.is_some(), sn.actor_loss.is_some());
        worst_stat = worst_stat.max(rel(st.critic_loss, sn.critic_loss)).max(rel(st.mean_q, sn.mean_q));
        if let (Some(a), Some(b)) = (st.actor_loss, sn.actor_loss) {
            worst_stat = worst_stat.max(rel(a, b));
        }
        torch.save(&dir).unwrap();
        let d = native.inner();
        let nets: Vec<_> =
            files.iter().copied().zip([&d.actor, &d.actor_target, &d.critic, &d.critic_target]).collect();
        let opts = [("adam_actor.ot", &d.actor_opt, &d.actor), ("adam_critic1.ot", &d.critic_opt, &d.critic)];
        let (w, at) = compare_files(&dir, &nets, &opts);
        if w > worst_weight.0 {
            worst_weight = (w, format!("update {u}, {at}"));
        }
    }
    eprintln!("ddpg: largest: statistics {worst_stat:.2e}; tensors {:.2e} at {}", worst_weight.0, worst_weight.1);
    // Weights within 2e-5 of their tensor's scale (measured: 1.2e-5, at
    // the first Adam step): that step moves each weight by lr·g/(|g| + ε),
    // so an entry whose gradient is a near-cancelling sum (|g| ≈ ε) turns
    // f32 rounding of g into up to lr of movement.
    assert!(worst_stat < 1e-5 && worst_weight.0 < 2e-5, "{worst_stat} {worst_weight:?}");
    // Its own checkpoint round trip.
    let dir2 = tmp("ddpg-roundtrip");
    native.save(&dir2).unwrap();
    let mut again = NativeDdpg::new(learner_config(), NetSpec::default(), 6).unwrap();
    again.retune(&tuning());
    again.load(&dir2).unwrap();
    let b = synthetic_batch(K, 300);
    assert_eq!(native.update(&b, &[], true), again.update(&b, &[], true));
    assert_eq!(native.inner().actor.params, again.inner().actor.params);
    assert_eq!(native.inner().critic_opt, again.inner().critic_opt);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn native_ddqn_equals_libtorch_ddqn_on_the_same_weights_and_batch() {
    use crate::ddqn::TchDdqn;
    tch::set_num_threads(1);
    tch::manual_seed(13);
    let mut torch = TchDdqn::new(learner_config(), NetSpec::default(), tch::Device::Cpu);
    torch.retune(&tuning());
    let mut native = NativeDdqn::new(learner_config(), NetSpec::default(), 5).unwrap();
    native.retune(&tuning());
    let dir = tmp("equiv-ddqn");
    torch.save(&dir).unwrap();
    {
        let d = native.inner_mut();
        for (file, net) in ["q.ot", "q_target.ot"].iter().zip([&mut d.q, &mut d.q_target]) {
            let named = tch_file(&dir.join(file));
            for tensor in Tensor::ALL {
                net.set_tensor(tensor, &find(&named, tensor.name()).2).unwrap();
            }
        }
    }
    let batch = synthetic_batch(K, 4);
    for i in 0..4 {
        let grid: &[f32; sttw_core::env::observation::GRID_LEN] =
            batch.grid[i * 1681..(i + 1) * 1681].try_into().unwrap();
        let s_b: &[f32; STATE_LEN] = batch.s_b[i * STATE_LEN..(i + 1) * STATE_LEN].try_into().unwrap();
        assert_eq!(torch.act(grid, s_b), native.act(grid, s_b));
    }
    for a in [-1.0, -0.95, -0.1, 0.0, 0.1, 0.3, 0.99, 1.0] {
        assert_eq!(torch.project(a), native.project(a), "project({a})");
    }
    let draw = ExploreDraw { z: 0.0, u: 0.05, noise_std: 0.0, total_steps: 10 };
    assert_eq!(
        torch.explore(&[0.0; 1681], &[0.0; STATE_LEN], &draw),
        native.explore(&[0.0; 1681], &[0.0; STATE_LEN], &draw)
    );
    let (mut worst_stat, mut worst_weight) = (0.0f64, (0.0, String::new()));
    for u in 0..4 {
        let batch = synthetic_batch(K, 400 + u);
        let (st, sn) = (torch.update(&batch, &[], false), native.update(&batch, &[], false));
        worst_stat = worst_stat.max(rel(st.critic_loss, sn.critic_loss)).max(rel(st.mean_q, sn.mean_q));
        torch.save(&dir).unwrap();
        let d = native.inner();
        let (w, at) =
            compare_files(&dir, &[("q.ot", &d.q), ("q_target.ot", &d.q_target)], &[("adam_q.ot", &d.opt, &d.q)]);
        if w > worst_weight.0 {
            worst_weight = (w, format!("update {u}, {at}"));
        }
    }
    eprintln!("ddqn: largest: statistics {worst_stat:.2e}; tensors {:.2e} at {}", worst_weight.0, worst_weight.1);
    // Weights within 5e-5 of their tensor's scale (measured: 3.1e-5, FC1
    // after the first Adam step), DDPG's reason: the worst entry's
    // gradient is 1.1e-9, below Adam's ε, a near-cancelling sum (each
    // sample trains one of 11 outputs) whose f32 rounding is a few per
    // cent of it, and the first step moves it by lr·g/(|g| + ε).
    assert!(worst_stat < 1e-5 && worst_weight.0 < 5e-5, "{worst_stat} {worst_weight:?}");
    let dir2 = tmp("ddqn-roundtrip");
    native.save(&dir2).unwrap();
    let mut again = NativeDdqn::new(learner_config(), NetSpec::default(), 6).unwrap();
    again.retune(&tuning());
    again.load(&dir2).unwrap();
    let b = synthetic_batch(K, 500);
    assert_eq!(native.update(&b, &[], false), again.update(&b, &[], false));
    assert_eq!(native.inner().q.params, again.inner().q.params);
    assert!(native.actor_weights().is_err());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn native_sac_equals_libtorch_sac_on_the_same_weights_batch_and_noise() {
    use crate::sac::TchSac;
    tch::set_num_threads(1);
    tch::manual_seed(14);
    let mut torch = TchSac::new(learner_config(), NetSpec::default(), tch::Device::Cpu);
    torch.retune(&tuning());
    let mut native = NativeSac::new(learner_config(), NetSpec::default(), 5).unwrap();
    native.retune(&tuning());
    let dir = tmp("equiv-sac");
    torch.save(&dir).unwrap();
    let files = ["actor.ot", "critic1.ot", "critic2.ot", "critic1_target.ot", "critic2_target.ot"];
    {
        let s = native.inner_mut();
        let [c1, c2] = &mut s.critics;
        let [t1, t2] = &mut s.critic_targets;
        for (file, net) in files.iter().zip([&mut s.actor, c1, c2, t1, t2]) {
            let named = tch_file(&dir.join(file));
            for tensor in Tensor::ALL {
                net.set_tensor(tensor, &find(&named, tensor.name()).2).unwrap();
            }
        }
        assert_eq!(tch_file(&dir.join("log_alpha.ot"))[0].2, s.log_alpha);
    }
    let batch = synthetic_batch(K, 4);
    let grid: &[f32; sttw_core::env::observation::GRID_LEN] = batch.grid[..1681].try_into().unwrap();
    let s_b: &[f32; STATE_LEN] = batch.s_b[..STATE_LEN].try_into().unwrap();
    let mut worst_stat = rel(torch.act(grid, s_b), native.act(grid, s_b));
    let draw = ExploreDraw { z: 0.7, u: 0.5, noise_std: 0.0, total_steps: 0 };
    worst_stat = worst_stat.max(rel(torch.explore(grid, s_b, &draw), native.explore(grid, s_b, &draw)));
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut worst_weight = (0.0, String::new());
    for (u, update_actor) in [true, true, true].into_iter().enumerate() {
        let batch = synthetic_batch(K, 600 + u as u64);
        let noise = normals(2 * K, &mut rng);
        let (st, sn) = (torch.update(&batch, &noise, update_actor), native.update(&batch, &noise, update_actor));
        worst_stat = worst_stat.max(rel(st.critic_loss, sn.critic_loss)).max(rel(st.mean_q, sn.mean_q));
        if let (Some(a), Some(b)) = (st.actor_loss, sn.actor_loss) {
            worst_stat = worst_stat.max(rel(a, b));
        }
        torch.save(&dir).unwrap();
        let s = native.inner();
        let nets: Vec<_> = files
            .iter()
            .copied()
            .zip([&s.actor, &s.critics[0], &s.critics[1], &s.critic_targets[0], &s.critic_targets[1]])
            .collect();
        let opts = [
            ("adam_actor.ot", &s.actor_opt, &s.actor),
            ("adam_critic1.ot", &s.critic_opts[0], &s.critics[0]),
            ("adam_critic2.ot", &s.critic_opts[1], &s.critics[1]),
        ];
        let (w, at) = compare_files(&dir, &nets, &opts);
        if w > worst_weight.0 {
            worst_weight = (w, format!("update {u}, {at}"));
        }
        let la = tch_file(&dir.join("log_alpha.ot"))[0].2[0];
        let r = rel(la, s.log_alpha[0]);
        eprintln!("sac update {u}: log α libtorch {la}, native {}, relative {r:.2e}", s.log_alpha[0]);
        worst_stat = worst_stat.max(r);
    }
    eprintln!("sac: largest: statistics {worst_stat:.2e}; tensors {:.2e} at {}", worst_weight.0, worst_weight.1);
    // DDPG's bound and reason for the weights (the first Adam step).
    assert!(worst_stat < 1e-5 && worst_weight.0 < 2e-5, "{worst_stat} {worst_weight:?}");
    let alpha_adam = tch_file(&dir.join("adam_alpha.ot"));
    let s = native.inner();
    assert_eq!(find(&alpha_adam, "steps").2[0] as u64, s.alpha_opt.steps);
    assert!(rel(find(&alpha_adam, "m0").2[0], s.alpha_opt.m[0]) < 1e-5);
    assert!(rel(find(&alpha_adam, "v0").2[0], s.alpha_opt.v[0]) < 1e-5);
    let dir2 = tmp("sac-roundtrip");
    native.save(&dir2).unwrap();
    let mut again = NativeSac::new(learner_config(), NetSpec::default(), 6).unwrap();
    again.retune(&tuning());
    again.load(&dir2).unwrap();
    let (b, z) = (synthetic_batch(K, 700), normals(2 * K, &mut rng));
    assert_eq!(native.update(&b, &z, true), again.update(&b, &z, true));
    assert_eq!(native.inner().actor.params, again.inner().actor.params);
    assert_eq!(native.inner().log_alpha, again.inner().log_alpha);
    assert_eq!(native.inner().alpha_opt, again.inner().alpha_opt);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}
