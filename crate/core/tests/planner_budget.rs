//! Planners under a budget (issue 38, item 4): a terrain beyond a planner's
//! bound is refused at once, naming the bound; every runway the project
//! uses stays within every bound.

use std::path::Path;
use std::time::Instant;
use sttw_core::planning::{
    check_free_space, check_terrain, plan, plan_baseline, FreeSpace, PlanError, Planner, PlannerParams, SizeBound,
};
use sttw_core::terrain::{builtin, generate, Terrain, BUILTIN_NAMES};

/// A valid runway `length_m` long along x: `roads` roads of `points`
/// centre-line points each, a 1 m road weaving ±0.5 m every 40 m.
fn long_runway(length_m: f64, roads: usize, points: usize) -> Terrain {
    runway(length_m, roads, points, 1.0, 0.5)
}

fn runway(length_m: f64, roads: usize, points: usize, width_m: f64, weave_m: f64) -> Terrain {
    let seg = length_m / (roads * (points - 1)) as f64;
    let mut pieces = Vec::new();
    for r in 0..roads {
        let pts: Vec<String> = (0..points)
            .map(|j| {
                let x = -3.0 + (r * (points - 1) + j) as f64 * seg;
                let y = if x > 5.0 { weave_m * (std::f64::consts::TAU * x / 40.0).sin() } else { 0.0 };
                format!("[{x:.6},{y:.6},3.0]")
            })
            .collect();
        pieces.push(format!(r#"{{"kind": "road", "width_m": {width_m}, "centerline_m": [{}]}}"#, pts.join(",")));
    }
    let json = format!(
        r#"{{"version": 1, "name": "long", "pieces": [{}], "start": {{"x_m": 0.0, "y_m": 0.0}},
            "finish_x_m": {}, "time_limit_s": 3600.0}}"#,
        pieces.join(","),
        length_m - 10.0
    );
    Terrain::from_json(&json).unwrap()
}

/// Every runway file of every suite under `suites/`.
fn suite_runways() -> Vec<(String, Terrain)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suites");
    let mut out = Vec::new();
    for dir in std::fs::read_dir(&root).unwrap() {
        let dir = dir.unwrap().path();
        for f in std::fs::read_dir(&dir).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|e| e == "json") && f.file_name().is_some_and(|n| n != "suite.json") {
                let text = std::fs::read_to_string(&f).unwrap();
                out.push((f.display().to_string(), Terrain::from_json(&text).unwrap()));
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn project_runways() -> Vec<(String, Terrain)> {
    let mut all = suite_runways();
    for n in BUILTIN_NAMES {
        all.push((format!("builtin {n}"), builtin(n).unwrap()));
    }
    for d in [0.0, 0.5, 1.0] {
        for seed in 0..40 {
            all.push((format!("gen {seed} @ {d}"), generate(seed, d)));
        }
    }
    all
}

fn terrain_vertices(t: &Terrain) -> usize {
    t.runway_parts().map(|(_, p)| p.len()).sum::<usize>()
        + t.spec().obstacles.iter().map(|o| o.polygon_m.len()).sum::<usize>()
}

fn free_vertices(f: &FreeSpace) -> usize {
    f.vertex_count()
}

/// The case of issue 38: a valid 9 km runway of 19 968 centre-line points
/// (78 roads of 256). Unbounded, Ryou's method had not ended after 150 s
/// and RRT* after 20 s; each planner now refuses it before any geometry,
/// naming the bound.
#[test]
fn the_9_km_runway_is_refused_by_every_planner_at_once_naming_the_bound() {
    let t = long_runway(9000.0, 78, 256);
    assert_eq!(t.spec().pieces.len(), 78);
    let params = PlannerParams::default();
    for p in Planner::ALL {
        let t0 = Instant::now();
        let plan = plan_baseline(p, &t, &params);
        assert!(t0.elapsed().as_secs_f64() < 5.0, "{}: {:?}", p.as_str(), t0.elapsed());
        let e = plan.result.unwrap_err();
        assert!(e.is_too_large(), "{}: {e}", p.as_str());
        assert!(matches!(e, PlanError::TooLarge { bound: SizeBound::TerrainVertices, .. }), "{e}");
        let msg = e.to_string();
        let want = format!("terrain too large for the `{}` planner: 79560 runway and obstacle outline vertices, over its bound of 8000 vertices (docs/limits.md, \"Planners\")", p.as_str());
        assert_eq!(msg, want);
        // The bike still gets the line ahead to follow (a result, no panic).
        assert!(plan.followed.len() >= 2);
    }
}

#[test]
fn an_evaluation_of_a_planner_on_a_too_large_runway_is_an_error_not_a_pass() {
    use sttw_core::env::Scenario;
    use sttw_core::eval::{evaluate, Driver, EvalError, Evaluation, Seeds};
    let t = long_runway(9000.0, 78, 256);
    for p in Planner::ALL {
        let job = Evaluation {
            driver: Driver { controller: p.as_str(), actor_onnx: None },
            scenario: Scenario::None,
            seeds: Seeds::new(0, 1).unwrap(),
        };
        let e = evaluate(std::slice::from_ref(&t), &job, 1).unwrap_err();
        assert!(matches!(e, EvalError::PlannerBudget { runway: 0, .. }), "{}: {e}", p.as_str());
        assert!(e.to_string().contains("terrain too large"), "{e}");
    }
}

/// Within the pre-geometry bounds but with a free space of more boundary
/// vertices than a planner takes: refused after the free space is built,
/// before the goal scan and the planner.
#[test]
fn a_free_space_with_too_many_vertices_is_refused_before_planning() {
    let t = long_runway(9000.0 / 78.0 * 6.0, 6, 256);
    let params = PlannerParams::default();
    let free = FreeSpace::from_terrain(&t, &params.free_space).unwrap();
    assert!(free.vertex_count() > 2000, "{}", free.vertex_count());
    for p in Planner::ALL {
        check_terrain(p, &t).unwrap();
        let t0 = Instant::now();
        let e = plan(p, &free, &params).unwrap_err();
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{}: {:?}", p.as_str(), t0.elapsed());
        assert!(matches!(e, PlanError::TooLarge { bound: SizeBound::FreeSpaceVertices, .. }), "{e}");
        assert!(e.to_string().contains("free-space boundary vertices, over its bound of 2000 vertices"), "{e}");
        let e = plan_baseline(p, &t, &params).result.unwrap_err();
        assert!(matches!(e, PlanError::TooLarge { bound: SizeBound::FreeSpaceVertices, .. }), "{e}");
    }
}

/// A straight road of two points, 1.2 km long: few vertices, but longer
/// than any planner takes.
#[test]
fn a_runway_longer_than_the_bound_is_refused_by_its_extent() {
    let json = r#"{"version": 1, "name": "far", "pieces": [{"kind": "road", "width_m": 1.0,
        "centerline_m": [[-3, 0, 3], [1197, 0, 3]]}], "start": {"x_m": 0.0, "y_m": 0.0},
        "finish_x_m": 1190.0, "time_limit_s": 600.0}"#;
    let t = Terrain::from_json(json).unwrap();
    for p in Planner::ALL {
        let e = plan_baseline(p, &t, &PlannerParams::default()).result.unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "terrain too large for the `{}` planner: 1200.0 m across (the longest side of its box), over its bound of 1000 m (docs/limits.md, \"Planners\")",
                p.as_str()
            )
        );
    }
}

