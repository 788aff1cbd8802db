//! Plane geometry on outlines: boxes, half-planes, simplicity, convexity,
//! triangulation, overlap tests.
//!
//! Everything downstream works on convex parts (a road segment is a convex
//! quadrilateral; a non-convex platform or obstacle is cut into triangles
//! here once), because a convex part is an intersection of half-planes: a
//! point test is a few dot products, a line meets it in one interval, and two
//! convex parts overlap unless one separating axis exists.

use glam::DVec2;

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: DVec2,
    pub max: DVec2,
}

impl Aabb {
    /// The box containing nothing; `include` grows it.
    pub const EMPTY: Aabb = Aabb { min: DVec2::splat(f64::INFINITY), max: DVec2::splat(f64::NEG_INFINITY) };

    pub fn from_points(points: &[DVec2]) -> Aabb {
        points.iter().fold(Aabb::EMPTY, |b, &p| b.including(p))
    }

    pub fn including(self, p: DVec2) -> Aabb {
        Aabb { min: self.min.min(p), max: self.max.max(p) }
    }

    pub fn union(self, other: Aabb) -> Aabb {
        Aabb { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y)
    }

    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.x <= other.max.x && other.min.x <= self.max.x && self.min.y <= other.max.y && other.min.y <= self.max.y
    }

    pub fn contains(&self, p: DVec2, tolerance_m: f64) -> bool {
        p.x >= self.min.x - tolerance_m
            && p.x <= self.max.x + tolerance_m
            && p.y >= self.min.y - tolerance_m
            && p.y <= self.max.y + tolerance_m
    }

    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }
}

/// The closed half-plane `normal · p ≥ offset_m`, `normal` a unit vector
/// pointing inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    pub normal: DVec2,
    pub offset_m: f64,
}

impl HalfPlane {
    /// Signed distance of `p` inside (positive) or outside (negative).
    #[inline]
    pub fn depth(&self, p: DVec2) -> f64 {
        self.normal.dot(p) - self.offset_m
    }
}

/// The half-planes of a counter-clockwise convex polygon, one per edge
/// (edge k runs from vertex k to vertex k + 1).
pub fn half_planes(ccw: &[DVec2]) -> impl Iterator<Item = HalfPlane> + '_ {
    (0..ccw.len()).map(move |k| {
        let a = ccw[k];
        let b = ccw[(k + 1) % ccw.len()];
        let normal = (b - a).perp().normalize_or_zero();
        HalfPlane { normal, offset_m: normal.dot(a) }
    })
}

/// Twice the signed area: positive for counter-clockwise winding.
pub fn signed_area2(poly: &[DVec2]) -> f64 {
    (0..poly.len()).map(|k| poly[k].perp_dot(poly[(k + 1) % poly.len()])).sum()
}

/// Orientation of `c` relative to the directed line `a → b`: positive left.
#[inline]
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

fn within_box(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether the closed segments `a0–a1` and `b0–b1` share a point.
pub fn segments_touch(a0: DVec2, a1: DVec2, b0: DVec2, b1: DVec2) -> bool {
    let d1 = orient(b0, b1, a0);
    let d2 = orient(b0, b1, a1);
    let d3 = orient(a0, a1, b0);
    let d4 = orient(a0, a1, b1);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && within_box(b0, b1, a0))
        || (d2 == 0.0 && within_box(b0, b1, a1))
        || (d3 == 0.0 && within_box(a0, a1, b0))
        || (d4 == 0.0 && within_box(a0, a1, b1))
}

/// The first pair of edges that makes the closed polygon non-simple: two
/// non-adjacent edges that touch, or two adjacent edges that fold back
/// onto each other. O(n²), n ≤ the vertex limit.
pub fn first_self_intersection(poly: &[DVec2]) -> Option<(usize, usize)> {
    let n = poly.len();
    let edge = |k: usize| (poly[k], poly[(k + 1) % n]);
    for i in 0..n {
        let (a0, a1) = edge(i);
        // Adjacent edge i+1 shares a1; it folds back if collinear and reversed.
        let a2 = poly[(i + 2) % n];
        if orient(a0, a1, a2) == 0.0 && (a1 - a0).dot(a2 - a1) < 0.0 {
            return Some((i, (i + 1) % n));
        }
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue; // adjacent through vertex 0
            }
            let (b0, b1) = edge(j);
            if segments_touch(a0, a1, b0, b1) {
                return Some((i, j));
            }
        }
    }
    None
}

/// The polygon without vertices that lie exactly on the line through their
/// neighbours (they change nothing and would make zero-area ears).
pub fn without_collinear(poly: &[DVec2]) -> Vec<DVec2> {
    let n = poly.len();
    (0..n).filter(|&k| orient(poly[(k + n - 1) % n], poly[k], poly[(k + 1) % n]) != 0.0).map(|k| poly[k]).collect()
}

