//! Shapes of a checked spec: outlines into convex parts, roads into mitred
//! quadrilaterals, each with its surface plane. Rejects outlines that are
//! not simple and road bends that fold over.

use super::error::TerrainError;
use super::geometry::{first_self_intersection, is_convex_ccw, signed_area2, triangulate_ccw, without_collinear};
use super::limits::TerrainLimits;
use super::parts::SurfacePlane;
use super::spec::{PlatformSpec, RoadSpec};
use glam::DVec2;

/// A simple polygon (either winding) as counter-clockwise convex parts:
/// itself if convex, else its triangles.
pub fn convex_parts(field: &str, poly: &[DVec2], lim: &TerrainLimits) -> Result<Vec<Vec<DVec2>>, TerrainError> {
    let n = poly.len();
    for k in 0..n {
        if (poly[(k + 1) % n] - poly[k]).length() < lim.min_edge_m {
            return Err(TerrainError::Degenerate {
                field: format!("{field}[{}]", (k + 1) % n),
                reason: format!("repeats vertex {k} (closer than {} m)", lim.min_edge_m),
            });
        }
    }
    if let Some((edge_a, edge_b)) = first_self_intersection(poly) {
        return Err(TerrainError::SelfIntersecting { field: field.to_string(), edge_a, edge_b });
    }
    let area2 = signed_area2(poly);
    if area2.abs() * 0.5 < lim.min_edge_m * lim.min_edge_m {
        return Err(TerrainError::Degenerate { field: field.to_string(), reason: "encloses no area".into() });
    }
    let mut ccw = poly.to_vec();
    if area2 < 0.0 {
        ccw.reverse();
    }
    let ccw = without_collinear(&ccw);
    if is_convex_ccw(&ccw) {
        return Ok(vec![ccw]);
    }
    let triangles = triangulate_ccw(&ccw).ok_or_else(|| TerrainError::Degenerate {
        field: field.to_string(),
        reason: "cannot be cut into triangles".into(),
    })?;
    Ok(triangles.into_iter().map(|t| t.iter().map(|&i| ccw[i]).collect()).collect())
}

/// The surface plane of a platform: through `z_m` at its vertex mean, with
/// the grade along +x and the bank along +y.
pub fn platform_plane(p: &PlatformSpec) -> SurfacePlane {
    let centre = p.polygon_m.iter().copied().sum::<DVec2>() / p.polygon_m.len().max(1) as f64;
    let gradient = DVec2::new(p.grade_deg.to_radians().tan(), p.bank_deg.to_radians().tan());
    SurfacePlane::through(centre, p.z_m, gradient)
}

/// A road as one counter-clockwise quadrilateral per centre-line segment,
/// with that segment's surface plane. At an interior point the two
/// neighbouring quadrilaterals share the mitre edge along the bisector, so
/// the outline has no notch or overlap at a bend.
pub fn road_quads(
    field: &str,
    r: &RoadSpec,
    lim: &TerrainLimits,
) -> Result<Vec<([DVec2; 4], SurfacePlane)>, TerrainError> {
    let pts: Vec<DVec2> = r.centerline_m.iter().map(|p| p.truncate()).collect();
    let n = pts.len();
    let dirs: Vec<DVec2> = pts.windows(2).map(|w| (w[1] - w[0]).normalize()).collect();
    let half_m = 0.5 * r.width_m;
    // Vector from the centre-line to the left edge at point i.
    let to_left = |i: usize| -> DVec2 {
        if i == 0 {
            dirs[0].perp() * half_m
        } else if i == n - 1 {
            dirs[n - 2].perp() * half_m
        } else {
            let bisector = (dirs[i - 1].perp() + dirs[i].perp()).normalize();
            bisector * (half_m / bisector.dot(dirs[i].perp()))
        }
    };
    let bank = r.bank_deg.to_radians().tan();
    let mut quads = Vec::with_capacity(n - 1);
    for k in 0..n - 1 {
        let (a, b, d) = (pts[k], pts[k + 1], dirs[k]);
        let (la, lb) = (to_left(k), to_left(k + 1));
        let quad = [a - la, b - lb, b + lb, a + la];
        let right_len = (quad[1] - quad[0]).dot(d);
        let left_len = (quad[2] - quad[3]).dot(d);
        if right_len < lim.min_edge_m || left_len < lim.min_edge_m {
            return Err(TerrainError::Degenerate {
                field: format!("{field}.centerline_m[{}]", k + 1),
                reason: "this segment is too short for the bends at its ends: its mitred outline folds over \
                         (lengthen it or bend less)"
                    .into(),
            });
        }
        let run = (b - a).length();
        let rise = r.centerline_m[k + 1].z - r.centerline_m[k].z;
        let gradient = d * (rise / run) + d.perp() * bank;
        quads.push((quad, SurfacePlane::through(a, r.centerline_m[k].z, gradient)));
    }
    Ok(quads)
}
