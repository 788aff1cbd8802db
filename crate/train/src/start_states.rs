//! Exploring starts: states a classical baseline (Ryou's polygon
//! decomposition + pure pursuit + lean PID, §5.3) visits while it drives a
//! terrain, for training episodes that begin part-way along the runway.
//!
//! Why: from the terrain's start, TD3 must learn every earlier section
//! before it ever reaches a later one, and a deterministic policy that
//! reaches a hard spot (the training terrain's 0.8 m gate) the same way
//! every time explores it only through its small action noise. Starting
//! some episodes from states on a feasible line puts experience of every
//! section into the replay buffer. The deterministic evaluation (what
//! "passing" means) always starts at the terrain's start.

use sttw_core::control::{Controller, LaneKeeper, PurePursuitParams};
use sttw_core::dynamics::BikeState;
use sttw_core::env::{Env, Termination};
use sttw_core::planning::{baseline_controller, plan_baseline, Planner, PlannerParams, BASELINE_LOOKAHEAD_M};

/// How a pool is drawn from the baseline's run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartPoolParams {
    /// Eq. 11's K_rid of the baseline, deg/m (Table 2: 9 on the training
    /// terrain).
    pub k_rid_deg_per_m: f64,
    /// Keep every this many control steps' state.
    pub stride: usize,
    /// Where the baseline did not finish, drop the states of this many
    /// seconds before its end (they may already be doomed).
    pub drop_before_failure_s: f64,
    /// Drop states this close to the finish line (nothing left to learn), m.
    pub min_to_finish_m: f64,
}

impl Default for StartPoolParams {
    fn default() -> Self {
        Self { k_rid_deg_per_m: 9.0, stride: 2, drop_before_failure_s: 1.5, min_to_finish_m: 3.0 }
    }
}

/// What the baseline's run gave.
#[derive(Debug, Clone)]
pub struct StartPool {
    pub states: Vec<BikeState>,
    /// How the baseline's run ended.
    pub baseline_end: Termination,
    pub baseline_distance_m: f64,
    /// The baseline itself (reset before each use), for demonstration
    /// episodes.
    pub controller: LaneKeeper,
}

/// Drives `env`'s terrain once with the baseline and keeps its states.
/// `env`'s episode state is left reset.
pub fn baseline_start_pool(env: &mut Env, params: &StartPoolParams) -> Result<StartPool, sttw_core::env::EnvError> {
    let plan = plan_baseline(Planner::PolygonDecomposition, env.terrain(), &PlannerParams::default());
    let mut controller =
        baseline_controller(&plan, params.k_rid_deg_per_m, PurePursuitParams { lookahead_m: BASELINE_LOOKAHEAD_M });
    controller.reset();
    let finish_x_m = env.terrain().spec().finish_x_m;
    let dt = env.params().control_dt_s();
    let (mut obs, mut info) = env.reset(0);
    let mut visited: Vec<(BikeState, f64)> = vec![(*env.state(), info.rear_contact_m.x)];
    let end = loop {
        let step = env.step(controller.act(&obs, &info))?;
        obs = step.obs;
        info = step.info;
        if let Some(end) = info.termination {
            break end;
        }
        visited.push((*env.state(), info.rear_contact_m.x));
    };
    if end != Termination::Finished && end != Termination::TimeLimit {
        let drop = (params.drop_before_failure_s / dt).ceil() as usize;
        visited.truncate(visited.len().saturating_sub(drop));
    }
    let states = visited
        .iter()
        .step_by(params.stride.max(1))
        .filter(|(_, x)| *x < finish_x_m - params.min_to_finish_m)
        .map(|(s, _)| *s)
        .collect();
    let distance_m = info.rear_contact_m.x;
    env.reset(0);
    controller.reset();
    Ok(StartPool { states, baseline_end: end, baseline_distance_m: distance_m, controller })
}
