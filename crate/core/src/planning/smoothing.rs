//! Turning a planner's polyline into one the bike can follow.
//!
//! Pure pursuit turns every kink into a lean demand, and midpoints of
//! polygon edges or tree nodes zig-zag. So: shortcut (keep a point only where
//! the straight line to a later one leaves the free space: string pulling
//! on the free space itself), resample evenly, then relax the interior
//! points toward their neighbours' midpoint (a discrete curvature flow that
//! rounds the corners), refusing any move that leaves the free space.

use super::free_space::FreeSpace;
use glam::DVec2;

/// Tunables of [`smooth_path`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingParams {
    /// Spacing of the output points, m (0.25 m: the sensor's row spacing;
    /// the bike covers 0.28 m per control step at 25 km/h).
    pub spacing_m: f64,
    /// Relaxation sweeps (each moves a point `relax_weight` of the way to its
    /// neighbours' midpoint). 60 sweeps spread a corner over about 2 m.
    pub relax_sweeps: usize,
    pub relax_weight: f64,
}

impl Default for SmoothingParams {
    fn default() -> Self {
        Self { spacing_m: 0.25, relax_sweeps: 60, relax_weight: 0.5 }
    }
}

/// The smoothed path: same ends, every point in `free`, spacing about
/// `spacing_m`. A path of fewer than two points is returned as it is.
pub fn smooth_path(free: &FreeSpace, path: &[DVec2], params: &SmoothingParams) -> Vec<DVec2> {
    if path.len() < 2 {
        return path.to_vec();
    }
    let pulled = shortcut(free, path);
    let mut pts = resample(&pulled, params.spacing_m.max(0.01));
    let n = pts.len();
    for _ in 0..params.relax_sweeps {
        for i in 1..n.saturating_sub(1) {
            let target = 0.5 * (pts[i - 1] + pts[i + 1]);
            let moved = pts[i] + (target - pts[i]) * params.relax_weight;
            if free.contains(moved) {
                pts[i] = moved;
            }
        }
    }
    pts
}

/// Greedy string pulling: from each kept point, jump to the furthest later
/// point of the run that stays visible.
pub fn shortcut(free: &FreeSpace, path: &[DVec2]) -> Vec<DVec2> {
    let mut out = vec![path[0]];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut j = i + 1;
        while j + 1 < path.len() && free.segment_free(path[i], path[j + 1]) {
            j += 1;
        }
        out.push(path[j]);
        i = j;
    }
    out
}

/// Points every `spacing_m` along the polyline, its last point included.
pub fn resample(path: &[DVec2], spacing_m: f64) -> Vec<DVec2> {
    let mut out = vec![path[0]];
    let mut carry = 0.0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b - a).length();
        let mut s = spacing_m - carry;
        while s < len {
            out.push(a + (b - a) * (s / len));
            s += spacing_m;
        }
        carry = len - (s - spacing_m);
    }
    let last = *path.last().unwrap_or(&path[0]);
    if out.last().is_none_or(|p| (*p - last).length() > 1e-9) {
        out.push(last);
    }
    out
}

/// Length of a polyline, m.
pub fn path_length_m(path: &[DVec2]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}
