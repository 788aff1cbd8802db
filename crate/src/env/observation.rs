//! What the agent sees: `s = [s_A, s_B]` (§3.1, eqs. 1–2).

use serde::Serialize;

/// Rows × columns of `s_A` (§3.1: 41 × 41).
pub const GRID_LEN: usize = 41 * 41;
/// Length of `s_B` (eq. 2).
pub const S_B_LEN: usize = 10;

/// Names and units of `s_B`, in order (eq. 2). Angles follow the bike's
/// (benchmark) convention: x forward, y right, z down, so positive roll
/// leans right, positive steer and steering torque turn right, positive yaw
/// turns right (clockwise seen from above); yaw is measured from the
/// runway's x axis.
pub const S_B_NAMES: [&str; S_B_LEN] = [
    "prev_action_nm",
    "speed_mps",
    "steer_rad",
    "steer_rate_radps",
    "yaw_rad",
    "roll_rad",
    "yaw_rate_radps",
    "roll_rate_radps",
    "yaw_acc_radps2",
    "roll_acc_radps2",
];

/// One observation. Raw SI values: scaling for a network is the network's
/// business (done inside the exported ONNX graph), so every consumer —
/// training, the baselines, the browser — reads the same numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observation {
    /// `s_A`: row-major, row i = 0.25·i m ahead, column j = 2.5 − 0.125·j m
    /// to the left; +1 passable, −1 not (off runway, obstacle, or hidden).
    #[serde(skip)]
    pub grid: Box<[f32; GRID_LEN]>,
    /// `s_B` (eq. 2), see [`S_B_NAMES`].
    pub s_b: [f32; S_B_LEN],
}

impl Observation {
    pub fn empty() -> Self {
        Self { grid: Box::new([-1.0; GRID_LEN]), s_b: [0.0; S_B_LEN] }
    }
}
