//! The robustness scenarios of §5.2, seeded.

use super::observation::GRID_LEN;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// §5.2 scenario I: action noise variance 0.01 (N m)².
pub const ACTUATOR_NOISE_STD_NM: f64 = 0.1;
/// §5.2 scenario II: lateral force variance 100 N².
pub const DISTURBANCE_FORCE_STD_N: f64 = 10.0;
/// §5.2 scenario III: probability per step that a row (or column) is
/// overwritten.
pub const PERCEPTION_FLIP_PROBABILITY: f64 = 0.025;

/// Which disturbance the episode runs under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// No disturbance.
    #[default]
    None,
    /// I: Gaussian noise (mean 0, variance 0.01) added to the steering torque.
    Actuator,
    /// II: a lateral Gaussian force (mean 0, variance 100 N²) at the
    /// rear-frame mass centre, drawn anew every control step and held.
    Force,
    /// III: each row and each column of `s_A` is, with probability 2.5% per
    /// step, overwritten with all +1 or all −1 (even odds).
    Perception,
}

impl Scenario {
    /// Every scenario, in the paper's order (none, then I–III).
    pub const ALL: [Scenario; 4] = [Scenario::None, Scenario::Actuator, Scenario::Force, Scenario::Perception];

    pub fn as_str(self) -> &'static str {
        match self {
            Scenario::None => "none",
            Scenario::Actuator => "actuator",
            Scenario::Force => "force",
            Scenario::Perception => "perception",
        }
    }

    /// Whether its noise, drawn from the episode's seed, reaches a
    /// controller: I and II move the bike; III corrupts only the grid, so
    /// reaches only one that reads it (`senses_grid`). Where it does not,
    /// every seed runs the same episode.
    pub fn noise_reaches(self, senses_grid: bool) -> bool {
        match self {
            Scenario::None => false,
            Scenario::Actuator | Scenario::Force => true,
            Scenario::Perception => senses_grid,
        }
    }

    /// Steering torque actually applied for `action_nm`.
    pub fn actuate(self, action_nm: f64, rng: &mut ChaCha8Rng) -> f64 {
        match self {
            Scenario::Actuator => action_nm + normal(ACTUATOR_NOISE_STD_NM).sample(rng),
            _ => action_nm,
        }
    }

    /// Lateral force on the rear frame for the coming control step, N.
    pub fn lateral_force_n(self, rng: &mut ChaCha8Rng) -> f64 {
        match self {
            Scenario::Force => normal(DISTURBANCE_FORCE_STD_N).sample(rng),
            _ => 0.0,
        }
    }

    /// Corrupts the grid in place (scenario III).
    pub fn perceive(self, grid: &mut [f32; GRID_LEN], rows: usize, cols: usize, rng: &mut ChaCha8Rng) {
        if self != Scenario::Perception {
            return;
        }
        for r in 0..rows {
            if rng.random_bool(PERCEPTION_FLIP_PROBABILITY) {
                let v = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                grid[r * cols..(r + 1) * cols].fill(v);
            }
        }
        for c in 0..cols {
            if rng.random_bool(PERCEPTION_FLIP_PROBABILITY) {
                let v = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                for r in 0..rows {
                    grid[r * cols + c] = v;
                }
            }
        }
    }
}

fn normal(std: f64) -> Normal<f64> {
    // The standard deviations above are positive constants.
    Normal::new(0.0, std).unwrap_or_else(|_| Normal::new(0.0, 1.0).expect("unit normal"))
}

impl std::str::FromStr for Scenario {
    type Err = crate::env::UnknownName;

    /// The name `as_str` gives (what the CLI, the page and configs use).
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Scenario::ALL
            .into_iter()
            .find(|s| s.as_str() == name)
            .ok_or_else(|| crate::env::UnknownName::new("scenario", name, Scenario::ALL.map(Scenario::as_str)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn actuator_noise_has_the_papers_variance() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let samples: Vec<f64> = (0..n).map(|_| Scenario::Actuator.actuate(0.0, &mut rng)).collect();
        let var = samples.iter().map(|x| x * x).sum::<f64>() / n as f64;
        assert!((var - 0.01).abs() < 0.001, "variance {var}");
        assert_eq!(Scenario::None.actuate(1.5, &mut rng), 1.5);
    }

    #[test]
    fn perception_errors_hit_about_two_and_a_half_percent_of_lines() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut changed_rows = 0;
        let steps = 2000;
        for _ in 0..steps {
            let mut grid = [0.0f32; GRID_LEN];
            Scenario::Perception.perceive(&mut grid, 41, 41, &mut rng);
            // A row overwritten by a row event is all ±1 (a column event
            // touches only one of its cells).
            changed_rows += (0..41).filter(|r| grid[r * 41..(r + 1) * 41].iter().all(|v| *v != 0.0)).count();
        }
        let rate = changed_rows as f64 / (steps * 41) as f64;
        assert!((rate - 0.025).abs() < 0.005, "rate {rate}");
    }
}
