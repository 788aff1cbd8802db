//! The paper's terrains (§4.2, §5.1, §5.2), embedded in the binary.
//!
//! The figures (7, 9, 10) are not in our copy of the paper, so each layout
//! is reconstructed from the text; every file's `notes` says how.

use super::error::TerrainError;
use super::model::Terrain;

/// Names accepted by [`builtin`], in the order the paper introduces them.
pub const BUILTIN_NAMES: [&str; 6] = ["training", "straight", "test1", "test2", "test3", "test4"];

const SOURCES: [(&str, &str); 6] = [
    ("training", include_str!("builtins/training.json")),
    ("straight", include_str!("builtins/straight.json")),
    ("test1", include_str!("builtins/test1.json")),
    ("test2", include_str!("builtins/test2.json")),
    ("test3", include_str!("builtins/test3.json")),
    ("test4", include_str!("builtins/test4.json")),
];

/// The JSON text of a built-in terrain.
pub fn builtin_json(name: &str) -> Option<&'static str> {
    SOURCES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// A built-in terrain by name (see [`BUILTIN_NAMES`]).
pub fn builtin(name: &str) -> Result<Terrain, TerrainError> {
    let text = builtin_json(name)
        .ok_or_else(|| TerrainError::UnknownBuiltin { name: name.to_string(), known: BUILTIN_NAMES.join(", ") })?;
    Terrain::from_json(text)
}
