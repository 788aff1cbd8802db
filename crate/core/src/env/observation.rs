//! What the agent sees: `s = [s_A, s_B]` (§3.1, eqs. 1–2).

use serde::Serialize;

/// Rows and columns of `s_A` (§3.1: 41 × 41).
pub const GRID_ROWS: usize = 41;
pub const GRID_COLS: usize = 41;
pub const GRID_LEN: usize = GRID_ROWS * GRID_COLS;
/// Length of `s_B` (eq. 2).
pub const S_B_LEN: usize = 10;

/// Names and units of `s_B`, in order (eq. 2). Angles follow the bike's
/// (benchmark) convention: x forward, y right, z down, so positive roll
/// leans right, positive steer and steering torque turn right, positive yaw
/// turns right (clockwise seen from above); yaw is measured from the
/// runway's x axis. Roll is measured from the true vertical, as an IMU
/// would (on a banked or cross-sloped road it differs from the lean off the
/// road's surface, which is the multibody model's roll coordinate); its
/// rates are the model's.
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

/// How each `s_B` entry changes when the world is mirrored left ↔ right
/// (y → −y): speed keeps its sign, every other entry is a lateral angle,
/// rate, acceleration or torque and flips. The benchmark bicycle is
/// symmetric about its plane, the grid's columns are symmetric about the
/// centre column, and reward and episode ends depend only on progress along
/// x and on falls and collisions, so the mirror of a transition is a
/// transition of the mirrored terrain: training may use both
/// (`train::ScheduleConfig::mirror_prob`).
pub const S_B_MIRROR_SIGN: [f32; S_B_LEN] = [-1.0, 1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0];

/// Mirrors a row-major `s_A` grid left ↔ right in place (column j ↔
/// `GRID_COLS` − 1 − j).
pub fn mirror_grid(grid: &mut [f32]) {
    for row in grid.chunks_exact_mut(GRID_COLS) {
        row.reverse();
    }
}

/// Mirrors an `s_B` vector left ↔ right in place (see [`S_B_MIRROR_SIGN`]).
pub fn mirror_s_b(s_b: &mut [f32]) {
    for (v, sign) in s_b.iter_mut().zip(S_B_MIRROR_SIGN) {
        *v *= sign;
    }
}

impl Observation {
    pub fn empty() -> Self {
        Self { grid: Box::new([-1.0; GRID_LEN]), s_b: [0.0; S_B_LEN] }
    }

    /// The observation of the mirrored world.
    pub fn mirrored(&self) -> Self {
        let mut m = self.clone();
        mirror_grid(&mut m.grid[..]);
        mirror_s_b(&mut m.s_b);
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{Env, EnvParams, Scenario};
    use crate::terrain::test_terrains::{block, build, spec_json};
    use serde_json::json;

    /// A road with a left offset and an occluding block on its right, and
    /// the same terrain mirrored (y → −y).
    fn terrain_pair() -> (crate::terrain::Terrain, crate::terrain::Terrain) {
        let make = |s: f64| {
            build(&spec_json(
                json!([{ "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [6.0, 0.0, 3.0], [14.0, s * 0.9, 3.0], [25.0, s * 0.9, 3.0]] }]),
                json!([block(8.0, 9.0, s * -1.6, s * -0.9, 2.5, true)]),
            ))
        };
        (make(1.0), make(-1.0))
    }

    #[test]
    fn the_mirror_of_an_episode_is_the_episode_on_the_mirrored_terrain() {
        let (terrain, mirror) = terrain_pair();
        let mut a = Env::new(terrain, EnvParams::default(), Scenario::None).unwrap();
        let mut b = Env::new(mirror, EnvParams::default(), Scenario::None).unwrap();
        let (mut oa, _) = a.reset(0);
        let (mut ob, _) = b.reset(0);
        let mut checked_grids = 0;
        for k in 0..40 {
            let m = oa.mirrored();
            let lateral_scale = 1.0 + oa.s_b.iter().map(|v| v.abs()).fold(0.0, f32::max);
            for (i, (x, y)) in m.s_b.iter().zip(ob.s_b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-4 * lateral_scale,
                    "step {k}, s_B[{i}] ({}): mirrored {x} vs {y}",
                    S_B_NAMES[i]
                );
            }
            // A cell centre exactly on an edge could fall either way in
            // floating point; allow a handful of the 1681.
            let differ = m.grid.iter().zip(ob.grid.iter()).filter(|(x, y)| x != y).count();
            assert!(differ <= 5, "step {k}: {differ} grid cells differ from the mirror");
            checked_grids += (oa.grid.iter().any(|&v| v > 0.0) && oa.grid.iter().any(|&v| v < 0.0)) as usize;
            let torque_nm = 3.0 * (0.4 * k as f64).sin();
            let (sa, sb) = (a.step(torque_nm).unwrap(), b.step(-torque_nm).unwrap());
            assert_eq!(sa.terminated, sb.terminated);
            assert!((sa.reward - sb.reward).abs() < 1e-9);
            if sa.terminated || sa.truncated {
                break;
            }
            (oa, ob) = (sa.obs, sb.obs);
        }
        assert!(checked_grids > 10, "the grids compared must show both road and void");
    }

    #[test]
    fn mirroring_twice_is_the_identity_and_flips_the_columns() {
        let mut o = Observation::empty();
        o.grid[3] = 1.0; // row 0, column 3
        o.s_b = [1.0, 7.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];
        let m = o.mirrored();
        assert_eq!(m.grid[GRID_COLS - 1 - 3], 1.0);
        assert_eq!(m.grid[3], -1.0);
        assert_eq!(m.s_b[1], 7.0);
        assert_eq!(m.s_b[5], -0.4);
        assert_eq!(m.mirrored(), o);
    }
}
