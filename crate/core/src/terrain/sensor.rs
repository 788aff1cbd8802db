//! The terrain part of the state, `s_A` (§3.1): a rows × cols grid of
//! passability in the robot's heading frame, with line-of-sight occlusion
//! (§5.2, Fig. 11).
//!
//! Layout (row-major, `out[row * cols + col]`):
//! - row `i` lies `i · ahead_m / (rows − 1)` metres ahead of the sensor
//!   (row 0 at the sensor, row 40 at D1 = 10 m);
//! - column `j` lies `half_width_m − j · 2 half_width_m / (cols − 1)` metres
//!   to the LEFT (col 0 is 2.5 m left, col 20 straight ahead, col 40 is
//!   2.5 m right);
//! - +1 passable, −1 not: off the runway, inside an obstacle's footprint,
//!   or hidden — the straight sight line from the eye to the cell's surface
//!   point passes through an occluding obstacle's footprint below its top.
//!
//! Only obstacles occlude; the runway itself (a crest) does not.
//!
//! # How it is fast
//! Each row is a line; a convex part meets a line in one interval, found by
//! clipping against the part's few half-planes, and becomes a bit mask of
//! columns (`u64`, so at most 64 columns). The runway is the OR of its
//! parts' masks, minus the obstacles' masks. Occlusion casts rays only for
//! passable cells inside an obstacle's angular shadow and beyond its nearest
//! point. Nothing is allocated.

use super::geometry::Aabb;
use super::grid_index::GridIndex;
use super::limits::TERRAIN_LIMITS;
use super::model::Terrain;
use super::parts::{clip_line, PartSet};
use glam::DVec2;
use std::f64::consts::FRAC_PI_2;
use thiserror::Error;

/// Side of the paper's square grid (§3.1: 41 × 41).
pub const PAPER_GRID_SIDE: usize = 41;

/// Cells in the paper's grid, the length of the `s_A` buffer.
pub const PAPER_GRID_CELLS: usize = PAPER_GRID_SIDE * PAPER_GRID_SIDE;

/// What the sensor samples, and from where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorParams {
    /// Samples ahead, row 0 at the sensor. §3.1: 41 (one every D1/40).
    pub rows: usize,
    /// Samples across. §3.1: 41 (one every D2/20).
    pub cols: usize,
    /// D1, the distance of the last row (m). §4.3: 10 m.
    pub ahead_m: f64,
    /// D2, the distance of the outer columns to either side (m). §4.3: 2.5 m.
    pub half_width_m: f64,
    /// Height of the eye above the runway surface under the sensor (m). The
    /// paper does not give it (its lidar/camera sits on a 211 kg
    /// motorcycle); 1.0 m is about a handlebar's height. Occlusion depends
    /// on it: an obstacle taller than this hides everything behind it.
    pub mount_height_m: f64,
}

impl SensorParams {
    /// Most rows a grid may have (the row masks live on the stack).
    pub const MAX_ROWS: usize = 128;
    /// Most columns (one bit per column in a `u64`).
    pub const MAX_COLS: usize = 64;

    /// Cells in the grid (`rows · cols`).
    pub fn cells(&self) -> usize {
        self.rows * self.cols
    }

    /// Spacing of the rows (m): 0.25 m by default.
    pub fn row_spacing_m(&self) -> f64 {
        self.ahead_m / (self.rows - 1) as f64
    }

    /// Spacing of the columns (m): 0.125 m by default.
    pub fn col_spacing_m(&self) -> f64 {
        2.0 * self.half_width_m / (self.cols - 1) as f64
    }

    /// Where a cell lies relative to the sensor: (ahead, left) in metres.
    pub fn cell_offset_m(&self, row: usize, col: usize) -> DVec2 {
        DVec2::new(row as f64 * self.row_spacing_m(), self.half_width_m - col as f64 * self.col_spacing_m())
    }

