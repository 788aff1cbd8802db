//! One episode of the narrow-terrain task: the bike on a terrain, stepped
//! at the control rate.
//!
//! # Frames
//! The terrain (map) frame is x along the runway, y to the left, z up; the
//! bike model's ground frame is x forward, y right, z down. The two share
//! x; map y = −model y and map heading = −model yaw. Observations use the
//! bike's convention for angles (see [`super::observation::S_B_NAMES`]);
//! positions in [`StepInfo`] are map coordinates.
//!
//! # What the bike feels of the terrain
//! The multibody model rolls on a plane. Under the rear contact the
//! terrain's local surface (grade along x, bank across) tilts that plane:
//! gravity is resolved into the tilted plane's axes, so a grade slows or
//! speeds the bike against its speed hold and a cross-slope pulls its lean
//! downhill. Elevation itself (raised sections, slopes) enters kinematically:
//! bodies are drawn and the sensor is mounted at the surface height, and
//! the plane's horizontal coordinates are used as map coordinates (on the
//! steepest 11.3° slope that shortens distances by 2%). A knife-edge wheel
//! model has no impact to offer at a step in elevation, so a step is not
//! crossed: one up beyond [`EnvParams::max_step_m`] ends the run as
//! `hit_step`, one down as `fell_off` (small ones, a bank meeting level
//! road, are rolled over).
//!
//! # Events, checked at every integrator substep (10 ms, 7 cm of travel)
//! capsized (roll past the limit, or the model cannot continue), fell off
//! (either contact not on the runway, or dropped down a step), hit a step
//! (the surface under a contact rose by more than the slope explains),
//! collided (a slab of the leaning body box overlaps an obstacle), finished
//! (rear contact past the finish line); then, after the step, the time
//! limit.

