//! Triangle meshes of the scene, map frame: the terrain (built once per
//! terrain) and the moving parts (bike, trail, sensor grid; built per frame
//! from a [`Snapshot`]).

use super::snapshot::{CellClass, Snapshot};
use glam::{DVec2, Vec3};
use sttw_core::terrain::{PieceSpec, Terrain};

/// One vertex: position, normal (zero: unlit), colour (linear-ish sRGB, alpha).
pub type Vertex = [f32; 10];

/// Bytes per vertex.
pub const VERTEX_BYTES: u64 = 40;

/// Height of the runway's sides drawn below its surface when the canyon
/// floor is not lower (m).
pub const MIN_WALL_M: f64 = 3.0;

pub mod colour {
    pub const ROAD_TOP: [f32; 4] = [0.74, 0.71, 0.64, 1.0];
    pub const PLATFORM_TOP: [f32; 4] = [0.62, 0.67, 0.74, 1.0];
    pub const SIDE: [f32; 4] = [0.42, 0.38, 0.34, 1.0];
    pub const FLOOR: [f32; 4] = [0.10, 0.11, 0.14, 1.0];
    pub const OCCLUDER: [f32; 4] = [0.86, 0.16, 0.14, 1.0];
    pub const OBSTACLE: [f32; 4] = [0.45, 0.50, 0.58, 1.0];
    pub const FRAME: [f32; 4] = [0.98, 0.55, 0.08, 1.0];
    pub const FORK: [f32; 4] = [0.80, 0.82, 0.86, 1.0];
    pub const TYRE: [f32; 4] = [0.07, 0.07, 0.08, 1.0];
    pub const RIM: [f32; 4] = [0.70, 0.72, 0.75, 1.0];
    pub const TRAIL: [f32; 4] = [1.0, 0.85, 0.1, 1.0];
    pub const PLAN: [f32; 4] = [0.55, 0.95, 1.0, 1.0];
    pub const PASSABLE: [f32; 4] = [0.15, 0.85, 0.35, 0.80];
    pub const BLOCKED: [f32; 4] = [0.90, 0.20, 0.18, 0.45];
    pub const HIDDEN: [f32; 4] = [0.70, 0.30, 1.00, 0.90];
    pub const FINISH_A: [f32; 4] = [0.95, 0.95, 0.95, 1.0];
    pub const FINISH_B: [f32; 4] = [0.05, 0.05, 0.05, 1.0];
    pub const SELECTED: [f32; 4] = [0.20, 0.65, 1.00, 1.0];
    /// Lines on the canyon floor (perspective and depth to read the drop by).
    pub const FLOOR_LINE: [f32; 4] = [0.20, 0.22, 0.27, 1.0];
    pub const SHADOW: [f32; 4] = [0.0, 0.0, 0.0, 0.45];
    /// Scenario II's lateral force arrow (pure magenta: nothing else is).
    pub const FORCE: [f32; 4] = [1.0, 0.0, 1.0, 1.0];
    /// The second controller, drawn translucent, and its trail.
    pub const GHOST: [f32; 4] = [0.55, 0.80, 1.0, 0.35];
    pub const GHOST_TRAIL: [f32; 4] = [0.75, 0.55, 1.0, 0.9];
    /// Where an evaluation run failed.
    pub const FAIL_MARK: [f32; 4] = [1.0, 0.19, 0.19, 1.0];
    /// Where pieces meet with a step a wheel cannot roll over (pure cyan:
    /// nothing else is; the plan's cyan has red in it).
    pub const STEP_MARK: [f32; 4] = [0.0, 1.0, 1.0, 1.0];
}

