//! Fixed-step integration that keeps the constraints.
//!
//! Classical Runge–Kutta (RK4) on the seven free coordinates and the three
//! independent speeds. Pitch is not integrated: at every stage it is solved
//! from roll and steer (Newton, warm-started from the last pitch), so the
//! holonomic front-contact constraint holds to round-off, and the dependent
//! rates come from the rolling constraints, so those hold exactly too. The
//! only integration error is RK4's own (fourth order); a fixed step keeps
//! runs bit-for-bit repeatable on every platform.

use super::error::DynamicsError;
use super::state::BikeState;
use super::whipple::{idx, Loads, Whipple, INDEPENDENT};

/// Integration settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratorParams {
    /// RK4 step, s. 10 ms: four per 40 ms control step. The robot's fastest
    /// mode at 25 km/h is |λ| ≈ 17 1/s (|λ·h| ≈ 0.17, far inside RK4's
    /// stability region); `cargo run --release --example substep_accuracy`
    /// measured, over 5 s of a steered run, a largest error against a
    /// 0.5 ms reference of 5e-9 rad in roll and 2e-8 m laterally (20 ms:
    /// 9e-8 rad; 5 ms: 3e-10 rad).
    pub substep_s: f64,
    /// Roll beyond which the model is no longer a bike on its wheels (the
    /// frame would be on the ground): reported as an error, rad.
    pub max_roll_rad: f64,
}

impl Default for IntegratorParams {
    fn default() -> Self {
        Self { substep_s: 0.01, max_roll_rad: 80_f64.to_radians() }
    }
}

/// Free coordinates (all but pitch), then the three speeds.
const FREE: [usize; 7] = [idx::X, idx::Y, idx::YAW, idx::ROLL, idx::REAR_WHEEL, idx::STEER, idx::FRONT_WHEEL];
const N: usize = FREE.len() + 3;

fn pack(s: &BikeState) -> [f64; N] {
    let mut x = [0.0; N];
    for (i, &k) in FREE.iter().enumerate() {
        x[i] = s.q[k];
    }
    x[7..].copy_from_slice(&s.u);
    x
}

fn unpack(bike: &Whipple, x: &[f64; N], pitch_guess: f64) -> Result<BikeState, DynamicsError> {
    let mut q = [0.0; 8];
    for (i, &k) in FREE.iter().enumerate() {
        q[k] = x[i];
    }
    q[idx::PITCH] = bike.solve_pitch(q[idx::ROLL], q[idx::STEER], pitch_guess)?;
    Ok(BikeState { q, u: [x[7], x[8], x[9]] })
}

fn derivative(bike: &Whipple, s: &BikeState, loads: &Loads) -> Result<[f64; N], DynamicsError> {
    let e = bike.evaluate(&s.q, &s.u, loads)?;
    let mut d = [0.0; N];
    for (i, &k) in FREE.iter().enumerate() {
        d[i] = e.qd[k];
    }
    for (j, &k) in INDEPENDENT.iter().enumerate() {
        d[7 + j] = e.qdd[k];
    }
    Ok(d)
}

fn axpy(x: &[f64; N], a: f64, d: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| x[i] + a * d[i])
}

/// One RK4 step of `h` seconds under constant `loads`.
pub fn rk4_step(bike: &Whipple, s: &BikeState, loads: &Loads, h: f64) -> Result<BikeState, DynamicsError> {
    let x = pack(s);
    let p = s.q[idx::PITCH];
    let k1 = derivative(bike, s, loads)?;
    let s2 = unpack(bike, &axpy(&x, 0.5 * h, &k1), p)?;
    let k2 = derivative(bike, &s2, loads)?;
    let s3 = unpack(bike, &axpy(&x, 0.5 * h, &k2), s2.q[idx::PITCH])?;
    let k3 = derivative(bike, &s3, loads)?;
    let s4 = unpack(bike, &axpy(&x, h, &k3), s3.q[idx::PITCH])?;
    let k4 = derivative(bike, &s4, loads)?;
    let next: [f64; N] = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    unpack(bike, &next, s4.q[idx::PITCH])
}

