//! The paper's terrains (§4.2, §5.1, §5.2), embedded in the binary.
//!
//! The figures (7, 9, 10) are not in our copy of the paper, so each layout
//! is reconstructed from the text; every file's `notes` says how.

use super::error::TerrainError;
use super::model::Terrain;

/// Names accepted by [`builtin`], in the order the paper introduces them.
pub const BUILTIN_NAMES: [&str; 6] = ["training", "straight", "test1", "test2", "test3", "test4"];

const SOURCES: [(&str, &str); 6] = [
    ("training", include_str!("builtins/training.json")),
    ("straight", include_str!("builtins/straight.json")),
    ("test1", include_str!("builtins/test1.json")),
    ("test2", include_str!("builtins/test2.json")),
    ("test3", include_str!("builtins/test3.json")),
    ("test4", include_str!("builtins/test4.json")),
];

/// The JSON text of a built-in terrain.
pub fn builtin_json(name: &str) -> Option<&'static str> {
    SOURCES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// A built-in terrain by name (see [`BUILTIN_NAMES`]).
pub fn builtin(name: &str) -> Result<Terrain, TerrainError> {
    let text = builtin_json(name)
        .ok_or_else(|| TerrainError::UnknownBuiltin { name: name.to_string(), known: BUILTIN_NAMES.join(", ") })?;
    Terrain::from_json(text)
}

#[cfg(test)]
mod tests {
    use super::super::sensor::{SensorParams, SensorPose};
    use super::*;
    use glam::DVec2;

    /// The paper's speed, 25 km/h (§4.3).
    const SPEED_MPS: f64 = 25.0 / 3.6;
    /// Lateral clearance a drivable line keeps from every edge (m): the
    /// tyre's half width (0.05 m) and a 0.1 m tracking error.
    const CLEARANCE_M: f64 = 0.15;
    /// Sharpest curvature of a drivable line (1/m): 4.8 m/s² at 25 km/h,
    /// a lean of about 26°.
    const MAX_CURVATURE_PER_M: f64 = 0.1;

    /// A design line `y(x)`: `y0`, then cosine blends `(x_from, x_to, y_to)`.
    struct Line {
        y0: f64,
        blends: &'static [(f64, f64, f64)],
    }

    impl Line {
        fn y(&self, x: f64) -> f64 {
            let mut y = self.y0;
            for &(a, b, to) in self.blends {
                if x >= b {
                    y = to;
                } else if x > a {
                    let s = 0.5 * (1.0 - (std::f64::consts::PI * (x - a) / (b - a)).cos());
                    return y + (to - y) * s;
                } else {
                    break;
                }
            }
            y
        }
    }

    /// A line through each built-in that a 25 km/h bike can follow.
    fn design_line(name: &str) -> Line {
        match name {
            "training" => {
                Line { y0: 0.0, blends: &[(14.0, 22.0, 0.5), (24.0, 31.0, 1.0), (31.0, 39.0, 0.0), (72.0, 81.0, -1.0)] }
            }
            "straight" => Line { y0: 0.0, blends: &[] },
            "test1" => Line { y0: 0.0, blends: &[(37.0, 47.0, 0.9), (82.0, 91.0, 0.3), (91.0, 100.0, -0.7)] },
            "test2" => Line { y0: 0.0, blends: &[(18.0, 30.0, 1.5), (46.0, 52.0, 1.0), (56.0, 68.0, -0.2)] },
            "test3" => Line {
                y0: 0.0,
                blends: &[
                    (14.0, 32.0, 3.5),
                    (48.0, 60.0, 2.0),
                    (60.0, 74.0, -1.0),
                    (78.0, 90.0, 0.5),
                    (93.0, 101.0, -0.5),
                ],
            },
            "test4" => {
                Line { y0: 0.0, blends: &[(11.0, 19.0, 0.4), (21.0, 29.0, -0.4), (55.0, 63.0, 0.6), (83.0, 91.0, 0.0)] }
            }
            other => panic!("no design line for {other}"),
        }
    }

