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
    /// Which generator: 1 builds the sections of the paper's kinds only
    /// (the frozen splits' runways), 2 adds the feature families of
    /// [`super::families`] that version 1 never or hardly builds (S-bends
    /// through platforms, posts to weave between, arcs, gates in sequence,
    /// passages narrower than the road, mirrored pairs, narrow climbs).
    /// Default: [`GENERATOR_VERSION`], the newest.
    pub version: u32,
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
    /// Version 2's sections, weighted at difficulty 0 and 1 beside
    /// `weights_easy`/`weights_hard`: platform alternation, slalom, curve,
    /// gates in sequence, slit, mirrored offsets, narrow climb.
    pub family_weights_easy: [f64; 7],
    pub family_weights_hard: [f64; 7],
    /// S-bends through platforms: platforms in a row (easy → hard), their
    /// width (m), and the least share of the room each shifts across.
    pub alternation_platforms: Span,
    pub alternation_width_m: Span,
    pub alternation_min_share: f64,
    /// Posts to weave between on a platform: how many, their spacing along
    /// x (m; the line moves `2 × slalom_line_offset_m` sideways per
    /// spacing, so at most `max_offset_slope`), their side (m), the post
    /// centres' and the line's distance from the platform's axis (m), the
    /// run before the first post and after the last (m), the platform's
    /// width (m) and the posts' height (m).
    pub slalom_posts: Span,
    pub slalom_spacing_m: Span,
    pub slalom_post_side_m: f64,
    pub slalom_post_offset_m: f64,
    pub slalom_line_offset_m: f64,
    pub slalom_lead_m: f64,
    pub slalom_width_m: f64,
    pub slalom_post_height_m: f64,
    /// Arcs: radius (m), the heading turned to and back (deg), and the
    /// chord of one centre-line segment (m).
    pub curve_radius_m: Span,
    pub curve_turn_deg: Span,
    pub curve_segment_m: f64,
    /// Gates in sequence on one platform: how many, the distance between
    /// them along x (m), each next gate's sideways shift (m), the run before
    /// the first (m), and the platform's width (m).
    pub gate_run_gates: Span,
    pub gate_run_spacing_m: Span,
    pub gate_run_shift_m: Span,
    pub gate_run_lead_m: f64,
    pub gate_run_width_m: f64,
    /// Slits: the road they stand on (m), how much narrower the passage
    /// between the two kerbs is than that road (m), the kerbs' length
    /// along x and height (m; test 3's are 0.2 m high), and how far they
    /// reach past the road edge (m).
    pub slit_road_width_m: Span,
    pub slit_narrowing_m: Span,
    pub slit_kerb_length_m: f64,
    pub slit_kerb_height_m: f64,
    pub slit_kerb_beyond_m: f64,
    /// Narrow climbs: the road's width (m) and the grade (deg).
    pub narrow_climb_width_m: Span,
    pub narrow_climb_deg: Span,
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
            version: GENERATOR_VERSION,
            family_weights_easy: [0.15, 0.15, 0.2, 0.05, 0.1, 0.2, 0.05],
            family_weights_hard: [0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4],
            alternation_platforms: Span::new((2.0, 2.0), (2.0, 3.0)),
            alternation_width_m: Span::new((2.5, 3.0), (2.5, 3.0)),
            alternation_min_share: 0.5,
            slalom_posts: Span::new((3.0, 3.0), (3.0, 5.0)),
            slalom_spacing_m: Span::new((5.0, 6.0), (3.6, 4.5)),
            slalom_post_side_m: 0.3,
            slalom_post_offset_m: 0.35,
            slalom_line_offset_m: 0.5,
            slalom_lead_m: 3.0,
            slalom_width_m: 3.5,
            slalom_post_height_m: 1.0,
            curve_radius_m: Span::new((40.0, 60.0), (20.0, 30.0)),
            curve_turn_deg: Span::new((10.0, 14.0), (12.0, 20.0)),
            curve_segment_m: 1.5,
            gate_run_gates: Span::new((2.0, 2.0), (2.0, 3.0)),
            gate_run_spacing_m: Span::new((5.0, 6.0), (4.0, 5.0)),
            gate_run_shift_m: Span::new((0.2, 0.4), (0.3, 0.6)),
            gate_run_lead_m: 3.0,
            gate_run_width_m: 3.0,
            slit_road_width_m: Span::new((1.0, 1.2), (0.9, 1.1)),
            slit_narrowing_m: Span::new((0.15, 0.25), (0.25, 0.4)),
            slit_kerb_length_m: 0.5,
            slit_kerb_height_m: 0.2,
            slit_kerb_beyond_m: 0.3,
            narrow_climb_width_m: Span::new((0.75, 0.8), (0.6, 0.75)),
            narrow_climb_deg: Span::new((4.5, 6.0), (6.0, 10.0)),
        }
    }
}

