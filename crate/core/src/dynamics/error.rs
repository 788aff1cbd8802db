//! What can go wrong inside the model: reported, never a NaN or a panic.

use thiserror::Error;

/// A state the model cannot continue from. The environment ends the episode
/// on it (the bike has, physically, crashed or left the model's validity).
#[derive(Debug, Clone, Copy, Error, PartialEq)]
pub enum DynamicsError {
    #[error("no pitch puts the front wheel on the ground at roll {roll_rad} rad, steer {steer_rad} rad")]
    PitchSolveFailed { roll_rad: f64, steer_rad: f64 },
    #[error("the rolling constraints are singular (the front wheel is flat on the ground or the steer is at ±90°)")]
    SingularConstraints,
    #[error("the reduced mass matrix is not positive definite")]
    SingularMass,
    #[error("the {what} became non-finite")]
    NonFinite { what: &'static str },
    #[error("roll {roll_rad} rad is past what the model covers (the frame would be on the ground)")]
    RollBeyondModel { roll_rad: f64 },
    #[error("input `{field}` is {value}, not a finite number")]
    BadInput { field: &'static str, value: f64 },
    #[error("speed {speed_mps} m/s is outside the linearised model's range (|v| ≤ {max_mps} m/s)")]
    SpeedOutOfRange { speed_mps: f64, max_mps: f64 },
    #[error("the eigenvalues at {speed_mps} m/s did not converge in {iterations} iterations")]
    EigenNotConverged { speed_mps: f64, iterations: usize },
}
