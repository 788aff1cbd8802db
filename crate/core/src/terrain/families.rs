//! The feature families a runway is built from, read from its pieces and
//! obstacles: what the terrain format can express, named the way a person
//! building a runway in the editor would (an S-bend through platforms, a
//! blind exit, a narrow climb, …).
//!
//! Why: to say which of these the generator produces and how often
//! (`sttw suite families`), and to count a controller's passes by family
//! on a split. It reads the terrain file itself, not the generator's
//! section log, so a hand-made runway, a paper terrain and a generated one
//! are classified by the same rules. Unlike [`super::feature`] (which one
//! feature a failed run ended at), a runway has every family it contains.
//!
//! Every threshold is a [`FamilyParams`] field.

use super::spec::{ObstacleSpec, PieceSpec, PlatformSpec, RoadSpec, TerrainSpec};
use glam::{DVec2, DVec3};
use serde::Serialize;

/// The families of runway features the format can build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Platforms crossed with a lateral shift, consecutive ones to opposite
    /// sides (an S-bend through platforms).
    PlatformAlternation,
    /// A tall occluder beside the runway, with the road turning toward its
    /// side just behind it: where the road leaves is hidden.
    BlindExit,
    /// A narrow road that climbs or descends.
    NarrowClimb,
    /// A passage between two obstacles narrower than the road leading in.
    NarrowPassage,
    /// Small posts standing on the runway, alternately left and right of
    /// its centre: a line that weaves between them.
    Slalom,
    /// A road whose heading turns the same way over several short segments
    /// (an arc), not one kink.
    Curve,
    /// A long straight road segment well off the runway's axis.
    Diagonal,
    /// Two or more gates one after the other.
    GateSequence,
    /// A lateral move followed by its mirror image (same length, same size,
    /// the other side).
    Mirrored,
    /// A banked road or platform.
    Bank,
}

impl Family {
    /// Every family, in the order tables list them.
    pub const ALL: [Family; 10] = [
        Family::PlatformAlternation,
        Family::BlindExit,
        Family::NarrowClimb,
        Family::NarrowPassage,
        Family::Slalom,
        Family::Curve,
        Family::Diagonal,
        Family::GateSequence,
        Family::Mirrored,
        Family::Bank,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Family::PlatformAlternation => "platform_alternation",
            Family::BlindExit => "blind_exit",
            Family::NarrowClimb => "narrow_climb",
            Family::NarrowPassage => "narrow_passage",
            Family::Slalom => "slalom",
            Family::Curve => "curve",
            Family::Diagonal => "diagonal",
            Family::GateSequence => "gate_sequence",
            Family::Mirrored => "mirrored",
            Family::Bank => "bank",
        }
    }

    /// The family named `name` (as [`Family::as_str`] writes it).
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.as_str() == name)
    }
}

/// Every threshold of the classification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyParams {
    /// A platform's exit road this far or more to the side of its entry
    /// road is a lateral shift through it, m.
    pub shift_min_m: f64,
    /// Two obstacles overlapping along x with at most this gap between them
    /// are a gate, m (as [`super::feature::FeatureParams::gate_max_gap_m`]).
    pub gate_max_gap_m: f64,
    /// A passage narrower than the road by at least this is narrow, m.
    pub passage_narrower_by_m: f64,
    /// Gates whose centres are this far apart along x or less are in
    /// sequence, m; and at least `gate_min_spacing_m` (two pairs at one x
    /// are one gate).
    pub gate_max_spacing_m: f64,
    pub gate_min_spacing_m: f64,
    /// An occluder hiding an exit is at least this tall, m.
    pub blind_min_height_m: f64,
    /// … and the road turns toward its side at a joint no further than this
    /// past its far end along x, m, and no further than `blind_side_m`
    /// sideways from it.
    pub blind_reach_m: f64,
    pub blind_side_m: f64,
    /// A turn at a road joint smaller than this is none, deg.
    pub turn_min_deg: f64,
    /// A road at most this wide is narrow, m.
    pub narrow_width_m: f64,
    /// A climb or descent is at least this steep, deg, over at least
    /// `climb_min_length_m` of road.
    pub climb_min_deg: f64,
    pub climb_min_length_m: f64,
    /// A post's footprint is at most this large, m².
    pub post_max_area_m2: f64,
    /// Posts weaved between: at least this many in a row, alternating sides,
    /// each `post_min_spacing_m` to `post_max_spacing_m` along x after the
    /// one before.
    pub slalom_min_posts: usize,
    pub post_min_spacing_m: f64,
    pub post_max_spacing_m: f64,
    /// An arc: at least this many joints in a row turning the same way, each
    /// by at most `curve_max_turn_deg`, together at least
    /// `curve_min_total_deg`.
    pub curve_min_joints: usize,
    pub curve_max_turn_deg: f64,
    pub curve_min_total_deg: f64,
    /// A diagonal: a road segment at least this far off +x, deg, over at
    /// least `diagonal_min_length_m`.
    pub diagonal_min_deg: f64,
    pub diagonal_min_length_m: f64,
    /// A mirrored pair: two lateral moves whose lengths agree and whose
    /// sideways sizes cancel within this share of their size.
    pub mirror_tolerance: f64,
    /// A bank below this is level, deg.
    pub bank_min_deg: f64,
}