    pub fn validate(&self) -> Result<(), SensorError> {
        let count = |field, n: usize, max: usize| {
            if n < 2 || n > max {
                Err(SensorError::BadParam { field, value: n as f64, rule: format!("an integer in [2, {max}]") })
            } else {
                Ok(())
            }
        };
        count("rows", self.rows, Self::MAX_ROWS)?;
        count("cols", self.cols, Self::MAX_COLS)?;
        for (field, value) in [("ahead_m", self.ahead_m), ("half_width_m", self.half_width_m)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SensorError::BadParam { field, value, rule: "a finite number > 0".into() });
            }
        }
        if !(self.mount_height_m.is_finite() && self.mount_height_m >= 0.0) {
            return Err(SensorError::BadParam {
                field: "mount_height_m",
                value: self.mount_height_m,
                rule: "a finite number ≥ 0".into(),
            });
        }
        Ok(())
    }
}

impl Default for SensorParams {
    /// The paper's grid (§3.1, §4.3) and our 1.0 m eye height.
    fn default() -> Self {
        Self { rows: PAPER_GRID_SIDE, cols: PAPER_GRID_SIDE, ahead_m: 10.0, half_width_m: 2.5, mount_height_m: 1.0 }
    }
}

/// Where the sensor is: its ground position, heading, and eye elevation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorPose {
    pub x_m: f64,
    pub y_m: f64,
    /// Heading from +x, counter-clockwise positive (map frame).
    pub yaw_rad: f64,
    /// Absolute elevation of the eye (m).
    pub eye_z_m: f64,
}

impl SensorPose {
    /// The sensor at (x, y) looking along `yaw_rad`, its eye
    /// `mount_height_m` above the runway there (above the floor off it).
    pub fn above_surface(terrain: &Terrain, x_m: f64, y_m: f64, yaw_rad: f64, params: &SensorParams) -> Self {
        let z_m = terrain.surface_at(x_m, y_m).map_or(terrain.ground_z_m(), |s| s.z_m);
        Self { x_m, y_m, yaw_rad, eye_z_m: z_m + params.mount_height_m }
    }
}

