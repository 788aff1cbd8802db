//! The planners on small hand-made maps.

use super::*;
use crate::terrain::Terrain;
use glam::DVec2;

/// A terrain from its pieces and obstacles (JSON snippets), finish at 30 m.
fn map(pieces: &str, obstacles: &str) -> Terrain {
    let json = format!(
        r#"{{"version": 1, "name": "hand", "pieces": [{pieces}], "obstacles": [{obstacles}],
            "start": {{"x_m": 0.0, "y_m": 0.0}}, "finish_x_m": 30.0, "time_limit_s": 6.0}}"#
    );
    Terrain::from_json(&json).unwrap()
}

fn road(points: &str, width_m: f64) -> String {
    format!(r#"{{"kind": "road", "width_m": {width_m}, "centerline_m": {points}}}"#)
}

fn straight() -> Terrain {
    map(&road("[[-3,0,3],[33,0,3]]", 1.0), "")
}

fn offset() -> Terrain {
    map(&road("[[-3,0,3],[10,0,3],[16,1.0,3],[33,1.0,3]]", 1.0), "")
}

/// A 1 m road onto a 3 m wide platform with two 1 m posts leaving a gap of
/// `gap_m` centred 0.4 m left of the road, then a 1 m road on.
fn gate(gap_m: f64) -> Terrain {
    let (c, h) = (0.4, gap_m / 2.0);
    let platform = r#"{"kind": "platform", "polygon_m": [[8,-1.5],[20,-1.5],[20,1.5],[8,1.5]], "z_m": 3.0}"#;
    let post = |y0: f64, y1: f64| {
        format!(
            r#"{{"polygon_m": [[13.5,{y0}],[14.5,{y0}],[14.5,{y1}],[13.5,{y1}]], "height_m": 1.0, "occludes": false}}"#
        )
    };
    let pieces = format!("{},{platform},{}", road("[[-3,0,3],[8.5,0,3]]", 1.0), road("[[19.5,0,3],[33,0,3]]", 1.0));
    map(&pieces, &format!("{},{}", post(c + h, 1.5), post(-1.5, c - h)))
}

/// Every 2 cm along `path`, the point and the points `margin_m` to either
/// side of the path are passable on the terrain.
fn assert_stays_passable(terrain: &Terrain, path: &[DVec2], margin_m: f64, what: &str) {
    for w in path.windows(2) {
        let d = w[1] - w[0];
        let len = d.length();
        let n = (len / 0.02).ceil().max(1.0) as usize;
        let side = d.perp().normalize_or_zero() * margin_m;
        for k in 0..=n {
            let p = w[0] + d * (k as f64 / n as f64);
            for q in [p, p + side, p - side] {
                assert!(terrain.is_passable(q.x, q.y), "{what}: ({:.3}, {:.3}) is not passable", q.x, q.y);
            }
        }
    }
}

fn crosses_finish(path: &[DVec2]) -> bool {
    path.first().is_some_and(|p| p.x < 1.0) && path.last().is_some_and(|p| p.x >= 30.0)
}

fn small_rrt() -> RrtStarParams {
    RrtStarParams { max_iterations: 8_000, refine_iterations: 500, ..Default::default() }
}

fn planners() -> [(Planner, PlannerParams); 3] {
    let p = PlannerParams { rrt_star: small_rrt(), ..Default::default() };
    [(Planner::Apf, p), (Planner::PolygonDecomposition, p), (Planner::RrtStar, p)]
}

#[test]
fn every_planner_crosses_a_straight_road_inside_its_lane() {
    let t = straight();
    for (planner, params) in planners() {
        let (_, path) = plan_on_terrain(planner, &t, &params).unwrap_or_else(|e| panic!("{planner:?}: {e}"));
        assert!(crosses_finish(&path.smoothed), "{planner:?}");
        // The lane is the road less 0.15 m each side: 0.14 m of it is checked.
        assert_stays_passable(&t, &path.raw, 0.14, planner.as_str());
        assert_stays_passable(&t, &path.smoothed, 0.14, planner.as_str());
    }
}

#[test]
fn every_planner_follows_a_road_with_a_lateral_offset() {
    let t = offset();
    for (planner, params) in planners() {
        let (free, path) = plan_on_terrain(planner, &t, &params).unwrap_or_else(|e| panic!("{planner:?}: {e}"));
        assert!(crosses_finish(&path.smoothed), "{planner:?}");
        assert!(path.smoothed.last().unwrap().y > 0.8, "{planner:?} ends on the shifted road");
        assert_stays_passable(&t, &path.smoothed, 0.14, planner.as_str());
        assert!(path.smoothed.iter().all(|&p| free.contains(p)));
    }
}

#[test]
fn polygon_decomposition_and_rrt_star_thread_a_gate_apf_reports_where_it_stalls() {
    let t = gate(0.8);
    for (planner, params) in planners() {
        match plan_on_terrain(planner, &t, &params) {
            Ok((_, path)) => {
                assert!(crosses_finish(&path.smoothed), "{planner:?}");
                // Through the gap (y 0.0..0.8 at x 13.5..14.5), kept 0.29 m off the posts.
                assert_stays_passable(&t, &path.smoothed, 0.14, planner.as_str());
                let at_gate = path.smoothed.iter().filter(|p| (13.5..=14.5).contains(&p.x));
                assert!(
                    at_gate.clone().count() > 0 && at_gate.clone().all(|p| (0.29..=0.51).contains(&p.y)),
                    "{planner:?}"
                );
            }
            Err(PlanError::LocalMinimum { at, partial }) if planner == Planner::Apf => {
                // APF may stall in front of the posts: a result, with its path so far.
                assert!(at.x < 14.5 && partial.len() > 10);
                assert_stays_passable(&t, &partial, 0.14, "apf partial");
            }
            Err(e) => panic!("{planner:?}: {e}"),
        }
    }
}

#[test]
fn a_gap_narrower_than_twice_the_margin_is_a_reported_failure() {
    // 0.5 m between 1 m posts: the body's 0.3 m margin on each side closes it.
    let t = gate(0.5);
    for (planner, params) in planners() {
        let err = plan_on_terrain(planner, &t, &params).expect_err(planner.as_str());
        let expected = match planner {
            Planner::Apf => matches!(err, PlanError::LocalMinimum { .. }),
            Planner::PolygonDecomposition => err == PlanError::Disconnected,
            Planner::RrtStar => matches!(err, PlanError::NotReached { .. }),
        };
        assert!(expected, "{planner:?}: {err}");
        assert!(!err.to_string().is_empty());
    }
}

#[test]
fn a_start_inside_the_margin_is_an_error_not_a_panic() {
    let runway =
        vec![vec![DVec2::new(-3.0, -0.5), DVec2::new(33.0, -0.5), DVec2::new(33.0, 0.5), DVec2::new(-3.0, 0.5)]];
    let free = FreeSpace::from_parts(&runway, &[], DVec2::new(0.0, 0.45), 30.0, &FreeSpaceParams::default()).unwrap();
    for (planner, params) in planners() {
        assert!(matches!(plan(planner, &free, &params), Err(PlanError::StartNotFree { .. })), "{planner:?}");
    }
    let too_wide = FreeSpaceParams { edge_margin_m: 0.6, ..Default::default() };
    assert!(matches!(
        FreeSpace::from_parts(&runway, &[], DVec2::ZERO, 30.0, &too_wide),
        Err(PlanError::NoFreeSpace { .. })
    ));
}

#[test]
fn rrt_star_is_deterministic_per_seed() {
    let t = offset();
    let free = FreeSpace::from_terrain(&t, &FreeSpaceParams::default()).unwrap();
    let goal = goal_point(&free, 0.5).unwrap();
    let run = |seed| plan_rrt_star(&free, goal, &RrtStarParams { seed, ..small_rrt() }).unwrap();
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}

#[test]
fn smoothing_keeps_the_ends_and_removes_kinks() {
    let free = FreeSpace::from_terrain(&straight(), &FreeSpaceParams::default()).unwrap();
    let zigzag: Vec<DVec2> =
        (0..=60).map(|k| DVec2::new(k as f64 * 0.5, if k % 2 == 0 { -0.2 } else { 0.2 })).collect();
    let s = smooth_path(&free, &zigzag, &SmoothingParams::default());
    assert_eq!(s.first(), zigzag.first());
    assert_eq!(s.last(), zigzag.last());
    assert!(s.iter().all(|&p| free.contains(p)));
    let max_turn = s.windows(3).map(|w| (w[1] - w[0]).angle_to(w[2] - w[1]).abs()).fold(0.0, f64::max);
    assert!(max_turn < 0.1, "largest turn between 0.25 m steps {max_turn} rad");
}

#[test]
fn planner_names_round_trip_and_table2_gains_are_per_terrain() {
    for p in Planner::ALL {
        assert_eq!(Planner::from_name(p.as_str()), Some(p));
    }
    assert_eq!(Planner::from_name("pid"), None);
    let t = |name: &str| crate::terrain::builtin(name).unwrap();
    assert_eq!(paper_k_rid(&t("test1"), Planner::Apf), 6.0);
    assert_eq!(paper_k_rid(&t("test1"), Planner::PolygonDecomposition), 5.5);
    assert_eq!(paper_k_rid(&t("test3"), Planner::RrtStar), 5.0);
    assert_eq!(paper_k_rid(&t("straight"), Planner::RrtStar), 9.0);
}

#[test]
fn table2_gains_follow_the_built_in_itself_not_a_terrain_named_like_it() {
    // A user's terrain that calls itself `test3` is not test 3: the
    // training terrain's runways under test 3's name get the default gain.
    let mut spec = crate::terrain::builtin("training").unwrap().spec().clone();
    spec.name = "test3".into();
    let impostor = crate::terrain::Terrain::from_spec(spec).unwrap();
    assert_eq!(impostor.name(), "test3");
    assert_eq!(paper_k_rid(&impostor, Planner::RrtStar), 9.0);
    // The name is part of the spec: a renamed copy of test 3 is a user's
    // terrain too.
    let mut renamed = crate::terrain::builtin("test3").unwrap().spec().clone();
    renamed.name = "mine".into();
    assert_eq!(paper_k_rid(&crate::terrain::Terrain::from_spec(renamed).unwrap(), Planner::RrtStar), 9.0);
}
