//! The terrain file format (JSON, `"version": 1`): what a person writes.
//!
//! Map frame: x along the runway (forward), y to the left, z up, metres,
//! origin at the runway start. Elevations are heights above the canyon
//! floor's datum (`ground_z_m` is the floor itself, normally 0).
//!
//! The runway is the union of its pieces; where pieces overlap the higher
//! surface is the one driven on. Anything off the runway is a fall into the
//! canyon. Obstacles are prisms rising from the canyon floor to
//! `height_m` above the runway surface they stand on.
//!
//! [`TerrainSpec`] is plain data; [`crate::terrain::Terrain`] is a checked
//! spec with the indexes the per-step queries use.

use super::reward::RewardSpec;
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// The file format version this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// A terrain as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// Format version; must be [`FORMAT_VERSION`].
    pub version: u32,
    /// Short name (`training`, `test1`, …).
    pub name: String,
    /// How the terrain was made: for the paper's terrains, how the layout
    /// was reconstructed from the text (the figures are not available).
    #[serde(default)]
    pub notes: String,
    /// Elevation of the canyon floor (m). Falling off the runway lands here.
    #[serde(default)]
    pub ground_z_m: f64,
    /// Runway pieces; their union is the drivable surface.
    pub pieces: Vec<PieceSpec>,
    /// Obstacles standing on (or beside) the runway.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Where and how the robot starts.
    pub start: StartPose,
    /// Finish line: the run is complete once x ≥ `finish_x_m`.
    pub finish_x_m: f64,
    /// Episode time limit (s): the paper's Table A1 duration for its terrains.
    pub time_limit_s: f64,
    /// C1 progress reward steps (§4.3). Missing: the paper's training steps
    /// scaled to this terrain's length ([`RewardSpec::scaled_to`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward: Option<RewardSpec>,
}

/// One piece of runway.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PieceSpec {
    Road(RoadSpec),
    Platform(PlatformSpec),
}

/// A road: a centre-line polyline swept at a constant width.
///
/// Each segment between consecutive points is a straight stretch whose
/// surface elevation varies linearly from one point's z to the next (a
/// constant grade: 10 % is 5.7°, 20 % is 11.3°). Joints are mitred, so a
/// bend leaves neither a gap nor an overlap at its outer edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Centre-line points `[x_m, y_m, z_m]`, z the surface elevation on the
    /// centre-line there. At least two.
    pub centerline_m: Vec<DVec3>,
    /// Full width (m).
    pub width_m: f64,
    /// Cross slope (deg); positive: the surface rises to the left of the
    /// direction of travel (first point to last). The centre-line keeps its z.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bank_deg: f64,
}

/// A platform: a flat (or uniformly tilted) simple polygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// Outline `[x_m, y_m]`, either winding, not closed (the last vertex
    /// joins the first), simple (no edge crosses another). Convex or not.
    pub polygon_m: Vec<DVec2>,
    /// Surface elevation at the mean of the outline's vertices (m).
    pub z_m: f64,
    /// Slope along +x (deg), positive rising toward +x.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub grade_deg: f64,
    /// Slope along +y (deg), positive rising toward +y (the left).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bank_deg: f64,
}

/// An obstacle: a vertical prism over a simple polygon.
///
/// It rises from the canyon floor to `height_m` above the base elevation:
/// the highest runway surface under its outline (sampled at its vertices and
/// their mean), or the floor where no runway lies under it. So `height_m` is
/// what a person standing on the runway would call its height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Footprint `[x_m, y_m]`, simple polygon, either winding.
    pub polygon_m: Vec<DVec2>,
    /// Height above its base elevation (m).
    pub height_m: f64,
    /// Whether it blocks the sensor's line of sight (§5.2, Fig. 11). When it
    /// does, a cell is hidden if the sight line from the sensor to the cell's
    /// surface point passes through the footprint below the top. The paper
    /// marks only some obstacles (red) as blocking sight, hence the flag.
    #[serde(default = "default_true")]
    pub occludes: bool,
}

/// The robot's starting pose on the runway.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    pub x_m: f64,
    pub y_m: f64,
    /// Heading from +x, counter-clockwise (to the left) positive.
    #[serde(default)]
    pub yaw_deg: f64,
}

fn default_true() -> bool {
    true
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