/// A sensor call that cannot be served.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SensorError {
    #[error("sensor parameter `{field}` is {value}; it must be {rule}")]
    BadParam { field: &'static str, value: f64, rule: String },
    #[error("sensor output holds {len} cells; rows × cols is {expected}")]
    BufferSize { len: usize, expected: usize },
    #[error("sensor pose `{field}` is {value}, not a finite number")]
    BadPose { field: &'static str, value: f64 },
}

/// The heading frame of one sensor call.
struct Frame {
    origin: DVec2,
    ahead: DVec2,
    left: DVec2,
    row_m: f64,
    col_m: f64,
    half_width_m: f64,
    ahead_m: f64,
    rows: usize,
    cols: usize,
    all_cols: u64,
}

impl Frame {
    fn new(params: &SensorParams, pose: &SensorPose) -> Self {
        let (sin, cos) = pose.yaw_rad.sin_cos();
        Self {
            origin: DVec2::new(pose.x_m, pose.y_m),
            ahead: DVec2::new(cos, sin),
            left: DVec2::new(-sin, cos),
            row_m: params.row_spacing_m(),
            col_m: params.col_spacing_m(),
            half_width_m: params.half_width_m,
            ahead_m: params.ahead_m,
            rows: params.rows,
            cols: params.cols,
            all_cols: u64::MAX >> (64 - params.cols),
        }
    }

    /// (ahead, left) of a map point.
    #[inline]
    fn local(&self, p: DVec2) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.ahead), d.dot(self.left))
    }

    #[inline]
    fn world(&self, ahead_m: f64, left_m: f64) -> DVec2 {
        self.origin + self.ahead * ahead_m + self.left * left_m
    }

    /// Box around the sampled area.
    fn window(&self) -> Aabb {
        let w = self.half_width_m;
        Aabb::from_points(&[
            self.world(0.0, w),
            self.world(0.0, -w),
            self.world(self.ahead_m, w),
            self.world(self.ahead_m, -w),
        ])
    }

    /// Mask of the columns whose left offset lies in `[lo, hi]`.
    #[inline]
    fn columns(&self, lo: f64, hi: f64) -> u64 {
        let first = ((self.half_width_m - hi) / self.col_m).ceil().max(0.0);
        let last = ((self.half_width_m - lo) / self.col_m).floor().min((self.cols - 1) as f64);
        if first.is_nan() || last.is_nan() || first > last {
            return 0;
        }
        (u64::MAX >> (63 - last as u32)) & (u64::MAX << first as u32)
    }

    /// ORs (`add`) or clears the columns each row shares with part `i`.
    fn paint(&self, set: &PartSet, i: usize, rows: &mut [u64], add: bool) {
        let tol = TERRAIN_LIMITS.boundary_tolerance_m;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &v in set.vertices(i) {
            let q = self.local(v);
            lo = lo.min(q);
            hi = hi.max(q);
        }
        if hi.y < -self.half_width_m - tol || lo.y > self.half_width_m + tol || hi.x < -tol || lo.x > self.ahead_m + tol
        {
            return;
        }
        let first = ((lo.x - tol) / self.row_m).ceil().max(0.0) as usize;
        let last = (((hi.x + tol) / self.row_m).floor() as usize).min(self.rows - 1);
        let planes = set.planes(i);
        for (r, row) in rows.iter_mut().enumerate().take(last + 1).skip(first) {
            let on_row = self.origin + self.ahead * (r as f64 * self.row_m);
            if let Some((v0, v1)) = clip_line(planes, on_row, self.left, tol) {
                let m = self.columns(v0, v1);
                if add {
                    *row |= m;
                } else {
                    *row &= !m;
                }
            }
        }
    }

    /// Clears the passable cells that obstacle part `i` hides from the eye.
    fn shade(&self, t: &Terrain, i: usize, rows: &mut [u64], eye_z_m: f64) {
        let tol = TERRAIN_LIMITS.boundary_tolerance_m;
        let top_z_m = t.obstacle_top_z_m[t.obstacles.parts[i].owner as usize];
        // Taller than the eye and than every surface: any sight line that
        // enters the footprint is below the top there.
        let blocks_every_ray = top_z_m > eye_z_m && top_z_m > t.max_surface_z_m;
        let verts = t.obstacles.vertices(i);
        // Angular extent (from straight ahead, left positive) and nearest
        // distance ahead of the part's portion in front of the eye.
        let (mut th_lo, mut th_hi, mut near) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
        let n = verts.len();
        for k in 0..n {
            let a = self.local(verts[k]);
            let b = self.local(verts[(k + 1) % n]);
            if a.x >= 0.0 {
                let th = a.y.atan2(a.x);
                th_lo = th_lo.min(th);
                th_hi = th_hi.max(th);
                near = near.min(a.x);
            }
            if (a.x < 0.0) != (b.x < 0.0) {
                let v = a.y + (b.y - a.y) * (a.x / (a.x - b.x));
                near = 0.0;
                if v >= 0.0 {
                    th_hi = FRAC_PI_2;
                }
                if v <= 0.0 {
                    th_lo = -FRAC_PI_2;
                }
            }
        }
        if near == f64::INFINITY {
            return; // wholly behind the eye
        }
        if t.obstacles.contains(i, self.origin, tol) {
            (th_lo, th_hi, near) = (-FRAC_PI_2, FRAC_PI_2, 0.0);
        }
        let (tan_lo, tan_hi) = (th_lo.tan(), th_hi.tan());
        let first = ((near - tol) / self.row_m).ceil().max(0.0) as usize;
        let planes = t.obstacles.planes(i);
        for (r, row) in rows.iter_mut().enumerate().take(self.rows).skip(first) {
            let u = r as f64 * self.row_m;
            let mut candidates = *row;
            if r > 0 {
                // Row 0 runs through the eye: every cell there is a candidate.
                candidates &= self.columns(u * tan_lo - tol, u * tan_hi + tol);
            }
            while candidates != 0 {
                let j = candidates.trailing_zeros();
                candidates &= candidates - 1;
                let cell = self.world(u, self.half_width_m - j as f64 * self.col_m);
                // Strictly inside (negative tolerance): a sight line that
                // only grazes an edge is not blocked.
                let Some((t0, t1)) = clip_line(planes, self.origin, cell - self.origin, -tol) else { continue };
                let (t0, t1) = (t0.max(0.0), t1.min(1.0));
                if t0 > t1 {
                    continue;
                }
                let blocked = blocks_every_ray || {
                    let cell_z_m = t.surface_at(cell.x, cell.y).map_or(t.ground_z_m(), |s| s.z_m);
                    let z_at = |s: f64| eye_z_m + s * (cell_z_m - eye_z_m);
                    z_at(t0) < top_z_m || z_at(t1) < top_z_m
                };
                if blocked {
                    *row &= !(1u64 << j);
                }
            }
        }
    }
}

