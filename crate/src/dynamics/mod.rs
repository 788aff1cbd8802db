//! The bike: a nonlinear Whipple–Carvallo multibody model, its parameters,
//! a fixed-step integrator that keeps the constraints, and its linearisation.

pub mod bike_params;
pub mod error;
pub mod linearize;
pub mod whipple;

pub use bike_params::{BikeParams, BikeParamsError, MooreParams, RobotDerivation};
pub use error::DynamicsError;
pub use linearize::{BenchmarkMatrices, Eigenvalue};
pub use whipple::{idx, Drive, Loads, Whipple};
