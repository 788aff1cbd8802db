//! Why a terrain was rejected: every variant names the field and the rule.

use thiserror::Error;

/// A terrain file or spec that cannot be used. Field paths follow the JSON
/// (`pieces[3].width_m`, `obstacles[0].polygon_m`), so the message points at
/// the line to fix.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TerrainError {
    #[error("{what} is {size}; the limit is {max}")]
    TooLarge { what: String, size: usize, max: usize },
    #[error("terrain JSON does not parse: {message}")]
    Parse { message: String },
    #[error("`version` is {found}; this build reads version {supported}")]
    UnsupportedVersion { found: String, supported: u32 },
    #[error("`{field}` is {value}, which is not a finite number")]
    NotFinite { field: String, value: f64 },
    #[error("`{field}` is {value}; it must be {rule}")]
    OutOfRange { field: String, value: f64, rule: String },
    #[error("`{field}` has {count} points; it must have {rule}")]
    PointCount { field: String, count: usize, rule: String },
    #[error("`{field}`: edges {edge_a} and {edge_b} cross or touch; an outline must be a simple polygon")]
    SelfIntersecting { field: String, edge_a: usize, edge_b: usize },
    #[error("`{field}`: {reason}")]
    Degenerate { field: String, reason: String },
    #[error("the start ({x_m} m, {y_m} m) is off the runway or inside an obstacle")]
    StartNotPassable { x_m: f64, y_m: f64 },
    #[error(
        "`finish_x_m` = {finish_x_m} m is unreachable: the runway that can be driven from the start \
         ends at x = {reached_x_m} m (a gap, an obstacle or the runway's end cuts it there)"
    )]
    FinishUnreachable { finish_x_m: f64, reached_x_m: f64 },
    #[error("`name` {name:?} is not a terrain name: {rule}")]
    BadName { name: String, rule: String },
    #[error("no built-in terrain is named `{name}`; the built-ins are {known}")]
    UnknownBuiltin { name: String, known: String },
}