/// Calls `f` once per part listed in the index cells under `window` (a
/// short stack list drops repeats; past its end a part may come twice,
/// which every caller tolerates: painting a mask twice changes nothing).
#[inline]
fn for_each_part_in(index: &GridIndex, window: &Aabb, mut f: impl FnMut(usize)) {
    const SEEN: usize = 64;
    let Some(cells) = index.cells_overlapping(window) else { return };
    let mut seen = [0u32; SEEN];
    let mut n_seen = 0;
    for cy in cells.y0..=cells.y1 {
        for cx in cells.x0..=cells.x1 {
            for &i in index.cell(cx, cy) {
                if seen[..n_seen].contains(&i) {
                    continue;
                }
                if n_seen < SEEN {
                    seen[n_seen] = i;
                    n_seen += 1;
                }
                f(i as usize);
            }
        }
    }
}

impl Terrain {
    /// Fills `out` (`params.rows × params.cols`, row-major) with the
    /// passability grid seen from `pose`: +1 passable, −1 not (see the
    /// module docs for the layout and the occlusion rule).
    pub fn sense(&self, params: &SensorParams, pose: SensorPose, out: &mut [f32]) -> Result<(), SensorError> {
        params.validate()?;
        if out.len() != params.cells() {
            return Err(SensorError::BufferSize { len: out.len(), expected: params.cells() });
        }
        for (field, value) in
            [("x_m", pose.x_m), ("y_m", pose.y_m), ("yaw_rad", pose.yaw_rad), ("eye_z_m", pose.eye_z_m)]
        {
            if !value.is_finite() {
                return Err(SensorError::BadPose { field, value });
            }
        }
        let frame = Frame::new(params, &pose);
        let mut masks = [0u64; SensorParams::MAX_ROWS];
        let rows = &mut masks[..params.rows];
        let window = frame.window();
        for_each_part_in(&self.runway_index, &window, |i| {
            if self.runway.parts[i].bbox.overlaps(&window) {
                frame.paint(&self.runway, i, rows, true);
            }
        });
        for_each_part_in(&self.obstacle_index, &window, |i| {
            if self.obstacles.parts[i].bbox.overlaps(&window) {
                frame.paint(&self.obstacles, i, rows, false);
            }
        });
        for_each_part_in(&self.obstacle_index, &window, |i| {
            let part = &self.obstacles.parts[i];
            if self.obstacle_occludes[part.owner as usize] && part.bbox.overlaps(&window) {
                frame.shade(self, i, rows, pose.eye_z_m);
            }
        });
        for (mask, line) in rows.iter().zip(out.chunks_exact_mut(params.cols)) {
            let mask = mask & frame.all_cols;
            for (j, cell) in line.iter_mut().enumerate() {
                *cell = if (mask >> j) & 1 == 1 { 1.0 } else { -1.0 };
            }
        }
        Ok(())
    }
}

