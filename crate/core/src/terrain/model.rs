//! [`Terrain`]: a checked terrain with the indexes its queries run on.
//!
//! Built once per episode set (from JSON, a built-in, or the generator);
//! the environment then asks it, every step, where the wheels stand
//! ([`Terrain::surface_at`]), whether the body hits something
//! ([`Terrain::obstacle_overlaps`]) and what the sensor sees
//! ([`Terrain::sense`]). Those queries read precomputed convex parts through
//! a uniform grid and never allocate.

use super::compile::{convex_parts, platform_plane, road_quads};
use super::error::TerrainError;
use super::geometry::{convex_overlap, Aabb};
use super::grid_index::GridIndex;
use super::limits::{TerrainLimits, TERRAIN_LIMITS};
use super::parts::{PartSet, SurfacePlane};
use super::reach::check_finish_reachable;
use super::reward::RewardSpec;
use super::spec::{PieceSpec, StartPose, TerrainSpec, FORMAT_VERSION};
use super::surface::Surface;
use super::validate::check_values;
use glam::DVec2;
use serde::Deserialize;

/// A terrain whose spec passed every check, ready for queries.
#[derive(Debug, Clone)]
pub struct Terrain {
    spec: TerrainSpec,
    reward: RewardSpec,
    pub(super) runway: PartSet,
    /// Surface plane of each runway part (same index).
    pub(super) surfaces: Vec<SurfacePlane>,
    pub(super) runway_index: GridIndex,
    pub(super) obstacles: PartSet,
    pub(super) obstacle_index: GridIndex,
    /// Top elevation of each obstacle (spec index).
    pub(super) obstacle_top_z_m: Vec<f64>,
    pub(super) obstacle_occludes: Vec<bool>,
    /// Highest runway surface anywhere: an occluder taller than this and
    /// than the eye blocks every sight line through it, no elevation needed.
    pub(super) max_surface_z_m: f64,
    bounds: Aabb,
}

impl Terrain {
    /// Parses and checks a terrain file. Never panics; every failure is a
    /// [`TerrainError`] naming the field and the rule.
    pub fn from_json(text: &str) -> Result<Terrain, TerrainError> {
        let lim = &TERRAIN_LIMITS;
        if text.len() > lim.max_json_bytes {
            return Err(TerrainError::TooLarge {
                what: "the terrain JSON (bytes)".into(),
                size: text.len(),
                max: lim.max_json_bytes,
            });
        }
        // The version decides the format, so read it before the rest.
        #[derive(Deserialize)]
        struct VersionProbe {
            version: Option<serde_json::Value>,
        }
        let probe: VersionProbe = serde_json::from_str(text).map_err(parse_error)?;
        match probe.version {
            Some(v) if v.as_u64() == Some(FORMAT_VERSION as u64) => {}
            Some(v) => {
                return Err(TerrainError::UnsupportedVersion { found: v.to_string(), supported: FORMAT_VERSION })
            }
            None => return Err(TerrainError::Parse { message: "missing field `version`".into() }),
        }
        let spec: TerrainSpec = serde_json::from_str(text).map_err(parse_error)?;
        Self::from_spec(spec)
    }

