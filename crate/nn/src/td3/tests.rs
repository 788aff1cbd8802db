//! TD3's update: its losses' gradients against finite differences, its
//! learning on a fixed batch, and its determinism.

use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::test_batch::{OwnedBatch, FD_COORDS, LEARNING_BATCH, LEARNING_UPDATES};

fn learner(seed: u64, k: usize, params: Td3Params) -> Td3 {
    Td3::new(params, NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(seed))
}

#[test]
fn updates_on_one_batch_lower_the_critic_loss() {
    let k = LEARNING_BATCH;
    let mut l = learner(1, k, Td3Params::default());
    let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(2));
    let first = l.update(&b.view(), &b.noise, false).critic_loss;
    let mut last = first;
    for u in 1..LEARNING_UPDATES {
        last = l.update(&b.view(), &b.noise, l.params.actor_turn(u)).critic_loss;
    }
    assert!(last < 0.5 * first, "critic loss {first} → {last} after {LEARNING_UPDATES} updates on one batch");
}

#[test]
fn the_same_seed_gives_the_same_weights_bit_for_bit() {
    let k = 16;
    let run = |seed: u64| {
        let mut l = learner(seed, k, Td3Params::default());
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(5));
        for u in 0..2 {
            l.update(&b.view(), &b.noise, l.params.actor_turn(u));
        }
        let nets =
            [&l.actor, &l.actor_target, &l.critics[0], &l.critics[1], &l.critic_targets[0], &l.critic_targets[1]];
        let bits: Vec<u32> = nets.iter().flat_map(|n| n.params.iter().map(|p| p.to_bits())).collect();
        (bits, l.actor_opt.m.clone(), l.critic_opts[1].v.clone())
    };
    let (a, b) = (run(3), run(3));
    assert!(a == b, "two runs from seed 3 differ");
    // And the comparison can fail: another seed gives other weights.
    assert!(run(4).0 != a.0);
}

#[test]
fn two_threads_give_the_weights_of_one_bit_for_bit() {
    let k = 16;
    let run = |threads: usize| {
        let mut l = learner(12, k, Td3Params::default());
        l.threads = threads;
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(13));
        let stats: Vec<_> = (0..4).map(|u| l.update(&b.view(), &b.noise, l.params.actor_turn(u))).collect();
        (stats, l.actor.params, l.critics[1].params.clone(), l.critic_targets[0].params.clone())
    };
    assert!(run(1) == run(2), "one and two threads differ");
}

#[test]
fn targets_start_equal_and_follow_their_sources_with_tau_on_the_actors_turn() {
    let k = 8;
    let mut l = learner(6, k, Td3Params { tau: 0.25, ..Td3Params::default() });
    assert_eq!(l.actor.params, l.actor_target.params);
    assert_eq!(l.critics[1].params, l.critic_targets[1].params);
    let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(7));
    let before = l.critic_targets[0].params.clone();
    l.update(&b.view(), &b.noise, false);
    assert_eq!(l.critic_targets[0].params, before, "targets moved on a critic-only update");
    let actor_before = l.actor.params.clone();
    l.update(&b.view(), &b.noise, true);
    assert_ne!(l.actor.params, actor_before);
    for i in [0, 500, 90_000] {
        let want = before[i] + 0.25 * (l.critics[0].params[i] - before[i]);
        assert!((l.critic_targets[0].params[i] - want).abs() <= 1e-7 * want.abs().max(1.0));
    }
}

/// `(loss(θ + h) − loss(θ − h)) / 2h` for coordinate `i` of a parameter
/// buffer that `set` writes into the learner.
fn central(l: &mut Td3, i: usize, h: f32, get: fn(&mut Td3) -> &mut Vec<f32>, loss: impl Fn(&mut Td3) -> f64) -> f64 {
    let x0 = get(l)[i];
    get(l)[i] = x0 + h;
    let up = loss(l);
    get(l)[i] = x0 - h;
    let down = loss(l);
    get(l)[i] = x0;
    (up - down) / (2.0 * h as f64)
}