use super::body_box::BodyBox;
use super::env_params::EnvParams;
use super::observation::{Observation, GRID_LEN, S_B_LEN};
use super::reward::reward;
use super::scenario::Scenario;
use super::termination::Termination;
use crate::dynamics::{advance, idx, BikeOutputs, BikeState, Drive, DynamicsError, Loads, Whipple};
use crate::terrain::{SensorPose, Surface, Terrain};
use glam::{DVec2, DVec3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use thiserror::Error;

/// Misuse of the environment (never a physical event: those end episodes).
#[derive(Debug, Error, PartialEq)]
pub enum EnvError {
    #[error("action {value} is not a finite steering torque (N m)")]
    BadAction { value: f64 },
    #[error("the episode is over ({0}); call reset first")]
    EpisodeOver(&'static str),
    #[error("the start pose ({x_m}, {y_m}) is not on the runway")]
    StartOffRunway { x_m: f64, y_m: f64 },
    #[error("bad environment parameter `{field}` = {value}: {rule}")]
    BadParam { field: &'static str, value: f64, rule: &'static str },
    #[error("the bike model failed at the start: {0}")]
    Model(#[from] DynamicsError),
}

/// Everything about a step that is not the observation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepInfo {
    /// Simulated time, s.
    pub t_s: f64,
    /// Control steps taken.
    pub steps: u64,
    /// Rear contact, map frame, m.
    pub rear_contact_m: DVec2,
    /// Front contact, map frame, m.
    pub front_contact_m: DVec2,
    /// Heading, map frame (counter-clockwise from +x), rad.
    pub heading_rad: f64,
    /// The paper's `d`: x position of the robot (rear contact), m.
    pub distance_m: f64,
    /// Largest `d` so far this episode, m.
    pub max_distance_m: f64,
    /// Surface elevation under the rear contact, m.
    pub surface_z_m: f64,
    /// Why the episode ended, if it did.
    pub termination: Option<Termination>,
    /// The C1 term at `d`.
    pub c1: f64,
    /// Steering torque actually applied (after scenario I noise), N m.
    pub applied_steer_torque_nm: f64,
    /// Lateral disturbance force applied (scenario II), N.
    pub lateral_force_n: f64,
    /// The bike's state read-out (model frame; its roll is the lean off
    /// the road surface).
    pub bike: BikeOutputs,
    /// Roll from the true vertical, rad, positive right: what an IMU
    /// measures and `s_B` carries ([`vertical_tilt_rad`]; equal to
    /// `bike.roll_rad` on level ground).
    pub roll_from_vertical_rad: f64,
}

/// The result of [`Env::step`], Gymnasium-style.
#[derive(Debug, Clone)]
pub struct StepResult {
    pub obs: Observation,
    pub reward: f64,
    /// A real end: fell off, collided, capsized, finished.
    pub terminated: bool,
    /// The time limit.
    pub truncated: bool,
    pub info: StepInfo,
}

/// The environment.
#[derive(Debug, Clone)]
pub struct Env {
    params: EnvParams,
    terrain: Terrain,
    scenario: Scenario,
    bike: Whipple,
    body: BodyBox,
    time_limit_s: f64,
    state: BikeState,
    loads: Loads,
    rng: ChaCha8Rng,
    info: StepInfo,
    prev_action_nm: f64,
    start: BikeState,
    /// Where each contact (rear, front) stood at the last check, with the
    /// surface there: a jump in elevation since then, beyond what that
    /// surface's slope explains, is a step.
    contacts: [Option<(DVec2, Surface)>; 2],
    /// A lateral force from outside (the playground's hand pushing the
    /// bike), N, added to the scenario's each step; 0 unless set.
    external_lateral_force_n: f64,
}

impl Env {
    /// An environment on `terrain` under `scenario`.
    pub fn new(terrain: Terrain, params: EnvParams, scenario: Scenario) -> Result<Self, EnvError> {
        let positive = [
            ("control_hz", params.control_hz),
            ("max_step_m", params.max_step_m),
            ("speed_mps", params.speed_mps),
            ("max_steer_torque_nm", params.max_steer_torque_nm),
            ("capsize_roll_rad", params.capsize_roll_rad),
            ("integrator.substep_s", params.integrator.substep_s),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(EnvError::BadParam { field, value, rule: "must be a positive finite number" });
            }
        }
        if params.sensor.validate().is_err() || params.sensor.cells() != GRID_LEN {
            return Err(EnvError::BadParam {
                field: "sensor",
                value: params.sensor.cells() as f64,
                rule: "must be the paper's valid 41 × 41 grid (§3.1)",
            });
        }
        params.bike.validate().map_err(|_| EnvError::BadParam {
            field: "bike",
            value: f64::NAN,
            rule: "must be a physical bike (see BikeParams::validate)",
        })?;
        let bike = Whipple::new(params.bike);
        let body = BodyBox::for_robot(params.bike.wheelbase_m, params.bike.rear_radius_m, params.bike.front_radius_m);
        let time_limit_s = params.time_limit_s.unwrap_or(terrain.spec().time_limit_s);
        let spec = terrain.spec();
        let start_yaw_model = -spec.start.yaw_deg.to_radians();
        let start = BikeState::upright(&bike, params.speed_mps, spec.start.x_m, -spec.start.y_m, start_yaw_model);
        if terrain.surface_at(spec.start.x_m, spec.start.y_m).is_none() {
            return Err(EnvError::StartOffRunway { x_m: spec.start.x_m, y_m: spec.start.y_m });
        }
        let loads = Loads::gravity_only(params.bike.gravity_mps2);
        let outputs = BikeOutputs::read(&bike, &start, &loads)?;
        let mut env = Self {
            params,
            terrain,
            scenario,
            bike,
            body,
            time_limit_s,
            state: start,
            loads,
            rng: ChaCha8Rng::seed_from_u64(0),
            info: StepInfo {
                t_s: 0.0,
                steps: 0,
                rear_contact_m: DVec2::ZERO,
                front_contact_m: DVec2::ZERO,
                heading_rad: 0.0,
                distance_m: 0.0,
                max_distance_m: 0.0,
                surface_z_m: 0.0,
                termination: None,
                c1: 0.0,
                applied_steer_torque_nm: 0.0,
                lateral_force_n: 0.0,
                bike: outputs,
                roll_from_vertical_rad: outputs.roll_rad,
            },
            prev_action_nm: 0.0,
            start,
            contacts: [None; 2],
            external_lateral_force_n: 0.0,
        };
        env.reset(0);
        Ok(env)
    }

    pub fn params(&self) -> &EnvParams {
        &self.params
    }

    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    pub fn scenario(&self) -> Scenario {
        self.scenario
    }

    pub fn time_limit_s(&self) -> f64 {
        self.time_limit_s
    }

    pub fn info(&self) -> &StepInfo {
        &self.info
    }

    pub fn bike(&self) -> &Whipple {
        &self.bike
    }

    pub fn state(&self) -> &BikeState {
        &self.state
    }

    pub fn body_box(&self) -> &BodyBox {
        &self.body
    }

    /// Adds `force_n` (N, positive to the bike's right: the model's +y) to
    /// the lateral force on the rear frame from the next step on, as
    /// scenario II's force enters it, until set again (a reset clears it).
    /// A force that is not finite counts as none.
    pub fn set_external_lateral_force_n(&mut self, force_n: f64) {
        self.external_lateral_force_n = if force_n.is_finite() { force_n } else { 0.0 };
    }

    /// The lateral force from outside set now, N.
    pub fn external_lateral_force_n(&self) -> f64 {
        self.external_lateral_force_n
    }

    /// Starts a new episode; `seed` seeds every random draw of the episode
    /// (the scenarios' noise), so equal seeds give bit-identical episodes.
    pub fn reset(&mut self, seed: u64) -> (Observation, StepInfo) {
        self.reset_to(seed, self.start)
    }

    /// Starts a new episode from `state` instead of the terrain's start
    /// pose (the clock starts at 0): training's exploring starts, drawn
    /// from states a baseline visited. The caller owns that `state` is one
    /// the bike can be in; the first step's events end it otherwise.
    pub fn reset_to(&mut self, seed: u64, state: BikeState) -> (Observation, StepInfo) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.external_lateral_force_n = 0.0;
        self.state = state;
        self.prev_action_nm = 0.0;
        self.contacts = self.contact_points().map(|p| self.terrain.surface_at(p.x, p.y).map(|s| (p, s)));
        let surface = self.terrain.surface_at(self.state.q[0], -self.state.q[1]);
        self.loads = self.loads_on(surface);
        let outputs = BikeOutputs::read(&self.bike, &self.state, &self.loads).unwrap_or(self.info.bike);
        self.info = self.make_info(0.0, 0, outputs, surface, None, 0.0, 0.0, f64::NEG_INFINITY);
        (self.observe(), self.info)
    }

    /// Applies steering torque `action_nm` (clamped to ±max) for one control
    /// step.
    pub fn step(&mut self, action_nm: f64) -> Result<StepResult, EnvError> {
        if let Some(end) = self.info.termination {
            return Err(EnvError::EpisodeOver(end.as_str()));
        }
        if !action_nm.is_finite() {
            return Err(EnvError::BadAction { value: action_nm });
        }
        let max = self.params.max_steer_torque_nm;
        let action = action_nm.clamp(-max, max);
        let applied = self.scenario.actuate(action, &mut self.rng);
        // The scenario draws its force whatever is added, so a push does
        // not change the noise of the steps after it.
        let lateral = self.scenario.lateral_force_n(&mut self.rng) + self.external_lateral_force_n;
        self.loads.steer_torque_nm = applied;
        self.loads.lateral_force_n = lateral;

        let dt = self.params.control_dt_s();
        let h = self.params.integrator.substep_s;
        let n_sub = (dt / h).round().max(1.0) as usize;
        let mut end = None;
        for _ in 0..n_sub {
            match advance(&self.bike, &self.state, &self.loads, dt / n_sub as f64, &self.params.integrator) {
                Ok(s) => self.state = s,
                Err(_) => {
                    end = Some(Termination::Capsized);
                    break;
                }
            }
            if let Some(e) = self.events() {
                end = Some(e);
                break;
            }
        }
        let t_s = self.info.t_s + dt;
        let steps = self.info.steps + 1;
        let rear = DVec2::new(self.state.q[0], -self.state.q[1]);
        let surface = self.terrain.surface_at(rear.x, rear.y);
        let yaw = self.state.q[idx::YAW];
        let tilt_before_rad = vertical_tilt_rad(self.loads.gravity_mps2, yaw);
        self.loads = self.loads_on(surface);
        let tilt_change_rad = vertical_tilt_rad(self.loads.gravity_mps2, yaw) - tilt_before_rad;
        if end.is_none() && tilt_change_rad != 0.0 {
            // Onto a differently tilted piece of road (a bank starts or
            // ends): the bike does not turn with the road, so its lean off
            // the new plane changes instead of its lean from the vertical.
            let s = self.state;
            match s.with_lean_steer(&self.bike, s.q[idx::ROLL] - tilt_change_rad, s.q[idx::STEER], s.u[0], s.u[2]) {
                Ok(moved) => self.state = moved,
                Err(_) => end = Some(Termination::Capsized),
            }
        }
        self.loads.steer_torque_nm = applied;
        self.loads.lateral_force_n = lateral;
        let outputs = match BikeOutputs::read(&self.bike, &self.state, &self.loads) {
            Ok(o) => o,
            Err(_) => {
                end = end.or(Some(Termination::Capsized));
                self.info.bike
            }
        };
        if end.is_none() && t_s >= self.time_limit_s - 1e-9 {
            end = Some(Termination::TimeLimit);
        }
        self.prev_action_nm = action;
        self.info = self.make_info(t_s, steps, outputs, surface, end, applied, lateral, self.info.max_distance_m);
        let r = reward(self.params.reward, self.info.c1, end.filter(|e| e.is_terminal()));
        let obs = self.observe();
        Ok(StepResult {
            obs,
            reward: r,
            terminated: end.is_some_and(|e| e.is_terminal()),
            truncated: end == Some(Termination::TimeLimit),
            info: self.info,
        })
    }

    /// The rear and front contacts now, map frame.
    fn contact_points(&self) -> [DVec2; 2] {
        let q = &self.state.q;
        let front_rel = self.bike.positions(q).front_contact;
        [DVec2::new(q[0], -q[1]), DVec2::new(q[0] + front_rel.x, -(q[1] + front_rel.y))]
    }

    /// Physical events at the current state; remembers where the contacts
    /// stand for the next substep's step check.
    fn events(&mut self) -> Option<Termination> {
        let q = self.state.q;
        if q[3].abs() > self.params.capsize_roll_rad {
            return Some(Termination::Capsized);
        }
        let points = self.contact_points();
        let [Some(rear_surface), Some(front_surface)] = points.map(|p| self.terrain.surface_at(p.x, p.y)) else {
            return Some(Termination::FellOff);
        };
        let rear = points[0];
        let now = [(points[0], rear_surface), (points[1], front_surface)];
        let before = std::mem::replace(&mut self.contacts, now.map(Some));
        for ((p, s), prev) in now.into_iter().zip(before) {
            if let Some(end) = prev.and_then(|(p0, s0)| step_end(p0, &s0, p, &s, self.params.max_step_m)) {
                return Some(end);
            }
        }
        let z = rear_surface.z_m;
        let heading = -q[2];
        for (footprint, z_lo, z_hi) in self.body.slabs(rear, heading, q[3]) {
            if self.terrain.obstacle_overlaps(&footprint, z + z_lo, z + z_hi).is_some() {
                return Some(Termination::Collided);
            }
        }
        if rear.x >= self.terrain.spec().finish_x_m {
            return Some(Termination::Finished);
        }
        None
    }

    /// Loads with gravity resolved into the plane of `surface` (the runway
    /// under the rear contact; level where there is none), speed hold on.
    fn loads_on(&self, surface: Option<Surface>) -> Loads {
        let g = self.params.bike.gravity_mps2;
        let (grade, bank) = surface.map(|s| (s.grade_rad, s.bank_rad)).unwrap_or((0.0, 0.0));
        let mut loads = Loads::gravity_only(g);
        loads.gravity_mps2 = gravity_in_surface_plane(g, grade, bank);
        loads.drive = Drive::SpeedHold {
            target_mps: self.params.speed_mps,
            gain_nm_per_mps: self.params.speed_gain_nm_per_mps,
            max_torque_nm: self.params.max_drive_torque_nm,
        };
        loads
    }

    #[allow(clippy::too_many_arguments)]
    fn make_info(
        &self,
        t_s: f64,
        steps: u64,
        bike: BikeOutputs,
        surface: Option<Surface>,
        termination: Option<Termination>,
        applied: f64,
        lateral: f64,
        prev_max: f64,
    ) -> StepInfo {
        let rear = DVec2::new(bike.rear_contact_m.x, -bike.rear_contact_m.y);
        let front = DVec2::new(bike.front_contact_m.x, -bike.front_contact_m.y);
        StepInfo {
            t_s,
            steps,
            rear_contact_m: rear,
            front_contact_m: front,
            heading_rad: -bike.yaw_rad,
            distance_m: rear.x,
            max_distance_m: prev_max.max(rear.x),
            surface_z_m: surface.map(|s| s.z_m).unwrap_or(self.terrain.spec().ground_z_m),
            termination,
            c1: self.terrain.reward().c1(rear.x),
            applied_steer_torque_nm: applied,
            lateral_force_n: lateral,
            roll_from_vertical_rad: bike.roll_rad + vertical_tilt_rad(self.loads.gravity_mps2, bike.yaw_rad),
            bike,
        }
    }

    /// The observation at the current state (with scenario III applied).
    fn observe(&mut self) -> Observation {
        let mut obs = Observation::empty();
        let b = &self.info.bike;
        let front = self.info.front_contact_m;
        let pose =
            SensorPose::above_surface(&self.terrain, front.x, front.y, self.info.heading_rad, &self.params.sensor);
        if self.terrain.sense(&self.params.sensor, pose, &mut obs.grid[..]).is_err() {
            // Only a non-finite pose can fail here (parameters are checked in
            // `new`), and the state is checked finite by the integrator: a
            // blind grid is the safe answer all the same.
            obs.grid.fill(-1.0);
        }
        let (rows, cols) = (self.params.sensor.rows, self.params.sensor.cols);
        self.scenario.perceive(&mut obs.grid, rows, cols, &mut self.rng);
        let s_b: [f64; S_B_LEN] = [
            self.prev_action_nm,
            b.speed_mps,
            b.steer_rad,
            b.steer_rate_radps,
            b.yaw_rad,
            self.info.roll_from_vertical_rad,
            b.yaw_rate_radps,
            b.roll_rate_radps,
            b.yaw_acc_radps2,
            b.roll_acc_radps2,
        ];
        obs.s_b = s_b.map(|v| v as f32);
        obs
    }
}

