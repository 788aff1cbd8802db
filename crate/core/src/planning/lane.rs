//! Whether a lane the bike fits joins the start to the finish line: the
//! planners' free space ([`FreeSpace`], the runway less the margins the
//! bike's body and wheels need) checked for one connected piece from the
//! start to past the finish. The page's editor warns with it when an edit
//! leaves a gap narrower than the bike (a 0.4 m post in the middle of a
//! 1 m road leaves two 0.3 m gaps: the bike's body alone is 0.3 m wide).

use super::budget::check_terrain;
use super::free_space::{FreeSpace, FreeSpaceParams};
use super::planner::Planner;
use crate::terrain::Terrain;
use geo::{BoundingRect, Coord, Distance, Euclidean, Intersects};
use glam::DVec2;

/// A runway with no lane the bike fits from the start to the finish.
#[derive(Debug, Clone, PartialEq)]
pub struct NarrowLane {
    /// How far (map x) the lane from the start reaches, m: where it is cut.
    pub reached_x_m: f64,
    /// The finish line, m.
    pub finish_x_m: f64,
    /// The margins the lane keeps (the planners' [`FreeSpaceParams`]).
    pub params: FreeSpaceParams,
}

impl NarrowLane {
    /// What a person reads: where the lane ends, and why it matters.
    pub fn message(&self) -> String {
        let p = &self.params;
        format!(
            "too narrow for the bike: past x = {:.1} m no lane joins the start to the finish (x = {:.1} m) that \
             keeps {} m from every obstacle taller than {} m and {} m from the runway's edges and low kerbs \
             (room for the bike's body and its lean). The planners find no path, and a run is likely to end \
             there",
            self.reached_x_m, self.finish_x_m, p.obstacle_margin_m, p.body_clearance_m, p.edge_margin_m
        )
    }
}

/// `Some` when no lane the bike fits (the free space of `params`) joins the
/// start to the finish line of `terrain`; `None` when one does, and when
/// the map is beyond the planners' size bound (nothing is claimed then).
pub fn narrow_lane(terrain: &Terrain, params: &FreeSpaceParams) -> Option<NarrowLane> {
    check_terrain(Planner::PolygonDecomposition, terrain).ok()?;
    let finish_x_m = terrain.finish_x_m();
    let free = match FreeSpace::from_terrain(terrain, params) {
        Ok(free) => free,
        // Nothing left once the margins are taken: the lane ends at the start.
        Err(_) => return Some(NarrowLane { reached_x_m: terrain.start().x_m, finish_x_m, params: *params }),
    };
    let reached_x_m = start_piece_reach_x_m(&free)?;
    (reached_x_m < finish_x_m).then_some(NarrowLane { reached_x_m, finish_x_m, params: *params })
}

/// The largest x of the free polygon holding the start (or, when the start
/// itself is within a margin, the polygon nearest it): each polygon of the
/// free space is one connected piece.
fn start_piece_reach_x_m(free: &FreeSpace) -> Option<f64> {
    let s: DVec2 = free.start();
    let c = Coord { x: s.x, y: s.y };
    let point = geo::Point::new(s.x, s.y);
    let region = &free.region().0;
    let holding = region.iter().find(|p| p.intersects(&c));
    let piece = holding.or_else(|| {
        region.iter().min_by(|a, b| Euclidean.distance(&point, *a).total_cmp(&Euclidean.distance(&point, *b)))
    })?;
    piece.bounding_rect().map(|r| r.max().x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{builtin, ObstacleSpec, BUILTIN_NAMES};

    fn post(terrain: &Terrain, x_m: f64, y_m: f64, side_m: f64) -> Terrain {
        let mut spec = terrain.spec().clone();
        let h = side_m / 2.0;
        spec.obstacles.push(ObstacleSpec {
            polygon_m: vec![
                DVec2::new(x_m - h, y_m - h),
                DVec2::new(x_m + h, y_m - h),
                DVec2::new(x_m + h, y_m + h),
                DVec2::new(x_m - h, y_m + h),
            ],
            height_m: 1.0,
            occludes: false,
        });
        Terrain::from_spec(spec).unwrap()
    }

    #[test]
    fn a_post_leaving_two_gaps_narrower_than_the_bike_is_found_and_located() {
        // `straight`: a 1 m road along y = 0. A 0.4 m post on its centre
        // line leaves 0.3 m either side.
        let t = builtin("straight").unwrap();
        assert_eq!(narrow_lane(&t, &FreeSpaceParams::default()), None, "the bare road has a lane");
        let blocked = post(&t, 40.0, 0.0, 0.4);
        let n = narrow_lane(&blocked, &FreeSpaceParams::default()).expect("0.3 m gaps are too narrow");
        assert!(n.reached_x_m < 40.0 && n.reached_x_m > 39.0, "cut just before the post: {n:?}");
        assert!(n.message().contains("too narrow for the bike"), "{}", n.message());
        // A 10 cm post at the road's edge leaves a lane.
        assert_eq!(narrow_lane(&post(&t, 40.0, 0.45, 0.1), &FreeSpaceParams::default()), None);
    }

    #[test]
    fn the_built_ins_the_planners_drive_have_a_lane() {
        for name in BUILTIN_NAMES {
            let t = builtin(name).unwrap();
            if let Some(n) = narrow_lane(&t, &FreeSpaceParams::default()) {
                panic!("{name}: {}", n.message());
            }
        }
    }
}