/// The numbers of the depth cues and overlays, in one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawParams {
    /// Brightness of a runway side face at the canyon floor, relative to
    /// its top edge: the faces darken downwards, so the drop reads as one.
    pub side_floor_shade: f32,
    /// Brightness of a runway top at the floor's height and at the highest
    /// surface: higher is lighter.
    pub top_shade_low: f32,
    pub top_shade_high: f32,
    /// Spacing and half width of the lines on the canyon floor, m.
    pub floor_line_spacing_m: f64,
    pub floor_line_half_width_m: f32,
    /// Shadow under the bike: its half width, m, and how far it reaches past
    /// each contact, m (a wheel radius).
    pub shadow_half_width_m: f32,
    pub shadow_overhang_m: f32,
    /// Arrow of the lateral force: its shortest, m, plus its length per
    /// newton, m/N (σ = 10 N reads as 1.1 m: some 50 px in the chase view
    /// at 1280 × 800), its longest, m, and the smallest force drawn, N.
    pub force_min_len_m: f32,
    pub force_m_per_n: f32,
    pub force_max_len_m: f32,
    pub force_min_n: f32,
    /// The arrow's shaft half width, head length and head half width, and
    /// the gap it leaves before the body's centre, m.
    pub force_shaft_half_m: f32,
    pub force_head_m: f32,
    pub force_head_half_m: f32,
    pub force_gap_m: f32,
    /// Segments of the shadow's outline, and its lift above the road (m:
    /// above the road, below the trail).
    pub shadow_segments: usize,
    pub shadow_lift_m: f32,
    /// Arm half width of an evaluation's failure cross, and its lift, m.
    pub mark_half_width_m: f32,
    pub mark_lift_m: f32,
}

pub const DRAW: DrawParams = DrawParams {
    side_floor_shade: 0.3,
    top_shade_low: 0.75,
    top_shade_high: 1.05,
    floor_line_spacing_m: 5.0,
    floor_line_half_width_m: 0.06,
    shadow_half_width_m: 0.3,
    shadow_overhang_m: 0.35,
    force_min_len_m: 0.5,
    force_m_per_n: 0.06,
    force_max_len_m: 3.0,
    force_min_n: 0.5,
    force_shaft_half_m: 0.05,
    force_head_m: 0.3,
    force_head_half_m: 0.16,
    force_gap_m: 0.2,
    shadow_segments: 20,
    shadow_lift_m: 0.012,
    mark_half_width_m: 0.06,
    mark_lift_m: 0.06,
};

fn scaled(c: [f32; 4], k: f32) -> [f32; 4] {
    [(c[0] * k).min(1.0), (c[1] * k).min(1.0), (c[2] * k).min(1.0), c[3]]
}

/// A growing triangle list.
#[derive(Debug, Default, Clone)]
pub struct MeshBuilder {
    pub vertices: Vec<Vertex>,
}

fn v(p: Vec3, n: Vec3, c: [f32; 4]) -> Vertex {
    [p.x, p.y, p.z, n.x, n.y, n.z, c[0], c[1], c[2], c[3]]
}

impl MeshBuilder {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    pub fn tri(&mut self, a: Vec3, b: Vec3, c: Vec3, n: Vec3, col: [f32; 4]) {
        self.vertices.extend_from_slice(&[v(a, n, col), v(b, n, col), v(c, n, col)]);
    }

