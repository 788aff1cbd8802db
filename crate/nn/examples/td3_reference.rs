//! Writes what `tests/td3_reference.py` checks against PyTorch: a TD3
//! learner's initial weights, a mini-batch (16 samples) and its
//! target-smoothing normals, the three losses' gradients at those
//! weights, and the weights after three updates (critics only, with the
//! actor, critics only), as JSON.
//!
//! `cargo run -p sttw-nn --release --example td3_reference -- OUT.json`
//! then `python3 crate/nn/tests/td3_reference.py OUT.json`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Map, Value};
use sttw_nn::td3::{BatchRef, Td3, Td3Params};
use sttw_nn::{NetShape, Tensor, TwoBranchNet, GRID_LEN, STATE_LEN};

/// A net's tensors by PyTorch name: `{name: [shape, values]}`.
fn tensors(net: &TwoBranchNet) -> Value {
    let mut m = Map::new();
    for t in Tensor::ALL {
        m.insert(t.name().into(), json!([net.layout.shape(t), net.tensor(t)]));
    }
    Value::Object(m)
}

/// A gradient buffer cut as `net`'s tensors.
fn split(net: &TwoBranchNet, g: &[f32]) -> Value {
    let mut m = Map::new();
    for t in Tensor::ALL {
        m.insert(t.name().into(), json!(&g[net.layout.range(t)]));
    }
    Value::Object(m)
}

fn nets(l: &Td3) -> Value {
    json!({
        "actor": tensors(&l.actor),
        "actor_target": tensors(&l.actor_target),
        "critic1": tensors(&l.critics[0]),
        "critic2": tensors(&l.critics[1]),
        "critic1_target": tensors(&l.critic_targets[0]),
        "critic2_target": tensors(&l.critic_targets[1]),
    })
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "td3_reference.json".into());
    let k = 16;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let params = Td3Params::default();
    let mut l = Td3::new(params, NetShape::default(), k, &mut rng);
    // Larger last layers than the init's ±3e-3, so that every layer's
    // gradient is well above f32 rounding.
    let [c1, c2] = &mut l.critics;
    for net in [&mut l.actor, c1, c2] {
        let r = net.layout.range(Tensor::Fc4W);
        net.params[r].iter_mut().for_each(|p| *p *= 100.0);
    }
    l.actor_target.params.copy_from_slice(&l.actor.params);
    for j in 0..2 {
        l.critic_targets[j].params.copy_from_slice(&l.critics[j].params);
    }
    let grid = |r: &mut ChaCha8Rng| -> Vec<f32> {
        (0..k * GRID_LEN).map(|_| if r.random_bool(0.3) { 1.0 } else { -1.0 }).collect()
    };
    let uni = |r: &mut ChaCha8Rng, n: usize, a: f32| -> Vec<f32> { (0..n).map(|_| r.random_range(-a..a)).collect() };
    let (g, g2) = (grid(&mut rng), grid(&mut rng));
    let (s, s2) = (uni(&mut rng, k * STATE_LEN, 3.0), uni(&mut rng, k * STATE_LEN, 3.0));
    let (a, r) = (uni(&mut rng, k, 1.0), uni(&mut rng, k, 1.0));
    // Normals large enough that some smoothing noise is clipped.
    let noise = uni(&mut rng, k, 4.0);
    let done: Vec<f32> = (0..k).map(|i| if i % 5 == 0 { 1.0 } else { 0.0 }).collect();
    let own = vec![1.0; k];
    let batch =
        BatchRef { grid: &g, s_b: &s, action: &a, reward: &r, next_grid: &g2, next_s_b: &s2, done: &done, own: &own };
    let init = nets(&l);
    let [gc1, gc2, ga] = l.gradients(&batch, &noise);
    let grads = json!({
        "critic1": split(&l.critics[0], &gc1),
        "critic2": split(&l.critics[1], &gc2),
        "actor": split(&l.actor, &ga),
    });
    let stats: Vec<Value> = (0..3)
        .map(|u| {
            let st = l.update(&batch, &noise, params.actor_turn(u));
            json!([st.critic_loss, st.mean_q, st.actor_loss])
        })
        .collect();
    let doc = json!({
        "params": {
            "gamma": params.gamma, "tau": params.tau, "actor_lr": params.actor_lr,
            "critic_lrs": params.critic_lrs, "target_noise_std": params.target_noise_std,
            "target_noise_clip": params.target_noise_clip,
            "beta1": params.adam.beta1, "beta2": params.adam.beta2, "eps": params.adam.eps,
            "state_scale": NetShape::default().state_scale,
        },
        "batch": { "grid": g, "s_b": s, "action": a, "reward": r, "next_grid": g2, "next_s_b": s2, "done": done },
        "noise": noise,
        "init": init,
        "grads": grads,
        "stats": stats,
        "after": nets(&l),
    });
    std::fs::write(&out, serde_json::to_string(&doc).expect("JSON")).expect("writing the reference file");
    println!("wrote {out}");
}
