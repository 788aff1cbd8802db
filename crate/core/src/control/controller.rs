//! The controller interface the environment, the CLI and the browser share.

use super::lean_pid::LeanPid;
use super::pure_pursuit::PurePursuit;
use crate::env::{Observation, StepInfo};
use glam::DVec2;

/// Turns what the robot knows into a steering torque, N m.
///
/// `obs` is what the paper's agent sees; `info` adds the pose, which the
/// classical baselines (pure pursuit on a planned path) need.
pub trait Controller {
    /// A short name for logs (`pid`, `td3`, …).
    fn name(&self) -> &str;
    /// Forget any internal state (integrators, filters) before an episode.
    fn reset(&mut self);
    /// The steering torque for this control step.
    fn act(&mut self, obs: &Observation, info: &StepInfo) -> f64;
}

/// The `pid` controller: pure pursuit of the lane straight ahead of the
/// start pose (no planner, no look at the grid) feeding the paper's lean
/// PID (§5.3). It finishes a straight road and falls off wherever the road
/// bends: a check that the environment's ends work.
#[derive(Debug, Clone)]
pub struct LaneKeeper {
    pursuit: PurePursuit,
    pid: LeanPid,
    name: &'static str,
}

impl LaneKeeper {
    /// Keeps the line from `start` along `heading_rad` (map frame).
    pub fn straight_ahead(start: DVec2, heading_rad: f64, pid: LeanPid) -> Self {
        let dir = DVec2::new(heading_rad.cos(), heading_rad.sin());
        let path = vec![start, start + dir * 1.0e4];
        Self { pursuit: PurePursuit::new(path, Default::default()), pid, name: "pid" }
    }

    /// Keeps the lane straight ahead of the pose in `start` (an episode's
    /// first `StepInfo`): the `pid` controller.
    pub fn from_start(start: &StepInfo, pid: LeanPid) -> Self {
        Self::straight_ahead(start.rear_contact_m, start.heading_rad, pid)
    }

    /// Follows `path` (map frame) with pure pursuit.
    pub fn following(pursuit: PurePursuit, pid: LeanPid) -> Self {
        Self { pursuit, pid, name: "pid" }
    }

    /// The same controller under another log name (`apf`, `ryou`, `rrt`).
    pub fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    /// The path being followed (map frame).
    pub fn path(&self) -> &[DVec2] {
        self.pursuit.path()
    }
}

impl Controller for LaneKeeper {
    fn name(&self) -> &str {
        self.name
    }

    fn reset(&mut self) {
        self.pid.reset();
        self.pursuit.reset();
    }

    fn act(&mut self, obs: &Observation, info: &StepInfo) -> f64 {
        let lateral_m = self.pursuit.lateral_error_m(info.rear_contact_m, info.heading_rad);
        self.pid.torque_nm(lateral_m, obs, info.bike.speed_mps)
    }
}