impl Default for FamilyParams {
    fn default() -> Self {
        Self {
            shift_min_m: 0.3,
            gate_max_gap_m: 2.0,
            passage_narrower_by_m: 0.05,
            gate_max_spacing_m: 15.0,
            gate_min_spacing_m: 1.0,
            blind_min_height_m: 1.0,
            blind_reach_m: 4.0,
            blind_side_m: 3.0,
            turn_min_deg: 0.5,
            narrow_width_m: 0.8,
            climb_min_deg: 4.0,
            climb_min_length_m: 2.0,
            post_max_area_m2: 0.5,
            slalom_min_posts: 3,
            post_min_spacing_m: 1.0,
            post_max_spacing_m: 8.0,
            curve_min_joints: 3,
            curve_max_turn_deg: 20.0,
            curve_min_total_deg: 10.0,
            diagonal_min_deg: 10.0,
            diagonal_min_length_m: 4.0,
            mirror_tolerance: 0.02,
            bank_min_deg: 1.0,
        }
    }
}

/// The families `spec` contains, in [`Family::ALL`]'s order.
pub fn families(spec: &TerrainSpec, p: &FamilyParams) -> Vec<Family> {
    let roads: Vec<&RoadSpec> = spec
        .pieces
        .iter()
        .filter_map(|piece| match piece {
            PieceSpec::Road(r) => Some(r),
            PieceSpec::Platform(_) => None,
        })
        .collect();
    let platforms: Vec<&PlatformSpec> = spec
        .pieces
        .iter()
        .filter_map(|piece| match piece {
            PieceSpec::Platform(pl) => Some(pl),
            PieceSpec::Road(_) => None,
        })
        .collect();
    let gates = gates(&spec.obstacles, p);
    let shifts = platform_shifts(&roads, &platforms);
    let found = |f: Family| match f {
        // Consecutive among the crossed platforms: one crossed straight
        // between two shifted ones breaks the alternation.
        Family::PlatformAlternation => shifts.windows(2).any(|w| {
            w[0].shift_m.abs() >= p.shift_min_m
                && w[1].shift_m.abs() >= p.shift_min_m
                && w[0].shift_m * w[1].shift_m < 0.0
        }),
        Family::BlindExit => blind_exit(spec, &roads, &gates, p),
        Family::NarrowClimb => roads.iter().any(|r| {
            r.width_m <= p.narrow_width_m
                && r.centerline_m.windows(2).any(|s| {
                    let run = (s[1] - s[0]).truncate().length();
                    run >= p.climb_min_length_m
                        && ((s[1].z - s[0].z) / run).atan().to_degrees().abs() >= p.climb_min_deg
                })
        }),
        Family::NarrowPassage => {
            gates.iter().any(|g| road_width_at(&roads, g.mid).is_some_and(|w| g.gap_m <= w - p.passage_narrower_by_m))
        }
        Family::Slalom => slalom(spec, &gates, p),
        Family::Curve => roads.iter().any(|r| is_curve(&r.centerline_m, p)),
        Family::Diagonal => roads.iter().any(|r| {
            r.centerline_m.windows(2).any(|s| {
                let d = (s[1] - s[0]).truncate();
                d.length() >= p.diagonal_min_length_m && d.y.atan2(d.x).to_degrees().abs() >= p.diagonal_min_deg
            })
        }),
        Family::GateSequence => gates.iter().enumerate().any(|(i, a)| {
            gates.iter().skip(i + 1).any(|b| {
                let dx = (a.mid.x - b.mid.x).abs();
                (p.gate_min_spacing_m..=p.gate_max_spacing_m).contains(&dx)
            })
        }),
        Family::Mirrored => mirrored(&roads, &shifts, p),
        Family::Bank => spec.pieces.iter().any(|piece| match piece {
            PieceSpec::Road(r) => r.bank_deg.abs() >= p.bank_min_deg,
            PieceSpec::Platform(pl) => pl.bank_deg.abs() >= p.bank_min_deg,
        }),
    };
    Family::ALL.into_iter().filter(|&f| found(f)).collect()
}

