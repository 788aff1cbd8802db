//! Value checks on a [`TerrainSpec`]: counts, finiteness, ranges, ordering.
//!
//! These run before any geometry is built, so later code may assume finite
//! numbers in bounded ranges. Shape rules (simple outlines, road bends that
//! fold over) are checked where the shapes are built, in `compile`.

use super::error::TerrainError;
use super::limits::TerrainLimits;
use super::reward::RewardSpec;
use super::spec::{ObstacleSpec, PieceSpec, PlatformSpec, RoadSpec, TerrainSpec, FORMAT_VERSION};
use glam::{DVec2, DVec3};

type Check = Result<(), TerrainError>;

fn finite(field: impl FnOnce() -> String, value: f64) -> Check {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TerrainError::NotFinite { field: field(), value })
    }
}

/// A terrain's name: 1 to `max_name_chars` letters, digits, `-`, `_`,
/// `.` or spaces, not starting with `.` or a space. It names files (a plot
/// per terrain, an export), so it may hold no path: no `/`, `\`, `..`.
fn name(name: &str, lim: &TerrainLimits) -> Check {
    let bad = |rule: String| Err(TerrainError::BadName { name: name.chars().take(lim.max_name_chars).collect(), rule });
    let n = name.chars().count();
    if n == 0 || n > lim.max_name_chars {
        return bad(format!("it has {n} characters; a name has 1 to {}", lim.max_name_chars));
    }
    if let Some(c) = name.chars().find(|c| !(c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | ' '))) {
        return bad(format!("{c:?} is not allowed; a name holds letters, digits, '-', '_', '.' and spaces"));
    }
    if name.starts_with(['.', ' ']) || name.ends_with(' ') {
        return bad("it may not start with '.' or a space, nor end with a space".into());
    }
    Ok(())
}

/// `value` finite and within `[lo, hi]`.
fn within(field: impl Fn() -> String, value: f64, lo: f64, hi: f64, unit: &str) -> Check {
    finite(&field, value)?;
    if value < lo || value > hi {
        return Err(TerrainError::OutOfRange { field: field(), value, rule: format!("in [{lo}, {hi}] {unit}") });
    }
    Ok(())
}

fn count(field: &str, count: usize, lo: usize, hi: usize) -> Check {
    if count < lo || count > hi {
        return Err(TerrainError::PointCount { field: field.to_string(), count, rule: format!("from {lo} to {hi}") });
    }
    Ok(())
}

fn point2(field: &str, p: DVec2, lim: &TerrainLimits) -> Check {
    let c = lim.max_abs_coord_m;
    within(|| format!("{field}.x"), p.x, -c, c, "m")?;
    within(|| format!("{field}.y"), p.y, -c, c, "m")
}

fn polygon(field: &str, poly: &[DVec2], lim: &TerrainLimits) -> Check {
    count(field, poly.len(), 3, lim.max_vertices)?;
    poly.iter().enumerate().try_for_each(|(k, &p)| point2(&format!("{field}[{k}]"), p, lim))
}

fn slope(field: impl Fn() -> String, deg: f64, lim: &TerrainLimits) -> Check {
    within(field, deg, -lim.max_slope_deg, lim.max_slope_deg, "deg")
}

fn above_ground(field: impl Fn() -> String, z_m: f64, ground_z_m: f64) -> Check {
    if z_m < ground_z_m {
        return Err(TerrainError::OutOfRange {
            field: field(),
            value: z_m,
            rule: format!("at or above the canyon floor (ground_z_m = {ground_z_m} m)"),
        });
    }
    Ok(())
}

