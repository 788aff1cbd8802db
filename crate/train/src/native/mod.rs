//! The native learners (issue 37): sttw-nn's hand-written networks and
//! updates behind the [`Learner`](crate::Learner) trait, beside the
//! libtorch ones, with checkpoints of their own ([`checkpoint`]) and the
//! same ONNX export ([`ActorWeights`]).
//!
//! * [`NativeTd3`]: TD3, equal to [`crate::TchTd3`] within f32 rounding
//!   (the equivalence test in `native/tests.rs`);
//! * [`NativeDdpg`]: DDPG, likewise against [`crate::ddpg::TchDdpg`];
//! * [`NativeDdqn`]: DDQN, likewise against [`crate::ddqn::TchDdqn`];
//! * [`NativeSac`]: SAC with its temperature, against [`crate::sac::TchSac`].
//!
//! An update that returns a non-finite loss ([`stats_are_finite`]) has
//! already stepped the networks on it: the trainer is to stop there,
//! naming the episode, update and loss, and keep the last checkpoint
//! written before it (not wired into trainer.rs yet).

pub mod checkpoint;
pub mod ddpg;
pub mod ddqn;
pub mod sac;
pub mod td3;

pub use ddpg::NativeDdpg;
pub use ddqn::NativeDdqn;
pub use sac::NativeSac;
pub use td3::NativeTd3;

use crate::backend::UpdateStats;
use crate::net_spec::{ActorWeights, Dense, NetSpec, STATE_LEN, STATE_SCALE};
use crate::replay_buffer::Batch;
use crate::train_config::LearnerConfig;
use crate::TrainError;
use std::time::Instant;
use sttw_nn::{NetShape, Tensor, TwoBranchNet};

/// sttw-nn's shape of the networks of `spec`, refused by field (with the
/// supported range) when the hand-written layers do not implement it.
pub fn net_shape(spec: &NetSpec) -> Result<NetShape, TrainError> {
    let mut state_scale = [0.0; sttw_nn::STATE_LEN];
    // sttw-nn's s_B has the same ten entries as net_spec's.
    const _: () = assert!(sttw_nn::STATE_LEN == STATE_LEN);
    state_scale.copy_from_slice(&STATE_SCALE);
    let shape = NetShape {
        conv_channels: spec.conv_channels,
        conv_kernel: spec.conv_kernel,
        conv_stride: spec.conv_stride,
        fc1: spec.fc1,
        fc2: spec.fc2,
        fc3: spec.fc3,
        lrn_size: spec.lrn_size,
        lrn_alpha: spec.lrn_alpha as f32,
        lrn_beta: spec.lrn_beta as f32,
        lrn_k: spec.lrn_k as f32,
        state_scale,
    };
    shape.check().map_err(|e| TrainError::Backend(format!("the native learner cannot build this network: {e}")))?;
    Ok(shape)
}

/// sttw-nn's update statistics as the trainer's.
pub(crate) fn to_stats(s: sttw_nn::td3::UpdateStats) -> UpdateStats {
    UpdateStats { critic_loss: s.critic_loss, actor_loss: s.actor_loss, mean_q: s.mean_q }
}

/// Whether every loss an update reported is finite: the trainer's NaN
/// guard (a non-finite loss means the networks just stepped on it).
pub fn stats_are_finite(s: &UpdateStats) -> bool {
    s.critic_loss.is_finite() && s.mean_q.is_finite() && s.actor_loss.is_none_or(f32::is_finite)
}

/// The exporter's weights of `net`, keeping FC4's output row `row` (the
/// exported graph is tanh of one output: SAC's mean is row 0), as
/// `tch_nets::TwoBranchNet::actor_weights` gives them.
pub fn actor_weights_of(net: &TwoBranchNet, spec: NetSpec, row: usize) -> ActorWeights {
    let dense = |t: Tensor| Dense { shape: net.layout.shape(t), values: net.tensor(t).to_vec() };
    let fc4_in = net.layout.fc4.inputs;
    let w4 = net.tensor(Tensor::Fc4W);
    ActorWeights {
        spec,
        conv_w: dense(Tensor::ConvW),
        conv_b: dense(Tensor::ConvB),
        fc1_w: dense(Tensor::Fc1W),
        fc1_b: dense(Tensor::Fc1B),
        fc2_w: dense(Tensor::Fc2W),
        fc2_b: dense(Tensor::Fc2B),
        fc3_w: dense(Tensor::Fc3W),
        fc3_b: dense(Tensor::Fc3B),
        fc4_w: Dense { shape: vec![1, fc4_in], values: w4[row * fc4_in..(row + 1) * fc4_in].to_vec() },
        fc4_b: Dense { shape: vec![1], values: vec![net.tensor(Tensor::Fc4B)[row]] },
    }
}

/// Median milliseconds per native TD3 update (the actor's every second
/// time) over `batches` pairs, on `update_timing`'s synthetic mini-batch
/// and noise: what `sttw bench` reports as `td3_update_ms`, beside
/// libtorch's `update_timing::median_update_ms` on the same workload.
pub fn median_update_ms(learner: LearnerConfig, spec: NetSpec, batches: usize) -> Result<f64, TrainError> {
    use crate::backend::Learner;
    let k = learner.batch_size;
    let mut l = NativeTd3::new(learner, spec, 0)?;
    let batch = crate::update_timing::synthetic_batch(k, 3);
    let noise = vec![0.25; k];
    let mut n = 0u64;
    let mut step = || {
        n += 1;
        l.update(&batch, &noise, n.is_multiple_of(2));
    };
    for _ in 0..4 {
        step();
    }
    let mut t: Vec<f64> = (0..batches.max(1))
        .map(|_| {
            let t0 = Instant::now();
            step();
            step();
            t0.elapsed().as_secs_f64() * 1e3 / 2.0
        })
        .collect();
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}

#[cfg(test)]
mod tests;

/// The trainer's mini-batch as sttw-nn's borrowed view (every algorithm
/// reads the same fields).
pub(crate) fn batch_ref(batch: &Batch) -> sttw_nn::actor_critic::BatchRef<'_> {
    sttw_nn::actor_critic::BatchRef {
        grid: &batch.grid,
        s_b: &batch.s_b,
        action: &batch.action,
        reward: &batch.reward,
        next_grid: &batch.next_grid,
        next_s_b: &batch.next_s_b,
        done: &batch.done,
        own: &batch.own,
    }
}
