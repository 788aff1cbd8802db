//! Seeded procedural runways.

use super::model::Terrain;

pub fn generate(_seed: u64, _difficulty: f64) -> Terrain {
    super::builtins::builtin("straight").unwrap()
}