fn road(field: &str, r: &RoadSpec, ground_z_m: f64, lim: &TerrainLimits) -> Check {
    let line = format!("{field}.centerline_m");
    count(&line, r.centerline_m.len(), 2, lim.max_vertices)?;
    within(|| format!("{field}.width_m"), r.width_m, lim.min_width_m, lim.max_width_m, "m")?;
    slope(|| format!("{field}.bank_deg"), r.bank_deg, lim)?;
    let edge_drop_m = 0.5 * r.width_m * r.bank_deg.to_radians().tan().abs();
    for (k, p) in r.centerline_m.iter().enumerate() {
        point2(&format!("{line}[{k}]"), p.truncate(), lim)?;
        within(|| format!("{line}[{k}].z"), p.z, -lim.max_abs_z_m, lim.max_abs_z_m, "m")?;
        above_ground(|| format!("{line}[{k}].z (lower edge, with the bank)"), p.z - edge_drop_m, ground_z_m)?;
    }
    let max_grade = lim.max_slope_deg.to_radians().tan();
    let pts: &[DVec3] = &r.centerline_m;
    for k in 0..pts.len() - 1 {
        let run = (pts[k + 1] - pts[k]).truncate().length();
        if run < lim.min_edge_m {
            return Err(TerrainError::OutOfRange {
                field: format!("{line}[{}]", k + 1),
                value: run,
                rule: format!("at least {} m from the previous point", lim.min_edge_m),
            });
        }
        let grade = (pts[k + 1].z - pts[k].z) / run;
        if grade.abs() > max_grade {
            return Err(TerrainError::OutOfRange {
                field: format!("{line}[{}].z", k + 1),
                value: pts[k + 1].z,
                rule: format!("within a {}° grade of the previous point", lim.max_slope_deg),
            });
        }
    }
    for k in 1..pts.len() - 1 {
        let a = (pts[k] - pts[k - 1]).truncate();
        let b = (pts[k + 1] - pts[k]).truncate();
        let turn_deg = a.angle_to(b).to_degrees();
        if turn_deg.abs() > lim.max_turn_deg {
            return Err(TerrainError::OutOfRange {
                field: format!("{line}[{k}]"),
                value: turn_deg,
                rule: format!("a bend of at most {}° (deg)", lim.max_turn_deg),
            });
        }
    }
    Ok(())
}

fn platform(field: &str, p: &PlatformSpec, ground_z_m: f64, lim: &TerrainLimits) -> Check {
    polygon(&format!("{field}.polygon_m"), &p.polygon_m, lim)?;
    within(|| format!("{field}.z_m"), p.z_m, -lim.max_abs_z_m, lim.max_abs_z_m, "m")?;
    slope(|| format!("{field}.grade_deg"), p.grade_deg, lim)?;
    slope(|| format!("{field}.bank_deg"), p.bank_deg, lim)?;
    let plane = super::compile::platform_plane(p);
    for (k, v) in p.polygon_m.iter().enumerate() {
        above_ground(|| format!("{field}.polygon_m[{k}] (surface elevation there)"), plane.z_at(*v), ground_z_m)?;
    }
    Ok(())
}

fn obstacle(field: &str, o: &ObstacleSpec, lim: &TerrainLimits) -> Check {
    polygon(&format!("{field}.polygon_m"), &o.polygon_m, lim)?;
    let h = o.height_m;
    finite(|| format!("{field}.height_m"), h)?;
    if h <= 0.0 || h > lim.max_obstacle_height_m {
        return Err(TerrainError::OutOfRange {
            field: format!("{field}.height_m"),
            value: h,
            rule: format!("in (0, {}] m", lim.max_obstacle_height_m),
        });
    }
    Ok(())
}

