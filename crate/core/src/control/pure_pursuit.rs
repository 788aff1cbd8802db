//! Pure pursuit (Coulter 1992) on a polyline path: the lateral offset of
//! the look-ahead point in the robot's heading frame is the tracking error
//! `L_tar` of eq. 11.

use glam::DVec2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PurePursuitParams {
    /// Look-ahead distance along the path, m: about 0.5 s at 25 km/h.
    pub lookahead_m: f64,
}

impl Default for PurePursuitParams {
    fn default() -> Self {
        Self { lookahead_m: 3.5 }
    }
}

/// Follows a polyline (map frame) from its first point to its last.
#[derive(Debug, Clone)]
pub struct PurePursuit {
    path: Vec<DVec2>,
    params: PurePursuitParams,
    /// Index of the segment nearest the robot last time (the search moves
    /// forward only, so a path that doubles back is followed in order).
    segment: usize,
}

impl PurePursuit {
    pub fn new(path: Vec<DVec2>, params: PurePursuitParams) -> Self {
        Self { path, params, segment: 0 }
    }

    pub fn path(&self) -> &[DVec2] {
        &self.path
    }

    pub fn reset(&mut self) {
        self.segment = 0;
    }

    /// Lateral offset (m, positive to the left) of the look-ahead point
    /// seen from `position` facing `heading_rad`.
    pub fn lateral_error_m(&mut self, position: DVec2, heading_rad: f64) -> f64 {
        let target = self.lookahead_point(position);
        let d = target - position;
        let (s, c) = heading_rad.sin_cos();
        -s * d.x + c * d.y
    }

    /// The point `lookahead_m` further along the path than the projection
    /// of `position`.
    pub fn lookahead_point(&mut self, position: DVec2) -> DVec2 {
        if self.path.len() < 2 {
            return self.path.first().copied().unwrap_or(position);
        }
        // Nearest segment at or after the last one (a window of 20 ahead).
        let mut best = (f64::INFINITY, self.segment, 0.0);
        let last = (self.segment + 20).min(self.path.len() - 1);
        for i in self.segment..last {
            let (a, b) = (self.path[i], self.path[i + 1]);
            let ab = b - a;
            let len2 = ab.length_squared().max(1e-12);
            let t = ((position - a).dot(ab) / len2).clamp(0.0, 1.0);
            let dist = (a + ab * t - position).length();
            if dist < best.0 {
                best = (dist, i, t);
            }
        }
        self.segment = best.1;
        // Walk forward along the path by the look-ahead.
        let (mut i, mut t) = (best.1, best.2);
        let mut left = self.params.lookahead_m;
        loop {
            let (a, b) = (self.path[i], self.path[i + 1]);
            let seg = (b - a).length();
            let remaining = seg * (1.0 - t);
            if left <= remaining || i + 2 >= self.path.len() {
                let frac = if seg > 0.0 { (t + left / seg).min(1.0) } else { 1.0 };
                return a + (b - a) * frac;
            }
            left -= remaining;
            i += 1;
            t = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_to_the_left_gives_a_positive_error() {
        let mut pp = PurePursuit::new(vec![DVec2::new(0.0, 1.0), DVec2::new(100.0, 1.0)], Default::default());
        let e = pp.lateral_error_m(DVec2::new(10.0, 0.0), 0.0);
        assert!((e - 1.0).abs() < 1e-12);
        let e = pp.lateral_error_m(DVec2::new(10.0, 2.0), 0.0);
        assert!((e + 1.0).abs() < 1e-12);
    }

    #[test]
    fn lookahead_follows_a_bend() {
        let mut pp = PurePursuit::new(
            vec![DVec2::new(0.0, 0.0), DVec2::new(10.0, 0.0), DVec2::new(10.0, 10.0)],
            PurePursuitParams { lookahead_m: 3.0 },
        );
        let p = pp.lookahead_point(DVec2::new(9.0, 0.0));
        assert!((p - DVec2::new(10.0, 2.0)).length() < 1e-12, "{p:?}");
    }
}
