//! What a planner may be given: bounds on the map's size, checked before
//! any planning work, so that every planner ends in bounded time on every
//! valid terrain (issue 38; `docs/limits.md`, "Planners").
//!
//! The bounds are sizes, not a clock: a refusal is the same on every
//! machine and in the browser, where core has no clock. The cost of each
//! planner grows with the free space's boundary vertices V (every
//! free-space point test walks the boundary of the polygon it falls in) and
//! with the map's extent (the goal scan, the path's length and so the
//! smoothing's points, RRT*'s sampling box, APF's step budget): Ryou's
//! method tests the centroid of each of its ~V triangles (V² work), RRT*
//! tests up to 63 000 samples and their edges, the smoothing tests each of
//! its points 60 times. Unbounded, a 577 m free space of 4109 vertices took
//! Ryou 1.1 s and RRT* 1.4 s, and a 988 m one of 3598 vertices APF 1.7 s
//! (release, one loaded core), the 9 km runway of issue 38 minutes. At the
//! bounds below (2000 vertices, 1000 m) a 990 m runway of 1626 vertices
//! takes each planner 0.6–0.8 s; they are 4.4×, 6.9× and 45× the largest
//! runway the project uses (456 free-space vertices, 145 m, 176 outline
//! vertices). RRT*'s time on a small map is bounded by its iteration count
//! ([`super::RrtStarParams::max_iterations`]), APF's by its step budget.

use super::error::{PlanError, SizeBound};
use super::free_space::FreeSpace;
use super::planner::Planner;
use crate::terrain::Terrain;

/// The bounds of one planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanBudget {
    /// Vertices of the runway outlines and obstacle footprints: the input of
    /// `geo`'s union, buffering and difference (checked before them).
    pub max_terrain_vertices: usize,
    /// Vertices of the free space's boundary, every ring of every polygon.
    pub max_free_space_vertices: usize,
    /// Longest side of the box around the runway (and its free space), m.
    pub max_extent_m: f64,
}

/// The bounds of every planner: the same sizes for all three (measured in
/// `docs/limits.md`, "Planners": each ends within about a second at them).
pub const PLAN_BUDGET: PlanBudget =
    PlanBudget { max_terrain_vertices: 8_000, max_free_space_vertices: 2_000, max_extent_m: 1_000.0 };

impl Planner {
    /// This planner's bounds on the map's size.
    pub fn budget(self) -> PlanBudget {
        match self {
            Planner::Apf | Planner::PolygonDecomposition | Planner::RrtStar => PLAN_BUDGET,
        }
    }
}

fn refuse(planner: Planner, bound: SizeBound, value: f64, limit: f64) -> Result<(), PlanError> {
    if value > limit {
        Err(PlanError::TooLarge { planner: planner.as_str(), bound, value, limit })
    } else {
        Ok(())
    }
}

/// Refuses `terrain` for `planner` before its free space is built: too many
/// outline vertices for the polygon operations, or too long.
pub fn check_terrain(planner: Planner, terrain: &Terrain) -> Result<(), PlanError> {
    let budget = planner.budget();
    let obstacles = terrain.spec().obstacles.iter().map(|o| o.polygon_m.len());
    let vertices = terrain.runway_parts().map(|(_, p)| p.len()).chain(obstacles).sum::<usize>();
    refuse(planner, SizeBound::TerrainVertices, vertices as f64, budget.max_terrain_vertices as f64)?;
    let (mut lo, mut hi) = (glam::DVec2::splat(f64::INFINITY), glam::DVec2::splat(f64::NEG_INFINITY));
    for (_, part) in terrain.runway_parts() {
        for p in part {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    let extent = (hi - lo).max_element();
    refuse(planner, SizeBound::ExtentM, if extent.is_finite() { extent } else { 0.0 }, budget.max_extent_m)
}

/// Refuses `free` for `planner`: too many boundary vertices, or too long.
pub fn check_free_space(planner: Planner, free: &FreeSpace) -> Result<(), PlanError> {
    let budget = planner.budget();
    refuse(planner, SizeBound::FreeSpaceVertices, free.vertex_count() as f64, budget.max_free_space_vertices as f64)?;
    let (lo, hi) = free.bounds();
    refuse(planner, SizeBound::ExtentM, (hi - lo).max_element(), budget.max_extent_m)
}
