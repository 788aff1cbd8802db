//! A classical baseline of §5.3 as a controller: plan once on the known
//! map, then pure pursuit of the smoothed path with the lean PID.

use super::budget::check_terrain;
use super::error::PlanError;
use super::free_space::FreeSpace;
use super::planner::{plan, PlannedPath, Planner, PlannerParams};
use crate::control::{LaneKeeper, LeanPid, LeanPidParams, PurePursuit, PurePursuitParams};
use crate::terrain::{builtin, Terrain, BUILTIN_NAMES};
use glam::DVec2;

/// Straight run appended past a path's end, m: the finish line is crossed
/// before the look-ahead runs out of path.
pub const RUN_OUT_M: f64 = 20.0;

/// Pure-pursuit look-ahead of the baselines, m: 1 s at 25 km/h. The paper
/// gives none. With eq. 11 the tracker is a PD law on the lateral error,
/// φ_ref ≈ −K_rid·(e + L·ψ_e), so ÿ ≈ −g·K_rid·(e + (L/v)·ė): the look-ahead
/// L sets the damping, ζ = L·√(g·K_rid)/(2v). At K_rid = 9°/m, the
/// pursuit's default 3.5 m gives ζ ≈ 0.3 (before the lean loop's lag) and
/// the bike overshoots every offset off the road (Table 2 with 3.5 m: no
/// baseline passes any terrain); 7 m gives ζ ≈ 0.6.
pub const BASELINE_LOOKAHEAD_M: f64 = 7.0;

/// Table 2's K_rid (deg/m) for `planner` on the paper terrain `terrain`
/// (`training`, `test1` … `test4`); any other terrain gets the training
/// terrain's 9. Shared by `sttw table2` and the playground, so both drive
/// a baseline with the same gain.
///
/// Keyed on the built-in terrain itself, not on a name: a terrain is one of
/// the paper's when its spec equals that built-in's (a user's terrain named
/// `test3` is not test 3, and gets the default gain).
pub fn paper_k_rid(terrain: &Terrain, planner: Planner) -> f64 {
    let builtin_name =
        BUILTIN_NAMES.iter().copied().find(|n| builtin(n).is_ok_and(|b| b.spec() == terrain.spec())).unwrap_or("");
    let [apf, ryou, rrt] = match builtin_name {
        "training" | "test2" => [9.0, 9.0, 9.0],
        "test1" => [6.0, 5.5, 5.5],
        "test3" => [2.5, 4.5, 5.0],
        "test4" => [7.0, 7.0, 7.0],
        _ => [9.0, 9.0, 9.0],
    };
    match planner {
        Planner::Apf => apf,
        Planner::PolygonDecomposition => ryou,
        Planner::RrtStar => rrt,
    }
}

/// What planning gave for one terrain.
#[derive(Debug, Clone)]
pub struct BaselinePlan {
    pub planner: Planner,
    /// The plan, or why there is none.
    pub result: Result<PlannedPath, PlanError>,
    /// What the robot follows: the smoothed plan, else a failed planner's
    /// partial path (so the robot drives as far as the planner got), else
    /// the line straight ahead of the start; with [`RUN_OUT_M`] appended.
    pub followed: Vec<DVec2>,
}

impl BaselinePlan {
    pub fn path_found(&self) -> bool {
        self.result.is_ok()
    }
}

/// Plans with `planner` on `terrain` (the whole map, no occlusion).
pub fn plan_baseline(planner: Planner, terrain: &Terrain, params: &PlannerParams) -> BaselinePlan {
    let result = check_terrain(planner, terrain)
        .and_then(|()| FreeSpace::from_terrain(terrain, &params.free_space))
        .and_then(|free| plan(planner, &free, params));
    let start = terrain.start();
    let start_p = DVec2::new(start.x_m, start.y_m);
    let mut followed = match &result {
        Ok(p) => p.smoothed.clone(),
        Err(e) if e.partial_path().len() >= 2 => e.partial_path().to_vec(),
        Err(_) => vec![start_p],
    };
    let heading = start.yaw_deg.to_radians();
    let dir = match followed.len() {
        0 | 1 => DVec2::new(heading.cos(), heading.sin()),
        n => (followed[n - 1] - followed[n - 2]).try_normalize().unwrap_or(DVec2::X),
    };
    let last = *followed.last().unwrap_or(&start_p);
    followed.push(last + dir * RUN_OUT_M);
    BaselinePlan { planner, result, followed }
}

/// The tracker of §5.3 on a baseline's path: pure pursuit, eq. 11 with
/// `k_rid_deg_per_m`, the speed-scheduled lean PID.
pub fn baseline_controller(plan: &BaselinePlan, k_rid_deg_per_m: f64, pursuit: PurePursuitParams) -> LaneKeeper {
    let pid = LeanPid::new(LeanPidParams { k_rid_deg_per_m, ..Default::default() });
    LaneKeeper::following(PurePursuit::new(plan.followed.clone(), pursuit), pid).named(plan.planner.as_str())
}
