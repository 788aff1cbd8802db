//! The bike's body for collisions: a box around frame, fork and wheels that
//! leans with the bike.

use glam::DVec2;

/// The box in the bike's heading frame: from behind the rear wheel to in
/// front of the front wheel, `width_m` wide, from `bottom_m` to `top_m`
/// above the road.
///
/// Sized for the paper's robot (§4.3: wheelbase 1.468 m, wheel radii
/// 0.33/0.333 m, tyres 0.1 m wide). Width 0.3 m is our assumption for an
/// unmanned motorcycle with no rider and a steering motor in place of
/// handlebars (frame, engine and fork are about that wide); the top at 1.1 m
/// covers the frame, tank and sensor mast. Below the 0.25 m ground clearance
/// only the wheels are there: each is its own slab, a tyre-wide (0.1 m)
/// strip one wheel diameter long, so low kerbs (test 3's 0.2 m slit blocks)
/// are hit only by a wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyBox {
    /// Rear end, m ahead of the rear contact (negative: behind it).
    pub rear_m: f64,
    /// Front end, m ahead of the rear contact.
    pub front_m: f64,
    pub width_m: f64,
    pub bottom_m: f64,
    pub top_m: f64,
    /// Height slabs the leaning box is cut into; each slab's footprint
    /// covers the lateral shift of its part of the box.
    pub slabs: usize,
    /// Wheel centres (m ahead of the rear contact) and radii, for the wheel slabs.
    pub wheels: [(f64, f64); 2],
    /// Tyre width, m (§4.3: 0.1 m).
    pub tyre_width_m: f64,
}

impl BodyBox {
    pub fn for_robot(wheelbase_m: f64, rear_radius_m: f64, front_radius_m: f64) -> Self {
        Self {
            rear_m: -rear_radius_m,
            front_m: wheelbase_m + front_radius_m,
            width_m: 0.3,
            bottom_m: 0.25,
            top_m: 1.1,
            slabs: 3,
            wheels: [(0.0, rear_radius_m), (wheelbase_m, front_radius_m)],
            tyre_width_m: 0.1,
        }
    }

    /// Footprints (map frame, counter-clockwise) and height ranges above the
    /// road of each slab, for a bike whose rear contact is at `origin`,
    /// heading `heading_rad` (map, CCW), leaning `lean_right_rad`.
    pub fn slabs(
        &self,
        origin: DVec2,
        heading_rad: f64,
        lean_right_rad: f64,
    ) -> impl Iterator<Item = ([DVec2; 4], f64, f64)> + '_ {
        let (s, c) = heading_rad.sin_cos();
        let fwd = DVec2::new(c, s);
        let left = DVec2::new(-s, c);
        let (sl, cl) = lean_right_rad.sin_cos();
        let n = self.slabs.max(1);
        let dh = (self.top_m - self.bottom_m) / n as f64;
        // Wheels first (below the clearance), then the body slabs.
        let wheel_slabs = self.wheels.into_iter().map(|(x, r)| (x - r, x + r, self.tyre_width_m, 0.0, self.bottom_m));
        let body_slabs = (0..n).map(move |i| {
            let h0 = self.bottom_m + i as f64 * dh;
            (self.rear_m, self.front_m, self.width_m, h0, h0 + dh)
        });
        wheel_slabs.chain(body_slabs).map(move |(x_rear, x_front, width, h0, h1)| {
            let half = 0.5 * width;
            // Lateral offset (to the left) of a body point at height h and
            // body-lateral offset l when leaning right by φ: l cos φ − h sin φ.
            let lat = [-half * cl - h0 * sl, half * cl - h0 * sl, -half * cl - h1 * sl, half * cl - h1 * sl];
            let lo = lat.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = lat.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let z_lo = h0 * cl - half * sl.abs();
            let z_hi = h1 * cl + half * sl.abs();
            let p = |a: f64, b: f64| origin + fwd * a + left * b;
            ([p(x_rear, lo), p(x_front, lo), p(x_front, hi), p(x_rear, hi)], z_lo.max(0.0), z_hi)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leaning_right_shifts_the_top_slab_right() {
        let b = BodyBox::for_robot(1.468, 0.33, 0.333);
        let upright: Vec<_> = b.slabs(DVec2::ZERO, 0.0, 0.0).collect();
        let leaning: Vec<_> = b.slabs(DVec2::ZERO, 0.0, 0.3).collect();
        assert_eq!(upright.len(), 2 + 3);
        let top_up = upright.last().unwrap().0;
        let top_lean = leaning.last().unwrap().0;
        // Map y is to the left: leaning right moves the box to negative y.
        assert!(top_lean[0].y < top_up[0].y - 0.2);
        assert!((top_up[2].y - top_up[0].y - 0.3).abs() < 1e-12);
        assert!((top_up[1].x - (1.468 + 0.333)).abs() < 1e-12);
        // The wheel slabs are tyre-wide and sit below the clearance.
        let (front_wheel, lo, hi) = upright[1];
        assert!((front_wheel[2].y - front_wheel[0].y - 0.1).abs() < 1e-12);
        assert!(lo == 0.0 && (hi - 0.25).abs() < 1e-12);
    }
}
