//! The shape of the networks (§3.4), independent of any DL library: the
//! training backend builds them from this, the ONNX exporter writes them
//! from this, so the two cannot drift apart.
//!
//! ```text
//! actor:  s_A [1,41,41] → Conv 1→4, 5×5, stride 3 → ReLU → LRN (eq. 3) → flatten 676 → FC1 128 ┐
//!         s_B [10] ÷ scale → FC2 64 ───────────────────────────────────────────────────────────┴ concat 192 → ReLU
//!         → FC3 128 → ReLU → FC4 1 → tanh (× 10 N m in the exported graph)
//! critic: the same, with the normalised action appended to s_B (FC2: 11 → 64), and FC4 the Q value.
//! ```
//!
//! Why these sizes: the first fully connected layer after the convolution
//! dominates the cost of an update; with 2 shared CPU cores a TD3 update
//! (two critics + half an actor update, batch 250) of this net costs
//! ≈ 25 ms in libtorch versus ≈ 90 ms for an 8-channel stride-2 net
//! (issue 7's measurements). Stride 3 with a 5×5 kernel still overlaps, so
//! no cell is skipped: a 0.8 m gate (6.4 columns of 0.125 m) spans two
//! output columns. 128 + 64 units leave room for the road geometry and
//! the ten attitude signals.

use serde::{Deserialize, Serialize};

/// Side of `s_A` (§3.1: 41).
pub const GRID_SIDE: usize = 41;
/// Length of `s_B` (eq. 2).
pub const STATE_LEN: usize = sttw_core::env::S_B_LEN;

/// Fixed scales that bring each raw `s_B` entry (SI units, see
/// [`sttw_core::env::S_B_NAMES`]) to order one inside the network (the network
/// divides by them, so the exported graph takes raw observations):
/// previous action ÷ 10 N m (its bound), speed ÷ 7 m/s (≈ 25 km/h),
/// steer, yaw, roll ÷ 0.5 rad (≈ 29°, beyond what a rider on a 1 m road
/// uses), steer/yaw/roll rates ÷ 2 rad/s, yaw/roll accelerations ÷ 10 rad/s².
pub const STATE_SCALE: [f32; STATE_LEN] = [10.0, 7.0, 0.5, 2.0, 0.5, 0.5, 2.0, 2.0, 10.0, 10.0];

/// Layer sizes and the cross-channel normalisation constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NetSpec {
    /// Convolution output channels.
    pub conv_channels: usize,
    /// Square kernel side.
    pub conv_kernel: usize,
    /// Stride (both axes), no padding.
    pub conv_stride: usize,
    /// FC1 (after the convolution) width.
    pub fc1: usize,
    /// FC2 (after `s_B`) width.
    pub fc2: usize,
    /// FC3 (after the concatenation) width.
    pub fc3: usize,
    /// Eq. (3): window channel size W_c.
    pub lrn_size: usize,
    /// Eq. (3): α_c.
    pub lrn_alpha: f64,
    /// Eq. (3): η.
    pub lrn_beta: f64,
    /// Eq. (3): K_c.
    pub lrn_k: f64,
    /// Output bound, N m (the actor's tanh is scaled by it).
    pub max_torque_nm: f64,
}

impl Default for NetSpec {
    /// The LRN constants are MATLAB's `crossChannelNormalizationLayer`
    /// defaults (α = 1e-4, β = 0.75, K = 2; the paper used MATLAB and names
    /// none of them), with a window of 3 channels (of 4).
    fn default() -> Self {
        Self {
            conv_channels: 4,
            conv_kernel: 5,
            conv_stride: 3,
            fc1: 128,
            fc2: 64,
            fc3: 128,
            lrn_size: 3,
            lrn_alpha: 1e-4,
            lrn_beta: 0.75,
            lrn_k: 2.0,
            max_torque_nm: 10.0,
        }
    }
}

impl NetSpec {
    /// Side of the convolution's output.
    pub fn conv_out_side(&self) -> usize {
        (GRID_SIDE - self.conv_kernel) / self.conv_stride + 1
    }

    /// Length of the flattened convolution output (FC1's input).
    pub fn conv_out_len(&self) -> usize {
        self.conv_channels * self.conv_out_side() * self.conv_out_side()
    }
}

/// A dense tensor: row-major values and their shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dense {
    pub shape: Vec<usize>,
    pub values: Vec<f32>,
}

/// The actor's weights in plain arrays (PyTorch layouts: conv
/// `[out, in, kh, kw]`, linear `[out, in]`), for the exporter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActorWeights {
    pub spec: NetSpec,
    pub conv_w: Dense,
    pub conv_b: Dense,
    pub fc1_w: Dense,
    pub fc1_b: Dense,
    pub fc2_w: Dense,
    pub fc2_b: Dense,
    pub fc3_w: Dense,
    pub fc3_b: Dense,
    pub fc4_w: Dense,
    pub fc4_b: Dense,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_conv_gives_thirteen_by_thirteen_by_four() {
        let s = NetSpec::default();
        assert_eq!(s.conv_out_side(), 13);
        assert_eq!(s.conv_out_len(), 676);
    }
}
