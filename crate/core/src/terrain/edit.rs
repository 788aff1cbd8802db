//! Terrain edits from the page, applied to a copy of the [`TerrainSpec`]
//! and then re-validated by [`Terrain::from_spec`]: an edit either gives a
//! valid terrain or the validation message, never a half-edited terrain.

use crate::terrain::{ObstacleSpec, PieceSpec, PlatformSpec, RoadSpec, Terrain, TerrainSpec};
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// What an edit acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ItemKind {
    Piece,
    Obstacle,
    /// The terrain as a whole (finish line, time limit, start).
    Terrain,
}

/// One edit, as the page sends it (JSON, `op` names the variant).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "op", rename_all = "snake_case")]
pub enum Edit {
    /// Shift a piece or obstacle by (dx, dy), m.
    Move {
        kind: ItemKind,
        index: usize,
        dx_m: f64,
        dy_m: f64,
    },
    /// Set one field (see [`describe`] for the fields of each item).
    Set {
        kind: ItemKind,
        index: usize,
        field: String,
        value: f64,
    },
    /// A straight road continuing the last road, 10 m long.
    AddRoad,
    /// A 4 m × 2 m platform centred at (x, y).
    AddPlatform {
        x_m: f64,
        y_m: f64,
    },
    /// A 0.4 m × 0.4 m obstacle, 1 m high, centred at (x, y).
    AddObstacle {
        x_m: f64,
        y_m: f64,
        occludes: bool,
    },
    Delete {
        kind: ItemKind,
        index: usize,
    },
}

/// One editable field: its name (what [`Edit::Set`] and [`describe`]
/// use), what a person reads, and its unit. The page's editor labels its
/// inputs from this table, so a field and its unit are written once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct EditField {
    pub name: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
}

/// Every field [`describe`] shows and [`Edit::Set`] takes. A field whose
/// unit is empty is a yes/no ([`describe`] gives a boolean; [`Edit::Set`]
/// takes 1 or 0).
pub const EDIT_FIELDS: [EditField; 15] = [
    EditField { name: "x_m", label: "x (centre)", unit: "m" },
    EditField { name: "y_m", label: "y (centre)", unit: "m" },
    EditField { name: "width_m", label: "width", unit: "m" },
    EditField { name: "length_m", label: "length", unit: "m" },
    EditField { name: "z_m", label: "height z", unit: "m" },
    EditField { name: "grade_pct", label: "slope", unit: "%" },
    EditField { name: "grade_deg", label: "slope along x", unit: "°" },
    EditField { name: "bank_deg", label: "bank", unit: "°" },
    EditField { name: "height_m", label: "obstacle height", unit: "m" },
    EditField { name: "occludes", label: "blocks sight", unit: "" },
    EditField { name: "finish_x_m", label: "finish line x", unit: "m" },
    EditField { name: "time_limit_s", label: "time limit", unit: "s" },
    EditField { name: "start_x_m", label: "start x", unit: "m" },
    EditField { name: "start_y_m", label: "start y", unit: "m" },
    EditField { name: "start_yaw_deg", label: "start heading", unit: "°" },
];

fn err(msg: impl Into<String>) -> String {
    msg.into()
}

fn road_length(r: &RoadSpec) -> f64 {
    r.centerline_m.windows(2).map(|w| (w[1] - w[0]).truncate().length()).sum()
}

fn centroid(poly: &[DVec2]) -> DVec2 {
    poly.iter().fold(DVec2::ZERO, |a, p| a + *p) / poly.len().max(1) as f64
}

fn extent(poly: &[DVec2]) -> (DVec2, DVec2) {
    poly.iter()
        .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

/// Scales `poly` about its centroid along x (`axis` 0) or y (1) so its
/// extent there becomes `size`.
fn resize(poly: &mut [DVec2], axis: usize, size: f64, field: &str) -> Result<(), String> {
    if !(size.is_finite() && size > 0.0) {
        return Err(err(format!("`{field}` must be a positive number of metres, not {size}")));
    }
    let (lo, hi) = extent(poly);
    let now = (hi - lo)[axis];
    if now <= 0.0 {
        return Err(err(format!("`{field}`: the outline has no extent to scale")));
    }
    let c = centroid(poly)[axis];
    for p in poly.iter_mut() {
        p[axis] = c + (p[axis] - c) * size / now;
    }
    Ok(())
}

fn finite(field: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(err(format!("`{field}` must be a finite number, not {v}")))
    }
}