    /// A quad a-b-c-d (either winding; no culling), flat normal.
    pub fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3, col: [f32; 4]) {
        let n = (b - a).cross(d - a).normalize_or_zero();
        self.tri(a, b, c, n, col);
        self.tri(a, c, d, n, col);
    }

    /// A quad a-b-c-d with one colour per corner (blended across), flat normal.
    pub fn shaded_quad(&mut self, p: [Vec3; 4], col: [[f32; 4]; 4]) {
        let n = (p[1] - p[0]).cross(p[3] - p[0]).normalize_or_zero();
        self.vertices.extend_from_slice(&[v(p[0], n, col[0]), v(p[1], n, col[1]), v(p[2], n, col[2])]);
        self.vertices.extend_from_slice(&[v(p[0], n, col[0]), v(p[2], n, col[2]), v(p[3], n, col[3])]);
    }

    /// An unlit quad (normal zero: drawn in its colour as is).
    pub fn flat_quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3, col: [f32; 4]) {
        self.tri(a, b, c, Vec3::ZERO, col);
        self.tri(a, c, d, Vec3::ZERO, col);
    }

    /// A box at `centre` with axes `axes` (unit) and half extents `half`.
    pub fn oriented_box(&mut self, centre: Vec3, axes: [Vec3; 3], half: Vec3, col: [f32; 4]) {
        let [ax, ay, az] = [axes[0] * half.x, axes[1] * half.y, axes[2] * half.z];
        for (axis, u, w) in [(ax, ay, az), (ay, az, ax), (az, ax, ay)] {
            for sgn in [-1.0f32, 1.0] {
                let c = centre + axis * sgn;
                self.quad(c - u - w, c + u - w, c + u + w, c - u + w, col);
            }
        }
    }

    /// A square beam of side `thick_m` from `a` to `b`.
    pub fn beam(&mut self, a: Vec3, b: Vec3, thick_m: f32, col: [f32; 4]) {
        let d = b - a;
        let len = d.length();
        if len < 1e-6 {
            return;
        }
        let x = d / len;
        let helper = if x.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
        let y = x.cross(helper).normalize();
        let z = x.cross(y);
        self.oriented_box((a + b) * 0.5, [x, y, z], Vec3::new(len * 0.5, thick_m * 0.5, thick_m * 0.5), col);
    }

    /// A wheel: tyre band, sidewalls and a rim ring, in the plane spanned
    /// by `u`, `w` around axle `axle`.
    pub fn wheel(&mut self, centre: Vec3, u: Vec3, w: Vec3, axle: Vec3, radius: f32, half_width: f32) {
        const N: usize = 24;
        let ring = |r: f32, k: usize| {
            let a = k as f32 / N as f32 * std::f32::consts::TAU;
            centre + (u * a.cos() + w * a.sin()) * r
        };
        let side = axle * half_width;
        for k in 0..N {
            let (p0, p1) = (ring(radius, k), ring(radius, k + 1));
            self.quad(p0 - side, p1 - side, p1 + side, p0 + side, colour::TYRE);
            let (i0, i1) = (ring(radius * 0.72, k), ring(radius * 0.72, k + 1));
            let (h0, h1) = (ring(radius * 0.58, k), ring(radius * 0.58, k + 1));
            for s in [-1.0f32, 1.0] {
                let o = side * s;
                self.quad(p0 + o, p1 + o, i1 + o, i0 + o, colour::TYRE);
                self.quad(i0 + o * 0.8, i1 + o * 0.8, h1 + o * 0.8, h0 + o * 0.8, colour::RIM);
            }
        }
        // Two spokes, so the wheel is seen to turn.
        self.beam(ring(radius * 0.6, 0), ring(radius * 0.6, N / 2), 0.03, colour::RIM);
        self.beam(ring(radius * 0.6, N / 4), ring(radius * 0.6, 3 * N / 4), 0.03, colour::RIM);
    }

    /// A vertical prism over `outline` (any simple polygon) from `z0` to `z1`.
    pub fn prism(&mut self, outline: &[DVec2], z0: f32, z1: f32, top: [f32; 4], side: [f32; 4]) {
        let pts: Vec<Vec3> = outline.iter().map(|p| Vec3::new(p.x as f32, p.y as f32, 0.0)).collect();
        let n = pts.len();
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let lift = |p: Vec3, z: f32| Vec3::new(p.x, p.y, z);
            self.quad(lift(a, z0), lift(b, z0), lift(b, z1), lift(a, z1), side);
        }
        for [a, b, c] in ear_clip(outline) {
            let l = |i: usize| Vec3::new(pts[i].x, pts[i].y, z1);
            self.tri(l(a), l(b), l(c), Vec3::Z, top);
        }
    }
}

/// Triangles of a simple polygon (either winding), by ear clipping.
pub fn ear_clip(poly: &[DVec2]) -> Vec<[usize; 3]> {
    let n = poly.len();
    if n < 3 {
        return Vec::new();
    }
    let area2: f64 = (0..n).map(|i| poly[i].perp_dot(poly[(i + 1) % n])).sum();
    let mut idx: Vec<usize> = if area2 >= 0.0 { (0..n).collect() } else { (0..n).rev().collect() };
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < 10 * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (poly[ia], poly[ib], poly[ic]);
            if (b - a).perp_dot(c - b) <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&j| {
                if j == ia || j == ib || j == ic {
                    return false;
                }
                let p = poly[j];
                (b - a).perp_dot(p - a) >= 0.0 && (c - b).perp_dot(p - b) >= 0.0 && (a - c).perp_dot(p - c) >= 0.0
            });
            if inside {
                continue;
            }
            out.push([ia, ib, ic]);
            idx.remove(i);
            clipped = true;
            break;
        }
        if !clipped {
            break;
        }
    }
    if idx.len() >= 3 {
        for k in 1..idx.len() - 1 {
            out.push([idx[0], idx[k], idx[k + 1]]);
        }
    }
    out
}

/// What the terrain mesh highlights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    None,
    Piece(usize),
    Obstacle(usize),
}

