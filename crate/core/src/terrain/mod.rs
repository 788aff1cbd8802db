//! Terrain: the runway format, built-in terrains, generator, occlusion sensor.

pub mod builtins;
mod compile;
pub mod edit;
pub mod error;
pub mod families;
pub mod feature;
pub mod generator;
pub mod geometry;
mod grid_index;
pub mod limits;
mod model;
mod parts;
mod reach;
pub mod reward;
pub mod sensor;
pub mod spec;
pub mod steps;
pub mod surface;
#[cfg(test)]
pub(crate) mod test_terrains;
mod validate;

pub use builtins::{builtin, BUILTIN_NAMES};
pub use error::TerrainError;
pub use families::{families, Family, FamilyParams};
pub use feature::{feature_at, FeatureKind, FeatureParams};
pub use generator::{generate, GENERATOR_VERSION};
pub use geometry::Aabb;
pub use limits::{TerrainLimits, TERRAIN_LIMITS};
pub use model::Terrain;
pub use reward::{RewardSpec, RewardStep};
pub use sensor::{sensor_to_ascii, SensorError, SensorParams, SensorPose, PAPER_GRID_CELLS, PAPER_GRID_SIDE};
pub use spec::{ObstacleSpec, PieceSpec, PlatformSpec, RoadSpec, StartPose, TerrainSpec, FORMAT_VERSION};
pub use steps::{height_steps, HeightStep};
pub use surface::Surface;
