//! What the four learners ([`crate::Td3Learner`], [`crate::DdpgLearner`],
//! [`crate::SacLearner`], [`crate::DdqnLearner`]) share: the network shape
//! of a [`NetSpec`], the exporter's weights, the mini-batch view and the
//! NaN guard.
//!
//! Each learner is sttw-nn's algorithm behind the [`Learner`](crate::Learner)
//! trait, with its files in [`crate::net_files`] and the ONNX export of
//! [`ActorWeights`]. They were checked against libtorch's (tch) learners
//! weight by weight before those were removed (issue 37: 8.1e-6 TD3,
//! 9.5e-6 SAC, 1.2e-5 DDPG, 3.1e-5 DDQN of each tensor's scale); the
//! reference check is now against PyTorch, in the Python package's tests
//! (crate/py/tests/test_learner_reference.py).
//!
//! An update that returns a non-finite loss ([`stats_are_finite`]) has
//! already stepped the networks on it: the trainer stops there, naming the
//! episode, update and loss, and keeps the last checkpoint written before.

use crate::backend::UpdateStats;
use crate::net_spec::{ActorWeights, Dense, NetSpec, STATE_LEN, STATE_SCALE};
use crate::replay_buffer::Batch;
use crate::TrainError;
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
/// exported graph is tanh of one output: SAC's mean is row 0).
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