/// Applies `edit` to a copy of `terrain`'s spec and validates the result.
pub fn apply(terrain: &Terrain, edit: &Edit) -> Result<Terrain, String> {
    let mut spec: TerrainSpec = terrain.spec().clone();
    let n_pieces = spec.pieces.len();
    let n_obstacles = spec.obstacles.len();
    let check = |kind: ItemKind, index: usize| -> Result<(), String> {
        match kind {
            ItemKind::Piece if index >= n_pieces => {
                Err(err(format!("there is no piece {index} (the terrain has {n_pieces})")))
            }
            ItemKind::Obstacle if index >= n_obstacles => {
                Err(err(format!("there is no obstacle {index} (the terrain has {n_obstacles})")))
            }
            _ => Ok(()),
        }
    };
    match edit {
        Edit::Move { kind, index, dx_m, dy_m } => {
            check(*kind, *index)?;
            let d = DVec2::new(finite("dx_m", *dx_m)?, finite("dy_m", *dy_m)?);
            match kind {
                ItemKind::Piece => shift_piece(&mut spec.pieces[*index], d),
                ItemKind::Obstacle => spec.obstacles[*index].polygon_m.iter_mut().for_each(|v| *v += d),
                ItemKind::Terrain => {
                    spec.start.x_m += d.x;
                    spec.start.y_m += d.y;
                }
            }
        }
        Edit::Set { kind, index, field, value } => {
            check(*kind, *index)?;
            let value = finite(field, *value)?;
            set_field(&mut spec, *kind, *index, field, value)?;
        }
        Edit::AddRoad => {
            let last = spec.pieces.iter().rev().find_map(|p| match p {
                PieceSpec::Road(r) => Some(r.clone()),
                _ => None,
            });
            let (end, dir, width, z) = match &last {
                Some(r) => {
                    let n = r.centerline_m.len();
                    let (a, b) = (r.centerline_m[n - 2], r.centerline_m[n - 1]);
                    ((b).truncate(), (b - a).truncate().normalize_or(DVec2::X), r.width_m, b.z)
                }
                None => {
                    let b = terrain.bounds();
                    (DVec2::new(b.max.x, 0.5 * (b.min.y + b.max.y)), DVec2::X, 1.5, terrain.max_surface_z_m())
                }
            };
            let far = end + dir * 10.0;
            spec.pieces.push(PieceSpec::Road(RoadSpec {
                centerline_m: vec![DVec3::new(end.x, end.y, z), DVec3::new(far.x, far.y, z)],
                width_m: width,
                bank_deg: 0.0,
            }));
        }
        Edit::AddPlatform { x_m, y_m } => {
            let c = DVec2::new(finite("x_m", *x_m)?, finite("y_m", *y_m)?);
            let z = terrain.surface_at(c.x, c.y).map_or(terrain.max_surface_z_m(), |s| s.z_m);
            let h = DVec2::new(2.0, 1.0);
            spec.pieces.push(PieceSpec::Platform(PlatformSpec {
                polygon_m: vec![c - h, c + DVec2::new(h.x, -h.y), c + h, c + DVec2::new(-h.x, h.y)],
                z_m: z,
                grade_deg: 0.0,
                bank_deg: 0.0,
            }));
        }
        Edit::AddObstacle { x_m, y_m, occludes } => {
            let c = DVec2::new(finite("x_m", *x_m)?, finite("y_m", *y_m)?);
            let h = 0.2;
            spec.obstacles.push(ObstacleSpec {
                polygon_m: vec![
                    c + DVec2::new(-h, -h),
                    c + DVec2::new(h, -h),
                    c + DVec2::new(h, h),
                    c + DVec2::new(-h, h),
                ],
                height_m: 1.0,
                occludes: *occludes,
            });
        }
        Edit::Delete { kind, index } => {
            check(*kind, *index)?;
            match kind {
                ItemKind::Piece => {
                    if n_pieces == 1 {
                        return Err(err("the last piece of runway cannot be deleted"));
                    }
                    spec.pieces.remove(*index);
                }
                ItemKind::Obstacle => {
                    spec.obstacles.remove(*index);
                }
                ItemKind::Terrain => return Err(err("the terrain itself cannot be deleted")),
            }
        }
    }
    // An edited built-in is no longer that built-in: it says so in its name
    // (what Export names the file, what Table 2's gains key on).
    if crate::terrain::BUILTIN_NAMES.contains(&spec.name.as_str()) {
        spec.name = format!("{}-edited", spec.name);
    }
    Terrain::from_spec(spec).map_err(|e| e.to_string())
}