/// The grid as text for debugging: far rows at the top, left on the left;
/// `#` passable, `.` not.
pub fn sensor_to_ascii(grid: &[f32], params: &SensorParams) -> String {
    let mut s = String::with_capacity(grid.len() + params.rows);
    for line in grid.chunks(params.cols.max(1)).rev() {
        s.extend(line.iter().map(|&c| if c > 0.0 { '#' } else { '.' }));
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::test_terrains::{block, build, spec_json, straight_road, wide_platform};
    use super::*;
    use serde_json::json;

    fn sense_at(t: &Terrain, x: f64, y: f64, yaw: f64) -> Vec<f32> {
        let params = SensorParams::default();
        let mut grid = vec![0.0f32; params.cells()];
        t.sense(&params, SensorPose::above_surface(t, x, y, yaw, &params), &mut grid).unwrap();
        grid
    }

    fn cell(grid: &[f32], row: usize, col: usize) -> f32 {
        grid[row * PAPER_GRID_SIDE + col]
    }

    #[test]
    fn default_params_are_the_papers_grid() {
        let p = SensorParams::default();
        assert_eq!((p.rows, p.cols, p.cells()), (41, 41, PAPER_GRID_CELLS));
        assert_eq!((p.row_spacing_m(), p.col_spacing_m()), (0.25, 0.125));
        assert_eq!(p.cell_offset_m(0, 0), DVec2::new(0.0, 2.5));
        assert_eq!(p.cell_offset_m(40, 20), DVec2::new(10.0, 0.0));
        assert_eq!(p.cell_offset_m(4, 40), DVec2::new(1.0, -2.5));
    }

    #[test]
    fn one_metre_road_is_passable_in_columns_16_to_24() {
        let t = build(&spec_json(straight_road(), json!([])));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        for row in 0..41 {
            for col in 0..41 {
                let expect = if (16..=24).contains(&col) { 1.0 } else { -1.0 };
                assert_eq!(
                    cell(&grid, row, col),
                    expect,
                    "row {row} col {col}\n{}",
                    sensor_to_ascii(&grid, &SensorParams::default())
                );
            }
        }
    }

    #[test]
    fn road_beyond_its_end_and_behind_offsets_reads_impassable() {
        // Sensor 15 m along: the road ends at 20 m, i.e. 5 m ahead (row 20).
        let t = build(&spec_json(straight_road(), json!([])));
        let grid = sense_at(&t, 15.0, 0.25, 0.0);
        for row in 0..41 {
            for col in 0..41 {
                // Offset 0.25 m left: the road spans left offsets −0.75..0.25,
                // i.e. columns 18..=26.
                let on = row <= 20 && (18..=26).contains(&col);
                assert_eq!(cell(&grid, row, col), if on { 1.0 } else { -1.0 }, "row {row} col {col}");
            }
        }
    }

    #[test]
    fn yawed_road_reads_the_same_as_a_straight_one() {
        let yaw = 30f64.to_radians();
        let (c, s) = (yaw.cos(), yaw.sin());
        let road = json!([{ "kind": "road", "width_m": 1.0,
            "centerline_m": [[-3.0 * c, -3.0 * s, 3.0], [20.0 * c, 20.0 * s, 3.0]] }]);
        let t = build(&spec_json(road, json!([])));
        let grid = sense_at(&t, 2.0 * c, 2.0 * s, yaw);
        for row in 0..41 {
            for col in 0..41 {
                let expect = if (16..=24).contains(&col) { 1.0 } else { -1.0 };
                assert_eq!(cell(&grid, row, col), expect, "row {row} col {col}");
            }
        }
    }

    #[test]
    fn gate_leaves_only_the_cells_strictly_between_its_posts() {
        // A 0.75 m gap between posts at x = 5..6: post edges at ±0.375 m are
        // grid columns 17 and 23, and an obstacle's edge belongs to it.
        let obstacles = json!([block(5.0, 6.0, 0.375, 3.0, 1.0, false), block(5.0, 6.0, -3.0, -0.375, 1.0, false)]);
        let t = build(&spec_json(wide_platform(), obstacles));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        for row in 0..41 {
            for col in 0..41 {
                let ahead = row as f64 * 0.25;
                let left = 2.5 - col as f64 * 0.125;
                let on_platform = ahead <= 12.0 && left.abs() <= 2.5;
                let in_posts = (5.0..=6.0).contains(&ahead) && left.abs() >= 0.375;
                let expect = if on_platform && !in_posts { 1.0 } else { -1.0 };
                assert_eq!(cell(&grid, row, col), expect, "row {row} col {col}");
            }
        }
        assert_eq!(cell(&grid, 22, 18), 1.0);
        assert_eq!(cell(&grid, 22, 17), -1.0);
    }

    #[test]
    fn occluder_hides_cells_behind_it_and_not_beside_it() {
        // A 2 m block (taller than the 1 m eye) at x = 4.1..5.1, |y| ≤ 0.5.
        let t = build(&spec_json(wide_platform(), json!([block(4.1, 5.1, -0.5, 0.5, 2.0, true)])));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        for row in 0..41 {
            for col in 0..41 {
                let ahead = row as f64 * 0.25;
                let left = 2.5 - col as f64 * 0.125;
                let inside = (4.1..=5.1).contains(&ahead) && left.abs() <= 0.5;
                // A sight line enters through the front face iff its slope
                // is below 0.5 / 4.1; it then crosses the block.
                let hidden = ahead > 5.1 && left.abs() / ahead < 0.5 / 4.1;
                let expect = if inside || hidden { -1.0 } else { 1.0 };
                assert_eq!(
                    cell(&grid, row, col),
                    expect,
                    "row {row} col {col}\n{}",
                    sensor_to_ascii(&grid, &SensorParams::default())
                );
            }
        }
        // Beside it and before it: still passable.
        assert_eq!(cell(&grid, 24, 10), 1.0);
        assert_eq!(cell(&grid, 30, 12), 1.0);
        assert_eq!(cell(&grid, 30, 14), -1.0);
        assert_eq!(cell(&grid, 10, 20), 1.0);
        assert_eq!(cell(&grid, 40, 20), -1.0);
    }

    #[test]
    fn low_obstacle_hides_only_its_near_shadow() {
        // A 0.3 m block: top at 3.3 m, eye at 4 m, cells at 3 m. Along the
        // centre line the sight line leaves the block at x = 5.1 at height
        // 4 − 5.1 / ahead, below the top iff ahead < 5.1 / 0.7 ≈ 7.29 m.
        let t = build(&spec_json(wide_platform(), json!([block(4.1, 5.1, -0.5, 0.5, 0.3, true)])));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        for row in 21..41 {
            let ahead = row as f64 * 0.25;
            let expect = if ahead < 5.1 / 0.7 { -1.0 } else { 1.0 };
            assert_eq!(cell(&grid, row, 20), expect, "row {row}");
        }
    }

    #[test]
    fn non_occluding_obstacle_hides_nothing() {
        let t = build(&spec_json(wide_platform(), json!([block(4.1, 5.1, -0.5, 0.5, 2.0, false)])));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        assert_eq!(cell(&grid, 30, 20), 1.0);
        assert_eq!(cell(&grid, 18, 20), -1.0);
    }

    #[test]
    fn uphill_road_stays_passable() {
        // 20 % (11.3°) up from x = 2 m to 12 m: 3 m → 5 m, above the eye.
        let road = json!([{ "kind": "road", "width_m": 1.0,
            "centerline_m": [[-3.0, 0.0, 3.0], [2.0, 0.0, 3.0], [12.0, 0.0, 5.0], [20.0, 0.0, 5.0]] }]);
        let t = build(&spec_json(road, json!([])));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        for row in 0..41 {
            for col in 0..41 {
                let expect = if (16..=24).contains(&col) { 1.0 } else { -1.0 };
                assert_eq!(cell(&grid, row, col), expect, "row {row} col {col}");
            }
        }
        let s = t.surface_at(7.0, 0.2).unwrap();
        assert!((s.z_m - 4.0).abs() < 1e-12);
        assert!((s.grade_rad - 0.2f64.atan()).abs() < 1e-12);
        assert!((s.grade_along_rad(0.0) - 0.2f64.atan()).abs() < 1e-12);
        assert!((s.grade_along_rad(std::f64::consts::PI) + 0.2f64.atan()).abs() < 1e-12);
    }

    #[test]
    fn occluder_on_a_slope_compares_sight_lines_with_its_top() {
        // Road climbs behind a 0.3 m block: the far cells are higher and the
        // sight lines to them clear the block's top.
        let road = json!([{ "kind": "road", "width_m": 3.0,
            "centerline_m": [[-3.0, 0.0, 3.0], [5.5, 0.0, 3.0], [12.0, 0.0, 5.6]] }]);
        let t = build(&spec_json(road, json!([block(4.1, 5.1, -0.5, 0.5, 0.3, true)])));
        let grid = sense_at(&t, 0.0, 0.0, 0.0);
        // Ahead 6 m: z = 3.2, sight line exits x = 5.1 at 4 − 0.85·0.8 = 3.32 > 3.3.
        assert_eq!(cell(&grid, 24, 20), 1.0);
        // Ahead 5.5 m (flat, z = 3): exits at 4 − 5.1/5.5 = 3.07 < 3.3, hidden.
        assert_eq!(cell(&grid, 22, 20), -1.0);
    }

    #[test]
    fn sensor_off_the_runway_reads_all_impassable() {
        let t = build(&spec_json(straight_road(), json!([])));
        let params = SensorParams::default();
        let mut grid = vec![0.0f32; params.cells()];
        let pose = SensorPose { x_m: 0.0, y_m: 50.0, yaw_rad: 0.0, eye_z_m: 1.0 };
        t.sense(&params, pose, &mut grid).unwrap();
        assert!(grid.iter().all(|&c| c == -1.0));
    }

    #[test]
    fn bad_buffer_params_and_pose_are_errors() {
        let t = build(&spec_json(straight_road(), json!([])));
        let params = SensorParams::default();
        let pose = SensorPose { x_m: 0.0, y_m: 0.0, yaw_rad: 0.0, eye_z_m: 4.0 };
        let mut small = vec![0.0f32; 10];
        assert!(matches!(t.sense(&params, pose, &mut small), Err(SensorError::BufferSize { .. })));
        let mut grid = vec![0.0f32; params.cells()];
        let nan = SensorPose { yaw_rad: f64::NAN, ..pose };
        assert!(matches!(t.sense(&params, nan, &mut grid), Err(SensorError::BadPose { field: "yaw_rad", .. })));
        let wide = SensorParams { cols: 65, ..params };
        let mut grid = vec![0.0f32; wide.cells()];
        assert!(matches!(t.sense(&wide, pose, &mut grid), Err(SensorError::BadParam { field: "cols", .. })));
    }

    #[test]
    fn ascii_shows_far_rows_first() {
        let t = build(&spec_json(straight_road(), json!([])));
        let grid = sense_at(&t, 15.0, 0.0, 0.0);
        let art = sensor_to_ascii(&grid, &SensorParams::default());
        let lines: Vec<&str> = art.lines().collect();
        assert_eq!(lines.len(), 41);
        assert_eq!(lines[0], ".".repeat(41));
        assert_eq!(lines[40], format!("{}{}{}", ".".repeat(16), "#".repeat(9), ".".repeat(16)));
    }
}