/// The end a contact meets moving from `p0` (surface `s0`) to `p` (surface
/// `s`), if the elevation jumped by more than `max_step_m` beyond what
/// `s0`'s slope explains: `HitStep` up, `FellOff` down.
fn step_end(p0: DVec2, s0: &Surface, p: DVec2, s: &Surface, max_step_m: f64) -> Option<Termination> {
    let jump_m = s.z_m - (s0.z_m + s0.gradient.dot(p - p0));
    if jump_m > max_step_m {
        Some(Termination::HitStep)
    } else if jump_m < -max_step_m {
        Some(Termination::FellOff)
    } else {
        None
    }
}

/// How far the true vertical leans from the normal of the plane the bike
/// rolls on, about the bike's heading `yaw_rad` (model frame), rad,
/// positive right (the bike's roll convention), for `gravity` in that
/// plane's axes ([`gravity_in_surface_plane`]). The model's roll is
/// measured from the plane; adding this gives the roll from the vertical
/// that an IMU measures. On a road banked 6° rising to the left a bike
/// upright on the surface leans 6° right of vertical: to go straight it
/// leans 6° left of the surface. Zero on level ground.
pub fn vertical_tilt_rad(gravity: DVec3, yaw_rad: f64) -> f64 {
    let (sin, cos) = yaw_rad.sin_cos();
    (-sin * gravity.x + cos * gravity.y).atan2(gravity.z)
}