/// The centre of an item's box (what [`describe`] gives as `x_m`, `y_m`).
fn piece_centre(p: &PieceSpec) -> DVec2 {
    match p {
        PieceSpec::Road(r) => {
            let flat: Vec<DVec2> = r.centerline_m.iter().map(|p| p.truncate()).collect();
            let (lo, hi) = extent(&flat);
            (lo + hi) * 0.5
        }
        PieceSpec::Platform(p) => {
            let (lo, hi) = extent(&p.polygon_m);
            (lo + hi) * 0.5
        }
    }
}

fn box_centre(poly: &[DVec2]) -> DVec2 {
    let (lo, hi) = extent(poly);
    (lo + hi) * 0.5
}

/// Moves a piece by `d` (every point of its outline or centre line).
fn shift_piece(p: &mut PieceSpec, d: DVec2) {
    match p {
        PieceSpec::Road(r) => r.centerline_m.iter_mut().for_each(|p| *p += d.extend(0.0)),
        PieceSpec::Platform(p) => p.polygon_m.iter_mut().for_each(|v| *v += d),
    }
}

/// The shift that puts a box centred at `centre` at `value` along `axis`.
fn to_centre(centre: DVec2, axis: usize, value: f64) -> DVec2 {
    let mut d = DVec2::ZERO;
    d[axis] = value - centre[axis];
    d
}

