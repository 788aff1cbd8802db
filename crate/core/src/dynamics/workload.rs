//! The benchmark workload of the dynamics, shared by `sttw bench` and the
//! criterion benches (`cargo bench -p sttw-core`), so both time the same
//! thing.

use super::{advance, BikeParams, BikeState, Drive, IntegratorParams, Loads, Whipple};

/// A control step of the robot at 25 km/h, with a steering torque and the
/// speed hold, from a mildly perturbed state; restarts before it drifts far.
pub struct DynamicsWorkload {
    pub bike: Whipple,
    pub loads: Loads,
    pub start: BikeState,
    pub params: IntegratorParams,
}

impl DynamicsWorkload {
    pub fn robot() -> Self {
        let bike = Whipple::new(BikeParams::robot());
        let v = 25.0 / 3.6;
        let start = BikeState::upright(&bike, v, 0.0, 0.0, 0.0)
            .with_lean_steer(&bike, 0.02, 0.01, 0.0, 0.0)
            .expect("upright robot state");
        let mut loads = Loads::gravity_only(9.81);
        loads.steer_torque_nm = 0.5;
        loads.drive = Drive::SpeedHold { target_mps: v, gain_nm_per_mps: 200.0, max_torque_nm: 400.0 };
        Self { bike, loads, start, params: IntegratorParams::default() }
    }

    pub fn control_step(&self, s: &BikeState) -> BikeState {
        advance(&self.bike, s, &self.loads, 0.04, &self.params).unwrap_or(self.start)
    }
}
