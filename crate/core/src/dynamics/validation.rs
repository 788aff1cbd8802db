//! The model's validation against the published benchmark, as numbers:
//! what the tests assert and what `sttw validate` prints.

use super::error::DynamicsError;
use super::integrator::{advance, IntegratorParams};
use super::linearize::BenchmarkMatrices;
use super::reference::*;
use super::state::BikeState;
use super::whipple::{Loads, Whipple};
use super::BikeParams;
use nalgebra::Matrix2;
use serde::Serialize;

/// Largest deviations from the published values.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ValidationReport {
    /// max |ours − published| over the entries of M, C1, K0, K2.
    pub matrices_max_abs_error: f64,
    pub weave_speed_mps: f64,
    pub capsize_speed_mps: f64,
    pub weave_speed_error_mps: f64,
    pub capsize_speed_error_mps: f64,
    /// max |q̈ − published u̇| over the eight Basu-Mandal accelerations.
    pub basu_mandal_max_abs_error: f64,
    /// Largest relative drift of total energy over 5 s from a perturbed
    /// state at 5 m/s, no input, no drive, 1 ms RK4 steps.
    pub energy_max_relative_drift: f64,
}

fn max_err(m: &Matrix2<f64>, r: [[f64; 2]; 2]) -> f64 {
    (0..4).map(|i| (m[(i / 2, i % 2)] - r[i / 2][i % 2]).abs()).fold(0.0, f64::max)
}

/// Simulated time of the energy check, s.
const ENERGY_CHECK_S: f64 = 5.0;

/// Runs every check on the benchmark bicycle.
pub fn validate_benchmark() -> Result<ValidationReport, DynamicsError> {
    let params = BikeParams::benchmark();
    let mats = BenchmarkMatrices::from_nonlinear(&params)?;
    let matrices_max_abs_error = [
        max_err(&mats.m, BENCHMARK_M),
        max_err(&mats.c1, BENCHMARK_C1),
        max_err(&mats.k0, BENCHMARK_K0),
        max_err(&mats.k2, BENCHMARK_K2),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    let weave = mats.weave_speed(10.0).unwrap_or(f64::NAN);
    let capsize = mats.capsize_speed(10.0).unwrap_or(f64::NAN);

    let bike = Whipple::new(params);
    let q = BASU_MANDAL_Q;
    let u = [BASU_MANDAL_U[3], BASU_MANDAL_U[5], BASU_MANDAL_U[6]];
    let loads = Loads::gravity_only(params.gravity_mps2);
    let eval = bike.evaluate(&q, &u, &loads)?;
    let basu = eval.qdd.iter().zip(BASU_MANDAL_UDOT).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);

    let energy = |s: &BikeState| -> Result<f64, DynamicsError> {
        let e = bike.evaluate(&s.q, &s.u, &loads)?;
        Ok(bike.energy_j(&s.q, &e.qd, loads.gravity_mps2))
    };
    let s0 = BikeState::upright(&bike, 5.0, 0.0, 0.0, 0.0).with_lean_steer(&bike, 0.05, -0.02, 0.5, 0.3)?;
    let e0 = energy(&s0)?;
    let params_1ms = IntegratorParams { substep_s: 0.001, ..Default::default() };
    let mut s = s0;
    let mut drift = 0.0_f64;
    let control_s = 0.04;
    for _ in 0..(ENERGY_CHECK_S / control_s).round() as usize {
        s = advance(&bike, &s, &loads, control_s, &params_1ms)?;
        drift = drift.max(((energy(&s)? - e0) / e0).abs());
    }
    Ok(ValidationReport {
        matrices_max_abs_error,
        weave_speed_mps: weave,
        capsize_speed_mps: capsize,
        weave_speed_error_mps: (weave - BENCHMARK_WEAVE_SPEED_MPS).abs(),
        capsize_speed_error_mps: (capsize - BENCHMARK_CAPSIZE_SPEED_MPS).abs(),
        basu_mandal_max_abs_error: basu,
        energy_max_relative_drift: drift,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn benchmark_validation_meets_the_tolerances() {
        let r = validate_benchmark().unwrap();
        assert!(r.matrices_max_abs_error <= 1e-8, "{r:?}");
        assert!(r.weave_speed_error_mps <= 1e-6, "{r:?}");
        assert!(r.capsize_speed_error_mps <= 1e-6, "{r:?}");
        assert!(r.basu_mandal_max_abs_error <= 1e-8, "{r:?}");
        assert!(r.energy_max_relative_drift < 1e-6, "{r:?}");
    }

    #[test]
    fn validation_detects_a_wrong_parameter() {
        // A 1% heavier rear frame must show up in the matrices.
        let mut p = BikeParams::benchmark();
        p.rear_frame_mass_kg *= 1.01;
        let mats = BenchmarkMatrices::from_nonlinear(&p).unwrap();
        assert!(max_err(&mats.m, BENCHMARK_M) > 1e-3);
    }
}
