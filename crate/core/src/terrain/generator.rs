//! Seeded procedural runways of the paper's kinds, for training diversity
//! and held-out tests.
//!
//! A runway is a sequence of sections along +x, each starting and ending
//! with the centre-line heading +x: straights, lateral offsets, grades,
//! small raised bumps, width changes (some opening a banked stretch),
//! platforms (with a lateral shift and sometimes a gate), and occluders (a
//! tall obstacle on a side platform at the inside of an offset, §5.2's
//! test 2 pattern). `difficulty` in [0, 1]
//! moves every range from its easy end to its hard end and makes the hard
//! sections likelier. Every range is a [`GeneratorParams`] field; the ranges
//! keep each offset gentle enough for a 25 km/h bike (slope ≤ 0.3, i.e.
//! 16.7° as on test 3's 0.8 m road, with straights between bends).
//!
//! Same seed and difficulty, same terrain (ChaCha8). The result always
//! passes validation; should a bug ever make a draw invalid, the next seed
//! in a fixed sequence is tried, and as a last resort the built-in
//! `straight` terrain is returned.

use super::builtins::builtin;
use super::model::Terrain;
use super::spec::{ObstacleSpec, PieceSpec, PlatformSpec, RoadSpec, StartPose, TerrainSpec, FORMAT_VERSION};
use glam::{DVec2, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A range drawn from: `easy` at difficulty 0, `hard` at 1, interpolated
/// between; each is `(lo, hi)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub easy: (f64, f64),
    pub hard: (f64, f64),
}

impl Span {
    const fn new(easy: (f64, f64), hard: (f64, f64)) -> Self {
        Self { easy, hard }
    }

    fn at(&self, difficulty: f64) -> (f64, f64) {
        let mix = |a: f64, b: f64| a + (b - a) * difficulty;
        (mix(self.easy.0, self.hard.0), mix(self.easy.1, self.hard.1))
    }
}

/// Every number the generator uses.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratorParams {
    /// Driving speed the time limit is sized for (m/s): 25 km/h (§4.3).
    pub speed_mps: f64,
    /// Time limit over the time to drive the centre-line to the finish.
    pub time_margin: f64,
    /// Distance of the finish line from the start (m).
    pub finish_x_m: Span,
    /// Road beyond the finish line and behind the start (m).
    pub apron_m: f64,
    /// Straight the robot starts on (m).
    pub first_straight_m: f64,
    /// Runway elevation at the start (m); the paper's 3 m (§4.2).
    pub runway_z_m: f64,
    /// How far grades may take the runway above / below `runway_z_m` (m).
    pub max_rise_m: f64,
    pub max_drop_m: f64,
    /// Canyon floor (m).
    pub ground_z_m: f64,
    /// Road widths (m): 0.6-1.2 m at the hard end (§4.2 uses 1 m, test 4 others).
    pub road_width_m: Span,
    /// Straight lengths (m).
    pub straight_m: Span,
    /// Straight after every bend or feature (m).
    pub settle_m: Span,
    /// Lateral offset sizes (m): up to 4 m at the hard end, so that test 3's
    /// 3.5 m diagonal lies inside the range at the training difficulties.
    pub offset_m: Span,
    /// Lengths over which an offset happens (m), lengthened if needed to keep
    /// the slope at most `max_offset_slope`.
    pub offset_length_m: Span,
    pub max_offset_slope: f64,
    /// |y| past which offsets head back toward y = 0 (m).
    pub max_drift_m: f64,
    /// Grades (deg): test 1's 5.7-11.3° at the hard end.
    pub grade_deg: Span,
    pub grade_length_m: Span,
    /// Raised bumps (test 2's raised surface): height (m), ramp, flat length.
    pub bump_height_m: Span,
    pub bump_ramp_m: f64,
    pub bump_flat_m: Span,
    /// Platforms: length and width (m); the paper's 8 × 2 and 10 × 3.
    pub platform_length_m: Span,
    pub platform_width_m: Span,
    /// Largest exit shift across a platform per metre of its length (test 1's
    /// 4 m platform shifts 0.9 m; 1.3 m as first reconstructed), and
    /// the edge clearance the shifted roads keep inside it (m).
    pub platform_shift_slope: f64,
    pub platform_margin_m: f64,
    /// Overlap of a road into a platform or the next road (m).
    pub joint_overlap_m: f64,
    /// Gate gaps (m): the paper's 0.8 m, down to 0.5 m at the hard end.
    pub gate_gap_m: Span,
    pub gate_post_height_m: f64,
    pub gate_post_depth_m: f64,
    /// Gate distance before the platform's end (m), and the shortest
    /// platform that gets one.
    pub gate_from_end_m: f64,
    pub gate_min_platform_m: f64,
    /// Occluders: height above the runway (m; test 2's 2.5 m), length of the
    /// side platform (m), its width, and the obstacle's gap to the road edge.
    pub occluder_height_m: Span,
    pub occluder_length_m: Span,
    pub side_platform_width_m: f64,
    pub occluder_edge_gap_m: f64,
    pub occluder_depth_m: f64,
    /// Section weights at difficulty 0 and 1:
    /// straight, offset, grade, bump, width change, platform, occluder.
    pub weights_easy: [f64; 7],
    pub weights_hard: [f64; 7],
    /// Chance that a long enough platform has a gate, easy → hard.
    pub gate_chance: (f64, f64),
    /// Chance that the new road of a width change starts with a banked
    /// stretch (easy → hard): cross slope (deg, either side; test 3's road is
    /// banked 6°) over a straight of `bank_length_m`, then level road of the
    /// same width.
    pub bank_chance: (f64, f64),
    pub bank_deg: Span,
    pub bank_length_m: Span,
    /// Chance that a platform without a gate is skewed (easy → hard): a
    /// parallelogram whose long edges slant with the exit shift, as test 3's
    /// platform at 50–58 m does, instead of a rectangle; and the share of the
    /// shift the edges follow. The robot's line keeps the same clearance as
    /// on a rectangle (less shift is left to cross inside the platform).
    pub skew_chance: (f64, f64),
    pub skew_share: Span,
}

