//! The lean controller of §5.3: lean reference from the tracking error
//! (eq. 11), then a PID on the lean angle producing steering torque.

use crate::env::Observation;

/// Gains and limits of §5.3; `k_rid` per terrain is Table 2's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeanPidParams {
    /// Path-follower gain K_rid (eq. 11) in degrees of lean per metre of
    /// lateral error. Table 2: 9 on the training terrain. The paper gives no
    /// unit; degrees per metre is the reading under which Table 2's values
    /// (2.5–9) ask for sensible leans (1 m of error → 9°, a 1.6 m/s²
    /// turn at 25 km/h). In rad/m, 9 would demand the 40° limit for any error
    /// above 8 cm, and the bike falls over (we tried).
    pub k_rid_deg_per_m: f64,
    /// Kp = kp0 + kp1·v (§5.3: −140 − 0.6875 v), N m/rad.
    pub kp: [f64; 2],
    /// Ki = ki0 + ki1·v (§5.3: −250 + 1.875 v), N m/(rad s).
    pub ki: [f64; 2],
    /// Kd = kd0 + kd1·v (§5.3: −40 + 0.6 v), N m s/rad.
    pub kd: [f64; 2],
    /// Lean reference limit (§5.3: 40°), rad.
    pub max_lean_rad: f64,
    /// Lean reference rate limit (§5.3: 300°/s), rad/s.
    pub max_lean_rate_radps: f64,
    /// Control step, s (25 Hz).
    pub dt_s: f64,
    /// Torque bound, N m: the same ±10 N m as the learned controller.
    pub max_torque_nm: f64,
}

impl Default for LeanPidParams {
    fn default() -> Self {
        Self {
            k_rid_deg_per_m: 9.0,
            kp: [-140.0, -0.6875],
            ki: [-250.0, 1.875],
            kd: [-40.0, 0.6],
            max_lean_rad: 40_f64.to_radians(),
            max_lean_rate_radps: 300_f64.to_radians(),
            dt_s: 0.04,
            max_torque_nm: 10.0,
        }
    }
}

/// The lean PID with its integrator and rate-limited reference.
///
/// Sign convention (the bike's, see `S_B_NAMES`): positive lean is to the
/// right and positive torque steers right. The lateral error `L_tar` is
/// positive when the target lies to the left, so eq. 11, φ_ref = −L_tar·K_rid,
/// leans left toward it; the error e = φ_ref − φ with the paper's negative
/// gains then steers into an excess lean, which is what rights a bike.
#[derive(Debug, Clone)]
pub struct LeanPid {
    pub params: LeanPidParams,
    integral: f64,
    lean_ref: f64,
}

