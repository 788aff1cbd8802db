//! What kind of terrain feature a position is at: the benchmark's answer to
//! "what ended this failed run?" (gate, skewed platform, bank, slope,
//! occluder, width, offset). It reads the terrain's own pieces and
//! obstacles, so it works on any terrain (the paper's, a generated one, a
//! hand-made file), not only on the generator's section log.
//!
//! A run usually ends a little after what caused it (a bike that clips a
//! gate post falls a metre on), so the window looks back along x further
//! than it looks ahead. Where several features lie in the window, the most
//! specific wins, in the order of [`FeatureKind::PRECEDENCE`].

use super::spec::{ObstacleSpec, PieceSpec, TerrainSpec};
use glam::DVec2;
use serde::Serialize;

/// The kinds of feature a failure is put down to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureKind {
    /// Two obstacles with a narrow gap between them (a gate's posts).
    Gate,
    /// A tall obstacle beside the road that hides what is behind it.
    Occluder,
    /// A platform whose far edge is shifted sideways (not a rectangle along x).
    SkewedPlatform,
    /// A banked road or platform.
    Bank,
    /// A road that climbs or drops, or a graded platform.
    Slope,
    /// A narrow road, or a joint where the width changes.
    Width,
    /// A lateral offset of the road (a bend).
    Offset,
    /// None of these: a straight, level road of ordinary width.
    Straight,
}

impl FeatureKind {
    /// Most specific first: the first kind found in the window wins.
    pub const PRECEDENCE: [FeatureKind; 8] = [
        FeatureKind::Gate,
        FeatureKind::Occluder,
        FeatureKind::SkewedPlatform,
        FeatureKind::Bank,
        FeatureKind::Slope,
        FeatureKind::Width,
        FeatureKind::Offset,
        FeatureKind::Straight,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            FeatureKind::Gate => "gate",
            FeatureKind::Occluder => "occluder",
            FeatureKind::SkewedPlatform => "skewed_platform",
            FeatureKind::Bank => "bank",
            FeatureKind::Slope => "slope",
            FeatureKind::Width => "width",
            FeatureKind::Offset => "offset",
            FeatureKind::Straight => "straight",
        }
    }
}

/// Every threshold of the classification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureParams {
    /// The window reaches this far behind the position along x, m (about
    /// 0.6 s at 25 km/h: the time from a mistake to the end it causes).
    pub behind_m: f64,
    /// … and this far ahead, m.
    pub ahead_m: f64,
    /// … and this far to either side, m.
    pub side_m: f64,
    /// Two obstacles overlapping along x with at most this gap between
    /// them sideways are a gate, m (the generator's gaps: 0.5–1.2 m).
    pub gate_max_gap_m: f64,
    /// A platform edge further than this from the x or y axis is skewed, deg.
    pub skew_min_deg: f64,
    /// A bank or grade below this is level, deg.
    pub level_max_deg: f64,
    /// A road rising faster than this is a slope (rise over run).
    pub slope_min: f64,
    /// A road narrower than this is narrow, m (the paper's roads are 1 m).
    pub narrow_width_m: f64,
    /// Roads in the window whose widths differ by more than this make a
    /// width change, m.
    pub width_change_m: f64,
    /// A road going sideways faster than this is an offset (run over rise).
    pub offset_min: f64,
}

impl Default for FeatureParams {
    fn default() -> Self {
        Self {
            behind_m: 4.0,
            ahead_m: 1.0,
            side_m: 2.5,
            gate_max_gap_m: 2.0,
            skew_min_deg: 1.0,
            level_max_deg: 0.5,
            slope_min: 0.02,
            narrow_width_m: 0.95,
            width_change_m: 0.05,
            offset_min: 0.05,
        }
    }
}

/// An axis-aligned window in the plane.
#[derive(Debug, Clone, Copy)]
struct Window {
    lo: DVec2,
    hi: DVec2,
}

impl Window {
    fn overlaps(&self, lo: DVec2, hi: DVec2) -> bool {
        lo.x <= self.hi.x && hi.x >= self.lo.x && lo.y <= self.hi.y && hi.y >= self.lo.y
    }