/// A passage between two obstacles overlapping along x.
#[derive(Debug, Clone, Copy)]
struct Gate {
    /// The two obstacles (indices into the terrain's obstacles).
    posts: (usize, usize),
    /// The passage's middle.
    mid: DVec2,
    gap_m: f64,
}

fn bounds(points: &[DVec2]) -> (DVec2, DVec2) {
    points
        .iter()
        .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

fn gates(obstacles: &[ObstacleSpec], p: &FamilyParams) -> Vec<Gate> {
    let mut out = Vec::new();
    for (i, a) in obstacles.iter().enumerate() {
        let (a_lo, a_hi) = bounds(&a.polygon_m);
        for (j, b) in obstacles.iter().enumerate().skip(i + 1) {
            let (b_lo, b_hi) = bounds(&b.polygon_m);
            let (x_lo, x_hi) = (a_lo.x.max(b_lo.x), a_hi.x.min(b_hi.x));
            if x_lo > x_hi {
                continue;
            }
            // The gap sideways, and its edges (the lower obstacle's top edge
            // and the upper one's bottom edge).
            let (gap, y_lo, y_hi) =
                if b_lo.y >= a_hi.y { (b_lo.y - a_hi.y, a_hi.y, b_lo.y) } else { (a_lo.y - b_hi.y, b_hi.y, a_lo.y) };
            if gap > 0.0 && gap <= p.gate_max_gap_m {
                out.push(Gate { posts: (i, j), mid: DVec2::new(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi)), gap_m: gap });
            }
        }
    }
    out
}

/// The width of the road the point `at` lies on; where it lies on none (a
/// gate on a platform), the width of the road that ends last before it
/// along x (the one leading in).
fn road_width_at(roads: &[&RoadSpec], at: DVec2) -> Option<f64> {
    let on = roads
        .iter()
        .filter(|r| {
            r.centerline_m
                .windows(2)
                .any(|s| distance_to_segment(at, s[0].truncate(), s[1].truncate()) <= 0.5 * r.width_m)
        })
        .map(|r| r.width_m)
        .fold(None, |m: Option<f64>, w| Some(m.map_or(w, |m| m.max(w))));
    on.or_else(|| {
        roads
            .iter()
            .filter_map(|r| r.centerline_m.last().map(|e| (e.x, r.width_m)))
            .filter(|(x, _)| *x <= at.x)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, w)| w)
    })
}

fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - p).length()
}

/// Even–odd point-in-polygon test.
fn inside(polygon: &[DVec2], q: DVec2) -> bool {
    let n = polygon.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + n - 1) % n]);
        if (a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x {
            c = !c;
        }
    }
    c
}

/// A platform crossed from an entry road to an exit road.
#[derive(Debug, Clone, Copy)]
struct Shift {
    /// Along x from the entry road's end to the exit road's start, m.
    length_m: f64,
    /// The exit road's start minus the entry road's end, sideways, m.
    shift_m: f64,
}

/// The platforms a road enters and another leaves, in order along x, with
/// their lateral shift (side platforms, which no road crosses, are left out).
fn platform_shifts(roads: &[&RoadSpec], platforms: &[&PlatformSpec]) -> Vec<Shift> {
    let mut out: Vec<(f64, Shift)> = Vec::new();
    for pl in platforms {
        let entry = roads.iter().filter_map(|r| r.centerline_m.last()).find(|e| inside(&pl.polygon_m, e.truncate()));
        let exit = roads.iter().filter_map(|r| r.centerline_m.first()).find(|s| inside(&pl.polygon_m, s.truncate()));
        if let (Some(a), Some(b)) = (entry, exit) {
            out.push((bounds(&pl.polygon_m).0.x, Shift { length_m: b.x - a.x, shift_m: b.y - a.y }));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, s)| s).collect()
}

