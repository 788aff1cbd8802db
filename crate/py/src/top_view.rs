//! `render_mode="rgb_array"`: a top view of the bike on the terrain, drawn
//! in software (no GPU: the playground's wgpu renderer is browser-only).
//!
//! The window runs from 5 m behind the rear contact to 25 m ahead (the
//! sensor sees 10 m), with +x to the right and +y (the left of the runway)
//! up. Runway is grey, brighter where it is higher; obstacles red; the
//! finish line green; the bike a blue bar from rear to front contact.

use glam::DVec2;
use sttw_core::env::Env;

/// Metres shown behind and ahead of the rear contact.
const BEHIND_M: f64 = 5.0;
const AHEAD_M: f64 = 25.0;
/// Largest image side, px (a bound on what a caller can allocate).
pub const MAX_SIDE_PX: usize = 4096;

const GROUND: [u8; 3] = [34, 38, 46];
const OBSTACLE: [u8; 3] = [200, 64, 52];
const FINISH: [u8; 3] = [60, 200, 90];
const BIKE: [u8; 3] = [40, 130, 255];
/// Half the drawn width of the bike, m.
const BIKE_HALF_WIDTH_M: f64 = 0.2;

/// The RGB pixels, row-major, `height_px` rows of `width_px`.
pub fn draw(env: &Env, width_px: usize, height_px: usize) -> Result<Vec<u8>, String> {
    if !(1..=MAX_SIDE_PX).contains(&width_px) || !(1..=MAX_SIDE_PX).contains(&height_px) {
        return Err(format!("the image is {width_px} × {height_px} px; each side must be 1 … {MAX_SIDE_PX}"));
    }
    let terrain = env.terrain();
    let info = env.info();
    let (rear, front) = (info.rear_contact_m, info.front_contact_m);
    let m_per_px = (BEHIND_M + AHEAD_M) / width_px as f64;
    let x0 = rear.x - BEHIND_M;
    let y_top = rear.y + 0.5 * height_px as f64 * m_per_px;
    let z_top = terrain.max_surface_z_m().max(terrain.ground_z_m() + 1e-3);
    let z_span = z_top - terrain.ground_z_m();
    let finish = terrain.finish_x_m();
    let mut pixels = vec![0u8; width_px * height_px * 3];
    for (row, line) in pixels.chunks_exact_mut(width_px * 3).enumerate() {
        let y = y_top - (row as f64 + 0.5) * m_per_px;
        for (col, px) in line.chunks_exact_mut(3).enumerate() {
            let x = x0 + (col as f64 + 0.5) * m_per_px;
            let p = DVec2::new(x, y);
            let colour = if segment_distance_m(p, rear, front) < BIKE_HALF_WIDTH_M {
                BIKE
            } else if terrain.obstacle_at(x, y).is_some() {
                OBSTACLE
            } else if (x - finish).abs() < 0.5 * m_per_px.max(0.1) {
                FINISH
            } else if let Some(s) = terrain.surface_at(x, y) {
                let shade = 120.0 + 100.0 * ((s.z_m - terrain.ground_z_m()) / z_span).clamp(0.0, 1.0);
                [shade as u8; 3]
            } else {
                GROUND
            };
            px.copy_from_slice(&colour);
        }
    }
    Ok(pixels)
}

/// Distance from `p` to the segment `a`–`b`, m.
fn segment_distance_m(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - p).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::env::{EnvParams, Scenario};
    use sttw_core::terrain::builtin;

    #[test]
    fn draws_the_bike_on_the_runway_and_refuses_empty_or_huge_images() {
        let env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
        let px = draw(&env, 120, 40).unwrap();
        assert_eq!(px.len(), 120 * 40 * 3);
        let colours: Vec<[u8; 3]> = px.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        assert!(colours.contains(&BIKE) && colours.contains(&GROUND));
        assert!(draw(&env, 0, 10).is_err() && draw(&env, MAX_SIDE_PX + 1, 10).is_err());
    }

    #[test]
    fn segment_distance_is_to_the_nearest_point() {
        let (a, b) = (DVec2::ZERO, DVec2::new(2.0, 0.0));
        assert_eq!(segment_distance_m(DVec2::new(1.0, 0.5), a, b), 0.5);
        assert_eq!(segment_distance_m(DVec2::new(3.0, 0.0), a, b), 1.0);
        assert_eq!(segment_distance_m(DVec2::new(0.0, 1.0), a, a), 1.0);
    }
}
