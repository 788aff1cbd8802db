//! The controller registry: every controller the project drives the bike
//! with, by the one name the CLI (`sttw run --controller NAME`), the page's
//! menu and the docs use, with its label and its constructor. A new
//! controller is added here once and appears everywhere.

use crate::control::{ActorError, Controller, LaneKeeper, LeanPid, LeanPidParams, OnnxActor, PurePursuitParams};
use crate::env::{Env, StepInfo};
use crate::planning::{
    baseline_controller, paper_k_rid, plan_baseline, BaselinePlan, Planner, PlannerParams, BASELINE_LOOKAHEAD_M,
};

/// One entry of the registry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct ControllerInfo {
    /// The name everything uses (`pid`, `td3`, `apf`, `ryou`, `rrt`).
    pub name: &'static str,
    /// What a person reads (menus, legends).
    pub label: &'static str,
    /// Its short name, as the paper writes it (table heads: `Ryou`, `RRT*`).
    pub short: &'static str,
    /// It drives with an exported actor (an ONNX file).
    pub needs_actor: bool,
    /// It plans once on the whole known map (the classical baselines).
    pub plans: bool,
    /// It reads the sensor grid as it drives (scenario III's perception
    /// errors reach only such a controller).
    pub senses_grid: bool,
}

/// Every controller, in the order menus list them.
pub const CONTROLLERS: [ControllerInfo; 5] = [
    ControllerInfo {
        name: "pid",
        label: "PID (lean PID + lane keeping)",
        short: "PID",
        needs_actor: false,
        plans: false,
        senses_grid: false,
    },
    ControllerInfo {
        name: "td3",
        label: "TD3 actor (ONNX)",
        short: "TD3",
        needs_actor: true,
        plans: false,
        senses_grid: true,
    },
    ControllerInfo {
        name: "apf",
        label: "APF: potential field + pure pursuit",
        short: "APF",
        needs_actor: false,
        plans: true,
        senses_grid: false,
    },
    ControllerInfo {
        name: "ryou",
        label: "Ryou: polygon decomposition + pure pursuit",
        short: "Ryou",
        needs_actor: false,
        plans: true,
        senses_grid: false,
    },
    ControllerInfo {
        name: "rrt",
        label: "RRT* + pure pursuit",
        short: "RRT*",
        needs_actor: false,
        plans: true,
        senses_grid: false,
    },
];

/// The registry entry called `name`.
pub fn controller_info(name: &str) -> Result<&'static ControllerInfo, ControllerError> {
    CONTROLLERS
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| ControllerError::Unknown { name: name.chars().take(64).collect(), known: names() })
}

fn names() -> String {
    CONTROLLERS.map(|c| c.name).join(", ")
}

/// What a constructor may be given beyond the environment.
#[derive(Debug, Clone, Copy, Default)]
pub struct ControllerOptions<'a> {
    /// The lean PID's K_rid, deg/m; `None`: the PID's default for `pid`,
    /// Table 2's gain for a baseline on a paper terrain
    /// ([`paper_k_rid`]).
    pub k_rid_deg_per_m: Option<f64>,
    /// RRT*'s seed.
    pub rrt_seed: u64,
    /// The exported actor, for `td3`.
    pub actor_onnx: Option<&'a [u8]>,
}

/// A built controller, with the plan when it is a baseline.
pub struct BuiltController {
    pub info: &'static ControllerInfo,
    pub controller: Box<dyn Controller>,
    pub plan: Option<BaselinePlan>,
    /// The lean PID's gain it drives with, deg/m (`None` for the actor).
    pub k_rid_deg_per_m: Option<f64>,
}

/// Why a controller could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    #[error("unknown controller `{name}`; known: {known}")]
    Unknown { name: String, known: String },
    #[error("the TD3 actor needs an exported actor (an ONNX file): none is loaded")]
    NoActor,
    /// The actor's error is in the message and not also a `source()`, so
    /// a caller that prints the chain (`{:#}`) prints it once.
    #[error("the TD3 actor: {0}")]
    Actor(ActorError),
}

impl From<ActorError> for ControllerError {
    fn from(e: ActorError) -> Self {
        ControllerError::Actor(e)
    }
}

/// Builds the controller `name` for `env`, whose episode starts at `start`
/// (the PID keeps the lane straight ahead of the start pose).
pub fn build_controller(
    name: &str,
    env: &Env,
    start: &StepInfo,
    options: &ControllerOptions,
) -> Result<BuiltController, ControllerError> {
    let info = controller_info(name)?;
    let built = |controller: Box<dyn Controller>, plan, k_rid| BuiltController {
        info,
        controller,
        plan,
        k_rid_deg_per_m: k_rid,
    };
    match info.name {
        "pid" => {
            let params = LeanPidParams {
                k_rid_deg_per_m: options.k_rid_deg_per_m.unwrap_or(LeanPidParams::default().k_rid_deg_per_m),
                ..Default::default()
            };
            Ok(built(Box::new(LaneKeeper::from_start(start, LeanPid::new(params))), None, Some(params.k_rid_deg_per_m)))
        }
        "td3" => {
            let bytes = options.actor_onnx.ok_or(ControllerError::NoActor)?;
            Ok(built(Box::new(OnnxActor::from_bytes(bytes)?), None, None))
        }
        planned => {
            let planner = match planned {
                "apf" => Planner::Apf,
                "ryou" => Planner::PolygonDecomposition,
                _ => Planner::RrtStar,
            };
            let mut params = PlannerParams::default();
            params.rrt_star.seed = options.rrt_seed;
            let plan = plan_baseline(planner, env.terrain(), &params);
            let k_rid = options.k_rid_deg_per_m.unwrap_or_else(|| paper_k_rid(env.terrain(), planner));
            let controller = baseline_controller(&plan, k_rid, PurePursuitParams { lookahead_m: BASELINE_LOOKAHEAD_M });
            Ok(built(Box::new(controller), Some(plan), Some(k_rid)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{run_episode, EnvParams, Scenario, Termination};
    use crate::terrain::builtin;

    #[test]
    fn every_registered_controller_builds_and_drives_and_a_bad_name_lists_the_known() {
        let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
        let start = *env.info();
        for c in CONTROLLERS.iter().filter(|c| !c.needs_actor) {
            let mut b = build_controller(c.name, &env, &start, &ControllerOptions::default()).unwrap();
            assert_eq!(b.plan.is_some(), c.plans, "{}", c.name);
            let out = run_episode(&mut env.clone(), b.controller.as_mut(), 0, false).unwrap();
            assert_eq!(out.termination, Termination::Finished, "{} on the straight runway", c.name);
        }
        let e = build_controller("td3", &env, &start, &ControllerOptions::default()).err().unwrap();
        assert!(matches!(e, ControllerError::NoActor));
        let e = build_controller("mpc", &env, &start, &ControllerOptions::default()).err().unwrap().to_string();
        assert_eq!(e, "unknown controller `mpc`; known: pid, td3, apf, ryou, rrt");
        // A baseline on a paper terrain takes Table 2's gain unless told.
        let t1 = Env::new(builtin("test1").unwrap(), EnvParams::default(), Scenario::None).unwrap();
        let b = build_controller("ryou", &t1, t1.info(), &ControllerOptions::default()).unwrap();
        assert_eq!(b.k_rid_deg_per_m, Some(5.5));
        let b = build_controller(
            "ryou",
            &t1,
            t1.info(),
            &ControllerOptions { k_rid_deg_per_m: Some(7.0), ..Default::default() },
        )
        .unwrap();
        assert_eq!(b.k_rid_deg_per_m, Some(7.0));
    }
}