fn reward(r: &RewardSpec, lim: &TerrainLimits) -> Check {
    count("reward.c1_steps", r.c1_steps.len(), 0, lim.max_reward_steps)?;
    let mut previous = f64::NEG_INFINITY;
    let m = lim.max_abs_reward;
    for (k, s) in r.c1_steps.iter().enumerate() {
        finite(|| format!("reward.c1_steps[{k}].up_to_x_m"), s.up_to_x_m)?;
        within(|| format!("reward.c1_steps[{k}].c1"), s.c1, -m, m, "per step")?;
        if s.up_to_x_m <= previous {
            return Err(TerrainError::OutOfRange {
                field: format!("reward.c1_steps[{k}].up_to_x_m"),
                value: s.up_to_x_m,
                rule: format!("greater than the previous step's ({previous} m)"),
            });
        }
        previous = s.up_to_x_m;
    }
    within(|| "reward.c1_beyond".to_string(), r.c1_beyond, -m, m, "per step")
}

/// Checks every value of `spec` against `lim`.
pub fn check_values(spec: &TerrainSpec, lim: &TerrainLimits) -> Check {
    if spec.version != FORMAT_VERSION {
        return Err(TerrainError::UnsupportedVersion { found: spec.version.to_string(), supported: FORMAT_VERSION });
    }
    name(&spec.name, lim)?;
    if spec.pieces.len() > lim.max_pieces {
        return Err(TerrainError::TooLarge {
            what: "`pieces` count".into(),
            size: spec.pieces.len(),
            max: lim.max_pieces,
        });
    }
    if spec.pieces.is_empty() {
        return Err(TerrainError::PointCount { field: "pieces".into(), count: 0, rule: "at least 1".into() });
    }
    if spec.obstacles.len() > lim.max_obstacles {
        return Err(TerrainError::TooLarge {
            what: "`obstacles` count".into(),
            size: spec.obstacles.len(),
            max: lim.max_obstacles,
        });
    }
    let total_vertices: usize = spec
        .pieces
        .iter()
        .map(|p| match p {
            PieceSpec::Road(r) => r.centerline_m.len(),
            PieceSpec::Platform(p) => p.polygon_m.len(),
        })
        .chain(spec.obstacles.iter().map(|o| o.polygon_m.len()))
        .sum();
    if total_vertices > lim.max_total_vertices {
        return Err(TerrainError::TooLarge {
            what: "the number of vertices and centre-line points".into(),
            size: total_vertices,
            max: lim.max_total_vertices,
        });
    }
    let z = lim.max_abs_z_m;
    within(|| "ground_z_m".into(), spec.ground_z_m, -z, z, "m")?;
    for (i, piece) in spec.pieces.iter().enumerate() {
        let field = format!("pieces[{i}]");
        match piece {
            PieceSpec::Road(r) => road(&field, r, spec.ground_z_m, lim)?,
            PieceSpec::Platform(p) => platform(&field, p, spec.ground_z_m, lim)?,
        }
    }
    for (i, o) in spec.obstacles.iter().enumerate() {
        obstacle(&format!("obstacles[{i}]"), o, lim)?;
    }
    let c = lim.max_abs_coord_m;
    within(|| "start.x_m".into(), spec.start.x_m, -c, c, "m")?;
    within(|| "start.y_m".into(), spec.start.y_m, -c, c, "m")?;
    within(|| "start.yaw_deg".into(), spec.start.yaw_deg, -360.0, 360.0, "deg")?;
    within(|| "finish_x_m".into(), spec.finish_x_m, -c, c, "m")?;
    if spec.finish_x_m <= spec.start.x_m {
        return Err(TerrainError::OutOfRange {
            field: "finish_x_m".into(),
            value: spec.finish_x_m,
            rule: format!("beyond the start (start.x_m = {} m)", spec.start.x_m),
        });
    }
    finite(|| "time_limit_s".into(), spec.time_limit_s)?;
    if spec.time_limit_s <= 0.0 || spec.time_limit_s > lim.max_time_limit_s {
        return Err(TerrainError::OutOfRange {
            field: "time_limit_s".into(),
            value: spec.time_limit_s,
            rule: format!("in (0, {}] s", lim.max_time_limit_s),
        });
    }
    if let Some(r) = &spec.reward {
        reward(r, lim)?;
    }
    Ok(())
}
