//! Controllers: anything that turns an observation into a steering torque.

pub mod controller;
pub mod lean_pid;
pub mod pure_pursuit;

pub use controller::{Controller, LaneKeeper};
pub use lean_pid::{LeanPid, LeanPidParams};
pub use pure_pursuit::{PurePursuit, PurePursuitParams};
