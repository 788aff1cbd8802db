//! Running a whole episode with a controller: the loop every caller (CLI,
//! evaluation, tests, the browser's turbo mode) would otherwise rewrite.

use super::episode::{Env, EnvError, StepInfo};
use super::termination::Termination;
use crate::control::Controller;
use serde::Serialize;

/// One row of an episode trace (the Fig. 8 quantities), map frame for
/// positions, the bike's convention for angles (roll from the vertical).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceRow {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub front_x_m: f64,
    pub front_y_m: f64,
    pub heading_rad: f64,
    pub speed_mps: f64,
    pub steer_rad: f64,
    pub roll_rad: f64,
    pub yaw_rad: f64,
    pub steer_torque_nm: f64,
    pub reward: f64,
}

impl TraceRow {
    pub fn from_info(info: &StepInfo, reward: f64) -> Self {
        Self {
            t_s: info.t_s,
            x_m: info.rear_contact_m.x,
            y_m: info.rear_contact_m.y,
            front_x_m: info.front_contact_m.x,
            front_y_m: info.front_contact_m.y,
            heading_rad: info.heading_rad,
            speed_mps: info.bike.speed_mps,
            steer_rad: info.bike.steer_rad,
            roll_rad: info.roll_from_vertical_rad,
            yaw_rad: info.bike.yaw_rad,
            steer_torque_nm: info.applied_steer_torque_nm,
            reward,
        }
    }
}

/// How an episode went.
#[derive(Debug, Clone, Serialize)]
pub struct EpisodeOutcome {
    /// Crossed the finish line.
    pub completed: bool,
    pub termination: Termination,
    /// Final x position `d`, m.
    pub distance_m: f64,
    /// Largest x reached, m.
    pub max_distance_m: f64,
    pub sim_time_s: f64,
    pub episode_return: f64,
    pub steps: u64,
    /// Every step (the initial state first), if asked for.
    #[serde(skip)]
    pub trace: Vec<TraceRow>,
}

/// Runs one episode from `reset(seed)` to its end.
pub fn run_episode(
    env: &mut Env,
    controller: &mut dyn Controller,
    seed: u64,
    keep_trace: bool,
) -> Result<EpisodeOutcome, EnvError> {
    let (mut obs, mut info) = env.reset(seed);
    controller.reset();
    let mut trace = Vec::new();
    if keep_trace {
        trace.push(TraceRow::from_info(&info, 0.0));
    }
    let mut ret = 0.0;
    loop {
        let action = controller.act(&obs, &info);
        let step = env.step(if action.is_finite() { action } else { 0.0 })?;
        ret += step.reward;
        if keep_trace {
            trace.push(TraceRow::from_info(&step.info, step.reward));
        }
        obs = step.obs;
        info = step.info;
        if let Some(end) = info.termination {
            return Ok(EpisodeOutcome {
                completed: end == Termination::Finished,
                termination: end,
                distance_m: info.distance_m,
                max_distance_m: info.max_distance_m,
                sim_time_s: info.t_s,
                episode_return: ret,
                steps: info.steps,
                trace,
            });
        }
    }
}
