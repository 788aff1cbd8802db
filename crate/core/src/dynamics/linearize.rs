//! Linearisation of the nonlinear model about upright, straight running,
//! in the benchmark's form `M q̈ + v C1 q̇ + (g K0 + v² K2) q = f`,
//! q = [roll φ, steer δ], f = [roll torque, steer torque].
//!
//! The matrices are read off the nonlinear equations numerically, not
//! derived separately, so that a match with the published benchmark values
//! validates the nonlinear model itself:
//! - `M` is the reduced mass matrix at upright;
//! - the forcing is exactly quadratic in the speeds, so a central difference
//!   in the roll and steer rates gives `v C1` with no truncation error;
//! - the stiffness comes from a fourth-order central difference in roll and
//!   steer (pitch re-solved from the holonomic constraint at each point),
//!   at v = 0 for `g K0` and at v = `reference speed` for `K2` (the forcing
//!   is quadratic in v, so two speeds determine it exactly).

use super::bike_params::BikeParams;
use super::error::DynamicsError;
use super::whipple::{idx, Drive, Loads, Whipple};
use nalgebra::{Complex, Matrix2, Matrix4};
use serde::Serialize;

/// Step of the finite differences (rad, rad/s): large enough that round-off
/// stays near 1e-11, small enough that fourth-order truncation is 1e-12.
const FD_STEP: f64 = 1e-3;
/// The speed at which `C1` and `K2` are read off (any nonzero speed gives
/// the same result up to round-off).
const REFERENCE_SPEED_MPS: f64 = 5.0;

/// The benchmark's coefficient matrices, row/column order [roll, steer].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchmarkMatrices {
    pub m: Matrix2<f64>,
    pub c1: Matrix2<f64>,
    pub k0: Matrix2<f64>,
    pub k2: Matrix2<f64>,
    pub gravity_mps2: f64,
}

/// One eigenvalue, for printing and JSON.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Eigenvalue {
    pub re: f64,
    pub im: f64,
}

impl BenchmarkMatrices {
    /// Linearises `params` numerically through the nonlinear model.
    pub fn from_nonlinear(params: &BikeParams) -> Result<Self, DynamicsError> {
        let bike = Whipple::new(*params);
        let pitch0 = bike.nominal_pitch();
        let rr = params.rear_radius_m;
        let g = params.gravity_mps2;
        // Roll/steer rows of the reduced forcing at upright with the given
        // roll, steer, their rates, and forward speed.
        let forcing =
            |roll: f64, steer: f64, roll_rate: f64, steer_rate: f64, v: f64| -> Result<[f64; 2], DynamicsError> {
                let mut q = [0.0; 8];
                q[idx::ROLL] = roll;
                q[idx::STEER] = steer;
                q[idx::PITCH] = bike.solve_pitch(roll, steer, pitch0)?;
                let u = [roll_rate, -v / rr, steer_rate];
                let mut loads = Loads::gravity_only(g);
                loads.drive = Drive::Torque(0.0);
                let r = bike.reduced(&q, &u, &loads)?;
                Ok([r.forcing[0], r.forcing[2]])
            };
        let mut q = [0.0; 8];
        q[idx::PITCH] = pitch0;
        let upright = bike.reduced(&q, &[0.0, 0.0, 0.0], &Loads::gravity_only(g))?;
        let m = Matrix2::new(upright.mass[(0, 0)], upright.mass[(0, 2)], upright.mass[(2, 0)], upright.mass[(2, 2)]);

        let h = FD_STEP;
        let v = REFERENCE_SPEED_MPS;
        // Stiffness at speed v: −∂F/∂(roll, steer), fourth-order stencil.
        let stiffness = |v: f64| -> Result<Matrix2<f64>, DynamicsError> {
            let mut k = Matrix2::zeros();
            for col in 0..2 {
                let at = |s: f64| if col == 0 { forcing(s, 0.0, 0.0, 0.0, v) } else { forcing(0.0, s, 0.0, 0.0, v) };
                let (m2, m1, p1, p2) = (at(-2.0 * h)?, at(-h)?, at(h)?, at(2.0 * h)?);
                for row in 0..2 {
                    k[(row, col)] = -(m2[row] - 8.0 * m1[row] + 8.0 * p1[row] - p2[row]) / (12.0 * h);
                }
            }
            Ok(k)
        };
        let k_static = stiffness(0.0)?;
        let k_moving = stiffness(v)?;
        let mut c1 = Matrix2::zeros();
        for col in 0..2 {
            let at = |s: f64| if col == 0 { forcing(0.0, 0.0, s, 0.0, v) } else { forcing(0.0, 0.0, 0.0, s, v) };
            let (minus, plus) = (at(-h)?, at(h)?);
            for row in 0..2 {
                c1[(row, col)] = -(plus[row] - minus[row]) / (2.0 * h) / v;
            }
        }
        Ok(Self { m, c1, k0: k_static / g, k2: (k_moving - k_static) / (v * v), gravity_mps2: g })
    }

