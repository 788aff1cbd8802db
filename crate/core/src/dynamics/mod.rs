//! The bike: a nonlinear Whipple–Carvallo multibody model, its parameters,
//! a fixed-step integrator that keeps the constraints, and its linearisation.

pub mod bike_params;
pub mod error;
pub mod integrator;
pub mod linearize;
pub mod reference;
pub mod state;
pub mod validation;
pub mod whipple;
pub mod workload;

pub use bike_params::{BikeParams, BikeParamsError, MooreParams, RobotDerivation};
pub use error::DynamicsError;
pub use integrator::{advance, IntegratorParams};
pub use linearize::{BenchmarkMatrices, Eigenvalue};
pub use state::{BikeOutputs, BikeState};
pub use validation::{validate_benchmark, ValidationReport};
pub use whipple::{idx, Drive, Loads, Whipple};
pub use workload::DynamicsWorkload;
