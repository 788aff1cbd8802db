//! The C1 progress reward of §4.3: a step function of the robot's x.
//!
//! The paper gives the steps for its training runway only. For any other
//! terrain we keep their shape and stretch them to the terrain's length:
//! each breakpoint is multiplied by `finish_x_m / 100 m` (the training
//! runway's length). A terrain file may instead list its own steps.

use serde::{Deserialize, Serialize};

/// Length of the paper's training runway, the reference the default steps
/// are scaled from (§4.2).
pub const PAPER_TRAINING_LENGTH_M: f64 = 100.0;

/// The paper's C1 breakpoints on the training runway (§4.3): C1 is `c1` for
/// `x ≤ up_to_x_m` (and above the previous breakpoint).
pub const PAPER_C1_STEPS: [(f64, f64); 7] =
    [(5.0, 0.0), (10.0, 0.2), (15.0, 0.4), (23.5, 0.6), (35.0, 1.2), (43.5, 1.4), (63.5, 2.0)];

/// The paper's C1 beyond its last breakpoint (x > 63.5 m).
pub const PAPER_C1_BEYOND: f64 = 2.5;

/// One step of C1: the value `c1` applies up to and including `up_to_x_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardStep {
    pub up_to_x_m: f64,
    pub c1: f64,
}

/// C1 as a step function of x: `c1_steps` in increasing `up_to_x_m`, then
/// `c1_beyond` past the last one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardSpec {
    pub c1_steps: Vec<RewardStep>,
    pub c1_beyond: f64,
}

impl RewardSpec {
    /// The paper's steps exactly (§4.3), for the 100 m training runway.
    pub fn paper() -> Self {
        Self::scaled_to(PAPER_TRAINING_LENGTH_M)
    }

    /// The paper's steps stretched to a runway whose finish is at
    /// `finish_x_m`: every breakpoint × `finish_x_m / 100 m`. This is the
    /// default for a terrain file without a `reward` field.
    pub fn scaled_to(finish_x_m: f64) -> Self {
        let scale = finish_x_m / PAPER_TRAINING_LENGTH_M;
        Self {
            c1_steps: PAPER_C1_STEPS.iter().map(|&(x, c1)| RewardStep { up_to_x_m: x * scale, c1 }).collect(),
            c1_beyond: PAPER_C1_BEYOND,
        }
    }

    /// C1 at position x (m).
    pub fn c1(&self, x_m: f64) -> f64 {
        self.c1_steps.iter().find(|s| x_m <= s.up_to_x_m).map_or(self.c1_beyond, |s| s.c1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_steps_match_section_4_3() {
        let r = RewardSpec::paper();
        let cases = [
            (0.0, 0.0),
            (5.0, 0.0),
            (5.01, 0.2),
            (10.0, 0.2),
            (12.0, 0.4),
            (23.5, 0.6),
            (30.0, 1.2),
            (40.0, 1.4),
            (63.5, 2.0),
            (63.6, 2.5),
            (99.0, 2.5),
        ];
        for (x, c1) in cases {
            assert_eq!(r.c1(x), c1, "C1 at x = {x}");
        }
    }

    #[test]
    fn scaled_steps_stretch_with_the_finish_line() {
        let r = RewardSpec::scaled_to(200.0);
        assert_eq!(r.c1(10.0), 0.0);
        assert_eq!(r.c1(127.0), 2.0);
        assert_eq!(r.c1(127.1), 2.5);
    }
}