    /// The first-order state matrix for x = [φ, δ, φ̇, δ̇] at speed `v`.
    pub fn state_matrix(&self, v_mps: f64) -> Matrix4<f64> {
        let minv = self.m.try_inverse().unwrap_or_else(Matrix2::zeros);
        let k = -(minv * (self.k0 * self.gravity_mps2 + self.k2 * v_mps * v_mps));
        let c = -(minv * self.c1 * v_mps);
        Matrix4::new(
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0, //
            k[(0, 0)],
            k[(0, 1)],
            c[(0, 0)],
            c[(0, 1)], //
            k[(1, 0)],
            k[(1, 1)],
            c[(1, 0)],
            c[(1, 1)],
        )
    }

    /// Eigenvalues at speed `v`, sorted by real part, largest first.
    pub fn eigenvalues(&self, v_mps: f64) -> [Eigenvalue; 4] {
        self.try_eigenvalues(v_mps).unwrap_or([Eigenvalue { re: f64::NAN, im: f64::NAN }; 4])
    }

    /// The eigenvalues at `v_mps`, or why there are none: a speed outside
    /// [`MAX_LINEARISED_SPEED_MPS`] (a bicycle, not a projectile; at 1e154
    /// m/s the state matrix overflows and the Schur iteration never ends),
    /// or an iteration that did not converge in [`EIGEN_MAX_ITERATIONS`].
    pub fn try_eigenvalues(&self, v_mps: f64) -> Result<[Eigenvalue; 4], DynamicsError> {
        if !(v_mps.is_finite() && v_mps.abs() <= MAX_LINEARISED_SPEED_MPS) {
            return Err(DynamicsError::SpeedOutOfRange { speed_mps: v_mps, max_mps: MAX_LINEARISED_SPEED_MPS });
        }
        let schur = nalgebra::linalg::Schur::try_new(self.state_matrix(v_mps), f64::EPSILON, EIGEN_MAX_ITERATIONS)
            .ok_or(DynamicsError::EigenNotConverged { speed_mps: v_mps, iterations: EIGEN_MAX_ITERATIONS })?;
        let ev: nalgebra::Vector4<Complex<f64>> = schur.complex_eigenvalues();
        let mut out: [Eigenvalue; 4] = std::array::from_fn(|i| Eigenvalue { re: ev[i].re, im: ev[i].im });
        out.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        Ok(out)
    }

    /// Largest real part of the oscillatory (weave) eigenvalues, if any.
    fn weave_growth(&self, v: f64) -> Option<f64> {
        self.eigenvalues(v).iter().filter(|e| e.im.abs() > OSCILLATORY_IM).map(|e| e.re).reduce(f64::max)
    }

    /// Largest real part of the non-oscillatory eigenvalues (capsize).
    fn capsize_growth(&self, v: f64) -> Option<f64> {
        self.eigenvalues(v).iter().filter(|e| e.im.abs() <= OSCILLATORY_IM).map(|e| e.re).reduce(f64::max)
    }

    /// Weave speed: the lowest speed in (0, `max`] where the weave mode turns stable.
    pub fn weave_speed(&self, max_mps: f64) -> Option<f64> {
        find_crossing(|v| self.weave_growth(v).map(|g| -g), 0.0, max_mps)
    }

