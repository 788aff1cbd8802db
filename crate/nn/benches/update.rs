//! One TD3 update at batch 250 on one thread: ms per update (the mean of
//! a critic-only update and an actor update, the policy delay of 2) and
//! the GFLOP/s its matrix products and convolutions reach; then DDPG's,
//! SAC's and DDQN's updates (this thread's CPU time).
//! `cargo bench -p sttw-nn --bench update`; the same updates in PyTorch,
//! in one run beside these, are `python -m sttw.bench --learner`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;
use sttw_nn::ddpg::{Ddpg, DdpgParams};
use sttw_nn::ddqn::{Ddqn, DdqnParams};
use sttw_nn::sac::{Sac, SacParams};
use sttw_nn::td3::{BatchRef, Td3, Td3Params};
use sttw_nn::{Arch, Layout, NetShape, GRID_LEN, STATE_LEN};

/// Multiply-adds ×2 of one net's forward pass, its full backward pass
/// and its inputs-only backward pass (the products and the convolution;
/// element-wise work is not counted).
fn flops(arch: Arch, batch: usize) -> (f64, f64, f64) {
    let l = Layout::new(arch);
    let b = batch as f64;
    let mm = |lin: sttw_nn::dense::Linear| 2.0 * b * (lin.inputs * lin.outputs) as f64;
    let conv = 2.0 * b * (l.conv.out_len() * l.conv.kernel * l.conv.kernel) as f64;
    let fwd = conv + mm(l.fc1) + mm(l.fc2) + mm(l.fc3) + mm(l.fc4);
    let bwd = conv + 2.0 * (mm(l.fc1) + mm(l.fc2) + mm(l.fc3) + mm(l.fc4));
    let inputs_only = mm(l.fc2) + mm(l.fc3) + mm(l.fc4);
    (fwd, bwd, inputs_only)
}

/// This thread's CPU time so far, s (user + system, from
/// `/proc/thread-self/stat`, in clock ticks of 1/100 s): on a shared
/// machine the time the thread actually ran, not the time it waited.
/// `None` off Linux.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are
    // the 14th and 15th of the line.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let k = 250;
    let shape = NetShape::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut l = Td3::new(Td3Params::default(), shape, k, &mut rng);
    let grid = |r: &mut ChaCha8Rng| -> Vec<f32> {
        (0..k * GRID_LEN).map(|_| if r.random_bool(0.3) { 1.0 } else { -1.0 }).collect()
    };
    let uni = |r: &mut ChaCha8Rng, n: usize| -> Vec<f32> { (0..n).map(|_| r.random_range(-1.0..1.0)).collect() };
    let (g, g2) = (grid(&mut rng), grid(&mut rng));
    let (s, s2) = (uni(&mut rng, k * STATE_LEN), uni(&mut rng, k * STATE_LEN));
    let (a, r, noise) = (uni(&mut rng, k), uni(&mut rng, k), uni(&mut rng, k));
    let (done, own) = (vec![0.0; k], vec![1.0; k]);
    let batch =
        BatchRef { grid: &g, s_b: &s, action: &a, reward: &r, next_grid: &g2, next_s_b: &s2, done: &done, own: &own };
    let pairs = 60;
    for u in 0..6 {
        l.update(&batch, &noise, u % 2 == 1);
    }
    let mut critic_only = Vec::new();
    let mut with_actor = Vec::new();
    let cpu0 = cpu_seconds();
    for _ in 0..pairs {
        let t = Instant::now();
        l.update(&batch, &noise, false);
        critic_only.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        l.update(&batch, &noise, true);
        with_actor.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) * 1e3 / (2 * pairs) as f64);
    // The fastest pair: on a shared machine, the least disturbed.
    let fastest = critic_only.iter().zip(&with_actor).map(|(a, b)| (a + b) / 2.0).fold(f64::INFINITY, f64::min);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let (c, w) = (median(&mut critic_only), median(&mut with_actor));
    let (fa, ba, _) = flops(Arch::actor(shape), k);
    let (fc, bc, ic) = flops(Arch::critic(shape), k);
    // Critic-only: μ'(s'), Q'_1, Q'_2 forward; Q_1, Q_2 forward and back.
    let flop_c = fa + 2.0 * fc + 2.0 * (fc + bc);
    // The actor's turn adds μ(s) forward and back, Q_1, Q_2 on (s, μ(s))
    // forward and back to the action.
    let flop_w = flop_c + fa + ba + 2.0 * (fc + ic);
    let per_update = (c + w) / 2.0;
    let flop = (flop_c + flop_w) / 2.0;
    println!("TD3 update, batch {k}, one thread (median of {pairs}):");
    println!("  critics only      {c:7.2} ms  {:6.3} GFLOP  {:5.1} GFLOP/s", flop_c / 1e9, flop_c / c / 1e6);
    println!("  with the actor    {w:7.2} ms  {:6.3} GFLOP  {:5.1} GFLOP/s", flop_w / 1e9, flop_w / w / 1e6);
    println!(
        "  per update        {per_update:7.2} ms  {:6.3} GFLOP  {:5.1} GFLOP/s",
        flop / 1e9,
        flop / per_update / 1e6
    );
    println!("  fastest pair      {fastest:7.2} ms  (wall, per update)  {:5.1} GFLOP/s", flop / fastest / 1e6);
    if let Some(cpu) = cpu {
        println!("  per update, CPU   {cpu:7.2} ms  (this thread's CPU time, mean)  {:5.1} GFLOP/s", flop / cpu / 1e6);
    }

    // Two threads: the critics side by side (wall time, median of pairs).
    l.threads = 2;
    let mut two = Vec::new();
    for _ in 0..pairs {
        let t = Instant::now();
        l.update(&batch, &noise, false);
        l.update(&batch, &noise, true);
        two.push(t.elapsed().as_secs_f64() * 1e3 / 2.0);
    }
    let t2 = median(&mut two);
    println!("  two threads       {t2:7.2} ms  (wall, median; {:.2}× one thread's)", per_update / t2);

    // The other learners, CPU ms per update (DDPG's actor every update,
    // SAC's every second, as the trainer's policy delays).
    let mut ddpg = Ddpg::new(DdpgParams::default(), shape, k, &mut rng);
    let t = cpu_ms_per_update(|_| {
        ddpg.update(&batch, true);
    });
    println!("DDPG update, CPU    {t:7.2} ms");
    let mut sac = Sac::new(SacParams::default(), shape, k, &mut rng);
    let noise2: Vec<f32> = noise.iter().chain(&noise).copied().collect();
    let t = cpu_ms_per_update(|u| {
        sac.update(&batch, &noise2, u % 2 == 1);
    });
    println!("SAC update, CPU     {t:7.2} ms");
    let mut ddqn = Ddqn::new(DdqnParams::default(), shape, k, &mut rng);
    let t = cpu_ms_per_update(|_| {
        ddqn.update(&batch);
    });
    println!("DDQN update, CPU    {t:7.2} ms");
}

/// Mean CPU ms per call of `update(u)` over 60 calls after 4 warm-up ones.
fn cpu_ms_per_update(mut update: impl FnMut(u64)) -> f64 {
    for u in 0..4 {
        update(u);
    }
    let t0 = cpu_seconds().unwrap_or(0.0);
    let n = 60;
    for u in 0..n {
        update(u);
    }
    (cpu_seconds().unwrap_or(0.0) - t0) * 1e3 / n as f64
}