    /// Checks a spec and builds the query indexes.
    pub fn from_spec(spec: TerrainSpec) -> Result<Terrain, TerrainError> {
        let lim = &TERRAIN_LIMITS;
        check_values(&spec, lim)?;
        let mut runway = PartSet::default();
        let mut surfaces = Vec::new();
        for (i, piece) in spec.pieces.iter().enumerate() {
            match piece {
                PieceSpec::Road(r) => {
                    for (quad, plane) in road_quads(&format!("pieces[{i}]"), r, lim)? {
                        runway.push(&quad, i);
                        surfaces.push(plane);
                    }
                }
                PieceSpec::Platform(p) => {
                    let plane = platform_plane(p);
                    for part in convex_parts(&format!("pieces[{i}].polygon_m"), &p.polygon_m, lim)? {
                        runway.push(&part, i);
                        surfaces.push(plane);
                    }
                }
            }
        }
        let mut obstacles = PartSet::default();
        for (i, o) in spec.obstacles.iter().enumerate() {
            for part in convex_parts(&format!("obstacles[{i}].polygon_m"), &o.polygon_m, lim)? {
                obstacles.push(&part, i);
            }
        }
        let bounds = runway.bounds().union(obstacles.bounds());
        let max_surface_z_m = (0..runway.len())
            .flat_map(|i| runway.vertices(i).iter().map(move |&v| (i, v)))
            .map(|(i, v)| surfaces[i].z_at(v))
            .fold(spec.ground_z_m, f64::max);
        let mut t = Terrain {
            reward: spec.reward.clone().unwrap_or_else(|| RewardSpec::scaled_to(spec.finish_x_m)),
            runway_index: GridIndex::build(bounds, &runway, lim),
            obstacle_index: GridIndex::build(bounds, &obstacles, lim),
            runway,
            surfaces,
            obstacles,
            obstacle_top_z_m: Vec::new(),
            obstacle_occludes: spec.obstacles.iter().map(|o| o.occludes).collect(),
            max_surface_z_m,
            bounds,
            spec,
        };
        t.obstacle_top_z_m = t
            .spec
            .obstacles
            .iter()
            .map(|o| {
                let mean = o.polygon_m.iter().copied().sum::<DVec2>() / o.polygon_m.len() as f64;
                let base_z_m = o
                    .polygon_m
                    .iter()
                    .chain(std::iter::once(&mean))
                    .filter_map(|p| t.surface_at(p.x, p.y))
                    .map(|s| s.z_m)
                    .fold(t.spec.ground_z_m, f64::max);
                base_z_m + o.height_m
            })
            .collect();
        let start = t.spec.start;
        if !t.is_passable(start.x_m, start.y_m) {
            return Err(TerrainError::StartNotPassable { x_m: start.x_m, y_m: start.y_m });
        }
        check_finish_reachable(&t, lim)?;
        Ok(t)
    }

    /// The spec as JSON that `from_json` reads back: pretty, unless the
    /// indentation would take it past the loader's size limit
    /// (`max_json_bytes`), then compact (whatever the tool writes, it reads).
    pub fn to_json(&self) -> String {
        let pretty = serde_json::to_string_pretty(&self.spec).unwrap_or_default();
        if pretty.len() <= TERRAIN_LIMITS.max_json_bytes {
            return pretty;
        }
        serde_json::to_string(&self.spec).unwrap_or_default()
    }

    /// The name as a file name's stem: names are validated (letters,
    /// digits, `-_.` and spaces), and spaces become `_`.
    pub fn file_stem(&self) -> String {
        self.spec
            .name
            .chars()
            .map(|c| if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') { c } else { '_' })
            .collect()
    }

    pub fn spec(&self) -> &TerrainSpec {
        &self.spec
    }

    pub fn name(&self) -> &str {
        &self.spec.name
    }

    pub fn notes(&self) -> &str {
        &self.spec.notes
    }

    pub fn ground_z_m(&self) -> f64 {
        self.spec.ground_z_m
    }

    pub fn start(&self) -> StartPose {
        self.spec.start
    }

    pub fn finish_x_m(&self) -> f64 {
        self.spec.finish_x_m
    }

    pub fn time_limit_s(&self) -> f64 {
        self.spec.time_limit_s
    }

    /// The C1 steps in force: the file's, or the default rule's.
    pub fn reward(&self) -> &RewardSpec {
        &self.reward
    }

    /// Box around the runway and the obstacles.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Highest runway surface anywhere (m).
    pub fn max_surface_z_m(&self) -> f64 {
        self.max_surface_z_m
    }

    /// Limits the loader applied.
    pub fn limits() -> &'static TerrainLimits {
        &TERRAIN_LIMITS
    }