    /// Capsize speed: the lowest speed above the weave speed (or above 0 if
    /// there is none) where the capsize mode turns unstable.
    pub fn capsize_speed(&self, max_mps: f64) -> Option<f64> {
        let from = self.weave_speed(max_mps).unwrap_or(0.0);
        find_crossing(|v| self.capsize_growth(v), from, max_mps)
    }
}

/// Largest |speed| the linearised model is evaluated at, m/s (360 km/h:
/// far past any bicycle's, well inside where the matrices stay finite).
pub const MAX_LINEARISED_SPEED_MPS: f64 = 100.0;
/// Most QR iterations of the eigenvalue solve (a 4 × 4 matrix converges in
/// tens).
pub const EIGEN_MAX_ITERATIONS: usize = 10_000;

/// Imaginary parts below this (1/s) count as a real eigenvalue.
const OSCILLATORY_IM: f64 = 1e-9;
/// Sweep resolution before bisection, m/s.
const SWEEP_STEP_MPS: f64 = 0.01;

/// First `v` in (lo, hi] where `f` goes from ≤ 0 to > 0, to 1e-12 m/s.
fn find_crossing(f: impl Fn(f64) -> Option<f64>, lo: f64, hi: f64) -> Option<f64> {
    let steps = ((hi - lo) / SWEEP_STEP_MPS).ceil() as usize;
    let mut a = lo + 1e-9;
    let mut fa = f(a);
    for i in 1..=steps {
        let b = (lo + i as f64 * SWEEP_STEP_MPS).min(hi);
        let fb = f(b);
        if let (Some(x), Some(y)) = (fa, fb) {
            if x <= 0.0 && y > 0.0 {
                let (mut l, mut r) = (a, b);
                while r - l > 1e-12 {
                    let mid = 0.5 * (l + r);
                    match f(mid) {
                        Some(m) if m > 0.0 => r = mid,
                        Some(_) => l = mid,
                        None => break,
                    }
                }
                return Some(0.5 * (l + r));
            }
        }
        a = b;
        fa = fb;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::reference::*;

    fn assert_close(name: &str, got: &Matrix2<f64>, want: [[f64; 2]; 2], tol: f64) {
        for r in 0..2 {
            for c in 0..2 {
                let err = (got[(r, c)] - want[r][c]).abs();
                assert!(err <= tol, "{name}[{r}][{c}] = {} vs {} (error {err:e})", got[(r, c)], want[r][c]);
            }
        }
    }

    #[test]
    fn linearisation_reproduces_the_benchmark_matrices() {
        let mats = BenchmarkMatrices::from_nonlinear(&BikeParams::benchmark()).unwrap();
        assert_close("M", &mats.m, BENCHMARK_M, 1e-8);
        assert_close("C1", &mats.c1, BENCHMARK_C1, 1e-8);
        assert_close("K0", &mats.k0, BENCHMARK_K0, 1e-8);
        assert_close("K2", &mats.k2, BENCHMARK_K2, 1e-8);
    }

    #[test]
    fn benchmark_weave_and_capsize_speeds() {
        let mats = BenchmarkMatrices::from_nonlinear(&BikeParams::benchmark()).unwrap();
        let weave = mats.weave_speed(10.0).unwrap();
        let capsize = mats.capsize_speed(10.0).unwrap();
        assert!((weave - BENCHMARK_WEAVE_SPEED_MPS).abs() < 1e-6, "weave {weave}");
        assert!((capsize - BENCHMARK_CAPSIZE_SPEED_MPS).abs() < 1e-6, "capsize {capsize}");
    }

    #[test]
    fn benchmark_is_self_stable_at_5_mps_and_not_at_3() {
        let mats = BenchmarkMatrices::from_nonlinear(&BikeParams::benchmark()).unwrap();
        assert!(mats.eigenvalues(5.0).iter().all(|e| e.re < 0.0));
        // A speed no bicycle has is an error, not an endless iteration.
        for v in [1e154, -1e300, f64::NAN, 101.0] {
            assert!(matches!(mats.try_eigenvalues(v), Err(DynamicsError::SpeedOutOfRange { .. })), "{v}");
        }
        assert!(mats.try_eigenvalues(100.0).is_ok());
        assert!(mats.eigenvalues(3.0).iter().any(|e| e.re > 0.0));
    }
}
