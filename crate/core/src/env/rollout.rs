//! Running a whole episode with a controller: the loop every caller (CLI,
//! evaluation, tests, the browser's turbo mode) would otherwise rewrite.

use super::episode::{Env, EnvError, StepInfo};
use super::observation::Observation;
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

/// One episode in progress: the one stepping loop that `sttw run` and
/// `sttw eval` (through [`run_episode`]), the playground and the trainer's
/// evaluation share, so they end episodes the same way — a non-finite
/// torque included ([`Termination::BadAction`], never "steers straight").
#[derive(Debug, Clone)]
pub struct Episode {
    pub obs: Observation,
    pub info: StepInfo,
    /// The last step's reward (0 before the first).
    pub last_reward: f64,
    pub episode_return: f64,
    /// How it ended, once it has: the environment's end, or `BadAction`.
    pub end: Option<Termination>,
}

impl Episode {
    /// Resets `env` with `seed` (and `controller`, if any).
    pub fn start(env: &mut Env, controller: Option<&mut dyn Controller>, seed: u64) -> Self {
        let (obs, info) = env.reset(seed);
        if let Some(c) = controller {
            c.reset();
        }
        Self { obs, info, last_reward: 0.0, episode_return: 0.0, end: None }
    }

    pub fn is_over(&self) -> bool {
        self.end.is_some()
    }

    /// One control step with `controller`'s torque; `false` once over.
    pub fn step(&mut self, env: &mut Env, controller: &mut dyn Controller) -> Result<bool, EnvError> {
        if self.is_over() {
            return Ok(false);
        }
        let action_nm = controller.act(&self.obs, &self.info);
        self.step_with(env, action_nm)
    }

    /// One control step with `action_nm`; `false` once over. A non-finite
    /// torque ends the episode as [`Termination::BadAction`].
    pub fn step_with(&mut self, env: &mut Env, action_nm: f64) -> Result<bool, EnvError> {
        if self.is_over() {
            return Ok(false);
        }
        if !action_nm.is_finite() {
            self.end = Some(Termination::BadAction);
            return Ok(true);
        }
        let step = env.step(action_nm)?;
        self.last_reward = step.reward;
        self.episode_return += step.reward;
        self.obs = step.obs;
        self.info = step.info;
        self.end = self.info.termination;
        Ok(true)
    }

    /// How it went (`trace` as recorded by the caller).
    pub fn outcome(&self, trace: Vec<TraceRow>) -> EpisodeOutcome {
        let end = self.end.unwrap_or(Termination::TimeLimit);
        EpisodeOutcome {
            completed: end == Termination::Finished,
            termination: end,
            distance_m: self.info.distance_m,
            max_distance_m: self.info.max_distance_m,
            sim_time_s: self.info.t_s,
            episode_return: self.episode_return,
            steps: self.info.steps,
            trace,
        }
    }
}

/// Runs one episode from `reset(seed)` to its end. A controller that gives
/// a non-finite torque ends it with [`Termination::BadAction`] (never
/// "steers straight").
pub fn run_episode(
    env: &mut Env,
    controller: &mut dyn Controller,
    seed: u64,
    keep_trace: bool,
) -> Result<EpisodeOutcome, EnvError> {
    let mut ep = Episode::start(env, Some(&mut *controller), seed);
    let mut trace = Vec::new();
    if keep_trace {
        trace.push(TraceRow::from_info(&ep.info, 0.0));
    }
    while ep.step(env, controller)? {
        if keep_trace && ep.end != Some(Termination::BadAction) {
            trace.push(TraceRow::from_info(&ep.info, ep.last_reward));
        }
    }
    Ok(ep.outcome(trace))
}
