//! Every tunable of the environment, with the paper's values as defaults.

use crate::dynamics::{BikeParams, IntegratorParams};
use crate::terrain::SensorParams;
use serde::{Deserialize, Serialize};

/// Which reward (§4.3 eq. 9, §5.5 eqs. 12–14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RewardKind {
    /// r0 = C1 − C2 (the paper's).
    #[default]
    R0,
    /// r1 = C1.
    R1,
    /// r2 = 1 − C2.
    R2,
}

impl RewardKind {
    /// Every reward, r0 (the paper's) first.
    pub const ALL: [RewardKind; 3] = [RewardKind::R0, RewardKind::R1, RewardKind::R2];

    pub fn as_str(self) -> &'static str {
        match self {
            RewardKind::R0 => "r0",
            RewardKind::R1 => "r1",
            RewardKind::R2 => "r2",
        }
    }
}

impl std::str::FromStr for RewardKind {
    type Err = super::UnknownName;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        RewardKind::ALL
            .into_iter()
            .find(|r| r.as_str() == name)
            .ok_or_else(|| super::UnknownName::new("reward", name, RewardKind::ALL.map(RewardKind::as_str)))
    }
}

/// The environment's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvParams {
    /// Control frequency, Hz (§4.3: 25 Hz).
    pub control_hz: f64,
    /// Fixed driving speed, m/s (§4.3: 25 km/h).
    pub speed_mps: f64,
    /// Steering torque bound, N m (§5.4: the discrete actions span −10…10).
    pub max_steer_torque_nm: f64,
    /// Roll beyond which the bike has capsized, rad. 45°: a tyre with a
    /// friction coefficient near 1 cannot hold a steady lean beyond
    /// atan(μ) ≈ 45°, and the baselines' lean limit (§5.3, 40°) stays inside.
    pub capsize_roll_rad: f64,
    /// Speed-hold gain of the rear-wheel drive, N m per m/s. With ≈ 24 kg m²
    /// of rear-wheel-equivalent inertia this is a 0.07 s time constant
    /// (|λ·h| ≈ 0.14 per 10 ms substep), and on test 1's 11.3° grade (134 N m
    /// to climb at the 0.33 m wheel) the proportional hold sags by ≈ 0.13 m/s.
    pub speed_gain_nm_per_mps: f64,
    /// Largest drive torque, N m (a 211 kg robot up an 11.3° slope at
    /// 25 km/h needs ≈ 135 N m at the 0.33 m wheel).
    pub max_drive_torque_nm: f64,
    /// Largest step in the runway surface a wheel rolls over, m. Where the
    /// surface under a contact jumps by more than this between two
    /// integrator substeps (beyond what the slope explains), the run ends:
    /// `hit_step` going up, `fell_off` going down. 0.1 m, under a third of
    /// the 0.33 m wheel radius (a kerb a tyre rolls over): test 3's 6° bank
    /// meets level road with up to 5.3 cm at its edges, and the
    /// generator's banks (≤ 8° on roads ≤ 1 m wide) with up to 7 cm; a
    /// raised platform's face, a road lifted metres by an edit, is not.
    pub max_step_m: f64,
    /// Reward function.
    pub reward: RewardKind,
    /// The bike.
    pub bike: BikeParams,
    /// Integration.
    pub integrator: IntegratorParams,
    /// The 41×41 grid sensor (§3.1).
    pub sensor: SensorParams,
    /// Time limit override, s; `None` uses the terrain's (Table A1).
    pub time_limit_s: Option<f64>,
}

impl Default for EnvParams {
    fn default() -> Self {
        Self {
            control_hz: 25.0,
            speed_mps: 25.0 / 3.6,
            max_steer_torque_nm: 10.0,
            capsize_roll_rad: 45_f64.to_radians(),
            speed_gain_nm_per_mps: 1000.0,
            max_drive_torque_nm: 400.0,
            max_step_m: 0.1,
            reward: RewardKind::R0,
            bike: BikeParams::robot(),
            integrator: IntegratorParams::default(),
            sensor: SensorParams::default(),
            time_limit_s: None,
        }
    }
}

impl EnvParams {
    /// Seconds per control step.
    pub fn control_dt_s(&self) -> f64 {
        1.0 / self.control_hz
    }
}