/// The static scene: canyon floor, runway parts as boxes from the floor to
/// their surface, obstacles, the finish line.
pub fn terrain_mesh(terrain: &Terrain, selected: Selection) -> MeshBuilder {
    let mut m = MeshBuilder::new();
    let ground = terrain.ground_z_m();
    let bounds = terrain.bounds();
    let margin = 60.0;
    let g = ground as f32;
    let (x0, y0) = ((bounds.min.x - margin) as f32, (bounds.min.y - margin) as f32);
    let (x1, y1) = ((bounds.max.x + margin) as f32, (bounds.max.y + margin) as f32);
    m.quad(Vec3::new(x0, y0, g), Vec3::new(x1, y0, g), Vec3::new(x1, y1, g), Vec3::new(x0, y1, g), colour::FLOOR);
    // Lines on the floor every few metres: perspective to judge the drop by.
    let (lw, lz) = (DRAW.floor_line_half_width_m, g + 0.005);
    let spacing = DRAW.floor_line_spacing_m;
    let mut x = ((bounds.min.x - margin) / spacing).ceil() * spacing;
    while x <= bounds.max.x + margin {
        let xf = x as f32;
        m.flat_quad(
            Vec3::new(xf - lw, y0, lz),
            Vec3::new(xf + lw, y0, lz),
            Vec3::new(xf + lw, y1, lz),
            Vec3::new(xf - lw, y1, lz),
            colour::FLOOR_LINE,
        );
        x += spacing;
    }
    let mut y = ((bounds.min.y - margin) / spacing).ceil() * spacing;
    while y <= bounds.max.y + margin {
        let yf = y as f32;
        m.flat_quad(
            Vec3::new(x0, yf - lw, lz),
            Vec3::new(x1, yf - lw, lz),
            Vec3::new(x1, yf + lw, lz),
            Vec3::new(x0, yf + lw, lz),
            colour::FLOOR_LINE,
        );
        y += spacing;
    }

    let spec = terrain.spec();
    let top_z = terrain.max_surface_z_m().max(ground + 1e-3);
    // Higher runway is lighter: the eye reads a raised piece as raised.
    let height_shade = |z: f32| {
        let share = ((z as f64 - ground) / (top_z - ground)).clamp(0.0, 1.0) as f32;
        DRAW.top_shade_low + (DRAW.top_shade_high - DRAW.top_shade_low) * share
    };
    for (owner, part) in terrain.runway_parts() {
        let top = match spec.pieces.get(owner) {
            _ if selected == Selection::Piece(owner) => colour::SELECTED,
            Some(PieceSpec::Platform(_)) => colour::PLATFORM_TOP,
            _ => colour::ROAD_TOP,
        };
        let centroid = part.iter().fold(DVec2::ZERO, |a, p| a + *p) / part.len().max(1) as f64;
        // The surface at each vertex, sampled a hair inside the part.
        let pts: Vec<Vec3> = part
            .iter()
            .map(|p| {
                let inner = *p + (centroid - *p) * 1e-3;
                let z = terrain.surface_at(inner.x, inner.y).map_or(ground, |s| s.z_m);
                Vec3::new(p.x as f32, p.y as f32, z as f32)
            })
            .collect();
        let n = pts.len();
        for k in 1..n.saturating_sub(1) {
            let (a, b, c) = (pts[0], pts[k], pts[k + 1]);
            m.vertices.extend_from_slice(&[
                v(a, Vec3::Z, scaled(top, height_shade(a.z))),
                v(b, Vec3::Z, scaled(top, height_shade(b.z))),
                v(c, Vec3::Z, scaled(top, height_shade(c.z))),
            ]);
        }
        // Side faces down to the canyon floor, darkening downwards.
        let bottom = (ground.min(pts.iter().map(|p| p.z as f64).fold(f64::INFINITY, f64::min) - MIN_WALL_M)) as f32;
        let low = scaled(colour::SIDE, DRAW.side_floor_shade);
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let (a0, b0) = (Vec3::new(a.x, a.y, bottom), Vec3::new(b.x, b.y, bottom));
            m.shaded_quad([a0, b0, b, a], [low, low, colour::SIDE, colour::SIDE]);
        }
    }

    for (i, o) in spec.obstacles.iter().enumerate() {
        let top_z = terrain.obstacle_top_z_m(i).unwrap_or(ground + o.height_m) as f32;
        let c = if selected == Selection::Obstacle(i) {
            colour::SELECTED
        } else if o.occludes {
            colour::OCCLUDER
        } else {
            colour::OBSTACLE
        };
        let side = [c[0] * 0.75, c[1] * 0.75, c[2] * 0.75, 1.0];
        m.prism(&o.polygon_m, g, top_z, c, side);
    }

    // Finish line: a checkered strip over whatever runway crosses it.
    let fx = terrain.finish_x_m();
    let step = 0.25;
    let mut y = bounds.min.y;
    let mut k = 0;
    while y < bounds.max.y {
        let yc = y + step * 0.5;
        for (j, xc) in [fx - 0.125, fx + 0.125].into_iter().enumerate() {
            if let Some(s) = terrain.surface_at(xc, yc) {
                let z = s.z_m as f32 + 0.015;
                let col = if (k + j) % 2 == 0 { colour::FINISH_A } else { colour::FINISH_B };
                let (xa, xb, ya, yb) = ((xc - 0.125) as f32, (xc + 0.125) as f32, y as f32, (y + step) as f32);
                m.flat_quad(
                    Vec3::new(xa, ya, z),
                    Vec3::new(xb, ya, z),
                    Vec3::new(xb, yb, z),
                    Vec3::new(xa, yb, z),
                    col,
                );
            }
        }
        y += step;
        k += 1;
    }
    m
}