impl LeanPid {
    pub fn new(params: LeanPidParams) -> Self {
        Self { params, integral: 0.0, lean_ref: 0.0 }
    }

    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.lean_ref = 0.0;
    }

    /// Steering torque for lateral error `lateral_m` (target to the left
    /// positive), from the observation's lean and lean rate.
    pub fn torque_nm(&mut self, lateral_m: f64, obs: &Observation, speed_mps: f64) -> f64 {
        let p = &self.params;
        let wanted = (-lateral_m * p.k_rid_deg_per_m).to_radians().clamp(-p.max_lean_rad, p.max_lean_rad);
        let max_change = p.max_lean_rate_radps * p.dt_s;
        self.lean_ref += (wanted - self.lean_ref).clamp(-max_change, max_change);
        self.lean_torque_nm(self.lean_ref, obs, speed_mps)
    }

    /// Steering torque to hold lean `lean_ref_rad`.
    pub fn lean_torque_nm(&mut self, lean_ref_rad: f64, obs: &Observation, speed_mps: f64) -> f64 {
        let p = &self.params;
        let roll = obs.s_b[5] as f64;
        let roll_rate = obs.s_b[7] as f64;
        let v = speed_mps;
        let (kp, ki, kd) = (p.kp[0] + p.kp[1] * v, p.ki[0] + p.ki[1] * v, p.kd[0] + p.kd[1] * v);
        let e = lean_ref_rad - roll;
        let raw = kp * e + ki * (self.integral + e * p.dt_s) - kd * roll_rate;
        let torque = raw.clamp(-p.max_torque_nm, p.max_torque_nm);
        // Anti-windup: integrate only while the torque is not saturated.
        if raw == torque {
            self.integral += e * p.dt_s;
        }
        torque
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Controller;
    use crate::env::{run_episode, Env, EnvParams, Scenario, StepInfo};
    use crate::terrain::Terrain;

    /// Holds a fixed lean reference, recording the lean at every step.
    struct HoldLean {
        pid: LeanPid,
        lean_ref_rad: f64,
        rolls: Vec<f64>,
    }

    impl Controller for HoldLean {
        fn name(&self) -> &str {
            "hold"
        }
        fn reset(&mut self) {
            self.pid.reset();
        }
        fn act(&mut self, obs: &Observation, info: &StepInfo) -> f64 {
            self.rolls.push(obs.s_b[5] as f64);
            self.pid.lean_torque_nm(self.lean_ref_rad, obs, info.bike.speed_mps)
        }
    }

    /// A straight road 30 m wide, so a held lean's turn stays on it.
    fn wide_straight_road() -> Terrain {
        Terrain::from_json(
            r#"{"version": 1, "name": "wide", "pieces": [{"kind": "road", "width_m": 30.0,
                "centerline_m": [[-3, 0, 3], [60, 0, 3]]}], "start": {"x_m": 0.0, "y_m": 0.0},
                "finish_x_m": 55.0, "time_limit_s": 3.0}"#,
        )
        .unwrap()
    }

    fn hold(lean_ref_deg: f64) -> (Vec<f64>, f64) {
        let mut env = Env::new(wide_straight_road(), EnvParams::default(), Scenario::None).unwrap();
        let mut c = HoldLean {
            pid: LeanPid::new(LeanPidParams::default()),
            lean_ref_rad: lean_ref_deg.to_radians(),
            rolls: Vec::new(),
        };
        let out = run_episode(&mut env, &mut c, 0, true).unwrap();
        assert_eq!(out.termination, crate::env::Termination::TimeLimit, "{:?}", out.termination);
        (c.rolls, out.trace.last().unwrap().heading_rad)
    }

    #[test]
    fn pid_holds_a_lean_reference_on_a_straight_road() {
        // 4° to the left (negative roll in the bike's convention): the last
        // second within 0.5° of it, and the bike turns left.
        let (rolls, heading) = hold(-4.0);
        let tail = &rolls[rolls.len() - 25..];
        for r in tail {
            assert!((r.to_degrees() + 4.0).abs() < 0.5, "lean {:.2}° against −4°", r.to_degrees());
        }
        assert!(heading > 0.1, "heading {heading} rad: a left lean turns left");
    }

    #[test]
    fn pid_keeps_the_bike_upright_with_a_zero_reference() {
        let (rolls, heading) = hold(0.0);
        assert!(rolls.iter().all(|r| r.abs() < 0.5_f64.to_radians()));
        assert!(heading.abs() < 0.05);
    }

    #[test]
    fn lean_reference_is_rate_and_angle_limited() {
        let mut pid = LeanPid::new(LeanPidParams::default());
        let obs = Observation::empty();
        pid.torque_nm(100.0, &obs, 7.0);
        // One 40 ms step at 300°/s: 12° at most.
        assert!((pid.lean_ref.to_degrees() + 12.0).abs() < 1e-9, "{}", pid.lean_ref.to_degrees());
        for _ in 0..20 {
            pid.torque_nm(100.0, &obs, 7.0);
        }
        assert!((pid.lean_ref.to_degrees() + 40.0).abs() < 1e-9);
    }
}
