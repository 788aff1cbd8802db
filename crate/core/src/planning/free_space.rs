//! The known map as the planners see it: where the rear contact may go.
//!
//! Free space = the runway's union eroded by the wheel's margin, minus every
//! obstacle grown by the margin of what hits it (the body for tall ones, a
//! wheel for kerbs below the body's ground clearance). The planners then
//! treat the robot as a point. Polygon boolean operations and buffering are
//! `geo`'s; the boundary's segments sit in an R*-tree (`rstar`) so that
//! segment checks and clearance queries look at nearby edges only.

use super::error::PlanError;
use crate::terrain::Terrain;
use geo::{
    unary_union, Area, BooleanOps, BoundingRect, Buffer, Coord, Intersects, Line, LineString, MultiPolygon, Point,
    Polygon, Rect,
};
use glam::DVec2;
use rstar::{PointDistance, RTree, AABB};

/// Margins of the free space, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSpaceParams {
    /// Distance kept from a runway edge: half a tyre (§4.3: 0.1 m wide)
    /// plus 0.1 m for tracking error. Default 0.15 m: a 1 m road leaves a
    /// 0.7 m lane, test 4's 0.6 m road 0.3 m.
    pub edge_margin_m: f64,
    /// Distance kept from an obstacle tall enough to hit the body: half the
    /// body box's 0.3 m width, plus 0.15 m for lean (the top of a 1.1 m box
    /// moves 0.1 m sideways per 5° of lean) and tracking. Default 0.3 m:
    /// the training terrain's 0.8 m gate leaves a 0.2 m lane.
    pub obstacle_margin_m: f64,
    /// Distance kept from a kerb below the body's ground clearance, which
    /// only a wheel can touch: as for an edge, 0.15 m. Test 3's 0.4 m slit
    /// leaves a 0.1 m lane.
    pub low_obstacle_margin_m: f64,
    /// The body box's ground clearance (`BodyBox::for_robot`: 0.25 m):
    /// obstacles lower than this are kerbs.
    pub body_clearance_m: f64,
}

impl Default for FreeSpaceParams {
    fn default() -> Self {
        Self { edge_margin_m: 0.15, obstacle_margin_m: 0.3, low_obstacle_margin_m: 0.15, body_clearance_m: 0.25 }
    }
}

/// The free space of one map, with the start and the finish line.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    region: MultiPolygon<f64>,
    /// Bounding box of each polygon of `region`, for a quick reject.
    boxes: Vec<Rect<f64>>,
    boundary: RTree<Line<f64>>,
    start: DVec2,
    finish_x_m: f64,
    min: DVec2,
    max: DVec2,
}

impl FreeSpace {
    /// The free space of a terrain (the whole map: no occlusion).
    pub fn from_terrain(terrain: &Terrain, params: &FreeSpaceParams) -> Result<Self, PlanError> {
        let runway: Vec<Vec<DVec2>> = terrain.runway_parts().map(|(_, p)| p.to_vec()).collect();
        let obstacles: Vec<(Vec<DVec2>, f64)> =
            terrain.spec().obstacles.iter().map(|o| (o.polygon_m.clone(), o.height_m)).collect();
        let s = terrain.start();
        Self::from_parts(&runway, &obstacles, DVec2::new(s.x_m, s.y_m), terrain.finish_x_m(), params)
    }

