//! End-to-end checks of training, checkpoints and export, sized to run in
//! seconds on two shared cores (one thread).

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::{Env, EnvParams, Scenario};
use sttw_core::terrain::builtin;

/// A fresh (removed, not created) scratch directory for one test, unique
/// to this process; the command-line tests use it too.
pub(crate) fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sttw-train-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A small run on the straight road: batches of 32 after 100 steps.
fn small_config() -> TrainConfig {
    let mut c = TrainConfig::default();
    c.run.terrain = "straight".into();
    (c.learner.batch_size, c.learner.warmup_steps, c.tuning.replay_capacity) = (32, 100, 5_000);
    c
}

fn trainer(dir: &std::path::Path, seed: u64) -> Trainer<Td3Learner> {
    trainer_with(dir, seed, small_config())
}

/// A trainer with `generated` more arenas (the straight terrain each) besides
/// the main one, for the tests of how generated terrains are drawn.
fn trainer_with_arenas(dir: &std::path::Path, seed: u64, generated: usize) -> Trainer<Td3Learner> {
    let mut t = trainer(dir, seed);
    for _ in 0..generated {
        t.add_arena(Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap(), Vec::new());
    }
    t
}

fn trainer_with(dir: &std::path::Path, seed: u64, mut cfg: TrainConfig) -> Trainer<Td3Learner> {
    cfg.run.seed = seed;
    let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let learner = Td3Learner::new(cfg.learner, NetSpec::default(), seed).unwrap();
    let state = TrainState::new(cfg, NetSpec::default(), "straight");
    Trainer::new(learner, env, state, dir).unwrap()
}

fn resumed(dir: &std::path::Path) -> Trainer<Td3Learner> {
    let state = checkpoint::read_state(&checkpoint::find(dir).unwrap()).unwrap();
    let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    Trainer::resume(Td3Learner::new(state.config.learner, state.net, 0).unwrap(), env, dir).unwrap()
}

#[test]
fn smoke_training_has_finite_losses_and_a_resumed_run_continues_exactly() {
    let dir = scratch("resume");
    let mut t = trainer(&dir, 5);
    // Mirrored samples too, so that their draws are part of the exact resume.
    t.state.config.schedule.mirror_prob = 0.5;
    let mut last = None;
    while t.state.total_steps < 250 {
        last = Some(t.train_episode().unwrap());
    }
    let rec = last.unwrap();
    assert!(t.state.updates > 0, "no update ran");
    for v in [rec.critic_loss, rec.actor_loss, rec.mean_q].into_iter().flatten() {
        assert!(v.is_finite(), "{rec:?}");
    }
    assert!(rec.critic_loss.is_some());
    t.checkpoint().unwrap();
    assert!(dir.join("checkpoint/state.json").is_file() && dir.join("checkpoint/replay.bin").is_file());
    let before = t.state.clone();
    let a: Vec<_> = (0..2).map(|_| t.train_episode().unwrap()).collect();

    let mut r = resumed(&dir);
    assert_eq!(
        (r.state.episodes, r.state.total_steps, r.state.updates),
        (before.episodes, before.total_steps, before.updates)
    );
    let b: Vec<_> = (0..2).map(|_| r.train_episode().unwrap()).collect();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((x.episode, x.length, x.total_steps), (y.episode, y.length, y.total_steps));
        assert_eq!(x.episode_return, y.episode_return);
        assert_eq!(x.critic_loss, y.critic_loss, "the resumed run drew different numbers");
    }
    assert_eq!(r.state.updates, t.state.updates);
    assert_eq!(r.state.config.schedule.mirror_prob, 0.5, "the schedule is part of the checkpoint");
    // The log keeps only the checkpoint's rows plus what the resumed run added.
    let log = std::fs::read_to_string(dir.join(run_log::EPISODES_CSV)).unwrap();
    assert_eq!(log.lines().count() as u64, 1 + r.state.episodes);
    let _ = std::fs::remove_dir_all(&dir);
}

fn algo_trainer_on(dir: &std::path::Path, algo: Algo, seed: u64) -> Trainer<Box<dyn Learner>> {
    let mut cfg = small_config();
    (cfg.run.algo, cfg.run.seed) = (algo, seed);
    let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let learner = build_learner(&cfg, NetSpec::default()).unwrap();
    let state = TrainState::new(cfg, NetSpec::default(), "straight");
    Trainer::new(learner, env, state, dir).unwrap()
}

