//! Convex parts: the compiled form of every runway piece and obstacle.
//!
//! A road segment becomes one convex quadrilateral, a convex platform or
//! obstacle one polygon, a non-convex one its triangles. All parts of a kind
//! live in one [`PartSet`] with flat vertex and half-plane arrays, so the
//! per-step queries walk contiguous memory and allocate nothing.

use super::geometry::{half_planes, Aabb, HalfPlane};
use glam::DVec2;

/// One convex part: a slice of its set's vertex/half-plane arrays, its box,
/// and the index of the piece or obstacle it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Part {
    start: u32,
    len: u32,
    pub bbox: Aabb,
    pub owner: u32,
}

/// Convex parts with counter-clockwise vertices and one inward half-plane
/// per edge (edge k from vertex k to k + 1).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PartSet {
    pub parts: Vec<Part>,
    vertices: Vec<DVec2>,
    planes: Vec<HalfPlane>,
}

impl PartSet {
    /// Adds a convex counter-clockwise polygon owned by piece/obstacle `owner`.
    pub fn push(&mut self, ccw: &[DVec2], owner: usize) {
        let start = self.vertices.len() as u32;
        self.vertices.extend_from_slice(ccw);
        self.planes.extend(half_planes(ccw));
        self.parts.push(Part { start, len: ccw.len() as u32, bbox: Aabb::from_points(ccw), owner: owner as u32 });
    }

    pub fn len(&self) -> usize {
        self.parts.len()
    }

    #[inline]
    pub fn vertices(&self, part: usize) -> &[DVec2] {
        let p = &self.parts[part];
        &self.vertices[p.start as usize..(p.start + p.len) as usize]
    }

    #[inline]
    pub fn planes(&self, part: usize) -> &[HalfPlane] {
        let p = &self.parts[part];
        &self.planes[p.start as usize..(p.start + p.len) as usize]
    }

    /// Whether `p` lies in the closed part, `tolerance_m` outside included.
    #[inline]
    pub fn contains(&self, part: usize, p: DVec2, tolerance_m: f64) -> bool {
        self.parts[part].bbox.contains(p, tolerance_m) && self.planes(part).iter().all(|h| h.depth(p) >= -tolerance_m)
    }

    /// Box around every part.
    pub fn bounds(&self) -> Aabb {
        self.parts.iter().fold(Aabb::EMPTY, |b, p| b.union(p.bbox))
    }
}

/// The parameter interval `[t0, t1]` over which `origin + t·dir` lies in the
/// convex part given by `planes`, with points up to `tolerance_m` outside
/// counted in (a negative tolerance demands that much depth). `None` when
/// the line misses. `dir` need not be a unit vector; the tolerance is in
/// metres only along unit normals, which `planes` has.
#[inline]
pub fn clip_line(planes: &[HalfPlane], origin: DVec2, dir: DVec2, tolerance_m: f64) -> Option<(f64, f64)> {
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    for h in planes {
        let depth = h.depth(origin) + tolerance_m;
        let rate = h.normal.dot(dir);
        if rate > 0.0 {
            lo = lo.max(-depth / rate);
        } else if rate < 0.0 {
            hi = hi.min(-depth / rate);
        } else if depth < 0.0 {
            return None;
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// A part's surface: the plane `z = z0_m + gradient · p` in map coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePlane {
    pub z0_m: f64,
    /// (∂z/∂x, ∂z/∂y).
    pub gradient: DVec2,
}

impl SurfacePlane {
    /// The plane through `z_m` at `p` with the given gradient.
    pub fn through(p: DVec2, z_m: f64, gradient: DVec2) -> Self {
        Self { z0_m: z_m - gradient.dot(p), gradient }
    }

    #[inline]
    pub fn z_at(&self, p: DVec2) -> f64 {
        self.z0_m + self.gradient.dot(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_line_finds_the_chord_of_a_square() {
        let mut set = PartSet::default();
        set.push(&[DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(0.0, 1.0)], 0);
        let (t0, t1) = clip_line(set.planes(0), DVec2::new(0.5, -2.0), DVec2::Y, 0.0).unwrap();
        assert_eq!((t0, t1), (2.0, 3.0));
        assert!(clip_line(set.planes(0), DVec2::new(1.5, 0.0), DVec2::Y, 0.0).is_none());
        // A line along an edge is inside the closed square.
        assert!(clip_line(set.planes(0), DVec2::new(1.0, 0.0), DVec2::Y, 0.0).is_some());
        assert!(set.contains(0, DVec2::new(1.0, 0.5), 0.0));
        assert!(!set.contains(0, DVec2::new(1.0 + 1e-6, 0.5), 1e-9));
    }
}
