//! `sttw bike`: a parameter set in the benchmark format, checked, with its
//! critical speeds.

use super::eigen::BikeChoice;
use anyhow::{Context, Result};
use sttw_core::dynamics::BenchmarkMatrices;

#[derive(Debug, clap::Args)]
pub struct BikeArgs {
    #[arg(long, value_enum, default_value = "robot")]
    pub bike: BikeChoice,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &BikeArgs) -> Result<()> {
    let p = args.bike.params();
    p.validate().context("bike parameters")?;
    let mats = BenchmarkMatrices::from_nonlinear(&p)?;
    let weave = mats.weave_speed(30.0);
    let capsize = mats.capsize_speed(30.0);
    if args.json {
        println!(
            "{}",
            serde_json::json!({"bike": args.bike, "params": p, "total_mass_kg": p.total_mass_kg(),
                "weave_speed_mps": weave, "capsize_speed_mps": capsize})
        );
        return Ok(());
    }
    println!("{:?} bike (benchmark format: x forward, z down, origin at the rear contact)", args.bike);
    println!(
        "  wheelbase w {:.4} m, trail c {:.4} m, steer axis tilt λ {:.2}°",
        p.wheelbase_m,
        p.trail_m,
        p.steer_axis_tilt_rad.to_degrees()
    );
    println!(
        "  rear wheel  rR {:.3} m, mR {:.2} kg, (IRxx, IRyy) = ({:.4}, {:.4}) kg m²",
        p.rear_radius_m, p.rear_wheel_mass_kg, p.rear_wheel_inertia_kgm2[0], p.rear_wheel_inertia_kgm2[1]
    );
    let [ixx, iyy, izz, ixz] = p.rear_frame_inertia_kgm2;
    println!("  rear frame  (xB, zB) = ({:.4}, {:.4}) m, mB {:.2} kg, (IBxx, IByy, IBzz, IBxz) = ({ixx:.3}, {iyy:.3}, {izz:.3}, {ixz:.3}) kg m²", p.rear_frame_com_m[0], p.rear_frame_com_m[1], p.rear_frame_mass_kg);
    let [ixx, iyy, izz, ixz] = p.front_frame_inertia_kgm2;
    println!("  front frame (xH, zH) = ({:.4}, {:.4}) m, mH {:.2} kg, (IHxx, IHyy, IHzz, IHxz) = ({ixx:.4}, {iyy:.4}, {izz:.4}, {ixz:.4}) kg m²", p.front_frame_com_m[0], p.front_frame_com_m[1], p.front_frame_mass_kg);
    println!(
        "  front wheel rF {:.3} m, mF {:.2} kg, (IFxx, IFyy) = ({:.4}, {:.4}) kg m²",
        p.front_radius_m, p.front_wheel_mass_kg, p.front_wheel_inertia_kgm2[0], p.front_wheel_inertia_kgm2[1]
    );
    println!(
        "  total mass {:.2} kg; physically valid (positive-definite inertias, triangle inequality)",
        p.total_mass_kg()
    );
    let show = |s: Option<f64>| {
        s.map(|v| format!("{v:.4} m/s ({:.2} km/h)", v * 3.6)).unwrap_or_else(|| "none below 30 m/s".into())
    };
    println!("  weave speed {}, capsize speed {}", show(weave), show(capsize));
    Ok(())
}
