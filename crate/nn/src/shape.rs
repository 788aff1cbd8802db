//! The sizes of the networks (§3.4) and of their inputs.
//!
//! The values are crate/train's `NetSpec::default()` and `STATE_SCALE`
//! (net_spec.rs), repeated here only until that file moves into this
//! crate (this crate cannot depend on sttw-train, which is to depend on
//! it).

/// Side of the grid `s_A` (§3.1: 41 × 41 cells).
pub const GRID_SIDE: usize = 41;
/// Cells of one grid.
pub const GRID_LEN: usize = GRID_SIDE * GRID_SIDE;
/// Length of `s_B` (eq. 2).
pub const STATE_LEN: usize = 10;

/// Layer sizes, the cross-channel normalisation's constants and the
/// scales of `s_B`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetShape {
    /// Convolution output channels (4).
    pub conv_channels: usize,
    /// Square kernel side (5).
    pub conv_kernel: usize,
    /// Stride on both axes, no padding (3).
    pub conv_stride: usize,
    /// FC1 width, after the convolution (128).
    pub fc1: usize,
    /// FC2 width, after `s_B` (64).
    pub fc2: usize,
    /// FC3 width, after the concatenation (128).
    pub fc3: usize,
    /// Eq. (3): window W_c, channels (3).
    pub lrn_size: usize,
    /// Eq. (3): α_c (1e-4), divided by the window size as ONNX, PyTorch
    /// and MATLAB do.
    pub lrn_alpha: f32,
    /// Eq. (3): η (0.75).
    pub lrn_beta: f32,
    /// Eq. (3): K_c (2).
    pub lrn_k: f32,
    /// Each raw `s_B` entry is divided by its scale inside the network.
    pub state_scale: [f32; STATE_LEN],
}

impl Default for NetShape {
    /// §3.4's networks as crate/train builds them: conv 1 → 4, 5×5,
    /// stride 3 (13 × 13 out), FC1 676 → 128, FC2 10 → 64, FC3 192 → 128;
    /// MATLAB's LRN defaults with a window of 3.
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
            state_scale: [10.0, 7.0, 0.5, 2.0, 0.5, 0.5, 2.0, 2.0, 10.0, 10.0],
        }
    }
}

impl NetShape {
    /// Side of the convolution's output planes (13).
    pub fn conv_out_side(&self) -> usize {
        (GRID_SIDE - self.conv_kernel) / self.conv_stride + 1
    }

    /// FC1's input: the flattened `[channels, side, side]` planes (676).
    pub fn conv_out_len(&self) -> usize {
        self.conv_channels * self.conv_out_side() * self.conv_out_side()
    }
}

/// One network: the shared shape plus what differs between actor,
/// critics and the Q-values net.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arch {
    pub shape: NetShape,
    /// Inputs appended to the scaled `s_B` before FC2 (critics: 1, the
    /// normalised action).
    pub extra_inputs: usize,
    /// FC4's units (actor and critics 1, SAC's actor 2, DDQN one per
    /// action).
    pub outputs: usize,
}

impl Arch {
    /// μ(s): one output, tanh'd by the caller.
    pub fn actor(shape: NetShape) -> Self {
        Self { shape, extra_inputs: 0, outputs: 1 }
    }

    /// Q(s, a).
    pub fn critic(shape: NetShape) -> Self {
        Self { shape, extra_inputs: 1, outputs: 1 }
    }

    /// FC2's input width: `s_B` and the extra inputs.
    pub fn state_in(&self) -> usize {
        STATE_LEN + self.extra_inputs
    }

    /// Width of the concatenation (FC1 ‖ FC2).
    pub fn concat(&self) -> usize {
        self.shape.fc1 + self.shape.fc2
    }
}