fn set_field(spec: &mut TerrainSpec, kind: ItemKind, index: usize, field: &str, value: f64) -> Result<(), String> {
    let unknown = |allowed: &str| Err(err(format!("unknown field `{field}`; this item has {allowed}")));
    let axis = match field {
        "x_m" => Some(0),
        "y_m" => Some(1),
        _ => None,
    };
    if let Some(axis) = axis {
        match kind {
            ItemKind::Piece => {
                let d = to_centre(piece_centre(&spec.pieces[index]), axis, value);
                shift_piece(&mut spec.pieces[index], d);
            }
            ItemKind::Obstacle => {
                let o = &mut spec.obstacles[index];
                let d = to_centre(box_centre(&o.polygon_m), axis, value);
                o.polygon_m.iter_mut().for_each(|v| *v += d);
            }
            ItemKind::Terrain => return unknown("finish_x_m, time_limit_s, start_x_m, start_y_m, start_yaw_deg"),
        }
        return Ok(());
    }
    match kind {
        ItemKind::Terrain => match field {
            "finish_x_m" => spec.finish_x_m = value,
            "time_limit_s" => spec.time_limit_s = value,
            "start_x_m" => spec.start.x_m = value,
            "start_y_m" => spec.start.y_m = value,
            "start_yaw_deg" => spec.start.yaw_deg = value,
            _ => return unknown("finish_x_m, time_limit_s, start_x_m, start_y_m, start_yaw_deg"),
        },
        ItemKind::Obstacle => {
            let o = &mut spec.obstacles[index];
            match field {
                "height_m" => o.height_m = value,
                "occludes" => o.occludes = value != 0.0,
                "length_m" => resize(&mut o.polygon_m, 0, value, field)?,
                "width_m" => resize(&mut o.polygon_m, 1, value, field)?,
                _ => return unknown("x_m, y_m, length_m, width_m, height_m, occludes"),
            }
        }
        ItemKind::Piece => match &mut spec.pieces[index] {
            PieceSpec::Road(r) => match field {
                "width_m" => r.width_m = value,
                "bank_deg" => r.bank_deg = value,
                "z_m" => {
                    let dz = value - r.centerline_m[0].z;
                    r.centerline_m.iter_mut().for_each(|p| p.z += dz);
                }
                "length_m" => {
                    let now = road_length(r);
                    if value.is_nan() || value <= 0.0 || now <= 0.0 {
                        return Err(err(format!("`length_m` must be a positive number of metres, not {value}")));
                    }
                    let k = value / now;
                    let p0 = r.centerline_m[0];
                    r.centerline_m.iter_mut().for_each(|p| *p = p0 + (*p - p0) * k);
                }
                "grade_pct" => {
                    let z0 = r.centerline_m[0].z;
                    let mut s = 0.0;
                    let pts = r.centerline_m.clone();
                    for (i, p) in r.centerline_m.iter_mut().enumerate().skip(1) {
                        s += (pts[i] - pts[i - 1]).truncate().length();
                        p.z = z0 + value / 100.0 * s;
                    }
                }
                _ => return unknown("x_m, y_m, width_m, length_m, z_m, grade_pct, bank_deg"),
            },
            PieceSpec::Platform(p) => match field {
                "z_m" => p.z_m = value,
                "grade_deg" => p.grade_deg = value,
                "bank_deg" => p.bank_deg = value,
                "length_m" => resize(&mut p.polygon_m, 0, value, field)?,
                "width_m" => resize(&mut p.polygon_m, 1, value, field)?,
                _ => return unknown("x_m, y_m, length_m, width_m, z_m, grade_deg, bank_deg"),
            },
        },
    }
    Ok(())
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The editable fields of every item, for the page's editor (JSON).
pub fn describe(terrain: &Terrain) -> Value {
    let spec = terrain.spec();
    let pieces: Vec<Value> = spec
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| match p {
            PieceSpec::Road(r) => {
                let len = road_length(r);
                let (a, b) = (r.centerline_m[0], r.centerline_m[r.centerline_m.len() - 1]);
                let c = piece_centre(p);
                json!({"kind": "road", "index": i,
                    "fields": {"x_m": round3(c.x), "y_m": round3(c.y),
                               "width_m": round3(r.width_m), "length_m": round3(len), "z_m": round3(a.z),
                               "grade_pct": round3(if len > 0.0 { (b.z - a.z) / len * 100.0 } else { 0.0 }),
                               "bank_deg": round3(r.bank_deg)}})
            }
            PieceSpec::Platform(p) => {
                let (lo, hi) = extent(&p.polygon_m);
                let c = (lo + hi) * 0.5;
                json!({"kind": "platform", "index": i,
                    "fields": {"x_m": round3(c.x), "y_m": round3(c.y), "length_m": round3(hi.x - lo.x), "width_m": round3(hi.y - lo.y), "z_m": round3(p.z_m),
                               "grade_deg": round3(p.grade_deg), "bank_deg": round3(p.bank_deg)}})
            }
        })
        .collect();
    let obstacles: Vec<Value> = spec
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let (lo, hi) = extent(&o.polygon_m);
            let c = (lo + hi) * 0.5;
            json!({"kind": "obstacle", "index": i,
                "fields": {"x_m": round3(c.x), "y_m": round3(c.y),
                           "length_m": round3(hi.x - lo.x), "width_m": round3(hi.y - lo.y), "height_m": round3(o.height_m),
                           "occludes": o.occludes}})
        })
        .collect();
    json!({
        "name": spec.name,
        "pieces": pieces,
        "obstacles": obstacles,
        "terrain": {"finish_x_m": spec.finish_x_m, "time_limit_s": spec.time_limit_s,
                    "start_x_m": spec.start.x_m, "start_y_m": spec.start.y_m, "start_yaw_deg": spec.start.yaw_deg},
    })
}