/// Signed plan-view turn at each interior point of a centre-line, deg
/// (positive: to the left).
fn turns_deg(line: &[DVec3]) -> Vec<(DVec2, f64, f64)> {
    line.windows(3)
        .filter_map(|w| {
            let (a, b) = ((w[1] - w[0]).truncate(), (w[2] - w[1]).truncate());
            if a.length() < 1e-9 || b.length() < 1e-9 {
                return None;
            }
            // The joint, the turn, and the new segment's sideways direction.
            Some((w[1].truncate(), a.perp_dot(b).atan2(a.dot(b)).to_degrees(), b.normalize().y))
        })
        .collect()
}

fn blind_exit(spec: &TerrainSpec, roads: &[&RoadSpec], gates: &[Gate], p: &FamilyParams) -> bool {
    let gate_post = |i: usize| gates.iter().any(|g| g.posts.0 == i || g.posts.1 == i);
    let joints: Vec<(DVec2, f64, f64)> = roads.iter().flat_map(|r| turns_deg(&r.centerline_m)).collect();
    spec.obstacles.iter().enumerate().any(|(i, o)| {
        if !o.occludes || o.height_m < p.blind_min_height_m || gate_post(i) {
            return false;
        }
        let (lo, hi) = bounds(&o.polygon_m);
        let centre_y = 0.5 * (lo.y + hi.y);
        joints.iter().any(|&(at, turn, heading_y)| {
            let side = centre_y - at.y;
            at.x >= lo.x
                && at.x <= hi.x + p.blind_reach_m
                && side.abs() <= p.blind_side_m
                && turn.abs() >= p.turn_min_deg
                && heading_y * side > 0.0
        })
    })
}

/// The centre of the runway piece a post at `q` stands on, sideways, if it
/// stands on one.
fn runway_centre_y(spec: &TerrainSpec, q: DVec2) -> Option<f64> {
    spec.pieces.iter().find_map(|piece| match piece {
        PieceSpec::Platform(pl) if inside(&pl.polygon_m, q) => {
            let (lo, hi) = bounds(&pl.polygon_m);
            Some(0.5 * (lo.y + hi.y))
        }
        PieceSpec::Road(r) => r.centerline_m.windows(2).find_map(|s| {
            let (a, b) = (s[0].truncate(), s[1].truncate());
            if distance_to_segment(q, a, b) > 0.5 * r.width_m || (b.x - a.x).abs() < 1e-9 {
                return None;
            }
            let t = ((q.x - a.x) / (b.x - a.x)).clamp(0.0, 1.0);
            Some(a.y + t * (b.y - a.y))
        }),
        PieceSpec::Platform(_) => None,
    })
}

fn slalom(spec: &TerrainSpec, gates: &[Gate], p: &FamilyParams) -> bool {
    let gate_post = |i: usize| gates.iter().any(|g| g.posts.0 == i || g.posts.1 == i);
    // (x, side) of every post standing on the runway, along x.
    let mut posts: Vec<(f64, f64)> = spec
        .obstacles
        .iter()
        .enumerate()
        .filter(|(i, _)| !gate_post(*i))
        .filter_map(|(_, o)| {
            let (lo, hi) = bounds(&o.polygon_m);
            let size = hi - lo;
            let c = 0.5 * (lo + hi);
            (size.x * size.y <= p.post_max_area_m2).then(|| runway_centre_y(spec, c).map(|y| (c.x, c.y - y)))?
        })
        .filter(|(_, side)| side.abs() > 1e-6)
        .collect();
    posts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut run = 1;
    for w in posts.windows(2) {
        let dx = w[1].0 - w[0].0;
        if (p.post_min_spacing_m..=p.post_max_spacing_m).contains(&dx) && w[0].1 * w[1].1 < 0.0 {
            run += 1;
            if run >= p.slalom_min_posts {
                return true;
            }
        } else {
            run = 1;
        }
    }
    false
}

fn is_curve(line: &[DVec3], p: &FamilyParams) -> bool {
    let (mut run, mut total, mut sign) = (0usize, 0.0f64, 0.0f64);
    for (_, turn, _) in turns_deg(line) {
        let same = turn.signum() == sign;
        if turn.abs() >= p.turn_min_deg && turn.abs() <= p.curve_max_turn_deg {
            if same {
                run += 1;
                total += turn.abs();
            } else {
                (run, total, sign) = (1, turn.abs(), turn.signum());
            }
            if run >= p.curve_min_joints && total >= p.curve_min_total_deg {
                return true;
            }
        } else {
            (run, total, sign) = (0, 0.0, 0.0);
        }
    }
    false
}

