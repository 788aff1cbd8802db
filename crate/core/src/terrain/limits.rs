//! Every bound the terrain loader and queries apply, in one place.
//!
//! The loader accepts untrusted files (`--terrain FILE`), so each input size
//! and value range has a limit here; the error names the limit it broke. The
//! geometric tolerance and the resolutions of the precomputed indexes live
//! here too, so no number in the terrain code goes unexplained.

/// Bounds on a terrain file and the resolutions of the checks run on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainLimits {
    /// Largest accepted JSON text (bytes).
    pub max_json_bytes: usize,
    /// Most runway pieces in one terrain.
    pub max_pieces: usize,
    /// Most obstacles in one terrain.
    pub max_obstacles: usize,
    /// Most vertices in one polygon, or points in one road centre-line.
    pub max_vertices: usize,
    /// Most vertices and centre-line points over the whole terrain (bounds
    /// the O(n²) simplicity checks and the index build).
    pub max_total_vertices: usize,
    /// Largest |x| or |y| of any point (m).
    pub max_abs_coord_m: f64,
    /// Largest |z| of any elevation, the ground included (m).
    pub max_abs_z_m: f64,
    /// Narrowest road (m). Below this the 0.1 m reachability grid cannot
    /// represent it.
    pub min_width_m: f64,
    /// Widest road (m).
    pub max_width_m: f64,
    /// Steepest grade or bank of any surface (deg).
    pub max_slope_deg: f64,
    /// Sharpest heading change at a road centre-line joint (deg). Mitred
    /// joints grow as 1/cos(turn/2); 90° keeps them within 1.42 × width.
    pub max_turn_deg: f64,
    /// Shortest polygon edge or centre-line segment (m).
    pub min_edge_m: f64,
    /// Tallest obstacle (m).
    pub max_obstacle_height_m: f64,
    /// Longest episode time limit (s).
    pub max_time_limit_s: f64,
    /// Most C1 reward steps.
    pub max_reward_steps: usize,
    /// Largest |C1| of a reward step (an episode's return must stay a
    /// finite number: 1e308 per step overflows to infinity).
    pub max_abs_reward: f64,
    /// Most characters in a terrain's name (it names files: plots, exports).
    pub max_name_chars: usize,
    /// Cell size of the reachability flood fill (m). At 0.1 m a 0.4 m gap
    /// holds at least three cell centres, so the paper's slit stays open.
    pub reach_cell_m: f64,
    /// Points checked on the segment between two neighbouring cells'
    /// centres before the fill steps across: gaps wider than
    /// `reach_cell_m / (samples + 1)` (0.025 m) are seen.
    pub reach_edge_samples: usize,
    /// Most cells the reachability grid may have (its bounding box over
    /// `reach_cell_m²`); bounds memory and time of validation.
    pub max_reach_cells: usize,
    /// Target cell size of the spatial index the queries use (m). About two
    /// road widths: a query point meets one or two pieces.
    pub index_cell_m: f64,
    /// Most cells in the spatial index; past it the cells grow.
    pub max_index_cells: usize,
    /// Spacing of the points along every runway outline at which
    /// [`super::steps::height_steps`] compares the surface on either side
    /// (m): a step shorter than this along the outline may go unreported.
    pub step_sample_m: f64,
    /// Most such points on a terrain (the spacing grows past it).
    pub max_step_samples: usize,
    /// How far either side of an outline those points probe (m): small
    /// enough that a 45° slope adds only 2 mm to the step.
    pub step_probe_m: f64,
    /// Points this close to an outline count as on it (m): outlines are
    /// closed sets, so a point exactly on a road edge is on the road, and a
    /// point exactly on an obstacle edge is inside the obstacle.
    pub boundary_tolerance_m: f64,
}

/// The limits every loader and query uses.
pub const TERRAIN_LIMITS: TerrainLimits = TerrainLimits {
    max_json_bytes: 1_000_000,
    max_pieces: 1000,
    max_obstacles: 1000,
    max_vertices: 256,
    max_total_vertices: 20_000,
    max_abs_coord_m: 10_000.0,
    max_abs_z_m: 1_000.0,
    min_width_m: 0.2,
    max_width_m: 50.0,
    max_slope_deg: 45.0,
    max_turn_deg: 90.0,
    min_edge_m: 1e-3,
    max_obstacle_height_m: 100.0,
    max_time_limit_s: 3600.0,
    max_reward_steps: 64,
    max_abs_reward: 1e6,
    max_name_chars: 64,
    reach_cell_m: 0.1,
    reach_edge_samples: 3,
    max_reach_cells: 10_000_000,
    index_cell_m: 2.0,
    max_index_cells: 65_536,
    step_sample_m: 0.05,
    max_step_samples: 400_000,
    step_probe_m: 1e-3,
    boundary_tolerance_m: 1e-9,
};

impl Default for TerrainLimits {
    fn default() -> Self {
        TERRAIN_LIMITS
    }
}