/// Every runway the project uses (all of `suites/`, the built-ins,
/// generated ones at difficulty 0, 0.5 and 1) is within every bound, with
/// room: at most a third of each (generator version 2's arcs brought one
/// to 516 of the 2000 free-space vertices, 26%).
#[test]
fn every_project_runway_is_well_within_every_planners_bound() {
    let params = PlannerParams::default();
    for (name, t) in project_runways() {
        let free = FreeSpace::from_terrain(&t, &params.free_space).unwrap();
        for p in Planner::ALL {
            check_terrain(p, &t).unwrap_or_else(|e| panic!("{name}: {e}"));
            check_free_space(p, &free).unwrap_or_else(|e| panic!("{name}: {e}"));
            let b = p.budget();
            let (lo, hi) = free.bounds();
            assert!(
                3 * free.vertex_count() <= b.max_free_space_vertices,
                "{name}: {} free-space vertices, bound {}",
                free.vertex_count(),
                b.max_free_space_vertices
            );
            assert!(3.0 * (hi - lo).max_element() <= b.max_extent_m, "{name}");
            assert!(3 * terrain_vertices(&t) <= b.max_terrain_vertices, "{name}");
        }
    }
}

#[test]
#[ignore = "a measurement: cargo test --release -p sttw-core --test planner_budget -- --ignored --nocapture"]
fn measure_sizes_and_planning_times() {
    let params = PlannerParams::default();
    let (mut max_tv, mut max_fv, mut max_w, mut max_h) = (0, 0, 0.0_f64, 0.0_f64);
    for (name, t) in project_runways() {
        let free = FreeSpace::from_terrain(&t, &params.free_space).unwrap();
        let (lo, hi) = free.bounds();
        let (tv, fv) = (terrain_vertices(&t), free_vertices(&free));
        if tv > max_tv || fv > max_fv || hi.x - lo.x > max_w || hi.y - lo.y > max_h {
            println!("{name}: terrain {tv} vertices, free space {fv}, box {:.1} x {:.1} m", hi.x - lo.x, hi.y - lo.y);
        }
        max_tv = max_tv.max(tv);
        max_fv = max_fv.max(fv);
        max_w = max_w.max(hi.x - lo.x);
        max_h = max_h.max(hi.y - lo.y);
    }
    println!("project max: terrain {max_tv} vertices, free space {max_fv}, box {max_w:.1} x {max_h:.1} m");
    let env = |k: &str, d: f64| std::env::var(k).map_or(d, |s| s.parse().unwrap());
    let sizes: Vec<usize> =
        std::env::var("ROADS").map_or(vec![1, 2, 4, 8], |s| s.split(',').map(|x| x.parse().unwrap()).collect());
    let (points, width, weave, per_road) =
        (env("POINTS", 256.0) as usize, env("WIDTH", 1.0), env("WEAVE", 0.5), env("PER_ROAD_M", 9000.0 / 78.0));
    for roads in sizes {
        let len = roads as f64 * per_road;
        let t = runway(len, roads, points, width, weave);
        let t0 = Instant::now();
        let free = FreeSpace::from_terrain(&t, &params.free_space).unwrap();
        let t_free = t0.elapsed().as_secs_f64();
        let mut line = format!(
            "{roads} roads x {points} points, {width} m wide, {len:.0} m, terrain {} vertices, free space {}: free {t_free:.3} s",
            terrain_vertices(&t),
            free_vertices(&free)
        );
        for p in Planner::ALL {
            let t0 = Instant::now();
            let mut params = params;
            let r = sttw_core::planning::goal_point(&free, 0.5).and_then(|goal| {
                let raw = match p {
                    Planner::Apf => sttw_core::planning::plan_apf(&free, goal, &params.apf),
                    Planner::PolygonDecomposition => sttw_core::planning::plan_polygon_decomposition(&free, goal),
                    Planner::RrtStar => sttw_core::planning::plan_rrt_star(&free, goal, &params.rrt_star),
                }?;
                params.smoothing.relax_sweeps = 60;
                Ok(sttw_core::planning::smooth_path(&free, &raw, &params.smoothing))
            });
            line += &format!(
                ", {} {:.3} s ({})",
                p.as_str(),
                t0.elapsed().as_secs_f64(),
                if r.is_ok() { "ok" } else { "err" }
            );
        }
        println!("{line}");
    }
}