    fn overlaps_polygon(&self, polygon: &[DVec2]) -> bool {
        let (lo, hi) = bounds(polygon);
        self.overlaps(lo, hi)
    }
}

fn bounds(points: &[DVec2]) -> (DVec2, DVec2) {
    points
        .iter()
        .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

/// The feature at (`x_m`, `y_m`) on `spec` (see the module doc).
pub fn feature_at(spec: &TerrainSpec, x_m: f64, y_m: f64, p: &FeatureParams) -> FeatureKind {
    let w =
        Window { lo: DVec2::new(x_m - p.behind_m, y_m - p.side_m), hi: DVec2::new(x_m + p.ahead_m, y_m + p.side_m) };
    let found = features_in(spec, &w, p);
    FeatureKind::PRECEDENCE.into_iter().find(|k| found.contains(k)).unwrap_or(FeatureKind::Straight)
}

fn features_in(spec: &TerrainSpec, w: &Window, p: &FeatureParams) -> Vec<FeatureKind> {
    let mut found = Vec::new();
    let near: Vec<&ObstacleSpec> = spec.obstacles.iter().filter(|o| w.overlaps_polygon(&o.polygon_m)).collect();
    let is_gate_post = |i: usize| {
        let (a_lo, a_hi) = bounds(&near[i].polygon_m);
        near.iter().enumerate().any(|(j, o)| {
            let (b_lo, b_hi) = bounds(&o.polygon_m);
            let x_overlap = a_lo.x <= b_hi.x && b_lo.x <= a_hi.x;
            let gap = (b_lo.y - a_hi.y).max(a_lo.y - b_hi.y);
            j != i && x_overlap && gap > 0.0 && gap <= p.gate_max_gap_m
        })
    };
    for i in 0..near.len() {
        found.push(if is_gate_post(i) { FeatureKind::Gate } else { FeatureKind::Occluder });
    }
    let mut widths = Vec::new();
    for piece in &spec.pieces {
        match piece {
            PieceSpec::Platform(pl) => {
                if !w.overlaps_polygon(&pl.polygon_m) {
                    continue;
                }
                if is_skewed(&pl.polygon_m, p.skew_min_deg) {
                    found.push(FeatureKind::SkewedPlatform);
                }
                if pl.bank_deg.abs() > p.level_max_deg {
                    found.push(FeatureKind::Bank);
                }
                if pl.grade_deg.abs() > p.level_max_deg {
                    found.push(FeatureKind::Slope);
                }
            }
            PieceSpec::Road(r) => {
                let half = 0.5 * r.width_m;
                let mut in_window = false;
                for seg in r.centerline_m.windows(2) {
                    let (a, b) = (seg[0], seg[1]);
                    let (lo, hi) = (
                        a.truncate().min(b.truncate()) - DVec2::splat(half),
                        a.truncate().max(b.truncate()) + DVec2::splat(half),
                    );
                    if !w.overlaps(lo, hi) {
                        continue;
                    }
                    in_window = true;
                    let run = (b.truncate() - a.truncate()).length().max(1e-9);
                    if ((b.z - a.z) / run).abs() > p.slope_min {
                        found.push(FeatureKind::Slope);
                    }
                    let along = (b.x - a.x).abs().max(1e-9);
                    if ((b.y - a.y) / along).abs() > p.offset_min {
                        found.push(FeatureKind::Offset);
                    }
                }
                if in_window {
                    if r.bank_deg.abs() > p.level_max_deg {
                        found.push(FeatureKind::Bank);
                    }
                    if r.width_m < p.narrow_width_m {
                        found.push(FeatureKind::Width);
                    }
                    widths.push(r.width_m);
                }
            }
        }
    }
    let (w_lo, w_hi) = widths.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if widths.len() >= 2 && w_hi - w_lo > p.width_change_m {
        found.push(FeatureKind::Width);
    }
    found
}

/// A polygon with an edge that is neither along x nor along y (by more
/// than `min_deg`).
fn is_skewed(polygon: &[DVec2], min_deg: f64) -> bool {
    let n = polygon.len();
    (0..n).any(|i| {
        let d = polygon[(i + 1) % n] - polygon[i];
        if d.length() < 1e-9 {
            return false;
        }
        let deg = d.y.atan2(d.x).to_degrees().rem_euclid(90.0);
        deg.min(90.0 - deg) > min_deg
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::generator::generate;
    use crate::terrain::test_terrains::{build, spec_json, straight_road};
    use serde_json::json;

    fn at(spec: &TerrainSpec, x: f64, y: f64) -> FeatureKind {
        feature_at(spec, x, y, &FeatureParams::default())
    }

    #[test]
    fn a_straight_level_road_is_straight_and_a_gate_beats_an_occluder() {
        let t = build(&spec_json(straight_road(), json!([])));
        assert_eq!(at(t.spec(), 5.0, 0.0), FeatureKind::Straight);
        let posts = json!([
            { "polygon_m": [[8.0, 0.4], [8.8, 0.4], [8.8, 2.0], [8.0, 2.0]], "height_m": 1.0 },
            { "polygon_m": [[8.0, -2.0], [8.8, -2.0], [8.8, -0.4], [8.0, -0.4]], "height_m": 1.0 },
        ]);
        let t = build(&spec_json(straight_road(), posts));
        assert_eq!(at(t.spec(), 9.0, 0.0), FeatureKind::Gate, "just past the posts");
        assert_eq!(at(t.spec(), 2.0, 0.0), FeatureKind::Straight, "the gate is 6 m ahead: outside the window");
        let one = json!([{ "polygon_m": [[8.0, 0.8], [12.0, 0.8], [12.0, 2.0], [8.0, 2.0]], "height_m": 2.0 }]);
        let t = build(&spec_json(straight_road(), one));
        assert_eq!(at(t.spec(), 9.0, 0.0), FeatureKind::Occluder);
    }

    #[test]
    fn slopes_banks_narrow_roads_and_offsets_are_told_apart() {
        let sloped = json!([{ "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [5.0, 0.0, 3.0], [20.0, 0.0, 4.0]] }]);
        assert_eq!(at(build(&spec_json(sloped, json!([]))).spec(), 8.0, 0.0), FeatureKind::Slope);
        let banked = json!([{ "kind": "road", "width_m": 1.0, "bank_deg": 6.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] }]);
        assert_eq!(at(build(&spec_json(banked, json!([]))).spec(), 8.0, 0.0), FeatureKind::Bank);
        let narrow = json!([{ "kind": "road", "width_m": 0.8, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] }]);
        assert_eq!(at(build(&spec_json(narrow, json!([]))).spec(), 8.0, 0.0), FeatureKind::Width);
        let bend = json!([{ "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [4.0, 0.0, 3.0], [10.0, 2.0, 3.0], [20.0, 2.0, 3.0]] }]);
        assert_eq!(at(build(&spec_json(bend, json!([]))).spec(), 7.0, 1.0), FeatureKind::Offset);
    }

    #[test]
    fn a_generated_runways_skewed_platform_is_found_where_its_log_says() {
        // Find a generated runway with a skewed platform (the generator's
        // notes name its sections) and check the classifier sees it.
        let found = (0..200u64).map(|s| generate(s, 1.0)).find(|t| t.notes().contains("skewed platform"));
        let t = found.expect("a skewed platform among 200 hard runways");
        let skewed = t.spec().pieces.iter().find_map(|p| match p {
            PieceSpec::Platform(pl) if is_skewed(&pl.polygon_m, 1.0) => Some(pl.clone()),
            _ => None,
        });
        let pl = skewed.expect("a platform that is not a rectangle along x");
        let (lo, hi) = bounds(&pl.polygon_m);
        let kind = at(t.spec(), 0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y));
        assert!(matches!(kind, FeatureKind::SkewedPlatform | FeatureKind::Gate | FeatureKind::Occluder), "{kind:?}");
    }
}
