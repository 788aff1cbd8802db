//! Small hand-made terrains for the unit tests.

use super::model::Terrain;
use serde_json::{json, Value};

/// A terrain JSON with the given pieces and obstacles, start at the origin
/// looking +x, finish at 10 m.
pub fn spec_json(pieces: Value, obstacles: Value) -> Value {
    json!({
        "version": 1,
        "name": "test",
        "pieces": pieces,
        "obstacles": obstacles,
        "start": { "x_m": 0.0, "y_m": 0.0 },
        "finish_x_m": 10.0,
        "time_limit_s": 5.0
    })
}

pub fn build(v: &Value) -> Terrain {
    Terrain::from_json(&v.to_string()).unwrap_or_else(|e| panic!("test terrain rejected: {e}"))
}

/// A 1 m road at z = 3 m along x from −3 m to 20 m.
pub fn straight_road() -> Value {
    json!([{ "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] }])
}

/// A 6 m wide platform at z = 3 m from x = −1 m to 12 m.
pub fn wide_platform() -> Value {
    json!([{ "kind": "platform", "z_m": 3.0, "polygon_m": [[-1.0, -3.0], [12.0, -3.0], [12.0, 3.0], [-1.0, 3.0]] }])
}

/// An axis-aligned box obstacle.
pub fn block(x0: f64, x1: f64, y0: f64, y1: f64, height_m: f64, occludes: bool) -> Value {
    json!({ "polygon_m": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]], "height_m": height_m, "occludes": occludes })
}