/// The axes of a surface plane with the given grade (rising along map +x)
/// and bank (rising toward map +y) in the map frame (z up): its x axis (over
/// map x), its left axis and its normal. The bike model's ground frame on
/// that plane is (x, −left, −normal).
pub fn surface_plane_axes(grade_rad: f64, bank_rad: f64) -> [DVec3; 3] {
    let (p, q) = (grade_rad.tan(), bank_rad.tan());
    let n = DVec3::new(-p, -q, 1.0).normalize();
    let x_axis = DVec3::new(1.0, 0.0, p).normalize();
    [x_axis, n.cross(x_axis), n]
}

/// Gravity (magnitude `g`) in the axes of a surface plane with the given
/// grade (rising along map +x) and bank (rising toward map +y), expressed in
/// the bike model's ground frame (x along the plane's x, y right, z into
/// the plane).
pub fn gravity_in_surface_plane(g: f64, grade_rad: f64, bank_rad: f64) -> DVec3 {
    let [x_axis, left, n] = surface_plane_axes(grade_rad, bank_rad);
    let g_map = DVec3::new(0.0, 0.0, -g);
    DVec3::new(g_map.dot(x_axis), -g_map.dot(left), -g_map.dot(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_on_level_ground_points_down() {
        let g = gravity_in_surface_plane(9.81, 0.0, 0.0);
        assert!((g - DVec3::new(0.0, 0.0, 9.81)).length() < 1e-12);
    }

    #[test]
    fn uphill_grade_pulls_back_and_bank_pulls_to_the_low_side() {
        let up = gravity_in_surface_plane(9.81, 10_f64.to_radians(), 0.0);
        assert!((up.x + 9.81 * 10_f64.to_radians().sin()).abs() < 1e-12);
        assert!(up.y.abs() < 1e-12);
        // Rising to the left: the low side is the right (+y in the model).
        let bank = gravity_in_surface_plane(9.81, 0.0, 5_f64.to_radians());
        assert!((bank.y - 9.81 * 5_f64.to_radians().sin()).abs() < 1e-12);
        assert!((bank.length() - 9.81).abs() < 1e-12);
    }

    #[test]
    fn an_external_lateral_force_enters_the_step_as_scenario_ii_does_and_keeps_its_noise() {
        let terrain = crate::terrain::builtin("straight").unwrap();
        let run = |scenario, push_n: f64| {
            let mut env = Env::new(terrain.clone(), EnvParams::default(), scenario).unwrap();
            env.reset(3);
            env.set_external_lateral_force_n(push_n);
            let infos: Vec<StepInfo> = (0..10).map(|_| env.step(0.0).unwrap().info).collect();
            (infos, env)
        };
        let (pushed, mut env) = run(Scenario::None, 20.0);
        assert!(pushed.iter().all(|i| i.lateral_force_n == 20.0), "the info reports it, as scenario II's");
        let (still, _) = run(Scenario::None, 0.0);
        // Pushed to the right, the bike leans and drifts away from the unpushed run.
        assert!((pushed[9].rear_contact_m.y - still[9].rear_contact_m.y).abs() > 1e-3);
        // Under scenario II the push adds to the same draws.
        let (noisy, _) = run(Scenario::Force, 0.0);
        let (both, _) = run(Scenario::Force, 5.0);
        for (a, b) in noisy.iter().zip(&both) {
            assert!((b.lateral_force_n - a.lateral_force_n - 5.0).abs() < 1e-12);
        }
        // A reset clears it; a bad value counts as none.
        env.reset(0);
        assert_eq!(env.external_lateral_force_n(), 0.0);
        env.set_external_lateral_force_n(f64::NAN);
        assert_eq!(env.external_lateral_force_n(), 0.0);
    }
}
