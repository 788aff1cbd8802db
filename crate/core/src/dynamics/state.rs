//! The bike's state and what can be read off it.

use super::error::DynamicsError;
use super::whipple::{idx, BodyPositions, Loads, Whipple, INDEPENDENT};
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// Coordinates (`q`, Moore's order: x, y, yaw, roll, pitch, rear wheel,
/// steer, front wheel; pitch always consistent with roll and steer) and the
/// three independent speeds (`u`: roll rate, rear wheel rate, steer rate).
/// Ground frame: x forward, y right, z down; rad, m, rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BikeState {
    pub q: [f64; 8],
    pub u: [f64; 3],
}

impl BikeState {
    /// Upright, straight running at `speed_mps` from the rear contact at
    /// (`x_m`, `y_m`) with heading `yaw_rad`.
    pub fn upright(bike: &Whipple, speed_mps: f64, x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        let mut q = [0.0; 8];
        q[idx::X] = x_m;
        q[idx::Y] = y_m;
        q[idx::YAW] = yaw_rad;
        q[idx::PITCH] = bike.nominal_pitch();
        Self { q, u: [0.0, -speed_mps / bike.params.rear_radius_m, 0.0] }
    }

    /// Sets roll and steer (and their rates), re-solving pitch.
    pub fn with_lean_steer(
        mut self,
        bike: &Whipple,
        roll_rad: f64,
        steer_rad: f64,
        roll_rate_radps: f64,
        steer_rate_radps: f64,
    ) -> Result<Self, DynamicsError> {
        self.q[idx::ROLL] = roll_rad;
        self.q[idx::STEER] = steer_rad;
        self.q[idx::PITCH] = bike.solve_pitch(roll_rad, steer_rad, self.q[idx::PITCH])?;
        self.u[0] = roll_rate_radps;
        self.u[2] = steer_rate_radps;
        Ok(self)
    }

    pub fn is_finite(&self) -> bool {
        self.q.iter().chain(&self.u).all(|v| v.is_finite())
    }
}

/// Everything the environment and the renderer read off the bike: the
/// paper's `s_B` quantities (eq. 2), contacts and body points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BikeOutputs {
    /// Forward speed of the rear contact, m/s (`v_p`).
    pub speed_mps: f64,
    pub steer_rad: f64,
    pub steer_rate_radps: f64,
    pub yaw_rad: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rate_radps: f64,
    pub roll_rate_radps: f64,
    pub yaw_acc_radps2: f64,
    pub roll_acc_radps2: f64,
    pub steer_acc_radps2: f64,
    /// Drive torque the speed hold applies now, N m.
    pub drive_torque_nm: f64,
    /// Contacts on the ground, ground frame (x forward, y right), m.
    pub rear_contact_m: DVec2,
    pub front_contact_m: DVec2,
    /// Body points in the ground frame (z down), m.
    pub rear_wheel_centre_m: DVec3,
    pub rear_frame_com_m: DVec3,
    pub steer_axis_point_m: DVec3,
    pub front_wheel_centre_m: DVec3,
    pub front_frame_com_m: DVec3,
}

impl BikeOutputs {
    /// Reads the outputs at `state` under `loads` (one evaluation of the
    /// equations of motion, for the accelerations).
    pub fn read(bike: &Whipple, state: &BikeState, loads: &Loads) -> Result<Self, DynamicsError> {
        let eval = bike.evaluate(&state.q, &state.u, loads)?;
        let q = &state.q;
        let origin = DVec3::new(q[idx::X], q[idx::Y], 0.0);
        let BodyPositions {
            rear_wheel_centre,
            rear_frame_com,
            steer_axis_point,
            front_wheel_centre,
            front_frame_com,
            front_contact,
        } = bike.positions(q);
        let (s, c) = q[idx::YAW].sin_cos();
        let speed_mps = eval.qd[idx::X] * c + eval.qd[idx::Y] * s;
        let front = origin + front_contact;
        Ok(Self {
            speed_mps,
            steer_rad: q[idx::STEER],
            steer_rate_radps: state.u[2],
            yaw_rad: q[idx::YAW],
            roll_rad: q[idx::ROLL],
            pitch_rad: q[idx::PITCH],
            yaw_rate_radps: eval.qd[idx::YAW],
            roll_rate_radps: eval.qd[idx::ROLL],
            yaw_acc_radps2: eval.qdd[idx::YAW],
            roll_acc_radps2: eval.qdd[INDEPENDENT[0]],
            steer_acc_radps2: eval.qdd[INDEPENDENT[2]],
            drive_torque_nm: loads.drive.torque_nm(speed_mps),
            rear_contact_m: DVec2::new(q[idx::X], q[idx::Y]),
            front_contact_m: DVec2::new(front.x, front.y),
            rear_wheel_centre_m: origin + rear_wheel_centre,
            rear_frame_com_m: origin + rear_frame_com,
            steer_axis_point_m: origin + steer_axis_point,
            front_wheel_centre_m: origin + front_wheel_centre,
            front_frame_com_m: origin + front_frame_com,
        })
    }
}