/// Length of a dash of the planned path and of the gap after it, m.
const PLAN_DASH_M: f32 = 0.5;

/// A ribbon `half_width_m` either side of the polyline `points`, just above
/// it, drawn in dashes of `dash_m` along its length (gaps as long), however
/// its points are spaced.
fn dashed_ribbon(m: &mut MeshBuilder, points: &[Vec3], dash_m: f32, half_width_m: f32, col: [f32; 4]) {
    let lift = Vec3::Z * 0.025;
    let mut along_m = 0.0f32;
    for w in points.windows(2) {
        let (a, d) = (w[0], w[1] - w[0]);
        let len = d.length();
        if len < 1e-4 {
            continue;
        }
        let side = Vec3::new(-d.y, d.x, 0.0) / len * half_width_m;
        let mut s0 = 0.0f32;
        while s0 < len {
            let dash = ((along_m + s0) / dash_m).floor();
            // The next dash boundary; never a zero step, whatever the rounding.
            let s1 = ((dash + 1.0) * dash_m - along_m).max(s0 + 1e-3).min(len);
            if dash as i64 % 2 == 0 {
                let (p, q) = (a + d * (s0 / len), a + d * (s1 / len));
                m.flat_quad(p - side + lift, q - side + lift, q + side + lift, p + side + lift, col);
            }
            s0 = s1;
        }
        along_m += len;
    }
}

/// The moving scene: bike, trail, a baseline's planned path (dashed, so it
/// reads apart from the trail), sensor grid.
pub fn dynamic_mesh(snap: &Snapshot, trail: &[Vec3], plan: &[Vec3], show_grid: bool) -> MeshBuilder {
    let mut m = MeshBuilder::new();
    shadow(&mut m, snap);
    bike(&mut m, snap);
    force_arrow(&mut m, snap);
    trail_ribbon(&mut m, trail, colour::TRAIL);
    dashed_ribbon(&mut m, plan, PLAN_DASH_M, 0.035, colour::PLAN);
    if show_grid {
        sensor_cells(&mut m, snap);
    }
    m
}

/// A second controller's bike and trail, translucent, added to `m`.
pub fn ghost_mesh(m: &mut MeshBuilder, snap: &Snapshot, trail: &[Vec3]) {
    trail_ribbon(m, trail, colour::GHOST_TRAIL);
    let mut g = MeshBuilder::new();
    bike(&mut g, snap);
    for vert in &mut g.vertices {
        // Keep the parts' lightness so the ghost still reads as a bike.
        let l = (vert[6] + vert[7] + vert[8]) / 3.0;
        let k = 0.5 + l;
        vert[6..10].copy_from_slice(&[
            colour::GHOST[0] * k,
            colour::GHOST[1] * k,
            colour::GHOST[2] * k,
            colour::GHOST[3],
        ]);
    }
    m.vertices.extend(g.vertices);
}

/// A cross at each point where an evaluation run ended in a failure (map
/// frame, on the surface), `half_m` across each arm, added to `m`.
pub fn failure_marks(m: &mut MeshBuilder, points: &[Vec3], half_m: f32) {
    crosses(m, points, half_m, colour::FAIL_MARK);
}

