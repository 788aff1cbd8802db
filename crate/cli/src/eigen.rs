//! `sttw eigen`: eigenvalues of the linearised bike, one speed or a sweep.

use crate::plot::root_locus::{draw_root_locus, SweepPoint};
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::PathBuf;
use sttw_core::dynamics::{BenchmarkMatrices, BikeParams, Eigenvalue};

/// Which parameter set.
#[derive(Debug, Clone, Copy, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BikeChoice {
    Benchmark,
    Robot,
}

impl BikeChoice {
    pub fn params(self) -> BikeParams {
        match self {
            BikeChoice::Benchmark => BikeParams::benchmark(),
            BikeChoice::Robot => BikeParams::robot(),
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct EigenArgs {
    /// Parameter set.
    #[arg(long, value_enum, default_value = "benchmark")]
    pub bike: BikeChoice,
    /// Forward speed, m/s: a finite number in [-100, 100] (the
    /// linearised model's range; a bicycle, not a projectile).
    #[arg(long, conflicts_with = "sweep", value_parser = speed_mps)]
    pub speed: Option<f64>,
    /// Speed sweep `from:to:step` in m/s, e.g. 0:10:0.1.
    #[arg(long)]
    pub sweep: Option<String>,
    /// Draw the sweep (real and imaginary parts vs speed) to this PNG (a
    /// path ending in .png).
    #[arg(long, requires = "sweep", value_parser = crate::files::png_path)]
    pub plot: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct OneSpeed {
    bike: BikeChoice,
    speed_mps: f64,
    eigenvalues: [Eigenvalue; 4],
}

/// Upper end of the search for weave and capsize speeds, m/s.
const CRITICAL_SPEED_SEARCH_MPS: f64 = 30.0;

pub fn run(args: &EigenArgs) -> Result<()> {
    let params = args.bike.params();
    params.validate().context("bike parameters")?;
    let mats = BenchmarkMatrices::from_nonlinear(&params).context("linearising the bike")?;
    if let Some(spec) = &args.sweep {
        let speeds = parse_sweep(spec)?;
        let sweep: Vec<SweepPoint> = speeds
            .iter()
            .map(|&v| Ok(SweepPoint { speed_mps: v, eigenvalues: mats.try_eigenvalues(v).context("--sweep")? }))
            .collect::<Result<_>>()?;
        let weave = mats.weave_speed(CRITICAL_SPEED_SEARCH_MPS);
        let capsize = mats.capsize_speed(CRITICAL_SPEED_SEARCH_MPS);
        if args.json {
            let rows: Vec<OneSpeed> = sweep
                .iter()
                .map(|p| OneSpeed { bike: args.bike, speed_mps: p.speed_mps, eigenvalues: p.eigenvalues })
                .collect();
            println!(
                "{}",
                serde_json::json!({"bike": args.bike, "weave_speed_mps": weave, "capsize_speed_mps": capsize, "sweep": rows})
            );
        } else {
            println!("{:>8}  eigenvalues [1/s]", "v [m/s]");
            for p in &sweep {
                println!("{:8.3}  {}", p.speed_mps, format_eigs(&p.eigenvalues));
            }
            print_critical(weave, capsize);
        }
        if let Some(path) = &args.plot {
            let title = format!("{:?} bike: eigenvalues vs speed", args.bike).to_lowercase();
            draw_root_locus(&sweep, &title, (weave, capsize), path)?;
            if !args.json {
                println!("plot written to {}", path.display());
            }
        }
        return Ok(());
    }
    let v = args.speed.unwrap_or(5.0);
    let eigenvalues = mats.try_eigenvalues(v).context("--speed")?;
    if args.json {
        println!("{}", serde_json::to_string(&OneSpeed { bike: args.bike, speed_mps: v, eigenvalues })?);
    } else {
        println!("{:?} bike at {v} m/s: {}", args.bike, format_eigs(&eigenvalues));
        print_critical(mats.weave_speed(CRITICAL_SPEED_SEARCH_MPS), mats.capsize_speed(CRITICAL_SPEED_SEARCH_MPS));
    }
    Ok(())
}

fn print_critical(weave: Option<f64>, capsize: Option<f64>) {
    let show = |s: Option<f64>| s.map(|v| format!("{v:.9} m/s")).unwrap_or_else(|| "none below 30 m/s".into());
    println!("weave speed {}, capsize speed {}", show(weave), show(capsize));
}

fn format_eigs(e: &[Eigenvalue; 4]) -> String {
    e.iter().map(|e| format!("{:+.6}{:+.6}i", e.re, e.im)).collect::<Vec<_>>().join("  ")
}

/// `--speed`: within ±[`MAX_LINEARISED_SPEED_MPS`](sttw_core::dynamics::linearize::MAX_LINEARISED_SPEED_MPS).
fn speed_mps(text: &str) -> Result<f64, String> {
    let max = sttw_core::dynamics::linearize::MAX_LINEARISED_SPEED_MPS;
    crate::files::finite_in(text, -max, max, "m/s")
}

/// Parses `from:to:step` (m/s) into the list of speeds.
pub fn parse_sweep(spec: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = spec.split(':').collect();
    let [from, to, step] = parts.as_slice() else {
        bail!("--sweep must be from:to:step in m/s (e.g. 0:10:0.1), got `{spec}`");
    };
    let num = |s: &str, name: &str| -> Result<f64> {
        let v: f64 = s.trim().parse().with_context(|| format!("--sweep {name} `{s}` is not a number"))?;
        if !v.is_finite() {
            bail!("--sweep {name} must be finite, got {v}");
        }
        Ok(v)
    };
    let (from, to, step) = (num(from, "from")?, num(to, "to")?, num(step, "step")?);
    let max = sttw_core::dynamics::linearize::MAX_LINEARISED_SPEED_MPS;
    if from.abs() > max || to.abs() > max {
        bail!("--sweep speeds must be within ±{max} m/s, got {from}:{to}:{step}");
    }
    if step <= 0.0 || to < from {
        bail!("--sweep needs from ≤ to and step > 0, got {from}:{to}:{step}");
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        bail!("--sweep would evaluate {n} speeds; use a larger step (at most 100000 points)");
    }
    Ok((0..=n).map(|i| from + i as f64 * step).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_speed_no_bicycle_has_is_refused_rather_than_iterated_forever() {
        let run_at = |speed: Option<f64>, sweep: Option<&str>| {
            run(&EigenArgs {
                bike: BikeChoice::Benchmark,
                speed,
                sweep: sweep.map(String::from),
                plot: None,
                json: true,
            })
            .map_err(|e| format!("{e:#}"))
        };
        for v in [1e154, 1e308, -1e200, 100.5] {
            let e = run_at(Some(v), None).unwrap_err();
            assert!(e.contains("--speed") && e.contains("outside the linearised model's range"), "{v}: {e}");
        }
        let e = run_at(None, Some("1e300:1e300:1")).unwrap_err();
        assert!(e.contains("within ±100"), "{e}");
        assert!(run_at(Some(5.0), None).is_ok());
        assert!(parse_sweep("0:10:0.5").unwrap().len() == 21);
    }
}