    /// The runway outlines as convex parts `(piece index, ccw vertices)`: a
    /// road gives one quadrilateral per segment (mitred), a non-convex
    /// platform its triangles. For drawing.
    pub fn runway_parts(&self) -> impl Iterator<Item = (usize, &[DVec2])> {
        (0..self.runway.len()).map(|i| (self.runway.parts[i].owner as usize, self.runway.vertices(i)))
    }

    /// Where pieces meet with a step higher than `max_step_m`
    /// ([`super::steps::height_steps`]): the runs that reach one end there.
    pub fn height_steps(&self, max_step_m: f64) -> Vec<super::steps::HeightStep> {
        super::steps::height_steps(self, max_step_m, &TERRAIN_LIMITS)
    }

    /// Top elevation of obstacle `index` (m), `None` past the last one.
    pub fn obstacle_top_z_m(&self, index: usize) -> Option<f64> {
        self.obstacle_top_z_m.get(index).copied()
    }

    /// The runway surface at (x, y), or `None` off the runway (a fall).
    /// Outlines are closed: a point on a road's edge is on the road. Where
    /// pieces overlap the highest surface wins.
    pub fn surface_at(&self, x_m: f64, y_m: f64) -> Option<Surface> {
        let p = DVec2::new(x_m, y_m);
        let tol = TERRAIN_LIMITS.boundary_tolerance_m;
        let mut best: Option<(f64, usize)> = None;
        for &i in self.runway_index.at(p) {
            let i = i as usize;
            if self.runway.contains(i, p, tol) {
                let z = self.surfaces[i].z_at(p);
                if best.is_none_or(|(bz, _)| z > bz) {
                    best = Some((z, i));
                }
            }
        }
        best.map(|(z_m, i)| {
            let gradient = self.surfaces[i].gradient;
            Surface {
                z_m,
                grade_rad: gradient.x.atan(),
                bank_rad: gradient.y.atan(),
                gradient,
                piece: self.runway.parts[i].owner as usize,
            }
        })
    }

    /// The obstacle whose footprint contains (x, y), the lowest index if
    /// several do.
    pub fn obstacle_at(&self, x_m: f64, y_m: f64) -> Option<usize> {
        let p = DVec2::new(x_m, y_m);
        let tol = TERRAIN_LIMITS.boundary_tolerance_m;
        self.obstacle_index
            .at(p)
            .iter()
            .filter(|&&i| self.obstacles.contains(i as usize, p, tol))
            .map(|&i| self.obstacles.parts[i as usize].owner as usize)
            .min()
    }

    /// On the runway and not inside an obstacle's footprint.
    pub fn is_passable(&self, x_m: f64, y_m: f64) -> bool {
        self.surface_at(x_m, y_m).is_some() && self.obstacle_at(x_m, y_m).is_none()
    }

    /// The lowest-index obstacle that a body overlaps: `footprint` a convex
    /// polygon in the map frame (either winding), occupying elevations
    /// `z_bottom_m..z_top_m`. An obstacle occupies its footprint from the
    /// canyon floor to its top; touching counts. `None` for an empty or
    /// non-finite footprint.
    pub fn obstacle_overlaps(&self, footprint: &[DVec2], z_bottom_m: f64, z_top_m: f64) -> Option<usize> {
        if footprint.is_empty()
            || !footprint.iter().all(|p| p.is_finite())
            || z_bottom_m.is_nan()
            || z_top_m.is_nan()
            || z_bottom_m > z_top_m
        {
            return None;
        }
        let bbox = Aabb::from_points(footprint);
        let cells = self.obstacle_index.cells_overlapping(&bbox)?;
        let mut hit: Option<usize> = None;
        for cy in cells.y0..=cells.y1 {
            for cx in cells.x0..=cells.x1 {
                for &i in self.obstacle_index.cell(cx, cy) {
                    let part = &self.obstacles.parts[i as usize];
                    let owner = part.owner as usize;
                    let top_z_m = self.obstacle_top_z_m[owner];
                    if hit.is_some_and(|h| h <= owner)
                        || !part.bbox.overlaps(&bbox)
                        || !(z_bottom_m <= top_z_m && z_top_m >= self.spec.ground_z_m)
                    {
                        continue;
                    }
                    if convex_overlap(self.obstacles.vertices(i as usize), footprint) {
                        hit = Some(owner);
                    }
                }
            }
        }
        hit
    }
}