/// A cross in `col` at each point, `half_m` across each arm.
pub fn crosses(m: &mut MeshBuilder, points: &[Vec3], half_m: f32, col: [f32; 4]) {
    let lift = Vec3::Z * DRAW.mark_lift_m;
    let w = DRAW.mark_half_width_m;
    for &p in points {
        for (a, b) in [
            (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)),
            (Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.0, -1.0, 0.0)),
        ] {
            let (s, e) = (p + a * half_m + lift, p + b * half_m + lift);
            let side = Vec3::new(-(e - s).y, (e - s).x, 0.0).normalize_or_zero() * w;
            m.flat_quad(s - side, e - side, e + side, s + side, col);
        }
    }
}

/// A soft dark patch on the surface under the bike, between its contacts.
fn shadow(m: &mut MeshBuilder, snap: &Snapshot) {
    let n = DRAW.shadow_segments.max(3);
    let b = &snap.bike;
    let along = b.front_contact - b.rear_contact;
    let len = Vec3::new(along.x, along.y, 0.0).length();
    if len < 1e-4 {
        return;
    }
    let fwd = Vec3::new(along.x, along.y, 0.0) / len;
    let left = Vec3::new(-fwd.y, fwd.x, 0.0);
    let centre = (b.rear_contact + b.front_contact) * 0.5 + Vec3::Z * DRAW.shadow_lift_m;
    let (ra, rb) = (0.5 * len + DRAW.shadow_overhang_m, DRAW.shadow_half_width_m);
    let point = |k: usize| {
        let a = k as f32 / n as f32 * std::f32::consts::TAU;
        centre + fwd * (ra * a.cos()) + left * (rb * a.sin())
    };
    for k in 0..n {
        m.tri(centre, point(k), point(k + 1), Vec3::ZERO, colour::SHADOW);
    }
}

/// Scenario II's lateral force: an arrow pushing at the body from the side
/// it comes from, as long as the force is strong.
fn force_arrow(m: &mut MeshBuilder, snap: &Snapshot) {
    let f = snap.lateral_force_n;
    if !f.is_finite() || f.abs() < DRAW.force_min_n {
        return;
    }
    let h = snap.heading_rad;
    // The model's +y is the bike's right: map (sin h, −cos h).
    let dir = Vec3::new(h.sin(), -h.cos(), 0.0) * f.signum();
    let len = (DRAW.force_min_len_m + f.abs() * DRAW.force_m_per_n).min(DRAW.force_max_len_m);
    let tip = snap.bike.rear_frame_com - dir * DRAW.force_gap_m;
    let tail = tip - dir * len;
    let head = DRAW.force_head_m.min(0.5 * len);
    let neck = tip - dir * head;
    // Two ribbons crossed along the arrow: it reads from any camera.
    for across in [Vec3::Z, Vec3::new(-dir.y, dir.x, 0.0)] {
        let w = across * DRAW.force_shaft_half_m;
        m.flat_quad(tail - w, neck - w, neck + w, tail + w, colour::FORCE);
        m.tri(
            neck - across * DRAW.force_head_half_m,
            tip,
            neck + across * DRAW.force_head_half_m,
            Vec3::ZERO,
            colour::FORCE,
        );
    }
}

/// A ribbon just above the surface along `trail`.
fn trail_ribbon(m: &mut MeshBuilder, trail: &[Vec3], col: [f32; 4]) {
    for w in trail.windows(2) {
        let (a, c) = (w[0], w[1]);
        let d = c - a;
        if d.length_squared() < 1e-8 {
            continue;
        }
        let side = Vec3::new(-d.y, d.x, 0.0).normalize_or_zero() * 0.05;
        let lift = Vec3::Z * 0.02;
        m.flat_quad(a - side + lift, c - side + lift, c + side + lift, a + side + lift, col);
    }
}

fn bike(m: &mut MeshBuilder, snap: &Snapshot) {
    let b = &snap.bike;
    // Wheels (tyres 0.1 m wide, §4.3).
    m.wheel(b.rear_wheel_centre, b.rear_axes[0], b.rear_axes[2], b.rear_axes[1], b.rear_radius_m, 0.05);
    m.wheel(b.front_wheel_centre, b.front_axes[0], b.front_axes[2], b.front_axes[1], b.front_radius_m, 0.05);
    // Rear frame: chain stays, down tube, a body box around its mass centre.
    m.beam(b.rear_wheel_centre, b.steer_axis_point, 0.07, colour::FRAME);
    m.beam(b.rear_wheel_centre, b.rear_frame_com, 0.07, colour::FRAME);
    let fy = b.frame_axes[1];
    let body_x = (b.steer_axis_point - b.rear_wheel_centre).normalize_or_zero();
    let body_z = body_x.cross(fy).normalize_or_zero();
    m.oriented_box(b.rear_frame_com, [body_x, fy, body_z], Vec3::new(0.42, 0.15, 0.17), colour::FRAME);
    // Fork along the steer axis, and handlebars across it: they show the steer.
    let steer_axis = b.frame_axes[2];
    let top = b.steer_axis_point - steer_axis * 0.25;
    m.beam(top, b.front_wheel_centre, 0.05, colour::FORK);
    let bar = b.front_axes[1] * 0.32;
    m.beam(top - bar, top + bar, 0.04, colour::FORK);
}