/// Advances `duration_s` under constant `loads` in fixed substeps (the last
/// one shortened if `duration_s` is not a multiple). Checks inputs and
/// results: no NaN leaves this function.
pub fn advance(
    bike: &Whipple,
    state: &BikeState,
    loads: &Loads,
    duration_s: f64,
    params: &IntegratorParams,
) -> Result<BikeState, DynamicsError> {
    let inputs = [
        ("steer_torque_nm", loads.steer_torque_nm),
        ("roll_torque_nm", loads.roll_torque_nm),
        ("lateral_force_n", loads.lateral_force_n),
        ("gravity_mps2.x", loads.gravity_mps2.x),
        ("gravity_mps2.y", loads.gravity_mps2.y),
        ("gravity_mps2.z", loads.gravity_mps2.z),
        ("duration_s", duration_s),
        ("drive", loads.drive.torque_nm(0.0)),
    ];
    for (field, value) in inputs {
        if !value.is_finite() {
            return Err(DynamicsError::BadInput { field, value });
        }
    }
    if !state.is_finite() {
        return Err(DynamicsError::NonFinite { what: "state" });
    }
    let mut s = *state;
    let mut left = duration_s;
    while left > 1e-12 {
        let h = left.min(params.substep_s);
        s = rk4_step(bike, &s, loads, h)?;
        left -= h;
        if !s.is_finite() {
            return Err(DynamicsError::NonFinite { what: "state" });
        }
        if s.q[idx::ROLL].abs() > params.max_roll_rad {
            return Err(DynamicsError::RollBeyondModel { roll_rad: s.q[idx::ROLL] });
        }
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::state::BikeOutputs;
    use crate::dynamics::whipple::Drive;
    use crate::dynamics::BikeParams;

    #[test]
    fn energy_check_can_fail_when_a_torque_does_work() {
        let bike = Whipple::new(BikeParams::benchmark());
        let s0 = BikeState::upright(&bike, 5.0, 0.0, 0.0, 0.0);
        let mut loads = Loads::gravity_only(9.81);
        loads.drive = Drive::Torque(5.0);
        let energy = |s: &BikeState| {
            let e = bike.evaluate(&s.q, &s.u, &loads).unwrap();
            bike.energy_j(&s.q, &e.qd, loads.gravity_mps2)
        };
        let s = advance(&bike, &s0, &loads, 1.0, &IntegratorParams::default()).unwrap();
        assert!((energy(&s) - energy(&s0)).abs() / energy(&s0) > 1e-3);
    }

    #[test]
    fn constraints_hold_after_integration() {
        let bike = Whipple::new(BikeParams::robot());
        let s0 = BikeState::upright(&bike, 6.944, 0.0, 0.0, 0.0).with_lean_steer(&bike, 0.1, 0.05, 0.0, 0.0).unwrap();
        let mut loads = Loads::gravity_only(9.81);
        loads.steer_torque_nm = 2.0;
        let s = advance(&bike, &s0, &loads, 0.4, &IntegratorParams::default()).unwrap();
        // Front contact on the ground (z = 0) to round-off.
        let pos = bike.positions(&s.q);
        assert!(pos.front_contact.z.abs() < 1e-12, "front contact z {}", pos.front_contact.z);
    }

    #[test]
    fn robot_stays_upright_for_10_s_at_25_kmh_under_a_lean_law() {
        let bike = Whipple::new(BikeParams::robot());
        let v = 25.0 / 3.6;
        let mut s = BikeState::upright(&bike, v, 0.0, 0.0, 0.0).with_lean_steer(&bike, 0.05, 0.0, 0.0, 0.0).unwrap();
        let mut loads = Loads::gravity_only(9.81);
        loads.drive = Drive::SpeedHold { target_mps: v, gain_nm_per_mps: 200.0, max_torque_nm: 400.0 };
        let params = IntegratorParams::default();
        let mut max_roll = 0.0_f64;
        for _ in 0..250 {
            let out = BikeOutputs::read(&bike, &s, &loads).unwrap();
            // Test helper, not the paper's controller: steer into the lean.
            loads.steer_torque_nm = (LEAN_GAIN * out.roll_rad + LEAN_RATE_GAIN * out.roll_rate_radps
                - STEER_RATE_DAMPING * out.steer_rate_radps)
                .clamp(-10.0, 10.0);
            s = advance(&bike, &s, &loads, 0.04, &params).unwrap();
            max_roll = max_roll.max(s.q[idx::ROLL].abs());
        }
        let out = BikeOutputs::read(&bike, &s, &loads).unwrap();
        assert!(max_roll < 0.2, "max roll {max_roll}");
        assert!(out.roll_rad.abs() < 0.01, "final roll {}", out.roll_rad);
        assert!((out.speed_mps - v).abs() < 0.05, "speed {}", out.speed_mps);
        assert!(s.q[idx::X] > 65.0, "distance {}", s.q[idx::X]);
    }

    const LEAN_GAIN: f64 = 60.0;
    const LEAN_RATE_GAIN: f64 = 15.0;
    const STEER_RATE_DAMPING: f64 = 1.0;

    #[test]
    fn bad_input_is_an_error_not_a_nan() {
        let bike = Whipple::new(BikeParams::robot());
        let s0 = BikeState::upright(&bike, 6.944, 0.0, 0.0, 0.0);
        let mut loads = Loads::gravity_only(9.81);
        loads.steer_torque_nm = f64::NAN;
        assert!(matches!(
            advance(&bike, &s0, &loads, 0.04, &IntegratorParams::default()),
            Err(DynamicsError::BadInput { field: "steer_torque_nm", .. })
        ));
    }

    #[test]
    fn falling_over_is_reported() {
        let bike = Whipple::new(BikeParams::robot());
        // Too slow to balance: it falls.
        let s0 = BikeState::upright(&bike, 0.5, 0.0, 0.0, 0.0).with_lean_steer(&bike, 0.1, 0.0, 0.0, 0.0).unwrap();
        let loads = Loads::gravity_only(9.81);
        let r = advance(&bike, &s0, &loads, 10.0, &IntegratorParams::default());
        assert!(r.is_err(), "{r:?}");
    }
}
