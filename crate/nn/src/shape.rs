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

/// A [`NetShape`] the hand-written layers do not implement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    #[error("conv_kernel {kernel} with conv_stride {stride}: the kernel must be 1 ..= {max_kernel} (taps ≤ {max_taps}) and no wider than the {GRID_SIDE}-cell grid, the stride ≥ 1")]
    Kernel { kernel: usize, stride: usize, max_kernel: usize, max_taps: usize },
    #[error("conv_channels {0}: 1 ..= {max} channels are supported", max = crate::conv::MAX_CHANNELS)]
    Channels(usize),
    #[error("lrn_size {0}: the window must be at least 1 channel")]
    LrnSize(usize),
    #[error("{field} = 0: every layer needs at least one unit")]
    EmptyLayer { field: &'static str },
    #[error("lrn_beta {beta}, lrn_k {k}: the LRN needs K > 0 and α ≥ 0 (got α = {alpha})")]
    LrnConstants { alpha: f32, beta: f32, k: f32 },
}

impl NetShape {
    /// Whether the hand-written layers implement this shape; a learner's
    /// `new` panics on one this refuses, so a config is checked here
    /// first, with the field and the supported range named.
    pub fn check(&self) -> Result<(), ShapeError> {
        let max_taps = crate::conv::MAX_TAPS;
        let max_kernel = (max_taps as f64).sqrt() as usize;
        if self.conv_kernel == 0 || self.conv_kernel > max_kernel.min(GRID_SIDE) || self.conv_stride == 0 {
            return Err(ShapeError::Kernel {
                kernel: self.conv_kernel,
                stride: self.conv_stride,
                max_kernel,
                max_taps,
            });
        }
        if self.conv_channels == 0 || self.conv_channels > crate::conv::MAX_CHANNELS {
            return Err(ShapeError::Channels(self.conv_channels));
        }
        if self.lrn_size == 0 {
            return Err(ShapeError::LrnSize(self.lrn_size));
        }
        for (field, n) in [("fc1", self.fc1), ("fc2", self.fc2), ("fc3", self.fc3)] {
            if n == 0 {
                return Err(ShapeError::EmptyLayer { field });
            }
        }
        if !(self.lrn_k > 0.0 && self.lrn_alpha >= 0.0 && self.lrn_beta.is_finite()) {
            return Err(ShapeError::LrnConstants { alpha: self.lrn_alpha, beta: self.lrn_beta, k: self.lrn_k });
        }
        Ok(())
    }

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_shape_passes_and_unsupported_ones_are_refused_by_field() {
        assert_eq!(NetShape::default().check(), Ok(()));
        let bad = [
            NetShape { conv_kernel: 9, ..NetShape::default() },
            NetShape { conv_stride: 0, ..NetShape::default() },
            NetShape { conv_channels: 17, ..NetShape::default() },
            NetShape { lrn_size: 0, ..NetShape::default() },
            NetShape { fc2: 0, ..NetShape::default() },
            NetShape { lrn_k: 0.0, ..NetShape::default() },
        ];
        let said: Vec<String> = bad.iter().map(|s| s.check().unwrap_err().to_string()).collect();
        for (msg, field) in
            said.iter().zip(["conv_kernel 9", "conv_stride 0", "conv_channels 17", "lrn_size 0", "fc2", "lrn_k"])
        {
            assert!(msg.contains(field), "{msg:?} does not name {field}");
        }
        assert!(said[0].contains("1 ..= 8"), "{}", said[0]);
    }
}