impl Default for GeneratorParams {
    fn default() -> Self {
        Self {
            speed_mps: 25.0 / 3.6,
            time_margin: 1.1,
            finish_x_m: Span::new((90.0, 110.0), (100.0, 130.0)),
            apron_m: 3.0,
            first_straight_m: 6.0,
            runway_z_m: 3.0,
            max_rise_m: 2.0,
            max_drop_m: 1.0,
            ground_z_m: 0.0,
            road_width_m: Span::new((1.0, 1.2), (0.6, 1.0)),
            straight_m: Span::new((5.0, 12.0), (3.0, 8.0)),
            settle_m: Span::new((3.0, 6.0), (2.0, 4.0)),
            offset_m: Span::new((0.3, 0.8), (0.6, 4.0)),
            offset_length_m: Span::new((8.0, 10.0), (5.0, 8.0)),
            max_offset_slope: 0.3,
            max_drift_m: 4.0,
            grade_deg: Span::new((2.0, 5.7), (5.7, 11.3)),
            grade_length_m: Span::new((5.0, 10.0), (4.0, 8.0)),
            bump_height_m: Span::new((0.03, 0.06), (0.06, 0.1)),
            bump_ramp_m: 0.5,
            bump_flat_m: Span::new((1.0, 3.0), (1.0, 3.0)),
            platform_length_m: Span::new((6.0, 10.0), (4.0, 8.0)),
            platform_width_m: Span::new((2.0, 3.0), (2.0, 3.0)),
            platform_shift_slope: 0.3,
            platform_margin_m: 0.1,
            joint_overlap_m: 0.5,
            gate_gap_m: Span::new((0.9, 1.2), (0.5, 0.8)),
            gate_post_height_m: 1.0,
            gate_post_depth_m: 0.8,
            gate_from_end_m: 1.5,
            gate_min_platform_m: 5.0,
            occluder_height_m: Span::new((1.5, 2.5), (2.0, 2.5)),
            occluder_length_m: Span::new((3.0, 5.0), (3.0, 5.0)),
            side_platform_width_m: 2.0,
            occluder_edge_gap_m: 0.3,
            occluder_depth_m: 1.5,
            weights_easy: [1.0, 1.0, 0.3, 0.2, 0.3, 0.7, 0.1],
            weights_hard: [0.4, 2.0, 0.8, 0.5, 0.7, 0.8, 0.5],
            gate_chance: (0.2, 0.6),
            bank_chance: (0.0, 0.5),
            bank_deg: Span::new((2.0, 4.0), (4.0, 8.0)),
            bank_length_m: Span::new((6.0, 10.0), (8.0, 14.0)),
            skew_chance: (0.0, 0.5),
            skew_share: Span::new((0.5, 1.0), (0.5, 1.0)),
        }
    }
}