    #[test]
    fn every_builtin_loads_and_is_named_for_itself() {
        for name in BUILTIN_NAMES {
            let t = builtin(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(t.name(), name);
            assert!(!t.notes().is_empty());
        }
        assert!(matches!(builtin("nope"), Err(TerrainError::UnknownBuiltin { .. })));
    }

    #[test]
    fn builtin_time_limits_are_table_a1() {
        let limits: Vec<f64> = ["training", "test1", "test2", "test3", "test4"]
            .iter()
            .map(|n| builtin(n).unwrap().time_limit_s())
            .collect();
        assert_eq!(limits, [11.0, 20.0, 13.0, 16.0, 15.0]);
    }

    #[test]
    fn every_builtin_has_a_drivable_line_to_its_finish_in_time() {
        let step_m = 0.05;
        for name in BUILTIN_NAMES {
            let t = builtin(name).unwrap();
            let line = design_line(name);
            let (x_end, mut length_m) = (t.finish_x_m(), 0.0);
            let mut x = t.start().x_m;
            while x < x_end {
                let (y0, y1, y2) = (line.y(x - step_m), line.y(x), line.y(x + step_m));
                let slope = (y2 - y0) / (2.0 * step_m);
                let curvature = ((y2 - 2.0 * y1 + y0) / (step_m * step_m)).abs() / (1.0 + slope * slope).powf(1.5);
                assert!(curvature <= MAX_CURVATURE_PER_M, "{name}: curvature {curvature} at x = {x}");
                let p = DVec2::new(x, y1);
                let normal = DVec2::new(-slope, 1.0).normalize();
                for q in [p, p + normal * CLEARANCE_M, p - normal * CLEARANCE_M] {
                    assert!(t.is_passable(q.x, q.y), "{name}: design line leaves the runway at ({}, {})", q.x, q.y);
                }
                length_m += step_m * (1.0 + slope * slope).sqrt();
                x += step_m;
            }
            let time_s = length_m / SPEED_MPS;
            assert!(time_s <= 0.97 * t.time_limit_s(), "{name}: {time_s} s to the finish, limit {}", t.time_limit_s());
        }
    }

    fn passable_columns(t: &Terrain, x: f64, y: f64, row: usize) -> Vec<usize> {
        let params = SensorParams::default();
        let mut grid = vec![0.0f32; params.cells()];
        t.sense(&params, SensorPose::above_surface(t, x, y, 0.0, &params), &mut grid).unwrap();
        (0..params.cols).filter(|&c| grid[row * params.cols + c] > 0.0).collect()
    }

    #[test]
    fn training_shows_the_left_exit_of_platform_1_from_13_5_m() {
        let t = builtin("training").unwrap();
        // Row 40 is 10 m ahead: at 13.5 m it reaches 23.5 m, past the
        // platform's end, where only the road on the left remains.
        let cols = passable_columns(&t, 13.5, 0.0, 40);
        assert_eq!(cols, (12..=20).collect::<Vec<_>>(), "left offsets 0..1 m");
        // A metre earlier, row 40 is still on the platform (|y| ≤ 1 m).
        assert_eq!(passable_columns(&t, 12.5, 0.0, 40), (12..=28).collect::<Vec<_>>());
    }

    #[test]
    fn training_gate_reads_0_8_m_wide_from_58_m() {
        let t = builtin("training").unwrap();
        // Row 20 is 5 m ahead: x = 63 m, between the posts (|y| < 0.4 m).
        assert_eq!(passable_columns(&t, 58.0, 0.0, 20), (17..=23).collect::<Vec<_>>());
    }

    #[test]
    fn test2_obstacle_hides_part_of_the_bend_behind_it() {
        let t = builtin("test2").unwrap();
        let params = SensorParams::default();
        let pose = SensorPose::above_surface(&t, 14.0, 0.0, 0.0, &params);
        let mut grid = vec![0.0f32; params.cells()];
        t.sense(&params, pose, &mut grid).unwrap();
        let mut hidden_road = 0;
        for row in 0..params.rows {
            for col in 0..params.cols {
                let off = params.cell_offset_m(row, col);
                let (x, y) = (14.0 + off.x, off.y);
                if grid[row * params.cols + col] < 0.0 && t.is_passable(x, y) {
                    assert!(x > 16.5 && y > 0.5, "hidden cell at ({x}, {y}) is not behind the obstacle");
                    if t.surface_at(x, y).is_some_and(|s| s.piece == 0) {
                        hidden_road += 1;
                    }
                }
            }
        }
        assert!(hidden_road >= 5, "only {hidden_road} road cells hidden");
    }

    #[test]
    fn test3_has_a_0_4_m_slit_at_10_m() {
        let t = builtin("test3").unwrap();
        assert_eq!(passable_columns(&t, 5.0, 0.0, 20), (19..=21).collect::<Vec<_>>());
        assert!(t.is_passable(10.0, 0.19) && !t.is_passable(10.0, 0.2) && !t.is_passable(10.0, -0.2));
    }

    #[test]
    fn test1_slopes_are_5_7_to_11_3_degrees() {
        let t = builtin("test1").unwrap();
        let grades: Vec<f64> = [15.0, 28.0, 57.0, 69.0]
            .iter()
            .map(|&x| t.surface_at(x, if x < 40.0 { 0.0 } else { 1.3 }).unwrap().grade_rad.to_degrees())
            .collect();
        let expect = [5.71, -11.31, 11.31, -8.53];
        for (g, e) in grades.iter().zip(expect) {
            assert!((g - e).abs() < 0.01, "{grades:?}");
        }
    }
}