    /// The free space of runway polygons (any winding; their union is the
    /// runway) and obstacles `(footprint, height above the runway m)`.
    pub fn from_parts(
        runway: &[Vec<DVec2>],
        obstacles: &[(Vec<DVec2>, f64)],
        start: DVec2,
        finish_x_m: f64,
        params: &FreeSpaceParams,
    ) -> Result<Self, PlanError> {
        let margins = [
            ("edge_margin_m", params.edge_margin_m),
            ("obstacle_margin_m", params.obstacle_margin_m),
            ("low_obstacle_margin_m", params.low_obstacle_margin_m),
            ("body_clearance_m", params.body_clearance_m),
        ];
        for (field, value) in margins {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PlanError::BadParam { field, value, rule: "must be a finite number ≥ 0" });
            }
        }
        let parts: Vec<Polygon<f64>> = runway.iter().map(|p| polygon(p)).collect();
        let union = unary_union(parts.iter());
        let eroded = if params.edge_margin_m > 0.0 { union.buffer(-params.edge_margin_m) } else { union };
        let grown: Vec<MultiPolygon<f64>> = obstacles
            .iter()
            .map(|(footprint, height_m)| {
                let margin = if *height_m > params.body_clearance_m {
                    params.obstacle_margin_m
                } else {
                    params.low_obstacle_margin_m
                };
                polygon(footprint).buffer(margin)
            })
            .collect();
        let blocked = unary_union(grown.iter());
        let region = eroded.difference(&blocked);
        let region = MultiPolygon::new(region.0.into_iter().filter(|p| p.unsigned_area() > 1e-6).collect());
        if region.0.is_empty() {
            return Err(PlanError::NoFreeSpace { margin_m: params.edge_margin_m });
        }
        Ok(Self::from_region(region, start, finish_x_m))
    }

    fn from_region(region: MultiPolygon<f64>, start: DVec2, finish_x_m: f64) -> Self {
        let boxes: Vec<Rect<f64>> = region.0.iter().filter_map(|p| p.bounding_rect()).collect();
        let mut lines = Vec::new();
        for p in &region.0 {
            for ring in std::iter::once(p.exterior()).chain(p.interiors()) {
                lines.extend(ring.lines());
            }
        }
        let (mut min, mut max) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for b in &boxes {
            min = min.min(DVec2::new(b.min().x, b.min().y));
            max = max.max(DVec2::new(b.max().x, b.max().y));
        }
        Self { region, boxes, boundary: RTree::bulk_load(lines), start, finish_x_m, min, max }
    }

    /// The free polygons (map frame, m).
    pub fn region(&self) -> &MultiPolygon<f64> {
        &self.region
    }

    pub fn start(&self) -> DVec2 {
        self.start
    }

    pub fn finish_x_m(&self) -> f64 {
        self.finish_x_m
    }

    /// Corners of the box around the free space.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        (self.min, self.max)
    }

    /// Whether `p` is free (boundary included).
    pub fn contains(&self, p: DVec2) -> bool {
        let c = Coord { x: p.x, y: p.y };
        self.region.0.iter().zip(&self.boxes).any(|(poly, b)| {
            c.x >= b.min().x && c.x <= b.max().x && c.y >= b.min().y && c.y <= b.max().y && poly.intersects(&c)
        })
    }

    /// Whether the straight segment `a`–`b` lies in the free space: both
    /// ends free and no boundary edge crossed or touched.
    pub fn segment_free(&self, a: DVec2, b: DVec2) -> bool {
        if !(self.contains(a) && self.contains(b)) {
            return false;
        }
        let seg = Line::new(Coord { x: a.x, y: a.y }, Coord { x: b.x, y: b.y });
        let env = AABB::from_corners(Point::new(a.x.min(b.x), a.y.min(b.y)), Point::new(a.x.max(b.x), a.y.max(b.y)));
        !self.boundary.locate_in_envelope_intersecting(&env).any(|edge| edge.intersects(&seg))
    }

    /// Distance from `p` to the nearest boundary of the free space, m
    /// (positive inside, negative outside).
    pub fn clearance_m(&self, p: DVec2) -> f64 {
        let q = Point::new(p.x, p.y);
        let d = self.boundary.nearest_neighbor(&q).map_or(0.0, |e| e.distance_2(&q).sqrt());
        if self.contains(p) {
            d
        } else {
            -d
        }
    }

    /// The nearest boundary point to `p`.
    pub fn nearest_boundary_point(&self, p: DVec2) -> Option<DVec2> {
        let q = Point::new(p.x, p.y);
        self.boundary.nearest_neighbor(&q).map(|e| {
            let (a, b) = (DVec2::new(e.start.x, e.start.y), DVec2::new(e.end.x, e.end.y));
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-18)).clamp(0.0, 1.0);
            a + ab * t
        })
    }

    /// Vertices of the free space's boundary (every ring of every polygon,
    /// each ring's closing vertex counted once).
    pub fn vertex_count(&self) -> usize {
        self.boundary.size()
    }

    /// Whether any free space lies past the finish line.
    pub fn reaches_finish(&self) -> bool {
        self.max.x >= self.finish_x_m
    }
}

fn polygon(points: &[DVec2]) -> Polygon<f64> {
    Polygon::new(LineString::from(points.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>()), vec![])
}

impl FreeSpace {
    /// Boundary edges within `radius_m` of `p`.
    pub fn boundary_within(&self, p: DVec2, radius_m: f64) -> impl Iterator<Item = &Line<f64>> {
        self.boundary.locate_within_distance(Point::new(p.x, p.y), radius_m * radius_m)
    }
}