/// The item under map point (x, y): an obstacle first, then the topmost piece.
pub fn pick(terrain: &Terrain, x_m: f64, y_m: f64) -> Option<(ItemKind, usize)> {
    if let Some(i) = terrain.obstacle_at(x_m, y_m) {
        return Some((ItemKind::Obstacle, i));
    }
    let p = DVec2::new(x_m, y_m);
    let mut hit = None;
    for (owner, part) in terrain.runway_parts() {
        let n = part.len();
        let sign: Vec<f64> = (0..n).map(|i| (part[(i + 1) % n] - part[i]).perp_dot(p - part[i])).collect();
        if sign.iter().all(|s| *s >= 0.0) || sign.iter().all(|s| *s <= 0.0) {
            hit = Some((ItemKind::Piece, owner));
        }
    }
    hit
}

/// [`pick`] with a reach: an obstacle whose outline passes within
/// `tolerance_m` of (x, y) is picked before the piece under the point, so a
/// 10 cm post is as easy to click as a road (the page passes a few
/// pixels' worth of metres). The nearest such obstacle wins.
pub fn pick_near(terrain: &Terrain, x_m: f64, y_m: f64, tolerance_m: f64) -> Option<(ItemKind, usize)> {
    if let Some(i) = terrain.obstacle_at(x_m, y_m) {
        return Some((ItemKind::Obstacle, i));
    }
    let p = DVec2::new(x_m, y_m);
    let tolerance_m = if tolerance_m.is_finite() { tolerance_m.max(0.0) } else { 0.0 };
    let nearest = terrain
        .spec()
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| (i, outline_distance_m(&o.polygon_m, p)))
        .filter(|&(_, d)| d <= tolerance_m)
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match nearest {
        Some((i, _)) => Some((ItemKind::Obstacle, i)),
        None => pick(terrain, x_m, y_m),
    }
}