fn mirrored(roads: &[&RoadSpec], shifts: &[Shift], p: &FamilyParams) -> bool {
    let pair = |moves: &[(f64, f64)]| {
        moves.iter().enumerate().any(|(i, a)| {
            moves.iter().skip(i + 1).any(|b| {
                let tol_y = p.mirror_tolerance * a.1.abs().max(b.1.abs());
                let tol_x = p.mirror_tolerance * a.0.abs().max(b.0.abs());
                (a.1 + b.1).abs() <= tol_y && (a.0 - b.0).abs() <= tol_x
            })
        })
    };
    let segments: Vec<(f64, f64)> = roads
        .iter()
        .flat_map(|r| r.centerline_m.windows(2).map(|s| (s[1].x - s[0].x, s[1].y - s[0].y)))
        .filter(|(_, dy)| dy.abs() >= p.shift_min_m)
        .collect();
    let crossings: Vec<(f64, f64)> =
        shifts.iter().filter(|s| s.shift_m.abs() >= p.shift_min_m).map(|s| (s.length_m, s.shift_m)).collect();
    pair(&segments) || pair(&crossings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::builtin;
    use crate::terrain::test_terrains::{block, build, spec_json};
    use serde_json::json;

    fn of(pieces: serde_json::Value, obstacles: serde_json::Value) -> Vec<Family> {
        families(build(&spec_json(pieces, obstacles)).spec(), &FamilyParams::default())
    }

    fn road(points: serde_json::Value, width_m: f64) -> serde_json::Value {
        json!({ "kind": "road", "width_m": width_m, "centerline_m": points })
    }

    fn platform(x0: f64, x1: f64, y0: f64, y1: f64) -> serde_json::Value {
        json!({ "kind": "platform", "z_m": 3.0, "polygon_m": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]] })
    }

    #[test]
    fn a_straight_road_has_no_family() {
        assert!(of(json!([road(json!([[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]]), 1.0)]), json!([])).is_empty());
    }

    #[test]
    fn platforms_shifted_to_alternate_sides_alternate_and_mirror() {
        let pieces = json!([
            road(json!([[-3.0, 0.0, 3.0], [3.0, 0.0, 3.0]]), 1.0),
            platform(2.0, 8.0, -1.5, 1.5),
            road(json!([[7.0, 0.8, 3.0], [11.0, 0.8, 3.0]]), 1.0),
            platform(10.0, 16.0, -0.7, 2.3),
            road(json!([[15.0, 0.0, 3.0], [22.0, 0.0, 3.0]]), 1.0),
        ]);
        let f = of(pieces, json!([]));
        assert_eq!(f, vec![Family::PlatformAlternation, Family::Mirrored]);
        // Both shifts to the same side: neither.
        let same = json!([
            road(json!([[-3.0, 0.0, 3.0], [3.0, 0.0, 3.0]]), 1.0),
            platform(2.0, 8.0, -1.5, 1.5),
            road(json!([[7.0, 0.8, 3.0], [11.0, 0.8, 3.0]]), 1.0),
            platform(10.0, 16.0, -0.7, 2.3),
            road(json!([[15.0, 1.6, 3.0], [22.0, 1.6, 3.0]]), 1.0),
        ]);
        assert!(of(same, json!([])).is_empty());
    }

    #[test]
    fn an_occluder_before_a_turn_toward_it_is_a_blind_exit_and_not_when_the_road_turns_away() {
        let pieces = |dy: f64| {
            json!([
                road(json!([[-3.0, 0.0, 3.0], [12.0, 0.0, 3.0], [16.0, dy, 3.0], [22.0, dy, 3.0]]), 1.0),
                platform(8.0, 12.0, 0.5, 2.5),
            ])
        };
        let tall = json!([block(8.5, 11.5, 0.8, 2.3, 2.5, true)]);
        assert!(of(pieces(1.0), tall.clone()).contains(&Family::BlindExit));
        assert!(!of(pieces(-1.0), tall).contains(&Family::BlindExit), "turns away from it");
        let low = json!([block(8.5, 11.5, 0.8, 2.3, 0.3, true)]);
        assert!(!of(pieces(1.0), low).contains(&Family::BlindExit), "a low block hides nothing");
    }

    #[test]
    fn narrow_climbs_need_both_narrow_and_steep() {
        let climb = |w: f64, rise: f64| {
            of(
                json!([road(
                    json!([[-3.0, 0.0, 3.0], [5.0, 0.0, 3.0], [13.0, 0.0, 3.0 + rise], [20.0, 0.0, 3.0 + rise]]),
                    w
                )]),
                json!([]),
            )
        };
        assert_eq!(climb(0.7, 1.0), vec![Family::NarrowClimb]);
        assert!(climb(1.0, 1.0).is_empty(), "wide");
        assert!(climb(0.7, 0.2).is_empty(), "1.4 deg is level");
    }

    #[test]
    fn a_gap_narrower_than_the_road_is_a_narrow_passage_and_two_gates_a_sequence() {
        let pieces = json!([road(json!([[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]]), 1.1)]);
        let kerbs = |x: f64, gap: f64| {
            vec![block(x, x + 0.5, 0.5 * gap, 0.9, 0.2, true), block(x, x + 0.5, -0.9, -0.5 * gap, 0.2, true)]
        };
        assert_eq!(of(pieces.clone(), json!(kerbs(8.0, 0.7))), vec![Family::NarrowPassage]);
        assert!(of(pieces.clone(), json!(kerbs(8.0, 1.1))).is_empty(), "as wide as the road");
        let two: Vec<_> = kerbs(4.0, 1.1).into_iter().chain(kerbs(9.0, 1.1)).collect();
        assert_eq!(of(pieces, json!(two)), vec![Family::GateSequence]);
    }

    #[test]
    fn posts_alternating_sides_are_a_slalom_and_posts_on_one_side_are_not() {
        let pieces = json!([road(json!([[-3.0, 0.0, 3.0], [3.0, 0.0, 3.0]]), 1.0), platform(2.0, 18.0, -1.75, 1.75)]);
        let posts = |sides: [f64; 3]| {
            json!(sides
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let x = 5.0 + 4.0 * i as f64;
                    block(x, x + 0.3, s * 0.15, s * 0.45, 1.0, false)
                })
                .collect::<Vec<_>>())
        };
        assert_eq!(of(pieces.clone(), posts([1.0, -1.0, 1.0])), vec![Family::Slalom]);
        assert!(of(pieces, posts([1.0, 1.0, 1.0])).is_empty());
    }

    #[test]
    fn an_arc_is_a_curve_a_kinked_offset_is_not_and_a_long_slant_is_a_diagonal() {
        let arc: Vec<[f64; 3]> = (0..=8)
            .map(|i| {
                let a = (i as f64 * 2.5).to_radians();
                [30.0 * a.sin(), 30.0 * (1.0 - a.cos()), 3.0]
            })
            .collect();
        let mut line = vec![[-3.0, 0.0, 3.0]];
        line.extend(arc);
        assert_eq!(of(json!([road(json!(line), 1.0)]), json!([])), vec![Family::Curve]);
        let kink = json!([road(json!([[-3.0, 0.0, 3.0], [5.0, 0.0, 3.0], [11.0, 2.0, 3.0], [20.0, 2.0, 3.0]]), 1.0)]);
        assert_eq!(of(kink, json!([])), vec![Family::Diagonal]);
    }

    #[test]
    fn banks_are_found_on_roads_and_platforms() {
        let banked = json!([{ "kind": "road", "width_m": 1.0, "bank_deg": 6.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] }]);
        assert_eq!(of(banked, json!([])), vec![Family::Bank]);
    }

    #[test]
    fn the_paper_terrains_have_the_families_their_text_describes() {
        let f = |n: &str| families(builtin(n).unwrap().spec(), &FamilyParams::default());
        assert!(f("test2").contains(&Family::BlindExit), "{:?}", f("test2"));
        let t3 = f("test3");
        for fam in [Family::Bank, Family::Diagonal, Family::NarrowPassage] {
            assert!(t3.contains(&fam), "{fam:?} in {t3:?}");
        }
        assert!(f("straight").is_empty());
        for n in ["training", "test1", "test4"] {
            assert!(!f(n).contains(&Family::BlindExit), "{n}");
        }
    }

    #[test]
    fn names_round_trip() {
        for f in Family::ALL {
            assert_eq!(Family::from_name(f.as_str()), Some(f));
        }
        assert_eq!(Family::from_name("nope"), None);
    }
}