fn algo_resumed(dir: &std::path::Path) -> Trainer<Box<dyn Learner>> {
    let state = checkpoint::read_state(&checkpoint::find(dir).unwrap()).unwrap();
    let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let learner = build_learner(&state.config, state.net).unwrap();
    Trainer::resume(learner, env, dir).unwrap()
}

/// Each of `algos`: 200 steps with finite losses, a checkpoint, and a
/// resumed run that continues exactly as the first.
fn trains_and_resumes_exactly(algos: &[Algo]) {
    for &algo in algos {
        let dir = scratch(&format!("algo-{}", algo.as_str()));
        let mut t = algo_trainer_on(&dir, algo, 3);
        let mut last = None;
        while t.state.total_steps < 200 {
            last = Some(t.train_episode().unwrap());
        }
        let rec = last.unwrap();
        assert!(t.state.updates > 0, "{algo:?}: no update ran");
        assert!(rec.critic_loss.is_some_and(f32::is_finite), "{algo:?}: {rec:?}");
        if algo != Algo::Ddqn {
            assert!(rec.actor_loss.is_some_and(f32::is_finite), "{algo:?}: {rec:?}");
        }
        t.checkpoint().unwrap();
        let a: Vec<_> = (0..2).map(|_| t.train_episode().unwrap()).collect();
        let mut r = algo_resumed(&dir);
        assert_eq!(r.state.config.run.algo, algo);
        if algo != Algo::Ddqn {
            // The exporter's weights come out of the checkpoint too.
            r.learner.actor_weights().unwrap();
        }
        let b: Vec<_> = (0..2).map(|_| r.train_episode().unwrap()).collect();
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                (x.length, x.episode_return, x.critic_loss),
                (y.length, y.episode_return, y.critic_loss),
                "{algo:?} resumed differently"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn every_algorithm_trains_with_finite_losses_and_resumes_exactly() {
    trains_and_resumes_exactly(&Algo::ALL);
}

#[test]
fn ddqn_acts_only_with_its_eleven_torques() {
    let l = DdqnLearner::new(small_config().learner, NetSpec::default(), 0).unwrap();
    let allowed: Vec<f32> = (0..11).map(|i| -1.0 + 0.2 * i as f32).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for k in 0..40 {
        let (g, s) = random_obs(&mut rng);
        let draw = ExploreDraw { z: 0.0, u: rng.random(), noise_std: 0.0, total_steps: k * 1000 };
        for a in [l.act(&g, &s), l.explore(&g, &s, &draw), l.project(rng.random_range(-1.0..1.0))] {
            assert!(allowed.iter().any(|x| (x - a).abs() < 1e-6), "{a} is not one of the 11 actions");
        }
    }
    assert!(l.actor_weights().is_err(), "a value-based agent has no actor to export");
    assert!((l.epsilon(0) - 0.3).abs() < 1e-12 && (l.epsilon(10_000_000) - 0.02).abs() < 1e-12);
}

#[test]
fn a_sac_actor_exports_its_deterministic_action() {
    let learner = SacLearner::new(LearnerConfig::default(), NetSpec::default(), 12).unwrap();
    let mut actor = OnnxActor::from_bytes(&onnx_export::actor_to_onnx(&learner.actor_weights().unwrap())).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..10 {
        let (g, s) = random_obs(&mut rng);
        let reference = learner.act(&g, &s) * 10.0;
        assert!((actor.torque_nm(&g, &s).unwrap() - reference).abs() <= 1e-5);
        // Exploration samples around it (z = 0 is the mean).
        let draw = ExploreDraw { z: 0.0, u: 0.5, noise_std: 0.0, total_steps: 0 };
        assert!((learner.explore(&g, &s, &draw) - learner.act(&g, &s)).abs() < 1e-6);
    }
}

#[test]
fn exploring_starts_begin_on_the_baseline_line_and_do_not_count_as_passes() {
    let dir = scratch("explore");
    let mut t = trainer(&dir, 9);
    let mut env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let pool = baseline_start_pool(&mut env, &StartPoolParams::default()).unwrap();
    assert_eq!(pool.baseline_end, sttw_core::env::Termination::Finished, "the baseline passes the training terrain");
    assert!(pool.states.len() > 50);
    let xs: Vec<f64> = pool.states.iter().map(|s| s.q[0]).collect();
    assert!(
        xs.iter().any(|x| *x > 55.0) && xs.iter().all(|x| *x < 73.0 - 2.9),
        "pool spans the runway up to the finish"
    );
    // Train on the straight road with starts drawn from a pool placed on it.
    let mut straight = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let (_, start) = straight.reset(0);
    let mut s = *straight.state();
    s.q[0] = start.rear_contact_m.x + 20.0;
    t.set_main_starts(vec![s]);
    t.state.config.schedule.explore_start_prob = 0.5;
    let recs: Vec<_> = (0..12).map(|_| t.train_episode().unwrap()).collect();
    assert!(recs.iter().any(|r| !r.from_start && (r.start_x_m - s.q[0]).abs() < 1e-9));
    assert!(recs.iter().any(|r| r.from_start && (r.start_x_m - start.rear_contact_m.x).abs() < 1e-9));
    let from_start = recs.iter().filter(|r| r.from_start).count();
    assert_eq!(t.state.recent_returns.len(), from_start.min(30), "only episodes from the start enter the averages");
    let _ = std::fs::remove_dir_all(&dir);
}

fn random_obs(rng: &mut ChaCha8Rng) -> (Box<[f32; GRID_LEN]>, [f32; 10]) {
    let mut g = Box::new([0.0f32; GRID_LEN]);
    for v in g.iter_mut() {
        *v = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    }
    let mut s = [0.0f32; 10];
    for (v, scale) in s.iter_mut().zip(net_spec::STATE_SCALE) {
        *v = rng.random_range(-1.5f32..1.5) * scale;
    }
    (g, s)
}

fn export_matches(spec: NetSpec) {
    let learner = Td3Learner::new(LearnerConfig::default(), spec, 11).unwrap();
    let mut actor = OnnxActor::from_bytes(&onnx_export::actor_to_onnx(&learner.actor_weights().unwrap())).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut worst = 0.0f32;
    for _ in 0..20 {
        let (g, s) = random_obs(&mut rng);
        let reference = learner.act(&g, &s) * spec.max_torque_nm as f32;
        worst = worst.max((actor.torque_nm(&g, &s).unwrap() - reference).abs());
    }
    assert!(worst <= 1e-5, "tract differs from the learner by {worst} N m");
}

#[test]
fn exported_actor_runs_in_tract_and_matches_the_learner() {
    export_matches(NetSpec::default());
}

#[test]
fn exported_lrn_matches_the_learner_when_it_normalises_strongly() {
    // With MATLAB's α = 1e-4 the LRN is nearly a constant factor; a large α
    // makes a wrong window or exponent visible.
    export_matches(NetSpec { lrn_alpha: 2.0, lrn_size: 3, ..Default::default() });
}

#[test]
fn an_onnx_model_with_the_wrong_inputs_is_an_error_not_a_panic() {
    // A valid ONNX file whose grid input is 1×1×20×20: FC1 no longer fits.
    let learner = Td3Learner::new(LearnerConfig::default(), NetSpec::default(), 1).unwrap();
    let mut w = learner.actor_weights().unwrap();
    w.fc1_w.shape = vec![128, 10];
    w.fc1_w.values.truncate(1280);
    let bytes = onnx_export::actor_to_onnx(&w);
    assert!(OnnxActor::from_bytes(&bytes).is_err());
    assert!(OnnxActor::from_bytes(&bytes[..bytes.len() / 2]).is_err());
}

#[test]
fn a_gate_share_draws_runways_with_a_gate_and_survives_a_resume() {
    let dir = scratch("gate-share");
    let mut t = trainer_with_arenas(&dir, 23, 8);
    // Arenas 3 and 6 (generated terrains 2 and 5) have a gate.
    t.set_gates(3, 1);
    t.set_gates(6, 2);
    let draws =
        |t: &mut Trainer<_>| (0..400).map(|_| t.draw_generated()).collect::<std::collections::BTreeSet<usize>>();
    t.state.config.schedule.generated_terrain_gate_prob = 1.0;
    assert_eq!(draws(&mut t), [3, 6].into(), "every draw keeps to the gated runways");
    t.state.config.schedule.generated_terrain_gate_prob = 0.5;
    assert_eq!(draws(&mut t), (1..=8).collect(), "half of them: the rest take any");
    // No gated runway: the draw takes any rather than none.
    t.state.config.schedule.generated_terrain_gate_prob = 1.0;
    t.set_gates(3, 0);
    t.set_gates(6, 0);
    assert_eq!(draws(&mut t), (1..=8).collect());
    t.checkpoint().unwrap();
    assert_eq!(resumed(&dir).state.config.schedule.generated_terrain_gate_prob, 1.0);
    let mut bad = t.state.config.clone();
    bad.schedule.generated_terrain_gate_prob = 1.5;
    assert!(format!("{}", bad.validate().unwrap_err()).contains("schedule.generated_terrain_gate_prob"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn averaged_actors_are_the_elementwise_mean_and_other_nets_are_refused() {
    use super::weight_average::average_actors;
    let (da, db, out) = (scratch("avg-a"), scratch("avg-b"), scratch("avg-out"));
    let mut a = trainer(&da, 31);
    let mut b = trainer(&db, 32);
    a.checkpoint().unwrap();
    b.checkpoint().unwrap();
    let (ca, cb) = (checkpoint::find(&da).unwrap(), checkpoint::find(&db).unwrap());
    average_actors(&[ca.clone(), cb.clone()], &out).unwrap();
    assert!(!out.join("replay.bin").exists(), "an average is not a checkpoint to resume");
    let state = checkpoint::read_state(&out).unwrap();
    let mut avg = Td3Learner::new(state.config.learner, state.net, 0).unwrap();
    avg.load(&out).unwrap();
    let (wa, wb, wm) =
        (a.learner.actor_weights().unwrap(), b.learner.actor_weights().unwrap(), avg.actor_weights().unwrap());
    assert_ne!(wa.fc1_w.values, wb.fc1_w.values, "two seeds, two nets");
    for (x, y, m) in
        [(&wa.conv_w, &wb.conv_w, &wm.conv_w), (&wa.fc1_w, &wb.fc1_w, &wm.fc1_w), (&wa.fc4_b, &wb.fc4_b, &wm.fc4_b)]
    {
        for ((x, y), m) in x.values.iter().zip(&y.values).zip(&m.values) {
            assert!((0.5 * (x + y) - m).abs() < 1e-6, "{m} is not the mean of {x} and {y}");
        }
    }
    // The critics are the first checkpoint's, untouched.
    let critic1 = "native_critic1.f32";
    assert_eq!(std::fs::read(ca.join(critic1)).unwrap(), std::fs::read(out.join(critic1)).unwrap());

    // Another net (a wider FC1) or a single checkpoint: an error, nothing written.
    let dc = scratch("avg-c");
    let spec = NetSpec { fc1: NetSpec::default().fc1 * 2, ..NetSpec::default() };
    let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let state = TrainState::new(small_config(), spec, "straight");
    let mut c = Trainer::new(Td3Learner::new(small_config().learner, spec, 0).unwrap(), env, state, &dc).unwrap();
    c.checkpoint().unwrap();
    let refused = scratch("avg-refused");
    let err = average_actors(&[ca.clone(), checkpoint::find(&dc).unwrap()], &refused).unwrap_err();
    assert!(err.to_string().contains("fc1"), "{err}");
    assert!(!refused.exists());
    assert!(average_actors(&[ca], &refused).is_err());
    for d in [da, db, dc, out] {
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// `n` random observations: ±1 grids and `s_B` entries in ±1.
fn random_observations(n: usize, seed: u64) -> Vec<([f32; GRID_LEN], [f32; super::net_spec::STATE_LEN])> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let mut g = [0f32; GRID_LEN];
            g.iter_mut().for_each(|v| *v = if rng.random::<bool>() { 1.0 } else { -1.0 });
            let mut s = [0f32; super::net_spec::STATE_LEN];
            s.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
            (g, s)
        })
        .collect()
}

#[test]
fn an_exported_actor_of_another_net_or_not_an_onnx_model_is_refused() {
    use super::onnx_export::actor_to_onnx;
    use super::onnx_import::actor_from_onnx;
    let other = NetSpec { fc1: 64, ..NetSpec::default() };
    let bytes = actor_to_onnx(&Td3Learner::new(small_config().learner, other, 0).unwrap().actor_weights().unwrap());
    let e = actor_from_onnx(&bytes, NetSpec::default()).unwrap_err().to_string();
    assert!(e.contains("fc1.weight"), "{e}");
    let e = actor_from_onnx(b"not a model", NetSpec::default()).unwrap_err().to_string();
    assert!(e.contains("exported actor") && e.contains("not an ONNX model"), "{e}");
    let lrn = NetSpec { lrn_k: 1.0, ..NetSpec::default() };
    let bytes = actor_to_onnx(&Td3Learner::new(small_config().learner, lrn, 0).unwrap().actor_weights().unwrap());
    let e = actor_from_onnx(&bytes, NetSpec::default()).unwrap_err().to_string();
    assert!(e.contains("lrn.k"), "{e}");
}

#[test]
fn the_actor_learning_rate_can_change_mid_run() {
    let dir = scratch("actor-lr");
    let mut t = trainer(&dir, 43);
    let tuning = t.state.config.tuning;
    t.learner.retune(&TuningConfig { actor_lr: 0.0, ..tuning });
    while t.state.updates < 40 {
        t.train_episode().unwrap();
    }
    let still = t.learner.actor_weights().unwrap();
    let before = t.state.updates;
    while t.state.updates < before + 20 {
        t.train_episode().unwrap();
    }
    assert_eq!(t.learner.actor_weights().unwrap(), still, "a zero learning rate moved the actor");
    t.learner.retune(&TuningConfig { actor_lr: 1e-3, ..tuning });
    let before = t.state.updates;
    while t.state.updates < before + 20 {
        t.train_episode().unwrap();
    }
    assert_ne!(t.learner.actor_weights().unwrap(), still, "the new learning rate did not take");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A replay of one-step episodes (done, reward 1 whatever the action):
/// on every state, one transition per (action, demonstration?) pair.
fn one_step_replay(
    states: &[([f32; GRID_LEN], [f32; super::net_spec::STATE_LEN])],
    actions: &[(f32, bool)],
) -> super::replay_buffer::ReplayBuffer {
    use super::replay_buffer::{ReplayBuffer, Transition};
    let mut buf = ReplayBuffer::new(states.len() * actions.len());
    for (g, s) in states {
        for &(action, demo) in actions {
            buf.push(&Transition { grid: g, s_b: s, action, reward: 1.0, next_grid: g, next_s_b: s, done: true, demo });
        }
    }
    buf
}

/// 150 TD3 updates (actor every time) on batches of 64 from `buf`, seeded.
fn update_150_times(l: &mut Td3Learner, buf: &super::replay_buffer::ReplayBuffer) {
    let mut batch = super::replay_buffer::Batch::default();
    let mut r = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..150 {
        buf.sample(64, &mut r, &mut batch);
        l.update(&batch, &vec![0.0; 64], true);
    }
}

#[test]
fn td3_bc_pulls_the_actor_to_its_own_replay_actions_not_a_demonstrators_and_plain_td3_does_not() {
    let states = random_observations(64, 3);
    // The actor's own stored action is 0.6 everywhere, a demonstrator's -0.9
    // on the same states, and the reward does not depend on it.
    let buf = one_step_replay(&states, &[(0.6, false), (-0.9, true)]);
    let mean_action_after = |bc_alpha: f64| {
        let c = small_config();
        let mut l = Td3Learner::new(LearnerConfig { batch_size: 64, ..c.learner }, NetSpec::default(), 5).unwrap();
        l.retune(&TuningConfig { actor_lr: 3e-3, bc_alpha, ..c.tuning });
        update_150_times(&mut l, &buf);
        states.iter().map(|(g, s)| l.act(g, s)).sum::<f32>() / states.len() as f32
    };
    let with_bc = mean_action_after(1e-3);
    let plain = mean_action_after(0.0);
    assert!(
        (with_bc - 0.6).abs() < 0.1,
        "TD3+BC ends at {with_bc}, the actor's own replay action is 0.6 (the mix's mean -0.15)"
    );
    assert!((plain - 0.6).abs() > 0.2, "plain TD3 ends at {plain}: nothing pulls it to 0.6");
}

#[test]
fn a_demonstration_episode_is_the_baselines_run_stored_and_not_counted_as_the_actors() {
    let dir = scratch("demo");
    let mut t = trainer(&dir, 29);
    // Noise-free, so the episode must be exactly the baseline's own run.
    t.state.config.tuning.noise_std_nm = 0.0;
    t.state.config.tuning.noise_std_min_nm = 0.0;
    let mut env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let pool = baseline_start_pool(&mut env, &StartPoolParams::default()).unwrap();
    assert_eq!(pool.baseline_end, sttw_core::env::Termination::Finished);
    let mut direct = pool.controller.clone();
    let (mut obs, mut info) = env.reset(0);
    let mut direct_steps = 0u64;
    while info.termination.is_none() {
        let step = env.step(sttw_core::control::Controller::act(&mut direct, &obs, &info)).unwrap();
        (obs, info) = (step.obs, step.info);
        direct_steps += 1;
    }
    t.set_demonstrator(0, pool.controller);
    // Off: no episode is a demonstration (and none is drawn for).
    let off = t.train_episode().unwrap();
    assert!(!off.demo && off.from_start);
    t.state.config.schedule.demo_episode_prob = 1.0;
    let averaged = t.state.recent_returns.len();
    let recs: Vec<_> = (0..2).map(|_| t.train_episode().unwrap()).collect();
    for r in &recs {
        assert!(r.demo && !r.from_start, "{r:?}");
        assert_eq!(r.termination, sttw_core::env::Termination::Finished);
        assert_eq!(r.length, direct_steps, "the stored episode is the baseline's run");
        assert!((r.max_distance_m - info.max_distance_m).abs() < 1e-9);
    }
    assert_eq!(t.state.recent_returns.len(), averaged, "demonstrations do not enter the actor's averages");
    assert!(t.state.first_pass_episode.is_none() || t.state.first_pass_episode <= Some(off.episode));
    let log = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    assert!(
        log.lines().next().unwrap().ends_with(",from_start,demo")
            && log.lines().last().unwrap().ends_with(",false,true")
    );
    let mut bad = t.state.config.clone();
    bad.schedule.demo_episode_prob = -0.1;
    assert!(bad.validate().unwrap_err().to_string().contains("schedule.demo_episode_prob"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_ensemble_is_the_mean_of_its_members_and_of_one_member_the_actor_itself() {
    use super::onnx_export::{actor_to_onnx, ensemble_to_onnx};
    use super::onnx_import::actor_from_onnx;
    let members: Vec<_> = (0..3)
        .map(|seed| {
            Td3Learner::new(small_config().learner, NetSpec::default(), 100 + seed).unwrap().actor_weights().unwrap()
        })
        .collect();
    let mut parts: Vec<OnnxActor> = members.iter().map(|w| OnnxActor::from_bytes(&actor_to_onnx(w)).unwrap()).collect();
    let bytes = ensemble_to_onnx(&members).unwrap();
    let mut whole = OnnxActor::from_bytes(&bytes).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut largest_spread = 0.0f32;
    for _ in 0..10 {
        let (g, s) = random_obs(&mut rng);
        let torques: Vec<f32> = parts.iter_mut().map(|p| p.torque_nm(&g, &s).unwrap()).collect();
        let mean = torques.iter().sum::<f32>() / 3.0;
        let got = whole.torque_nm(&g, &s).unwrap();
        assert!((got - mean).abs() <= 1e-5, "ensemble {got} N m, mean of members {mean} N m");
        largest_spread = largest_spread.max(torques.iter().map(|t| (t - got).abs()).fold(0.0, f32::max));
    }
    // The members differ, so a graph that ran only one of them would fail above.
    assert!(largest_spread > 1e-3, "the members agree to {largest_spread} N m: the test cannot tell them apart");
    assert_eq!(ensemble_to_onnx(&members[..1]).unwrap(), actor_to_onnx(&members[0]));
    assert!(ensemble_to_onnx(&[]).unwrap_err().to_string().contains("at least one member"));
    // An ensemble is not one actor.
    let e = actor_from_onnx(&bytes, NetSpec::default()).unwrap_err().to_string();
    assert!(e.contains("ensemble of 3 actors"), "{e}");
}
