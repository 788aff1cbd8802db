//! Why a planner gave no path. Not finding one is a result (Table 2 has
//! rows where the classical methods fail), so it is a value, never a panic.

use glam::DVec2;
use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// Eroding the runway by the margins left nothing to drive on.
    #[error("no free space is left once the runway is eroded by {margin_m} m")]
    NoFreeSpace { margin_m: f64 },
    /// The start is not in the free space (too near an edge or obstacle).
    #[error("the start ({x_m:.2}, {y_m:.2}) is not in the free space (within the margin of an edge or obstacle)")]
    StartNotFree { x_m: f64, y_m: f64 },
    /// No free space reaches the finish line.
    #[error("no free space reaches the finish line x = {finish_x_m} m")]
    GoalNotFree { finish_x_m: f64 },
    /// The polygon graph has no chain of polygons from start to finish
    /// (e.g. a gap narrower than twice the margin cuts it).
    #[error("the free space is cut between the start and the finish (no polygon sequence joins them)")]
    Disconnected,
    /// APF: the descent stalled where attraction and repulsion balance.
    /// `partial` is the path up to there (the robot can still drive it).
    #[error("the potential field has a local minimum at ({:.2}, {:.2}) after {} points", at.x, at.y, partial.len())]
    LocalMinimum { at: DVec2, partial: Vec<DVec2> },
    /// RRT*: the tree did not reach the finish within its sample budget.
    #[error("RRT* did not reach the finish in {iterations} iterations ({nodes} nodes, furthest x = {best_x_m:.2} m)")]
    NotReached { iterations: usize, nodes: usize, best_x_m: f64, partial: Vec<DVec2> },
    /// A parameter out of its range.
    #[error("bad planner parameter `{field}` = {value}: {rule}")]
    BadParam { field: &'static str, value: f64, rule: &'static str },
    /// The map is beyond this planner's size bound ([`super::budget`]):
    /// refused before any planning, so no planner runs unbounded. Not a
    /// planner failure: the terrain is too large for this planner.
    #[error(
        "terrain too large for the `{planner}` planner: {}, over its bound of {} (docs/limits.md, \"Planners\")",
        bound.describe(*value),
        bound.describe_limit(*limit)
    )]
    TooLarge { planner: &'static str, bound: SizeBound, value: f64, limit: f64 },
}

/// Which size bound a [`PlanError::TooLarge`] names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SizeBound {
    /// Vertices of the runway outlines and obstacle footprints.
    TerrainVertices,
    /// Vertices of the free space's boundary.
    FreeSpaceVertices,
    /// Longest side of the box around the runway, m.
    ExtentM,
}

impl SizeBound {
    /// `value` in words: "79560 runway and obstacle outline vertices".
    pub fn describe(self, value: f64) -> String {
        match self {
            SizeBound::TerrainVertices => format!("{value} runway and obstacle outline vertices"),
            SizeBound::FreeSpaceVertices => format!("{value} free-space boundary vertices"),
            SizeBound::ExtentM => format!("{value:.1} m across (the longest side of its box)"),
        }
    }

    /// The bound in words: "8000 vertices", "1000 m".
    pub fn describe_limit(self, limit: f64) -> String {
        match self {
            SizeBound::TerrainVertices | SizeBound::FreeSpaceVertices => format!("{limit} vertices"),
            SizeBound::ExtentM => format!("{limit} m"),
        }
    }
}

impl PlanError {
    /// Whether the terrain was refused as too large for the planner (a size
    /// bound, not a failure of the planner on it).
    pub fn is_too_large(&self) -> bool {
        matches!(self, PlanError::TooLarge { .. })
    }

    /// The part of a path a failed planner got (APF's descent, RRT*'s
    /// branch toward the furthest node), empty when there is none.
    pub fn partial_path(&self) -> &[DVec2] {
        match self {
            PlanError::LocalMinimum { partial, .. } | PlanError::NotReached { partial, .. } => partial,
            _ => &[],
        }
    }
}
