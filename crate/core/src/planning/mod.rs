//! Global path planners for the classical baselines of §5.3 (Table 2).
//!
//! They plan once, on the whole known map (test 2 without its occlusion, as
//! the paper does), from the start to the finish line; the path is then
//! followed by pure pursuit and the lean PID ([`crate::control`]). All three
//! share one free-space representation ([`FreeSpace`]: the runway eroded by
//! the wheel's margin, minus the obstacles grown by the body's) and one
//! smoothing step ([`smooth_path`]). No I/O, no clocks: the same code runs
//! natively, in tests and in the browser.
//!
//! [`plan`], [`plan_on_terrain`] and [`plan_baseline`] first check the map
//! against the planner's size bound ([`budget`], [`PLAN_BUDGET`]) and refuse
//! a larger one with [`PlanError::TooLarge`]; the planners' own functions
//! (`plan_apf`, …) do not, and are for maps already checked.

pub mod apf;
pub mod baseline;
pub mod budget;
pub mod error;
pub mod free_space;
pub mod lane;
pub mod planner;
pub mod polygon_decomposition;
pub mod rrt_star;
pub mod smoothing;

pub use apf::{plan_apf, ApfParams};
pub use baseline::{baseline_controller, paper_k_rid, plan_baseline, BaselinePlan, BASELINE_LOOKAHEAD_M, RUN_OUT_M};
pub use budget::{check_free_space, check_terrain, PlanBudget, PLAN_BUDGET};
pub use error::{PlanError, SizeBound};
pub use free_space::{FreeSpace, FreeSpaceParams};
pub use lane::{narrow_lane, NarrowLane};
pub use planner::{goal_point, plan, plan_on_terrain, PlannedPath, Planner, PlannerParams};
pub use polygon_decomposition::{plan_polygon_decomposition, Decomposition};
pub use rrt_star::{plan_rrt_star, RrtStarParams};
pub use smoothing::{smooth_path, SmoothingParams};

#[cfg(test)]
mod tests;