impl GeneratorParams {
    /// The default ranges of generator `version` (1 to
    /// [`GENERATOR_VERSION`]), or `None` for a version this build does not
    /// have.
    pub fn of_version(version: u32) -> Option<Self> {
        (1..=GENERATOR_VERSION).contains(&version).then(|| Self { version, ..Self::default() })
    }
}

/// The generator's version: what a frozen benchmark runway records beside
/// its seed (`suites/`). Raise it with any change that alters the runway a
/// seed and difficulty give, so that a suite says which generator made it;
/// keep the older versions buildable ([`GeneratorParams::of_version`]), so
/// that a frozen split rebuilds byte for byte and a resumed training run
/// gets its runways back. 2: the feature families (see
/// [`GeneratorParams::version`]); version 1's runways are unchanged.
pub const GENERATOR_VERSION: u32 = 2;

/// A terrain for `seed` at `difficulty` (clamped to [0, 1]; NaN reads 0),
/// with the default ranges of the newest generator.
pub fn generate(seed: u64, difficulty: f64) -> Terrain {
    generate_with(&GeneratorParams::default(), seed, difficulty)
}

/// [`generate`] with generator `version`'s default ranges; `None` for a
/// version this build does not have.
pub fn generate_version(version: u32, seed: u64, difficulty: f64) -> Option<Terrain> {
    GeneratorParams::of_version(version).map(|p| generate_with(&p, seed, difficulty))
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
    Alternation,
    Slalom,
    Curve,
    GateRun,
    Slit,
    Mirror,
    NarrowClimb,
}

/// Version 1's sections, in the order of `weights_easy`.
const SECTIONS: [Section; 7] = [
    Section::Straight,
    Section::Offset,
    Section::Grade,
    Section::Bump,
    Section::Width,
    Section::Platform,
    Section::Occluder,
];

