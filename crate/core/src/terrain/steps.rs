//! Steps in the runway surface: where pieces that meet differ in height.
//!
//! Where pieces overlap the highest surface carries the wheels
//! ([`Terrain::surface_at`]), so a piece raised above its neighbour leaves a
//! vertical face at its outline. The environment ends a run that meets one
//! higher than its `max_step_m` (`hit_step` up, `fell_off` down); this finds
//! them before a run does, so a terrain edit that makes one can say so.
//! They are warnings, not load errors: a user building a ramp to a raised
//! platform passes through such states one edit at a time.

use super::limits::TerrainLimits;
use super::model::Terrain;
use glam::DVec2;
use serde::Serialize;

/// Where two pieces meet with a step higher than the limit asked about.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeightStep {
    /// The piece on the low side (spec index).
    pub low_piece: usize,
    /// The piece on the high side.
    pub high_piece: usize,
    /// The highest step found between the two, m (positive).
    pub step_m: f64,
    /// Where it is, map frame, m.
    pub x_m: f64,
    pub y_m: f64,
}

impl HeightStep {
    /// One line for a person: which pieces, how high, where, what happens.
    pub fn message(&self) -> String {
        format!(
            "piece #{} rises {:.2} m above piece #{} at ({:.1}, {:.1}) m: a wheel cannot climb that (a run ends there as hit_step, or fell_off coming down)",
            self.high_piece, self.step_m, self.low_piece, self.x_m, self.y_m
        )
    }
}

/// Every pair of pieces that meet with a step higher than `max_step_m`,
/// the highest step of each pair, highest first. The outline of every
/// runway part is walked every `lim.step_sample_m` (coarser on very long
/// outlines, so at most `lim.max_step_samples` points), comparing the
/// surface just inside with the surface just outside.
pub fn height_steps(terrain: &Terrain, max_step_m: f64, lim: &TerrainLimits) -> Vec<HeightStep> {
    let perimeter_m: f64 = terrain
        .runway_parts()
        .map(|(_, v)| (0..v.len()).map(|k| (v[(k + 1) % v.len()] - v[k]).length()).sum::<f64>())
        .sum();
    let spacing_m = lim.step_sample_m.max(perimeter_m / lim.max_step_samples.max(1) as f64);
    let eps_m = lim.step_probe_m;
    let mut found: Vec<HeightStep> = Vec::new();
    for (_, v) in terrain.runway_parts() {
        let n = v.len();
        for k in 0..n {
            let (a, b) = (v[k], v[(k + 1) % n]);
            let len = (b - a).length();
            if len <= 0.0 {
                continue;
            }
            // Counter-clockwise: the outward normal is the edge turned right.
            let out = DVec2::new(b.y - a.y, a.x - b.x) / len;
            let samples = (len / spacing_m).ceil().max(1.0) as usize;
            for i in 0..samples {
                let p = a + (b - a) * ((i as f64 + 0.5) / samples as f64);
                let (Some(inside), Some(outside)) = (
                    terrain.surface_at(p.x - out.x * eps_m, p.y - out.y * eps_m),
                    terrain.surface_at(p.x + out.x * eps_m, p.y + out.y * eps_m),
                ) else {
                    continue;
                };
                let step_m = (inside.z_m - outside.z_m).abs();
                if step_m <= max_step_m || inside.piece == outside.piece {
                    continue;
                }
                let (low, high) = if inside.z_m < outside.z_m {
                    (inside.piece, outside.piece)
                } else {
                    (outside.piece, inside.piece)
                };
                match found.iter_mut().find(|s| s.low_piece == low && s.high_piece == high) {
                    Some(s) if s.step_m >= step_m => {}
                    Some(s) => *s = HeightStep { low_piece: low, high_piece: high, step_m, x_m: p.x, y_m: p.y },
                    None => found.push(HeightStep { low_piece: low, high_piece: high, step_m, x_m: p.x, y_m: p.y }),
                }
            }
        }
    }
    found.sort_by(|a, b| b.step_m.total_cmp(&a.step_m));
    found
}

#[cfg(test)]
mod tests {
    use super::super::limits::TERRAIN_LIMITS;
    use super::super::test_terrains::{build, spec_json};
    use super::super::{builtin, generate, BUILTIN_NAMES};
    use super::*;
    use serde_json::json;

    /// The environment's default (`EnvParams::max_step_m`).
    const MAX_STEP_M: f64 = 0.1;

    #[test]
    fn a_platform_raised_above_its_road_is_a_step() {
        let pieces = json!([
            { "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] },
            { "kind": "platform", "z_m": 3.5, "polygon_m": [[10.0, -1.0], [14.0, -1.0], [14.0, 1.0], [10.0, 1.0]] }
        ]);
        let steps = height_steps(&build(&spec_json(pieces, json!([]))), MAX_STEP_M, &TERRAIN_LIMITS);
        assert_eq!(steps.len(), 1, "{steps:?}");
        let s = steps[0];
        assert_eq!((s.low_piece, s.high_piece), (0, 1));
        assert!((s.step_m - 0.5).abs() < 1e-6, "{s:?}");
        assert!(s.message().contains("piece #1 rises 0.50 m above piece #0"), "{}", s.message());
    }

    #[test]
    fn a_low_bump_is_no_step() {
        let pieces = json!([
            { "kind": "road", "width_m": 1.0, "centerline_m": [[-3.0, 0.0, 3.0], [20.0, 0.0, 3.0]] },
            { "kind": "platform", "z_m": 3.05, "polygon_m": [[10.0, -1.0], [14.0, -1.0], [14.0, 1.0], [10.0, 1.0]] }
        ]);
        assert!(height_steps(&build(&spec_json(pieces, json!([]))), MAX_STEP_M, &TERRAIN_LIMITS).is_empty());
    }

    #[test]
    fn no_paper_terrain_and_no_generated_one_has_a_step() {
        for name in BUILTIN_NAMES {
            assert_eq!(height_steps(&builtin(name).unwrap(), MAX_STEP_M, &TERRAIN_LIMITS), vec![], "{name}");
        }
        for seed in 0..40 {
            for d in [0.0, 0.5, 1.0] {
                let steps = height_steps(&generate(seed, d), MAX_STEP_M, &TERRAIN_LIMITS);
                assert_eq!(steps, vec![], "generated seed {seed} difficulty {d}");
            }
        }
    }
}
