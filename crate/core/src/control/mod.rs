//! Controllers: anything that turns an observation into a steering torque.

pub mod controller;
pub mod lean_pid;
pub mod onnx_actor;
pub mod onnx_guard;
pub mod pure_pursuit;

pub use controller::{Controller, LaneKeeper};
pub use lean_pid::{LeanPid, LeanPidParams};
pub use onnx_actor::{ActorError, OnnxActor};
pub use pure_pursuit::{PurePursuit, PurePursuitParams};