/// Distance from `p` to the closest edge of a closed outline, m.
fn outline_distance_m(poly: &[DVec2], p: DVec2) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            (a + ab * t - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_obstacle_is_picked_from_beside_it() {
        let t = builtin("straight").unwrap();
        let mut spec = t.spec().clone();
        spec.obstacles.push(crate::terrain::ObstacleSpec {
            polygon_m: vec![DVec2::new(20.0, 0.0), DVec2::new(20.1, 0.0), DVec2::new(20.1, 0.1), DVec2::new(20.0, 0.1)],
            height_m: 0.5,
            occludes: false,
        });
        let t = Terrain::from_spec(spec).unwrap();
        // 8 cm beside the 10 cm post, on the road: the exact pick gets the road.
        assert_eq!(pick(&t, 20.05, 0.18), Some((ItemKind::Piece, 0)));
        assert_eq!(pick_near(&t, 20.05, 0.18, 0.1), Some((ItemKind::Obstacle, 0)));
        assert_eq!(pick_near(&t, 20.05, 0.3, 0.1), Some((ItemKind::Piece, 0)), "out of reach");
        assert_eq!(pick_near(&t, 20.05, 0.18, f64::NAN), Some((ItemKind::Piece, 0)));
    }

    #[test]
    fn an_edited_built_in_is_renamed_once() {
        let t = builtin("training").unwrap();
        let e = Edit::Set { kind: ItemKind::Terrain, index: 0, field: "time_limit_s".into(), value: 12.0 };
        let once = apply(&t, &e).unwrap();
        assert_eq!(once.name(), "training-edited");
        assert_eq!(apply(&once, &e).unwrap().name(), "training-edited", "not training-edited-edited");
    }

    #[test]
    fn every_field_described_is_in_the_field_table() {
        let known: Vec<&str> = EDIT_FIELDS.iter().map(|f| f.name).collect();
        for name in crate::terrain::BUILTIN_NAMES {
            let d = describe(&crate::terrain::builtin(name).unwrap());
            let mut fields: Vec<String> = d["terrain"].as_object().unwrap().keys().cloned().collect();
            for list in ["pieces", "obstacles"] {
                for item in d[list].as_array().unwrap() {
                    fields.extend(item["fields"].as_object().unwrap().keys().cloned());
                }
            }
            for f in fields {
                assert!(known.contains(&f.as_str()), "{name}: field {f} has no label and unit");
            }
        }
    }
    use crate::terrain::builtin;

    #[test]
    fn narrowing_a_road_is_validated_and_applied() {
        let t = builtin("straight").unwrap();
        let i = t.spec().pieces.iter().position(|p| matches!(p, PieceSpec::Road(_))).unwrap();
        let e = Edit::Set { kind: ItemKind::Piece, index: i, field: "width_m".into(), value: 0.6 };
        let t2 = apply(&t, &e).unwrap();
        match &t2.spec().pieces[i] {
            PieceSpec::Road(r) => assert_eq!(r.width_m, 0.6),
            _ => unreachable!(),
        }
        let bad = Edit::Set { kind: ItemKind::Piece, index: i, field: "width_m".into(), value: -1.0 };
        assert!(apply(&t, &bad).unwrap_err().contains("width"));
        let nope = Edit::Set { kind: ItemKind::Piece, index: 99, field: "width_m".into(), value: 1.0 };
        assert!(apply(&t, &nope).unwrap_err().contains("no piece 99"));
    }

    #[test]
    fn every_item_is_placed_by_its_centre_and_a_boolean_is_described_as_one() {
        let t = builtin("straight").unwrap();
        let s = t.start();
        let t = apply(&t, &Edit::AddObstacle { x_m: s.x_m + 20.0, y_m: s.y_m, occludes: true }).unwrap();
        let k = t.spec().obstacles.len() - 1;
        let d = describe(&t);
        let o = &d["obstacles"][k]["fields"];
        assert_eq!((o["x_m"].as_f64(), o["y_m"].as_f64()), (Some(s.x_m + 20.0), Some(s.y_m)));
        assert_eq!(o["occludes"], Value::Bool(true));
        let set = |t: &Terrain, kind, index, field: &str, value| {
            apply(t, &Edit::Set { kind, index, field: field.into(), value }).unwrap()
        };
        let moved = set(&t, ItemKind::Obstacle, k, "x_m", 30.0);
        let moved = set(&moved, ItemKind::Obstacle, k, "y_m", 0.2);
        let o = &describe(&moved)["obstacles"][k]["fields"];
        assert_eq!((o["x_m"].as_f64(), o["y_m"].as_f64(), o["width_m"].as_f64()), (Some(30.0), Some(0.2), Some(0.4)));
        let seen = set(&moved, ItemKind::Obstacle, k, "occludes", 0.0);
        assert_eq!(describe(&seen)["obstacles"][k]["fields"]["occludes"], Value::Bool(false));
        // A road moves as a whole by its box's centre.
        let road = set(&t, ItemKind::Piece, 0, "y_m", 0.2);
        assert_eq!(describe(&road)["pieces"][0]["fields"]["y_m"].as_f64(), Some(0.2));
        assert!(apply(&t, &Edit::Set { kind: ItemKind::Terrain, index: 0, field: "x_m".into(), value: 1.0 }).is_err());
    }

    #[test]
    fn added_obstacle_is_picked_and_deleted() {
        let t = builtin("straight").unwrap();
        let s = t.start();
        let t2 = apply(&t, &Edit::AddObstacle { x_m: s.x_m + 20.0, y_m: s.y_m, occludes: true }).unwrap();
        let k = t2.spec().obstacles.len() - 1;
        assert_eq!(pick(&t2, s.x_m + 20.0, s.y_m), Some((ItemKind::Obstacle, k)));
        let t3 = apply(&t2, &Edit::Delete { kind: ItemKind::Obstacle, index: k }).unwrap();
        assert_eq!(t3.spec().obstacles.len(), k);
        assert!(!describe(&t3)["pieces"].as_array().unwrap().is_empty());
    }
}