#[test]
#[ignore = "a measurement: the free space of a platform with `OBSTACLES` posts"]
fn measure_obstacles() {
    let n: usize = std::env::var("OBSTACLES").map_or(1000, |s| s.parse().unwrap());
    let side = (n as f64).sqrt().ceil() as usize;
    let posts: Vec<String> = (0..n)
        .map(|k| {
            let (x, y) = (5.0 + (k % side) as f64 * 2.0, -30.0 + (k / side) as f64 * 2.0);
            format!(
                r#"{{"polygon_m": [[{x},{y}],[{},{y}],[{},{}],[{x},{}]], "height_m": 1.0}}"#,
                x + 0.5,
                x + 0.5,
                y + 0.5,
                y + 0.5
            )
        })
        .collect();
    let json = format!(
        r#"{{"version": 1, "name": "posts", "pieces": [{{"kind": "platform", "z_m": 3.0,
            "polygon_m": [[-3,-32],[80,-32],[80,40],[-3,40]]}}], "obstacles": [{}],
            "start": {{"x_m": 0.0, "y_m": 0.0}}, "finish_x_m": 75.0, "time_limit_s": 60.0}}"#,
        posts.join(",")
    );
    let t = Terrain::from_json(&json).unwrap();
    let params = PlannerParams::default();
    let t0 = Instant::now();
    let free = FreeSpace::from_terrain(&t, &params.free_space).unwrap();
    println!(
        "{n} posts: terrain {} vertices, free space {} ({:.3} s)",
        terrain_vertices(&t),
        free.vertex_count(),
        t0.elapsed().as_secs_f64()
    );
}

#[test]
#[ignore = "a measurement: RRT* on a free space cut by a post (the tree fills what it reaches)"]
fn measure_rrt_cut() {
    let len: f64 = std::env::var("CUT_AT_M").map_or(20.0, |s| s.parse().unwrap());
    let json = format!(
        r#"{{"version": 1, "name": "cut", "pieces": [{{"kind": "road", "width_m": 1.0,
            "centerline_m": [[-3, 0, 3], [60, 0, 3]]}}], "obstacles": [{{"polygon_m":
            [[{len},-0.3],[{},-0.3],[{},0.6],[{len},0.6]], "height_m": 1.0}}],
            "start": {{"x_m": 0.0, "y_m": 0.0}}, "finish_x_m": 55.0, "time_limit_s": 60.0}}"#,
        len + 0.5,
        len + 0.5
    );
    let square = r#"{"version": 1, "name": "cut", "pieces": [{"kind": "platform", "z_m": 3.0,
        "polygon_m": [[-3,-10],[25,-10],[25,10],[-3,10]]}], "obstacles": [{"polygon_m":
        [[22,-10],[22.5,-10],[22.5,9.8],[22,9.8]], "height_m": 1.0}],
        "start": {"x_m": 0.0, "y_m": 0.0}, "finish_x_m": 24.0, "time_limit_s": 60.0}"#;
    let t = Terrain::from_json(if len < 0.0 { square } else { &json }).unwrap();
    let params = PlannerParams::default();
    for p in Planner::ALL {
        let t0 = Instant::now();
        let r = plan_baseline(p, &t, &params);
        println!(
            "cut at {len} m: {} {:.3} s: {:?}",
            p.as_str(),
            t0.elapsed().as_secs_f64(),
            r.result.err().map(|e| e.to_string())
        );
    }
}