/// Version 2's additions, in the order of `family_weights_easy`.
const FAMILY_SECTIONS: [Section; 7] = [
    Section::Alternation,
    Section::Slalom,
    Section::Curve,
    Section::GateRun,
    Section::Slit,
    Section::Mirror,
    Section::NarrowClimb,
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
        self.grade_with(self.p.grade_deg);
    }

    fn grade_with(&mut self, grade_deg: Span) {
        let slope = self.draw(grade_deg).to_radians().tan();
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
    /// Ends the open road `joint_overlap_m` into a platform starting at the
    /// cursor and pushes `polygon` (level, at the cursor's height).
    fn enter_platform(&mut self, polygon: Vec<DVec2>) {
        self.close_road(self.p.joint_overlap_m);
        self.pieces.push(PieceSpec::Platform(PlatformSpec {
            polygon_m: polygon,
            z_m: self.at.z,
            grade_deg: 0.0,
            bank_deg: 0.0,
        }));
    }

    /// Leaves a platform ending at `x_end_m` on a new road of `width_m` at
    /// `y_m`, the design line meeting it there.
    fn leave_platform(&mut self, x_end_m: f64, y_m: f64, width_m: f64) {
        let start = DVec3::new(x_end_m - self.p.joint_overlap_m, y_m, self.at.z);
        self.advance(start);
        self.open_road(start, width_m);
        self.settle();
    }

    /// An S-bend through platforms: two or three in a row, each crossed
    /// with a lateral shift of at least `alternation_min_share` of its room,
    /// to alternate sides.
    fn alternation(&mut self) {
        let n = self.draw(self.p.alternation_platforms).round().max(2.0) as usize;
        let mut sign = self.lateral_sign();
        for _ in 0..n {
            let (x0, y0) = (self.at.x, self.at.y);
            let length = self.draw(self.p.platform_length_m);
            let width = self.draw(self.p.alternation_width_m);
            let next_width = self.draw(self.p.road_width_m);
            let room = width - self.width_m.max(next_width) - 2.0 * self.p.platform_margin_m;
            let max_shift = room.min(self.p.platform_shift_slope * length).max(0.0);
            let share = self.rng.random_range(self.p.alternation_min_share..=1.0);
            let shift = sign * share * max_shift;
            let yc = y0 + 0.5 * shift;
            self.enter_platform(rect(x0, x0 + length, yc - 0.5 * width, yc + 0.5 * width));
            self.advance(DVec3::new(x0 + length, y0 + shift, self.at.z));
            self.leave_platform(x0 + length, y0 + shift, next_width);
            sign = -sign;
        }
    }

    /// Posts to weave between: a wide platform with posts alternately left
    /// and right of its axis, the line passing each on the other side.
    fn slalom(&mut self) {
        let p = self.p;
        let (x0, y0) = (self.at.x, self.at.y);
        let n = self.draw(p.slalom_posts).round().max(2.0) as usize;
        let spacing = self.draw(p.slalom_spacing_m).max(2.0 * p.slalom_line_offset_m / p.max_offset_slope);
        let length = 2.0 * p.slalom_lead_m + spacing * (n - 1) as f64;
        let next_width = self.draw(p.road_width_m);
        let first = self.sign();
        self.enter_platform(rect(x0, x0 + length, y0 - 0.5 * p.slalom_width_m, y0 + 0.5 * p.slalom_width_m));
        let half = 0.5 * p.slalom_post_side_m;
        for k in 0..n {
            let side = if k % 2 == 0 { first } else { -first };
            let x = x0 + p.slalom_lead_m + spacing * k as f64;
            let y = y0 + side * p.slalom_post_offset_m;
            self.obstacles.push(ObstacleSpec {
                polygon_m: rect(x - half, x + half, y - half, y + half),
                height_m: p.slalom_post_height_m,
                occludes: false,
            });
            self.advance(DVec3::new(x, y0 - side * p.slalom_line_offset_m, self.at.z));
        }
        self.leave_platform(x0 + length, y0, next_width);
    }

    /// An arc: the road turns on a circle to a heading and back to +x,
    /// in short chords (a curved offset, not a kink).
    fn curve(&mut self) {
        // A centre-line holds at most 256 points: a long one is ended first.
        const MAX_POINTS_BEFORE: usize = 200;
        if self.road.len() > MAX_POINTS_BEFORE {
            let w = self.width_m;
            self.joint(w);
        }
        let radius = self.draw(self.p.curve_radius_m);
        let turn = self.lateral_sign() * self.draw(self.p.curve_turn_deg).to_radians();
        let n = ((radius * turn.abs()) / self.p.curve_segment_m).ceil().max(2.0) as usize;
        let step = turn / n as f64;
        let chord = 2.0 * radius * (0.5 * step.abs()).sin();
        let mut heading = 0.0;
        for (dir, count) in [(1.0, n), (-1.0, n)] {
            for _ in 0..count {
                let mid = heading + 0.5 * dir * step;
                heading += dir * step;
                self.go_to(self.at + DVec3::new(chord * mid.cos(), chord * mid.sin(), 0.0));
            }
        }
        self.settle();
    }

    /// Gates in sequence: a platform with two or three gates, each next one
    /// shifted sideways; the line runs straight through each gate.
    fn gate_run(&mut self) {
        let p = self.p;
        let (x0, y0) = (self.at.x, self.at.y);
        let n = self.draw(p.gate_run_gates).round().max(2.0) as usize;
        let spacing = self.draw(p.gate_run_spacing_m);
        let straight = p.gate_post_depth_m + 2.0 * p.platform_margin_m;
        let mut ys = vec![y0];
        for _ in 1..n {
            let room = 0.5 * p.gate_run_width_m - 1.0;
            let d = (self.sign() * self.draw(p.gate_run_shift_m)).clamp(-room, room);
            let d = d.clamp(-p.max_offset_slope * (spacing - straight), p.max_offset_slope * (spacing - straight));
            let last = *ys.last().unwrap_or(&y0);
            // Keep within the platform: turn back where the shift would leave it.
            ys.push(if (last + d - y0).abs() > room { last - d } else { last + d });
        }
        let length = 2.0 * p.gate_run_lead_m + spacing * (n - 1) as f64;
        let (lo, hi) = ys.iter().fold((y0, y0), |(lo, hi), &y| (lo.min(y), hi.max(y)));
        let yc = 0.5 * (lo + hi);
        let (y_lo, y_hi) = (yc - 0.5 * p.gate_run_width_m, yc + 0.5 * p.gate_run_width_m);
        let next_width = self.draw(p.road_width_m);
        self.enter_platform(rect(x0, x0 + length, y_lo, y_hi));
        let beyond = p.platform_margin_m + 0.5;
        for (k, &yg) in ys.iter().enumerate() {
            let gap = self.draw(p.gate_gap_m);
            let xg = x0 + p.gate_run_lead_m + spacing * k as f64;
            let (x_a, x_b) = (xg - 0.5 * p.gate_post_depth_m, xg + 0.5 * p.gate_post_depth_m);
            for (a, b) in [(yg + 0.5 * gap, y_hi + beyond), (y_lo - beyond, yg - 0.5 * gap)] {
                self.obstacles.push(ObstacleSpec {
                    polygon_m: rect(x_a, x_b, a, b),
                    height_m: p.gate_post_height_m,
                    occludes: true,
                });
            }
            self.log.push(GATE_SECTION);
            self.advance(DVec3::new(x_a - p.platform_margin_m, yg, self.at.z));
            self.advance(DVec3::new(x_b + p.platform_margin_m, yg, self.at.z));
        }
        let exit_y = *ys.last().unwrap_or(&y0);
        self.advance(DVec3::new(x0 + length, exit_y, self.at.z));
        self.leave_platform(x0 + length, exit_y, next_width);
    }

    /// A passage narrower than the road: two low kerbs across a new road,
    /// test 3's slit pattern.
    fn slit(&mut self) {
        let p = self.p;
        let w = self.draw(p.slit_road_width_m);
        self.joint(w);
        self.straight(p.slit_kerb_length_m + p.joint_overlap_m);
        let gap = w - self.draw(p.slit_narrowing_m);
        let (x, y) = (self.at.x, self.at.y);
        let outer = 0.5 * w + p.slit_kerb_beyond_m;
        for (a, b) in [(y + 0.5 * gap, y + outer), (y - outer, y - 0.5 * gap)] {
            self.obstacles.push(ObstacleSpec {
                polygon_m: rect(x, x + p.slit_kerb_length_m, a, b),
                height_m: p.slit_kerb_height_m,
                occludes: true,
            });
        }
        self.straight(p.slit_kerb_length_m);
        self.settle();
    }

    /// An offset and its mirror image: the same length and size, back to
    /// the other side.
    fn mirror(&mut self) {
        let d = self.lateral_sign() * self.draw(self.p.offset_m);
        let length = self.draw(self.p.offset_length_m).max(d.abs() / self.p.max_offset_slope);
        self.go_to(self.at + DVec3::new(length, d, 0.0));
        self.settle();
        self.go_to(self.at + DVec3::new(length, -d, 0.0));
        self.settle();
    }

    /// A narrow road that climbs or descends.
    fn narrow_climb(&mut self) {
        let w = self.draw(self.p.narrow_climb_width_m);
        self.joint(w);
        self.grade_with(self.p.narrow_climb_deg);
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
    let mix = |easy: &[f64; 7], hard: &[f64; 7]| -> Vec<f64> {
        easy.iter().zip(hard).map(|(e, h)| (e + (h - e) * d).max(0.0)).collect()
    };
    let mut weights = mix(&params.weights_easy, &params.weights_hard);
    let mut sections = SECTIONS.to_vec();
    if params.version >= 2 {
        weights.extend(mix(&params.family_weights_easy, &params.family_weights_hard));
        sections.extend(FAMILY_SECTIONS);
    }
    let total: f64 = weights.iter().sum();
    while b.at.x < finish_x_m {
        let mut pick = b.rng.random_range(0.0..total.max(f64::MIN_POSITIVE));
        let mut section = Section::Straight;
        for (s, w) in sections.iter().zip(&weights) {
            if pick < *w {
                section = *s;
                break;
            }
            pick -= w;
        }
        // Platforms and occluders sit on level runway.
        let level = b.road.len() < 2 || (b.road[b.road.len() - 1].z - b.road[b.road.len() - 2].z).abs() < 1e-12;
        match section {
            Section::Platform | Section::Occluder | Section::Alternation | Section::Slalom | Section::GateRun
                if !level =>
            {
                section = Section::Straight
            }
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
            Section::Alternation => {
                b.alternation();
                b.log.push("platform alternation");
            }
            Section::Slalom => {
                b.slalom();
                b.log.push("slalom");
            }
            Section::Curve => {
                b.curve();
                b.log.push("curve");
            }
            Section::GateRun => {
                b.gate_run();
                b.log.push("gates in sequence");
            }
            Section::Slit => {
                b.slit();
                b.log.push("slit");
            }
            Section::Mirror => {
                b.mirror();
                b.log.push("mirrored offsets");
            }
            Section::NarrowClimb => {
                b.narrow_climb();
                b.log.push("narrow climb");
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
            "Procedural runway: seed {seed}, difficulty {d:.2} (sttw terrain generator{}). Sections: {}. \
             Time limit {:.0} % of the centre-line's driving time at 25 km/h.",
            // Version 1's notes stay as they were: its runways rebuild byte for byte.
            if params.version >= 2 { format!(", version {}", params.version) } else { String::new() },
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

    /// The default ranges of every version this build has.
    fn every_version() -> Vec<GeneratorParams> {
        (1..=GENERATOR_VERSION).map(|v| GeneratorParams::of_version(v).unwrap()).collect()
    }

    #[test]
    fn every_seed_and_difficulty_validates() {
        for params in every_version() {
            for seed in 0..200 {
                for d in [0.0, 0.5, 1.0] {
                    let spec = generate_spec(&params, seed, d);
                    if let Err(e) = Terrain::from_spec(spec.clone()) {
                        panic!(
                            "version {} seed {seed} difficulty {d}: {e}\n{}",
                            params.version,
                            serde_json::to_string(&spec).unwrap()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn version_2_builds_the_families_version_1_never_or_hardly_does() {
        use crate::terrain::families::{families, Family, FamilyParams};
        let count = |version: u32, f: Family| {
            (0..60u64)
                .filter(|&seed| {
                    let t = generate_version(version, seed, 1.0).unwrap();
                    families(t.spec(), &FamilyParams::default()).contains(&f)
                })
                .count()
        };
        for f in Family::ALL {
            assert!(count(2, f) >= 5, "{f:?}: {} of 60 hard version-2 runways", count(2, f));
        }
        for f in [Family::Slalom, Family::Curve] {
            assert_eq!(count(1, f), 0, "{f:?} in version 1");
        }
        assert_eq!(generate_version(0, 1, 0.5).map(|t| t.name().to_string()), None);
        assert_eq!(generate_version(GENERATOR_VERSION + 1, 1, 0.5).map(|t| t.name().to_string()), None);
        assert_eq!(generate(5, 0.5).spec(), generate_version(GENERATOR_VERSION, 5, 0.5).unwrap().spec());
    }

    #[test]
    fn design_line_keeps_clear_of_every_edge_and_obstacle() {
        const CLEARANCE_M: f64 = 0.15;
        for params in every_version() {
            check_design_line(&params, CLEARANCE_M);
        }
    }

    fn check_design_line(params: &GeneratorParams, clearance_m: f64) {
        let v = params.version;
        for seed in 0..40 {
            for d in [0.0, 1.0] {
                let Generated { spec, line, .. } = build(params, seed, d);
                let t = Terrain::from_spec(spec).unwrap();
                for w in line.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    let n = (b - a).normalize().perp();
                    let steps = ((b - a).length() / 0.05).ceil() as usize;
                    for k in 0..=steps {
                        let p = a + (b - a) * (k as f64 / steps as f64);
                        for q in [p, p + n * clearance_m, p - n * clearance_m] {
                            assert!(
                                t.is_passable(q.x, q.y),
                                "version {v} seed {seed} d {d}: line leaves the runway at {q}"
                            );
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