impl TerrainSpec {
    /// Every check [`Terrain::from_spec`] runs (values, shapes, start,
    /// reachability), without keeping the result.
    pub fn validate(&self) -> Result<(), TerrainError> {
        Terrain::from_spec(self.clone()).map(|_| ())
    }
}

fn parse_error(e: serde_json::Error) -> TerrainError {
    TerrainError::Parse { message: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::super::test_terrains::{block, build, spec_json, straight_road, wide_platform};
    use super::*;
    use serde_json::{json, Value};

    fn error_of(v: &Value) -> TerrainError {
        Terrain::from_json(&v.to_string()).expect_err("terrain should be rejected")
    }

    fn field_of(e: &TerrainError) -> String {
        match e {
            TerrainError::NotFinite { field, .. }
            | TerrainError::OutOfRange { field, .. }
            | TerrainError::PointCount { field, .. }
            | TerrainError::SelfIntersecting { field, .. }
            | TerrainError::Degenerate { field, .. } => field.clone(),
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn surface_is_the_highest_overlapping_piece() {
        let pieces = json!([
            { "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] },
            { "kind": "platform", "z_m": 3.1, "polygon_m": [[4.0, -1.0], [6.0, -1.0], [6.0, 1.0], [4.0, 1.0]] }
        ]);
        let t = build(&spec_json(pieces, json!([])));
        assert_eq!(t.surface_at(5.0, 0.0).map(|s| (s.z_m, s.piece)), Some((3.1, 1)));
        assert_eq!(t.surface_at(3.0, 0.0).map(|s| (s.z_m, s.piece)), Some((3.0, 0)));
        assert_eq!(t.surface_at(5.0, 0.9).map(|s| s.piece), Some(1));
        assert!(t.surface_at(3.0, 0.9).is_none());
    }

    #[test]
    fn road_edges_belong_to_the_road() {
        let t = build(&spec_json(straight_road(), json!([])));
        assert!(t.surface_at(1.0, 0.5).is_some());
        assert!(t.surface_at(1.0, -0.5).is_some());
        assert!(t.surface_at(1.0, 0.5 + 1e-6).is_none());
        assert!(t.surface_at(f64::NAN, 0.0).is_none());
        assert!(t.surface_at(1e300, 0.0).is_none());
    }

    #[test]
    fn banked_road_rises_to_its_left() {
        let road = json!([{ "kind": "road", "width_m": 2.0, "bank_deg": 5.0,
            "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] }]);
        let t = build(&spec_json(road, json!([])));
        let s = t.surface_at(5.0, 0.8).unwrap();
        assert!((s.z_m - (3.0 + 0.8 * 5f64.to_radians().tan())).abs() < 1e-12);
        assert!((s.bank_rad - 5f64.to_radians()).abs() < 1e-12);
        assert!((s.bank_across_rad(0.0) - 5f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn bent_road_has_no_notch_at_its_outer_edge() {
        // A 20° bend at x = 10: the outer corner point (on the mitre line)
        // is on the road; just outside the mitre edge is not.
        let a = 20f64.to_radians();
        let road = json!([{ "kind": "road", "width_m": 1.0,
            "centerline_m": [[-3.0, 0.0, 3.0], [10.0, 0.0, 3.0], [10.0 + 10.0 * a.cos(), 10.0 * a.sin(), 3.0]] }]);
        let t = build(&spec_json(road, json!([])));
        let bisector = DVec2::new(-(a / 2.0).sin(), (a / 2.0).cos());
        let reach = 0.5 / (a / 2.0).cos();
        let outer = DVec2::new(10.0, 0.0) - bisector * reach;
        assert!(t.surface_at(outer.x, outer.y).is_some());
        let beyond = DVec2::new(10.0, 0.0) - bisector * (reach + 1e-6);
        assert!(t.surface_at(beyond.x, beyond.y).is_none());
        assert!(t.surface_at(10.0, -0.5).is_some());
    }

    #[test]
    fn obstacle_overlap_reports_the_first_obstacle_hit_in_its_height_range() {
        let obstacles = json!([block(5.0, 6.0, 0.4, 3.0, 1.0, true), block(5.5, 6.5, -3.0, -0.4, 0.5, true)]);
        let t = build(&spec_json(wide_platform(), obstacles));
        assert_eq!(t.obstacle_top_z_m(0), Some(4.0));
        let body = |x: f64, y: f64, half_w: f64| {
            vec![
                DVec2::new(x - 0.8, y - half_w),
                DVec2::new(x + 0.8, y - half_w),
                DVec2::new(x + 0.8, y + half_w),
                DVec2::new(x - 0.8, y + half_w),
            ]
        };
        assert_eq!(t.obstacle_overlaps(&body(5.5, 0.0, 0.3), 3.2, 4.2), None);
        assert_eq!(t.obstacle_overlaps(&body(5.5, 0.0, 0.45), 3.2, 4.2), Some(0));
        assert_eq!(t.obstacle_overlaps(&body(5.8, 0.0, 0.45), 3.2, 4.2), Some(0));
        // Above the lower block's top (3.5 m): only the left one is hit.
        assert_eq!(t.obstacle_overlaps(&body(6.3, -0.1, 0.35), 3.6, 4.2), None);
        assert_eq!(t.obstacle_overlaps(&body(6.3, -0.1, 0.35), 3.2, 4.2), Some(1));
        assert_eq!(t.obstacle_overlaps(&[], 3.2, 4.2), None);
        assert_eq!(t.obstacle_overlaps(&[DVec2::new(f64::NAN, 0.0)], 3.2, 4.2), None);
        assert!(!t.is_passable(5.5, 1.0));
        assert!(t.is_passable(5.5, 0.0));
    }

    #[test]
    fn spec_validate_reports_what_from_spec_would() {
        let t = build(&spec_json(straight_road(), json!([])));
        assert_eq!(t.spec().validate(), Ok(()));
        let mut bad = t.spec().clone();
        bad.finish_x_m = 50.0;
        assert!(matches!(bad.validate(), Err(TerrainError::FinishUnreachable { .. })));
    }

    #[test]
    fn json_round_trips() {
        let t = build(&spec_json(wide_platform(), json!([block(5.0, 6.0, 0.4, 3.0, 1.0, true)])));
        let again = Terrain::from_json(&t.to_json()).unwrap();
        assert_eq!(again.spec(), t.spec());
    }

    #[test]
    fn missing_reward_defaults_to_the_paper_steps_scaled_to_the_finish() {
        let t = build(&spec_json(straight_road(), json!([])));
        assert_eq!(t.reward(), &RewardSpec::scaled_to(10.0));
    }

    #[test]
    fn errors_name_the_field_and_rule() {
        let mut v = spec_json(straight_road(), json!([]));
        v["pieces"][0]["width_m"] = json!(-1.0);
        let e = error_of(&v);
        assert_eq!(field_of(&e), "pieces[0].width_m");
        assert!(e.to_string().contains("must be in [0.2, 50]"), "{e}");

        let mut v = spec_json(straight_road(), json!([]));
        v["pieces"][0]["centerline_m"][1][2] = json!(1e300);
        assert_eq!(field_of(&error_of(&v)), "pieces[0].centerline_m[1].z");

        let mut v = spec_json(straight_road(), json!([]));
        v["time_limit_s"] = json!(0.0);
        assert_eq!(field_of(&error_of(&v)), "time_limit_s");

        let mut v = spec_json(straight_road(), json!([block(5.0, 6.0, 0.4, 3.0, 1.0, true)]));
        v["obstacles"][0]["height_m"] = json!(0.0);
        assert_eq!(field_of(&error_of(&v)), "obstacles[0].height_m");

        let mut v = spec_json(straight_road(), json!([]));
        v["reward"] =
            json!({ "c1_steps": [{ "up_to_x_m": 5.0, "c1": 0.0 }, { "up_to_x_m": 4.0, "c1": 1.0 }], "c1_beyond": 2.0 });
        assert_eq!(field_of(&error_of(&v)), "reward.c1_steps[1].up_to_x_m");

        // Reward steps so large an episode's return would overflow.
        let mut v = spec_json(straight_road(), json!([]));
        v["reward"] = json!({ "c1_steps": [{ "up_to_x_m": 5.0, "c1": 1e308 }], "c1_beyond": 2.0 });
        assert_eq!(field_of(&error_of(&v)), "reward.c1_steps[0].c1");
    }

    #[test]
    fn a_large_terrain_written_by_to_json_reads_back() {
        // 999 twenty-sided obstacles beside the road: about 0.5 MB of
        // compact JSON, past the loader's limit once indented.
        let ring = |cx: f64, cy: f64| {
            (0..20)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::TAU / 20.0;
                    json!([cx + 0.3 * a.cos(), cy + 0.3 * a.sin()])
                })
                .collect::<Vec<_>>()
        };
        let obstacles: Vec<Value> = (0..999).map(|i| json!({"polygon_m": ring(1.0 + (i % 100) as f64 * 0.9, 3.0 + (i / 100) as f64), "height_m": 1.0, "occludes": false})).collect();
        let v = spec_json(straight_road(), json!(obstacles));
        let t = Terrain::from_json(&v.to_string()).unwrap();
        let written = t.to_json();
        assert!(
            serde_json::to_string_pretty(t.spec()).unwrap().len() > TERRAIN_LIMITS.max_json_bytes,
            "the test needs a terrain whose pretty JSON is past the limit"
        );
        assert_eq!(Terrain::from_json(&written).unwrap().spec(), t.spec());
        assert_eq!(t.file_stem(), t.name());
    }

    #[test]
    fn a_name_that_would_be_a_path_or_is_too_long_is_refused() {
        for bad in ["../x", "/etc/passwd", "a/b", "a\\b", "nul\u{0}", "", ".hidden", " lead"] {
            let mut v = spec_json(straight_road(), json!([]));
            v["name"] = json!(bad);
            let e = error_of(&v);
            assert!(matches!(e, TerrainError::BadName { .. }), "{bad:?}: {e}");
        }
        let mut v = spec_json(straight_road(), json!([]));
        v["name"] = json!("x".repeat(900_000));
        assert!(matches!(error_of(&v), TerrainError::BadName { .. } | TerrainError::TooLarge { .. }));
        for good in ["hand", "generated-1000003-0.50", "my runway 2", "Übungsbahn_1"] {
            let mut v = spec_json(straight_road(), json!([]));
            v["name"] = json!(good);
            assert!(Terrain::from_json(&v.to_string()).is_ok(), "{good}");
        }
    }

    #[test]
    fn self_intersecting_outlines_are_rejected() {
        let mut pieces = straight_road();
        pieces.as_array_mut().unwrap().push(json!({ "kind": "platform", "z_m": 3.0,
            "polygon_m": [[4.0, -1.0], [6.0, 1.0], [6.0, -1.0], [4.0, 1.0]] }));
        let e = error_of(&spec_json(pieces, json!([])));
        assert!(matches!(&e, TerrainError::SelfIntersecting { field, .. } if field == "pieces[1].polygon_m"), "{e}");

        let mut o = block(5.0, 6.0, 0.6, 2.0, 1.0, true);
        o["polygon_m"] = json!([[5.0, 0.6], [6.0, 2.0], [6.0, 0.6], [5.0, 2.0]]);
        let e = error_of(&spec_json(straight_road(), json!([o])));
        assert_eq!(field_of(&e), "obstacles[0].polygon_m");
    }

    #[test]
    fn non_convex_platform_is_accepted_and_queried_exactly() {
        let mut pieces = straight_road();
        pieces.as_array_mut().unwrap().push(json!({ "kind": "platform", "z_m": 3.0,
            "polygon_m": [[4.0, 0.0], [8.0, 0.0], [8.0, 3.0], [7.0, 3.0], [7.0, 1.0], [4.0, 1.0]] }));
        let t = build(&spec_json(pieces, json!([])));
        assert!(t.surface_at(7.5, 2.5).is_some());
        assert!(t.surface_at(5.0, 2.0).is_none());
        assert!(t.surface_at(5.0, 0.9).is_some());
    }

    #[test]
    fn start_off_the_runway_is_rejected() {
        let mut v = spec_json(straight_road(), json!([]));
        v["start"]["y_m"] = json!(0.6);
        assert!(matches!(error_of(&v), TerrainError::StartNotPassable { .. }));
        let v = spec_json(straight_road(), json!([block(-0.5, 0.5, -0.2, 0.2, 1.0, true)]));
        assert!(matches!(error_of(&v), TerrainError::StartNotPassable { .. }));
    }

    #[test]
    fn finish_behind_a_gap_or_a_wall_is_unreachable() {
        let pieces = json!([
            { "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [5.0, 0.0, 3.0]] },
            { "kind": "road", "width_m": 1.0, "centerline_m": [[5.2, 0.0, 3.0], [20.0, 0.0, 3.0]] }
        ]);
        let e = error_of(&spec_json(pieces, json!([])));
        assert!(
            matches!(e, TerrainError::FinishUnreachable { reached_x_m, .. } if (reached_x_m - 5.0).abs() < 0.11),
            "{e}"
        );

        let wall = block(6.0, 6.5, -1.0, 1.0, 0.1, false);
        let e = error_of(&spec_json(straight_road(), json!([wall])));
        assert!(matches!(e, TerrainError::FinishUnreachable { .. }), "{e}");

        // Gaps narrower than the fill's 0.1 m cell, at any offset from its
        // cell centres, straight across the road and skewed: 5 cm and 3 cm.
        for (gap_m, at) in [(0.05, 5.0), (0.05, 5.03), (0.05, 5.071), (0.03, 5.012), (0.03, 5.0551)] {
            let pieces = json!([
                { "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [at, 0.0, 3.0]] },
                { "kind": "road", "width_m": 1.0, "centerline_m": [[at + gap_m, 0.0, 3.0], [20.0, 0.0, 3.0]] }
            ]);
            let e = error_of(&spec_json(pieces, json!([])));
            assert!(matches!(e, TerrainError::FinishUnreachable { .. }), "a {gap_m} m gap at {at} m: {e}");
        }
        // A 4 cm sliver of obstacle across the road.
        let sliver = block(6.013, 6.053, -1.0, 1.0, 0.1, false);
        assert!(matches!(
            error_of(&spec_json(straight_road(), json!([sliver]))),
            TerrainError::FinishUnreachable { .. }
        ));
    }

    #[test]
    fn slit_of_0_4_m_keeps_the_finish_reachable() {
        let slit = json!([block(6.0, 6.5, 0.2, 1.0, 0.2, false), block(6.0, 6.5, -1.0, -0.2, 0.2, false)]);
        build(&spec_json(straight_road(), slit));
        // Skewed by 30°, it still holds cell centres.
        let road = json!([{ "kind": "road", "width_m": 0.4, "centerline_m": [[-1.0, 0.0, 3.0], [5.0, 0.0, 3.0], [10.0, 2.887, 3.0], [12.0, 2.887, 3.0]] }]);
        build(&spec_json(road, json!([])));
    }

    #[test]
    fn road_bends_that_fold_over_are_rejected() {
        let road = json!([{ "kind": "road", "width_m": 2.0,
            "centerline_m": [[-3.0, 0.0, 3.0], [5.0, 0.0, 3.0], [5.3, 0.3, 3.0], [5.3, 3.0, 3.0]] }]);
        let e = error_of(&spec_json(road, json!([])));
        assert!(
            matches!(&e, TerrainError::Degenerate { field, .. } if field.starts_with("pieces[0].centerline_m")),
            "{e}"
        );
        let sharp = json!([{ "kind": "road", "width_m": 1.0,
            "centerline_m": [[-3.0, 0.0, 3.0], [5.0, 0.0, 3.0], [4.0, 5.0, 3.0], [20.0, 5.0, 3.0]] }]);
        assert_eq!(field_of(&error_of(&spec_json(sharp, json!([])))), "pieces[0].centerline_m[1]");
    }

    #[test]
    fn oversized_inputs_are_rejected() {
        let huge = " ".repeat(TERRAIN_LIMITS.max_json_bytes + 1);
        assert!(matches!(Terrain::from_json(&huge), Err(TerrainError::TooLarge { .. })));

        let piece = json!({ "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] });
        let pieces = Value::Array(vec![piece; TERRAIN_LIMITS.max_pieces + 1]);
        assert!(matches!(error_of(&spec_json(pieces, json!([]))), TerrainError::TooLarge { .. }));

        let ring: Vec<Value> = (0..300)
            .map(|k| {
                let a = k as f64 / 300.0 * std::f64::consts::TAU;
                json!([5.0 + a.cos(), a.sin()])
            })
            .collect();
        let mut pieces = straight_road();
        pieces.as_array_mut().unwrap().push(json!({ "kind": "platform", "z_m": 3.0, "polygon_m": ring }));
        let e = error_of(&spec_json(pieces, json!([])));
        assert!(
            matches!(&e, TerrainError::PointCount { field, count: 300, .. } if field == "pieces[1].polygon_m"),
            "{e}"
        );
    }

    #[test]
    fn unknown_version_and_unknown_fields_are_rejected() {
        let mut v = spec_json(straight_road(), json!([]));
        v["version"] = json!(2);
        assert!(matches!(error_of(&v), TerrainError::UnsupportedVersion { .. }));
        v["version"] = json!("1");
        assert!(matches!(error_of(&v), TerrainError::UnsupportedVersion { .. }));
        let mut v = spec_json(straight_road(), json!([]));
        v["pieces"][0]["widht_m"] = json!(1.0);
        let e = error_of(&v);
        assert!(matches!(&e, TerrainError::Parse { message } if message.contains("widht_m")), "{e}");
        let mut v = spec_json(straight_road(), json!([]));
        v.as_object_mut().unwrap().remove("version");
        assert!(matches!(error_of(&v), TerrainError::Parse { .. }));
    }

    #[test]
    fn garbage_never_panics() {
        let good = build(&spec_json(wide_platform(), json!([block(5.0, 6.0, 0.4, 3.0, 1.0, true)]))).to_json();
        let mut inputs: Vec<String> = vec![
            String::new(),
            "{".into(),
            "null".into(),
            "[]".into(),
            "{\"version\":1}".into(),
            "{\"version\":1e400}".into(),
            "[".repeat(100_000),
            "{\"version\":1,\"pieces\":".to_string() + &"[".repeat(10_000),
            "\u{0}\u{1}\u{fffd}".into(),
        ];
        // Every truncation of a valid file.
        inputs.extend((0..good.len()).step_by(7).map(|n| good[..n].to_string()));
        // Numbers replaced by extremes.
        for extreme in ["1e308", "-1e308", "1e999", "0", "-0", "5e-324", "18446744073709551616"] {
            let mut out = String::new();
            let mut in_number = false;
            for ch in good.chars() {
                let numeric = ch.is_ascii_digit() || ch == '.' || ch == '-';
                if numeric && !in_number {
                    out.push_str(extreme);
                }
                if !numeric {
                    out.push(ch);
                }
                in_number = numeric;
            }
            inputs.push(out);
        }
        // Deterministic byte noise.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..200 {
            let s: String = (0..64)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let alphabet = b"{}[]\",:0123456789.e-truefalsnul versionpiecesxyz_m ";
                    alphabet[(state % alphabet.len() as u64) as usize] as char
                })
                .collect();
            inputs.push(s);
        }
        for text in &inputs {
            let _ = Terrain::from_json(text);
        }
    }
}