/// The generator's version: what a frozen benchmark runway records beside
/// its seed (`suites/`). Raise it with any change that alters the runway a
/// seed and difficulty give, so that a suite says which generator made it.
pub const GENERATOR_VERSION: u32 = 1;

/// A terrain for `seed` at `difficulty` (clamped to [0, 1]; NaN reads 0),
/// with the default ranges.
pub fn generate(seed: u64, difficulty: f64) -> Terrain {
    generate_with(&GeneratorParams::default(), seed, difficulty)
}

/// [`generate`] with explicit ranges.
pub fn generate_with(params: &GeneratorParams, seed: u64, difficulty: f64) -> Terrain {
    generate_counting_gates(params, seed, difficulty).0
}

/// [`generate_with`] and the number of gates on the terrain it returns:
/// training can then draw the runways with a gate more often (gates are the
/// trained controller's most common failure on held-out runways).
pub fn generate_counting_gates(params: &GeneratorParams, seed: u64, difficulty: f64) -> (Terrain, usize) {
    const ATTEMPTS: u64 = 8;
    for attempt in 0..ATTEMPTS {
        let g = build(params, seed.wrapping_add(attempt.wrapping_mul(0x9e37_79b9_7f4a_7c15)), difficulty);
        if let Ok(t) = Terrain::from_spec(g.spec) {
            return (t, g.sections.iter().filter(|&&s| s == GATE_SECTION).count());
        }
    }
    (builtin("straight").expect("the built-in straight terrain is valid"), 0)
}

/// The section log's name for a gate (also in the terrain's notes).
const GATE_SECTION: &str = "gate";

#[derive(Clone, Copy)]
enum Section {
    Straight,
    Offset,
    Grade,
    Bump,
    Width,
    Platform,
    Occluder,
}

const SECTIONS: [Section; 7] = [
    Section::Straight,
    Section::Offset,
    Section::Grade,
    Section::Bump,
    Section::Width,
    Section::Platform,
    Section::Occluder,
];

struct Builder<'a> {
    p: &'a GeneratorParams,
    d: f64,
    rng: ChaCha8Rng,
    pieces: Vec<PieceSpec>,
    obstacles: Vec<ObstacleSpec>,
    road: Vec<DVec3>,
    width_m: f64,
    /// Cross slope of the open road (deg).
    bank_deg: f64,
    at: DVec3,
    path_m: f64,
    finish_x_m: f64,
    path_to_finish_m: Option<f64>,
    /// The centre-line a robot would follow, corner to corner.
    line: Vec<DVec2>,
    log: Vec<&'static str>,
}