/// Whether a counter-clockwise polygon is convex (no right turns).
pub fn is_convex_ccw(ccw: &[DVec2]) -> bool {
    let n = ccw.len();
    (0..n).all(|k| orient(ccw[k], ccw[(k + 1) % n], ccw[(k + 2) % n]) >= 0.0)
}

fn in_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0
}

/// Ear-clipping triangulation of a simple counter-clockwise polygon, as
/// vertex-index triples. `None` if no ear can be found (only possible for
/// a polygon that is not simple).
pub fn triangulate_ccw(ccw: &[DVec2]) -> Option<Vec<[usize; 3]>> {
    let mut ring: Vec<usize> = (0..ccw.len()).collect();
    let mut triangles = Vec::with_capacity(ccw.len().saturating_sub(2));
    while ring.len() > 3 {
        let m = ring.len();
        let ear = (0..m).find(|&k| {
            let (ia, ib, ic) = (ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]);
            let (a, b, c) = (ccw[ia], ccw[ib], ccw[ic]);
            orient(a, b, c) > 0.0
                && !ring.iter().any(|&q| q != ia && q != ib && q != ic && in_triangle(ccw[q], a, b, c))
        });
        match ear {
            Some(k) => {
                triangles.push([ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]]);
                ring.remove(k);
            }
            None => {
                // A vertex in line with its neighbours can be dropped without
                // losing area; anything else means the polygon is not simple.
                let flat = (0..m)
                    .find(|&k| orient(ccw[ring[(k + m - 1) % m]], ccw[ring[k]], ccw[ring[(k + 1) % m]]) == 0.0)?;
                ring.remove(flat);
            }
        }
    }
    if ring.len() == 3 && orient(ccw[ring[0]], ccw[ring[1]], ccw[ring[2]]) > 0.0 {
        triangles.push([ring[0], ring[1], ring[2]]);
    }
    Some(triangles)
}

/// Whether two convex polygons (closed sets) share a point, by the
/// separating axis theorem over both polygons' edge normals. Either winding.
pub fn convex_overlap(a: &[DVec2], b: &[DVec2]) -> bool {
    fn separated_along_edges_of(p: &[DVec2], a: &[DVec2], b: &[DVec2]) -> bool {
        let n = p.len();
        (0..n).any(|k| {
            let axis = (p[(k + 1) % n] - p[k]).perp();
            if axis == DVec2::ZERO {
                return false;
            }
            let (amin, amax) = project(a, axis);
            let (bmin, bmax) = project(b, axis);
            amax < bmin || bmax < amin
        })
    }
    fn project(p: &[DVec2], axis: DVec2) -> (f64, f64) {
        p.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            let d = axis.dot(*v);
            (lo.min(d), hi.max(d))
        })
    }
    if a.is_empty() || b.is_empty() {
        return false;
    }
    !separated_along_edges_of(a, a, b) && !separated_along_edges_of(b, a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn bow_tie_is_found_self_intersecting() {
        let bow = [v(0.0, 0.0), v(1.0, 1.0), v(1.0, 0.0), v(0.0, 1.0)];
        assert_eq!(first_self_intersection(&bow), Some((0, 2)));
        let square = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)];
        assert_eq!(first_self_intersection(&square), None);
    }

    #[test]
    fn spike_folding_back_is_self_intersecting() {
        let spike = [v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)];
        assert!(first_self_intersection(&spike).is_some());
    }

    #[test]
    fn l_shape_triangulates_to_its_area() {
        let l = [v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0), v(1.0, 1.0), v(1.0, 2.0), v(0.0, 2.0)];
        assert!(!is_convex_ccw(&l));
        let tris = triangulate_ccw(&l).unwrap();
        let area: f64 = tris.iter().map(|t| signed_area2(&[l[t[0]], l[t[1]], l[t[2]]])).sum();
        assert!((area - 2.0 * 3.0).abs() < 1e-12);
        assert_eq!(tris.len(), 4);
    }

    #[test]
    fn convex_overlap_separates_and_touches() {
        let a = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)];
        let touching = [v(1.0, 0.0), v(2.0, 0.0), v(2.0, 1.0)];
        let apart = [v(1.5, 0.0), v(2.0, 0.0), v(2.0, 1.0)];
        let diagonal_miss = [v(1.2, 0.5), v(2.0, -0.3), v(2.0, 0.5)];
        assert!(convex_overlap(&a, &touching));
        assert!(!convex_overlap(&a, &apart));
        assert!(!convex_overlap(&a, &diagonal_miss));
    }
}
