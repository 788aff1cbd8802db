//! Pass rates with their 95% Wilson score intervals.

use serde::Serialize;

/// z for a two-sided 95% interval.
const Z_95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval for `k` successes of `n` at 95% (z = 1.96):
/// unlike the normal approximation it stays inside [0, 1] and is honest at
/// 0 or n of a small n (Wilson 1927; Brown, Cai & DasGupta 2001). `(0, 1)`
/// for `n = 0`.
pub fn wilson_95(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z_95 * Z_95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z_95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// A pass rate with its 95% Wilson interval.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Rate {
    pub passed: u64,
    pub total: u64,
    /// `passed / total` (0 for no runs).
    pub rate: f64,
    pub lo95: f64,
    pub hi95: f64,
}

impl Rate {
    pub fn of(passed: u64, total: u64) -> Self {
        let (lo95, hi95) = wilson_95(passed, total);
        Self { passed, total, rate: if total == 0 { 0.0 } else { passed as f64 / total as f64 }, lo95, hi95 }
    }

    /// `passed/total rate% [lo, hi]`, in columns for a table.
    pub fn text(&self) -> String {
        format!(
            "{:>4}/{:<4} {:5.1}% [{:4.1}, {:5.1}]",
            self.passed,
            self.total,
            100.0 * self.rate,
            100.0 * self.lo95,
            100.0 * self.hi95
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wilson_interval_matches_published_values_and_stays_in_range() {
        // Brown, Cai & DasGupta's example and the edge cases.
        let (lo, hi) = wilson_95(81, 263);
        assert!((lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4, "{lo} {hi}");
        let (lo, hi) = wilson_95(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.2775).abs() < 5e-4, "{hi}");
        let (lo, hi) = wilson_95(10, 10);
        assert!((lo - 0.7225).abs() < 5e-4 && (hi - 1.0).abs() < 1e-12, "{lo} {hi}");
        assert_eq!(wilson_95(0, 0), (0.0, 1.0));
    }
}