impl Builder<'_> {
    fn draw(&mut self, span: Span) -> f64 {
        let (lo, hi) = span.at(self.d);
        if hi > lo {
            self.rng.random_range(lo..=hi)
        } else {
            lo
        }
    }

    /// True with a chance that runs from `easy` at difficulty 0 to `hard`
    /// at 1.
    fn chance(&mut self, (easy, hard): (f64, f64)) -> bool {
        self.rng.random_bool((easy + (hard - easy) * self.d).clamp(0.0, 1.0))
    }

    fn sign(&mut self) -> f64 {
        if self.rng.random_bool(0.5) {
            1.0
        } else {
            -1.0
        }
    }

    /// A lateral direction, back toward y = 0 once past the drift limit.
    fn lateral_sign(&mut self) -> f64 {
        if self.at.y.abs() > self.p.max_drift_m {
            -self.at.y.signum()
        } else {
            self.sign()
        }
    }

    /// Moves the cursor (and the design line) without adding road.
    fn advance(&mut self, next: DVec3) {
        let before = self.at;
        let step_m = (next - before).truncate().length();
        self.path_m += step_m;
        if self.path_to_finish_m.is_none() && next.x >= self.finish_x_m {
            let share = (self.finish_x_m - before.x) / (next.x - before.x);
            self.path_to_finish_m = Some(self.path_m - (1.0 - share) * step_m);
        }
        self.at = next;
        self.line.push(next.truncate());
    }

    /// Extends the open road to `next`.
    fn go_to(&mut self, next: DVec3) {
        self.advance(next);
        self.road.push(next);
    }

    fn straight(&mut self, length_m: f64) {
        self.go_to(self.at + DVec3::X * length_m);
    }

    fn settle(&mut self) {
        let l = self.draw(self.p.settle_m);
        self.straight(l);
    }

    /// Ends the open road `overlap` past the cursor (the heading is +x).
    fn close_road(&mut self, overlap_m: f64) {
        let mut pts = std::mem::take(&mut self.road);
        if let Some(last) = pts.last_mut() {
            last.x += overlap_m;
        }
        if pts.len() >= 2 {
            self.pieces.push(PieceSpec::Road(RoadSpec {
                centerline_m: pts,
                width_m: self.width_m,
                bank_deg: self.bank_deg,
            }));
        }
    }

    fn open_road(&mut self, from: DVec3, width_m: f64) {
        self.width_m = width_m;
        self.bank_deg = 0.0;
        self.road = vec![from];
    }

    fn offset(&mut self, sign: f64, size: Span) {
        let d = sign * self.draw(size);
        let length = self.draw(self.p.offset_length_m).max(d.abs() / self.p.max_offset_slope);
        self.go_to(self.at + DVec3::new(length, d, 0.0));
        self.settle();
    }

    fn grade(&mut self) {
        let slope = self.draw(self.p.grade_deg).to_radians().tan();
        let length = self.draw(self.p.grade_length_m);
        let rise = slope * length;
        let base = self.p.runway_z_m;
        let dir = if self.at.z + rise > base + self.p.max_rise_m {
            -1.0
        } else if self.at.z - rise < base - self.p.max_drop_m {
            1.0
        } else {
            self.sign()
        };
        self.go_to(self.at + DVec3::new(length, 0.0, dir * rise));
        self.settle();
    }

    fn bump(&mut self) {
        let h = self.draw(self.p.bump_height_m);
        let flat = self.draw(self.p.bump_flat_m);
        let ramp = self.p.bump_ramp_m;
        self.go_to(self.at + DVec3::new(ramp, 0.0, h));
        self.go_to(self.at + DVec3::new(flat, 0.0, 0.0));
        self.go_to(self.at + DVec3::new(ramp, 0.0, -h));
        self.settle();
    }

    /// Ends the open road at the cursor and starts a level one of
    /// `width_m` there, the two overlapping by half a joint.
    fn joint(&mut self, width_m: f64) {
        let overlap = 0.5 * self.p.joint_overlap_m;
        let here = self.at;
        self.close_road(overlap);
        self.open_road(here - DVec3::X * overlap, width_m);
    }

    fn width_change(&mut self) {
        let w = self.draw(self.p.road_width_m);
        self.joint(w);
        if self.chance(self.p.bank_chance) {
            self.bank_deg = self.sign() * self.draw(self.p.bank_deg);
            let l = self.draw(self.p.bank_length_m);
            self.straight(l);
            self.joint(w);
        }
        self.settle();
    }

    fn platform(&mut self) {
        let (x0, y0, z) = (self.at.x, self.at.y, self.at.z);
        let length = self.draw(self.p.platform_length_m);
        let width = self.draw(self.p.platform_width_m);
        let next_width = self.draw(self.p.road_width_m);
        let gate = length >= self.p.gate_min_platform_m && self.chance(self.p.gate_chance);
        let shift_run = if gate { length - self.p.gate_from_end_m - self.p.gate_post_depth_m } else { length };
        let room = width - self.width_m.max(next_width) - 2.0 * self.p.platform_margin_m;
        let max_shift = room.min(self.p.platform_shift_slope * shift_run).max(0.0);
        let shift = self.lateral_sign() * self.rng.random_range(0.0..=1.0) * max_shift;
        let skewed = !gate && shift != 0.0 && self.chance(self.p.skew_chance);
        // The far edge sits `skew` to the side of the near one; centred so
        // that the entry and exit roads keep equal clearance, as on a
        // rectangle (skew 0).
        let skew = if skewed { self.draw(self.p.skew_share) * shift } else { 0.0 };
        let yc = y0 + 0.5 * (shift - skew);
        let (y_lo, y_hi) = (yc - 0.5 * width, yc + 0.5 * width);
        self.close_road(self.p.joint_overlap_m);
        if skewed {
            self.log.push("skewed platform");
        }
        self.pieces.push(PieceSpec::Platform(PlatformSpec {
            polygon_m: vec![
                DVec2::new(x0, y_lo),
                DVec2::new(x0 + length, y_lo + skew),
                DVec2::new(x0 + length, y_hi + skew),
                DVec2::new(x0, y_hi),
            ],
            z_m: z,
            grade_deg: 0.0,
            bank_deg: 0.0,
        }));
        if gate {
            let gap = self.draw(self.p.gate_gap_m);
            let xg = x0 + length - self.p.gate_from_end_m;
            let (x_a, x_b) = (xg - 0.5 * self.p.gate_post_depth_m, xg + 0.5 * self.p.gate_post_depth_m);
            let yg = y0 + shift;
            let beyond = self.p.platform_margin_m + 0.5;
            for (lo, hi) in [(yg + 0.5 * gap, y_hi + beyond), (y_lo - beyond, yg - 0.5 * gap)] {
                self.obstacles.push(ObstacleSpec {
                    polygon_m: rect(x_a, x_b, lo, hi),
                    height_m: self.p.gate_post_height_m,
                    occludes: true,
                });
            }
            self.log.push(GATE_SECTION);
        }
        // The design line shifts before the gate, then meets the next road.
        self.advance(DVec3::new(x0 + shift_run, y0 + shift, z));
        let start = DVec3::new(x0 + length - self.p.joint_overlap_m, y0 + shift, z);
        self.advance(start);
        self.open_road(start, next_width);
        self.settle();
    }

    fn occluder(&mut self) {
        let s = self.lateral_sign();
        let (x0, y0, z) = (self.at.x, self.at.y, self.at.z);
        let length = self.draw(self.p.occluder_length_m);
        let edge = y0 + s * 0.5 * self.width_m;
        let (a, b) = (edge, edge + s * self.p.side_platform_width_m);
        self.pieces.push(PieceSpec::Platform(PlatformSpec {
            polygon_m: rect(x0, x0 + length, a.min(b), a.max(b)),
            z_m: z,
            grade_deg: 0.0,
            bank_deg: 0.0,
        }));
        let (a, b) =
            (edge + s * self.p.occluder_edge_gap_m, edge + s * (self.p.occluder_edge_gap_m + self.p.occluder_depth_m));
        let height_m = self.draw(self.p.occluder_height_m);
        self.obstacles.push(ObstacleSpec {
            polygon_m: rect(x0 + 0.5, x0 + length - 0.5, a.min(b), a.max(b)),
            height_m,
            occludes: true,
        });
        self.straight(length);
        // The road turns toward the obstacle's side, behind it.
        let span = Span::new((0.8, 1.0), (1.0, 1.5));
        self.offset(s, span);
    }
}

fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<DVec2> {
    vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
}

/// The spec [`generate_with`] validates (its first attempt).
pub fn generate_spec(params: &GeneratorParams, seed: u64, difficulty: f64) -> TerrainSpec {
    build(params, seed, difficulty).spec
}

/// What one draw of the generator makes.
struct Generated {
    spec: TerrainSpec,
    /// The design line: the polyline through road centres and platform
    /// shifts that a robot would follow (the tests check it keeps clear).
    #[cfg_attr(not(test), allow(dead_code))]
    line: Vec<DVec2>,
    /// The sections in order, as the notes list them.
    sections: Vec<&'static str>,
}

fn build(params: &GeneratorParams, seed: u64, difficulty: f64) -> Generated {
    let d = if difficulty.is_nan() { 0.0 } else { difficulty.clamp(0.0, 1.0) };
    let mut b = Builder {
        p: params,
        d,
        rng: ChaCha8Rng::seed_from_u64(seed),
        pieces: Vec::new(),
        obstacles: Vec::new(),
        road: Vec::new(),
        width_m: 1.0,
        bank_deg: 0.0,
        at: DVec3::ZERO,
        path_m: 0.0,
        finish_x_m: 0.0,
        path_to_finish_m: None,
        line: Vec::new(),
        log: Vec::new(),
    };
    let finish_x_m = b.draw(params.finish_x_m).round();
    b.finish_x_m = finish_x_m;
    let first_width = b.draw(params.road_width_m);
    b.open_road(DVec3::new(-params.apron_m, 0.0, params.runway_z_m), first_width);
    b.at = DVec3::new(0.0, 0.0, params.runway_z_m);
    b.road.push(b.at);
    b.line.push(b.at.truncate());
    b.straight(params.first_straight_m);
    let weights: Vec<f64> =
        params.weights_easy.iter().zip(params.weights_hard).map(|(e, h)| (e + (h - e) * d).max(0.0)).collect();
    let total: f64 = weights.iter().sum();
    while b.at.x < finish_x_m {
        let mut pick = b.rng.random_range(0.0..total.max(f64::MIN_POSITIVE));
        let mut section = Section::Straight;
        for (s, w) in SECTIONS.iter().zip(&weights) {
            if pick < *w {
                section = *s;
                break;
            }
            pick -= w;
        }
        // Platforms and occluders sit on level runway.
        let level = b.road.len() < 2 || (b.road[b.road.len() - 1].z - b.road[b.road.len() - 2].z).abs() < 1e-12;
        match section {
            Section::Platform | Section::Occluder if !level => section = Section::Straight,
            _ => {}
        }
        match section {
            Section::Straight => {
                let l = b.draw(params.straight_m);
                b.straight(l);
                b.log.push("straight");
            }
            Section::Offset => {
                let s = b.lateral_sign();
                b.offset(s, params.offset_m);
                b.log.push("offset");
            }
            Section::Grade => {
                b.grade();
                b.log.push("grade");
            }
            Section::Bump => {
                b.bump();
                b.log.push("bump");
            }
            Section::Width => {
                b.width_change();
                b.log.push("width");
            }
            Section::Platform => {
                b.platform();
                b.log.push("platform");
            }
            Section::Occluder => {
                b.occluder();
                b.log.push("occluder");
            }
        }
    }
    let end = finish_x_m + params.apron_m;
    if b.at.x < end {
        b.straight(end - b.at.x);
    }
    b.close_road(0.0);
    let path_m = b.path_to_finish_m.unwrap_or(b.path_m);
    let time_limit_s = (2.0 * params.time_margin * path_m / params.speed_mps).ceil() / 2.0;
    let spec = TerrainSpec {
        version: FORMAT_VERSION,
        name: format!("generated-{seed}-{d:.2}"),
        notes: format!(
            "Procedural runway: seed {seed}, difficulty {d:.2} (sttw terrain generator). Sections: {}. \
             Time limit {:.0} % of the centre-line's driving time at 25 km/h.",
            b.log.join(", "),
            params.time_margin * 100.0
        ),
        ground_z_m: params.ground_z_m,
        pieces: b.pieces,
        obstacles: b.obstacles,
        start: StartPose { x_m: 0.0, y_m: 0.0, yaw_deg: 0.0 },
        finish_x_m,
        time_limit_s,
        reward: None,
    };
    Generated { spec, line: b.line, sections: b.log }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gate_count_is_the_number_of_gates_the_notes_list() {
        let params = GeneratorParams::default();
        let (mut with, mut without) = (0, 0);
        for seed in 0..40 {
            let (t, gates) = generate_counting_gates(&params, seed, 0.8);
            let sections =
                t.notes().split("Sections: ").nth(1).and_then(|r| r.split(". Time limit").next()).unwrap_or_default();
            let listed = sections.split(", ").filter(|&s| s == GATE_SECTION).count();
            assert_eq!(gates, listed, "seed {seed}: {}", t.notes());
            // Each gate is two posts.
            assert!(t.spec().obstacles.len() >= 2 * gates, "seed {seed}");
            if gates > 0 {
                with += 1
            } else {
                without += 1
            }
        }
        assert!(with > 0 && without > 0, "both kinds at difficulty 0.8: {with} with a gate, {without} without");
    }

    #[test]
    fn every_seed_and_difficulty_validates() {
        let params = GeneratorParams::default();
        for seed in 0..200 {
            for d in [0.0, 0.5, 1.0] {
                let spec = generate_spec(&params, seed, d);
                if let Err(e) = Terrain::from_spec(spec.clone()) {
                    panic!("seed {seed} difficulty {d}: {e}\n{}", serde_json::to_string(&spec).unwrap());
                }
            }
        }
    }

    #[test]
    fn design_line_keeps_clear_of_every_edge_and_obstacle() {
        const CLEARANCE_M: f64 = 0.15;
        let params = GeneratorParams::default();
        for seed in 0..40 {
            for d in [0.0, 1.0] {
                let Generated { spec, line, .. } = build(&params, seed, d);
                let t = Terrain::from_spec(spec).unwrap();
                for w in line.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    let n = (b - a).normalize().perp();
                    let steps = ((b - a).length() / 0.05).ceil() as usize;
                    for k in 0..=steps {
                        let p = a + (b - a) * (k as f64 / steps as f64);
                        for q in [p, p + n * CLEARANCE_M, p - n * CLEARANCE_M] {
                            assert!(t.is_passable(q.x, q.y), "seed {seed} d {d}: line leaves the runway at {q}");
                        }
                    }
                }
                assert!(line.last().unwrap().x >= t.finish_x_m());
            }
        }
    }

    #[test]
    fn same_seed_same_terrain_other_seed_other_terrain() {
        let a = generate(42, 0.7);
        let b = generate(42, 0.7);
        let c = generate(43, 0.7);
        assert_eq!(a.spec(), b.spec());
        assert_ne!(a.spec(), c.spec());
    }

    #[test]
    fn difficulty_narrows_roads_and_adds_hazards() {
        let params = GeneratorParams::default();
        let stats = |d: f64| {
            let (mut width_sum, mut roads, mut obstacles) = (0.0, 0, 0);
            for seed in 0..50 {
                let spec = generate_spec(&params, seed, d);
                obstacles += spec.obstacles.len();
                for p in &spec.pieces {
                    if let PieceSpec::Road(r) = p {
                        width_sum += r.width_m;
                        roads += 1;
                    }
                }
            }
            (width_sum / roads as f64, obstacles)
        };
        let (easy_width, easy_obstacles) = stats(0.0);
        let (hard_width, hard_obstacles) = stats(1.0);
        assert!(easy_width > 1.0 && hard_width < 0.9, "{easy_width} {hard_width}");
        assert!(hard_obstacles > easy_obstacles);
        for seed in 0..50 {
            for p in &generate_spec(&params, seed, 1.0).pieces {
                if let PieceSpec::Road(r) = p {
                    assert!((0.6..=1.2).contains(&r.width_m));
                }
            }
        }
    }

    /// What `pick` finds in the pieces of the default generator's terrains
    /// for seeds 0..`seeds` at difficulty `d`.
    fn found<T>(seeds: u64, d: f64, pick: impl Fn(PieceSpec) -> Option<T>) -> Vec<T> {
        let params = GeneratorParams::default();
        (0..seeds).flat_map(|seed| generate_spec(&params, seed, d).pieces).filter_map(pick).collect()
    }

    #[test]
    fn banked_stretches_appear_only_toward_the_hard_end_and_within_range() {
        let banks = |d: f64| {
            found(50, d, |p| match p {
                PieceSpec::Road(r) if r.bank_deg != 0.0 => Some(r.bank_deg),
                _ => None,
            })
        };
        assert!(banks(0.0).is_empty());
        let hard = banks(1.0);
        assert!(hard.len() >= 5, "{hard:?}");
        assert!(hard.iter().any(|b| *b > 0.0) && hard.iter().any(|b| *b < 0.0), "{hard:?}");
        assert!(hard.iter().all(|b| (4.0..=8.0).contains(&b.abs())), "{hard:?}");
    }

    #[test]
    fn skewed_platforms_appear_only_toward_the_hard_end_with_slanted_edges() {
        // The sideways slant (m) of every skewed platform's long edges.
        let skews = |d: f64| {
            found(60, d, |p| match p {
                PieceSpec::Platform(pl) => {
                    let v = &pl.polygon_m;
                    let slant = v[1].y - v[0].y;
                    assert!((v[2].y - v[3].y - slant).abs() < 1e-9, "a parallelogram: {v:?}");
                    (slant != 0.0).then_some(slant)
                }
                _ => None,
            })
        };
        assert!(skews(0.0).is_empty());
        let hard = skews(1.0);
        assert!(hard.len() >= 5, "{hard:?}");
        assert!(hard.iter().any(|s| *s > 0.0) && hard.iter().any(|s| *s < 0.0), "{hard:?}");
    }

    #[test]
    fn odd_difficulties_are_clamped() {
        let params = GeneratorParams::default();
        assert_eq!(generate_spec(&params, 3, f64::NAN).pieces, generate_spec(&params, 3, 0.0).pieces);
        assert_eq!(generate_spec(&params, 3, 7.0).pieces, generate_spec(&params, 3, 1.0).pieces);
    }
}