/// Checks `analytic` on a spread of coordinates of each layer's tensors
/// (skipping a coordinate whose difference disagrees between two steps:
/// a ReLU kink), requiring most to be checked.
fn check_loss_gradient(
    l: &mut Td3,
    analytic: &[f32],
    get: fn(&mut Td3) -> &mut Vec<f32>,
    loss: impl Fn(&mut Td3) -> f64,
) {
    let len = analytic.len();
    let largest = analytic.iter().fold(0.0f32, |m, g| m.max(g.abs())) as f64;
    let (mut checked, mut tried) = (0, 0);
    for i in (0..len).step_by(len / FD_COORDS) {
        tried += 1;
        let (n1, n2) = (central(l, i, 3e-3, get, &loss), central(l, i, 1e-3, get, &loss));
        // A kink shows as two steps disagreeing; f32 rounding as noise
        // below the tolerance.
        let tol = 1e-4 + 3e-3 * largest;
        if (n1 - n2).abs() > tol + 1e-2 * n1.abs() {
            continue;
        }
        let a = analytic[i] as f64;
        assert!(
            (a - n1).abs() <= tol + 2e-2 * a.abs().max(n1.abs()),
            "coordinate {i}: analytic {a:e}, finite difference {n1:e}"
        );
        checked += 1;
    }
    assert!(checked * 4 >= tried * 3, "only {checked} of {tried} coordinates away from kinks");
}

#[test]
fn the_critic_loss_gradient_matches_finite_differences() {
    let k = 6;
    let mut l = learner(8, k, Td3Params::default());
    let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(9));
    let view = b.view();
    l.set_grids(&view);
    l.target(&view, &b.noise);
    l.critic_gradient(1, &view);
    let analytic = l.work.critic_grads[1].clone();
    check_loss_gradient(
        &mut l,
        &analytic,
        |l| &mut l.critics[1].params,
        |l| actor_critic::critic_objective(&l.critics[1], &mut l.work, 1, &view) as f64,
    );
}

#[test]
fn the_actor_loss_gradient_through_the_smaller_critic_matches_finite_differences() {
    for bc_alpha in [0.0, 2.5] {
        let k = 6;
        let mut l = learner(10, k, Td3Params { bc_alpha, ..Td3Params::default() });
        // Critics whose Q depends on the action noticeably.
        for c in &mut l.critics {
            let r = c.layout.range(crate::two_branch::Tensor::Fc4W);
            for p in &mut c.params[r] {
                *p *= 300.0;
            }
            // No constant offset: which critic is smaller varies by sample.
            let r = c.layout.range(crate::two_branch::Tensor::Fc4B);
            c.params[r].fill(0.0);
        }
        let b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(11));
        let view = b.view();
        // Critic 2 shifted onto critic 1's mean Q on (s, μ(s)).
        l.set_grids(&view);
        l.actor_gradient(&view);
        let shift = (0..k).map(|i| l.work.critics[0].out[i] - l.work.critics[1].out[i]).sum::<f32>() / k as f32;
        let r = l.critics[1].layout.range(crate::two_branch::Tensor::Fc4B);
        l.critics[1].params[r].iter_mut().for_each(|p| *p += shift);
        l.actor_gradient(&view);
        let analytic = l.work.actor_grads.clone();
        // Both critics are the smaller one for some samples.
        let w = &l.work;
        let first = (0..k).filter(|&i| w.critics[0].out[i] < w.critics[1].out[i]).count();
        assert!(first > 0 && first < k, "critic 1 is the smaller for {first} of {k} samples");
        // TD3+BC's λ = α / mean|Q| takes no gradient (PyTorch detaches
        // it): the finite differences hold it at its value here.
        let lambda0 = lambda_of(&l, bc_alpha);
        check_loss_gradient(
            &mut l,
            &analytic,
            |l| &mut l.actor.params,
            |l| {
                let loss = actor_critic::actor_objective(&l.actor, &l.critics, &mut l.work, &view, bc_alpha) as f64;
                let (w, k) = (&l.work, l.work.batch);
                let mean_q =
                    (0..k).map(|i| w.critics[0].out[i].min(w.critics[1].out[i]) as f64).sum::<f64>() / k as f64;
                loss + mean_q * (lambda_of(l, bc_alpha) - lambda0)
            },
        );
    }
}

/// TD3+BC's λ from the critics' last outputs on (s, μ(s)) (1 for plain TD3).
fn lambda_of(l: &Td3, bc_alpha: f64) -> f64 {
    if bc_alpha == 0.0 {
        return 1.0;
    }
    let (w, k) = (&l.work, l.work.batch);
    let mean_abs = (0..k).map(|i| w.critics[0].out[i].min(w.critics[1].out[i]).abs() as f64).sum::<f64>() / k as f64;
    bc_alpha / (mean_abs + 1e-6)
}
