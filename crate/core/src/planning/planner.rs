//! The three planners behind one call, with the shared goal and smoothing.

use super::apf::{plan_apf, ApfParams};
use super::budget::{check_free_space, check_terrain};
use super::error::PlanError;
use super::free_space::{FreeSpace, FreeSpaceParams};
use super::polygon_decomposition::plan_polygon_decomposition;
use super::rrt_star::{plan_rrt_star, RrtStarParams};
use super::smoothing::{smooth_path, SmoothingParams};
use glam::DVec2;

/// Which global planner (§5.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Planner {
    /// Artificial potential field.
    Apf,
    /// Ryou's polygon decomposition.
    PolygonDecomposition,
    /// RRT*.
    RrtStar,
}

impl Planner {
    pub const ALL: [Planner; 3] = [Planner::Apf, Planner::PolygonDecomposition, Planner::RrtStar];

    /// Short name (the CLI's `--controller` value).
    pub fn as_str(self) -> &'static str {
        match self {
            Planner::Apf => "apf",
            Planner::PolygonDecomposition => "ryou",
            Planner::RrtStar => "rrt",
        }
    }

    /// The planner a short name means (`apf`, `ryou`, `rrt`), if any.
    pub fn from_name(name: &str) -> Option<Planner> {
        Planner::ALL.into_iter().find(|p| p.as_str() == name)
    }
}

/// Every tunable of planning, one struct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerParams {
    pub free_space: FreeSpaceParams,
    pub apf: ApfParams,
    pub rrt_star: RrtStarParams,
    pub smoothing: SmoothingParams,
    /// Where the goal lies past the finish line, m (0.5: the run is complete
    /// at the line, and the path must cross it).
    pub goal_past_finish_m: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            free_space: FreeSpaceParams::default(),
            apf: ApfParams::default(),
            rrt_star: RrtStarParams::default(),
            smoothing: SmoothingParams::default(),
            goal_past_finish_m: 0.5,
        }
    }
}

/// A plan: the planner's own polyline and the smoothed one to follow.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedPath {
    pub raw: Vec<DVec2>,
    pub smoothed: Vec<DVec2>,
}

/// The goal: the middle of the widest free stretch across the map at
/// `goal_past_finish_m` past the finish line (or on it, if the free space
/// ends sooner).
pub fn goal_point(free: &FreeSpace, goal_past_finish_m: f64) -> Result<DVec2, PlanError> {
    let (lo, hi) = free.bounds();
    for x in [free.finish_x_m() + goal_past_finish_m, free.finish_x_m()] {
        let step = 0.01;
        let n = ((hi.y - lo.y) / step).ceil() as usize + 1;
        let (mut best, mut run_start): (Option<(f64, f64)>, Option<f64>) = (None, None);
        for i in 0..=n {
            let y = lo.y + i as f64 * step;
            let free_here = i < n && free.contains(DVec2::new(x, y));
            match (free_here, run_start) {
                (true, None) => run_start = Some(y),
                (false, Some(y0)) => {
                    let y1 = y - step;
                    if best.is_none_or(|(a, b)| y1 - y0 > b - a) {
                        best = Some((y0, y1));
                    }
                    run_start = None;
                }
                _ => {}
            }
        }
        if let Some((y0, y1)) = best {
            return Ok(DVec2::new(x, 0.5 * (y0 + y1)));
        }
    }
    Err(PlanError::GoalNotFree { finish_x_m: free.finish_x_m() })
}

/// Plans on `free` with `planner` and smooths the result; a free space
/// beyond the planner's size bound ([`Planner::budget`]) is refused first.
pub fn plan(planner: Planner, free: &FreeSpace, params: &PlannerParams) -> Result<PlannedPath, PlanError> {
    check_free_space(planner, free)?;
    let goal = goal_point(free, params.goal_past_finish_m)?;
    let raw = match planner {
        Planner::Apf => plan_apf(free, goal, &params.apf)?,
        Planner::PolygonDecomposition => plan_polygon_decomposition(free, goal)?,
        Planner::RrtStar => plan_rrt_star(free, goal, &params.rrt_star)?,
    };
    let smoothed = smooth_path(free, &raw, &params.smoothing);
    Ok(PlannedPath { raw, smoothed })
}

/// Builds the free space of `terrain` and plans on it; a terrain beyond the
/// planner's size bound is refused before its free space is built.
pub fn plan_on_terrain(
    planner: Planner,
    terrain: &crate::terrain::Terrain,
    params: &PlannerParams,
) -> Result<(FreeSpace, PlannedPath), PlanError> {
    check_terrain(planner, terrain)?;
    let free = FreeSpace::from_terrain(terrain, &params.free_space)?;
    let path = plan(planner, &free, params)?;
    Ok((free, path))
}
