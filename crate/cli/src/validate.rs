//! `sttw validate`: the bike model against the published benchmark.

use anyhow::Result;
use sttw_core::dynamics::validate_benchmark;

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ValidateArgs) -> Result<()> {
    let r = validate_benchmark()?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    println!("benchmark bicycle (Meijaard et al. 2007) vs the nonlinear model:");
    println!("  M, C1, K0, K2 largest |error|      {:.2e}  (tolerance 1e-8)", r.matrices_max_abs_error);
    println!("  weave speed   {:.12} m/s, error {:.2e}  (tolerance 1e-6)", r.weave_speed_mps, r.weave_speed_error_mps);
    println!(
        "  capsize speed {:.12} m/s, error {:.2e}  (tolerance 1e-6)",
        r.capsize_speed_mps, r.capsize_speed_error_mps
    );
    println!("  Basu-Mandal u̇ largest |error|      {:.2e}  (tolerance 1e-8)", r.basu_mandal_max_abs_error);
    println!("  energy drift over 5 s at 5 m/s     {:.2e}  (tolerance 1e-6, relative)", r.energy_max_relative_drift);
    Ok(())
}