fn sensor_cells(m: &mut MeshBuilder, snap: &Snapshot) {
    {
        let (s, c) = (snap.heading_rad.sin(), snap.heading_rad.cos());
        let fwd = Vec3::new(c, s, 0.0) * (snap.cell_size_m.0 * 0.42);
        let left = Vec3::new(-s, c, 0.0) * (snap.cell_size_m.1 * 0.42);
        for cell in &snap.cells {
            let col = match cell.class {
                CellClass::Passable => colour::PASSABLE,
                CellClass::Blocked => colour::BLOCKED,
                CellClass::Hidden => colour::HIDDEN,
            };
            let p = cell.centre + Vec3::Z * 0.03;
            m.flat_quad(p - fwd - left, p + fwd - left, p + fwd + left, p - fwd + left, col);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::terrain::builtin;

    #[test]
    fn ear_clip_triangulates_a_concave_outline() {
        let l = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(0.0, 2.0),
        ];
        let tris = ear_clip(&l);
        assert_eq!(tris.len(), 4);
        let area: f64 = tris.iter().map(|t| 0.5 * (l[t[1]] - l[t[0]]).perp_dot(l[t[2]] - l[t[0]]).abs()).sum();
        assert!((area - 3.0).abs() < 1e-12);
    }

    #[test]
    fn planned_path_is_drawn_in_dashes_half_its_length() {
        // 10 m straight, points every 0.3 m (not a multiple of the dash).
        let pts: Vec<Vec3> =
            (0..=33).map(|i| Vec3::new(0.3 * i as f32, 0.0, 1.0)).chain([Vec3::new(10.0, 0.0, 1.0)]).collect();
        let mut m = MeshBuilder::new();
        dashed_ribbon(&mut m, &pts, 0.5, 0.035, colour::PLAN);
        // Two triangles a quad; a quad's length is along x.
        let quads: Vec<&[Vertex]> = m.vertices.chunks(6).collect();
        let drawn_m: f32 = quads
            .iter()
            .map(|q| {
                let xs = q.iter().map(|v| v[0]);
                xs.clone().fold(f32::MIN, f32::max) - xs.fold(f32::MAX, f32::min)
            })
            .sum();
        assert!((drawn_m - 5.0).abs() < 1e-3, "drawn {drawn_m} m of 10 m");
        assert!(m.vertices.iter().all(|v| v[1].abs() <= 0.035 + 1e-6 && v[2] > 1.0));
    }

    fn snapshot_on(name: &str, scenario: sttw_core::env::Scenario, steps: usize) -> Snapshot {
        use sttw_core::env::{Env, EnvParams};
        let terrain = builtin(name).unwrap();
        let clear = crate::snapshot::unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), scenario).unwrap();
        let (mut obs, _) = env.reset(3);
        for _ in 0..steps {
            obs = env.step(0.0).unwrap().obs;
        }
        Snapshot::capture(&env, &obs.grid, &clear)
    }

    fn has_colour(m: &MeshBuilder, c: [f32; 4]) -> usize {
        m.vertices.iter().filter(|v| v[6..10] == c).count()
    }

    #[test]
    fn the_runway_sides_darken_down_to_the_floor_and_higher_road_is_lighter() {
        let t = Terrain::from_json(
            r#"{"version": 1, "name": "h", "pieces": [
            {"kind": "road", "centerline_m": [[-3, 0, 3], [20, 0, 3]], "width_m": 1.0},
            {"kind": "platform", "z_m": 6, "polygon_m": [[30, -1], [34, -1], [34, 1], [30, 1]]}],
          "obstacles": [], "start": {"x_m": 0, "y_m": 0}, "finish_x_m": 10, "time_limit_s": 5}"#,
        )
        .unwrap();
        let m = terrain_mesh(&t, Selection::None);
        let side_low = scaled(colour::SIDE, DRAW.side_floor_shade);
        assert!(has_colour(&m, side_low) > 0 && has_colour(&m, colour::SIDE) > 0);
        // Every vertex at the floor of a side face is the dark shade.
        assert!(m.vertices.iter().filter(|v| v[6..10] == side_low).all(|v| v[2] <= t.ground_z_m() as f32 + 1e-4));
        let top_of = |x: f32| {
            m.vertices.iter().find(|v| v[5] > 0.9 && (v[0] - x).abs() < 0.6 && v[2] > 1.0).map(|v| v[6]).unwrap()
        };
        assert!(
            top_of(30.0) / colour::PLATFORM_TOP[0] > top_of(20.0) / colour::ROAD_TOP[0],
            "the 6 m platform is lighter than the 3 m road"
        );
        assert!(has_colour(&m, colour::FLOOR_LINE) > 0);
    }

    #[test]
    fn the_bike_casts_a_shadow_and_scenario_ii_draws_its_force() {
        let calm = snapshot_on("straight", sttw_core::env::Scenario::None, 5);
        let m = dynamic_mesh(&calm, &[], &[], false);
        let shadow: Vec<&Vertex> = m.vertices.iter().filter(|v| v[6..10] == colour::SHADOW).collect();
        assert!(!shadow.is_empty());
        // On the road under the bike, between (and a little past) its contacts.
        let b = calm.bike;
        assert!(shadow.iter().all(|v| (v[2] - b.rear_contact.z).abs() < 0.05
            && v[0] > b.rear_contact.x - 0.5
            && v[0] < b.front_contact.x + 0.5));
        assert_eq!(has_colour(&m, colour::FORCE), 0, "no force, no arrow");
        let pushed = snapshot_on("straight", sttw_core::env::Scenario::Force, 5);
        assert!(pushed.lateral_force_n.abs() > DRAW.force_min_n, "{}", pushed.lateral_force_n);
        let m = dynamic_mesh(&pushed, &[], &[], false);
        let arrow: Vec<&Vertex> = m.vertices.iter().filter(|v| v[6..10] == colour::FORCE).collect();
        assert!(!arrow.is_empty());
        // It comes from the side the force pushes from: a force to the right
        // (+) starts on the left (map +y of a bike heading +x).
        let mean_y = arrow.iter().map(|v| v[1]).sum::<f32>() / arrow.len() as f32;
        assert_eq!(mean_y > pushed.bike.rear_frame_com.y, pushed.lateral_force_n > 0.0, "arrow at y {mean_y}");
    }

    #[test]
    fn each_failure_is_marked_by_a_cross_on_the_surface() {
        let mut m = MeshBuilder::new();
        failure_marks(&mut m, &[Vec3::new(10.0, 0.5, 3.0), Vec3::new(40.0, -1.0, 0.0)], 0.6);
        assert_eq!(m.len(), 2 * 2 * 6, "two arms of two triangles each, per mark");
        assert!(m
            .vertices
            .iter()
            .all(|v| v[6..10] == colour::FAIL_MARK && ((v[2] - 3.06).abs() < 1e-4 || (v[2] - 0.06).abs() < 1e-4)));
        assert!(m.vertices[..12].iter().all(|v| (v[0] - 10.0).abs() <= 0.7 && (v[1] - 0.5).abs() <= 0.7));
    }

    #[test]
    fn the_ghost_is_a_translucent_bike_with_its_own_trail() {
        let snap = snapshot_on("straight", sttw_core::env::Scenario::None, 5);
        let mut m = MeshBuilder::new();
        ghost_mesh(&mut m, &snap, &[Vec3::new(0.0, 0.0, 3.0), Vec3::new(1.0, 0.0, 3.0)]);
        assert!(has_colour(&m, colour::GHOST_TRAIL) > 0);
        let bike: Vec<&Vertex> = m.vertices.iter().filter(|v| v[6..10] != colour::GHOST_TRAIL).collect();
        assert!(bike.len() > 100 && bike.iter().all(|v| v[9] == colour::GHOST[3]));
    }

    #[test]
    fn terrain_mesh_covers_every_builtin() {
        for name in sttw_core::terrain::BUILTIN_NAMES {
            let t = builtin(name).unwrap();
            let m = terrain_mesh(&t, Selection::None);
            assert!(m.len() > 30, "{name}");
            assert!(m.vertices.iter().all(|v| v.iter().all(|x| x.is_finite())));
        }
    }
}
