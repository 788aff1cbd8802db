//! How large can the RK4 substep be? Runs the robot for 5 s at 25 km/h under
//! a lean-stabilising law with a steering disturbance, for several substeps,
//! and prints the largest roll / lateral-position error against a 0.5 ms
//! reference. `cargo run --release --example substep_accuracy`
use sttw_core::dynamics::*;

fn run(h: f64) -> Vec<(f64, f64, f64)> {
    let bike = Whipple::new(BikeParams::robot());
    let v = 25.0 / 3.6;
    let mut s = BikeState::upright(&bike, v, 0.0, 0.0, 0.0).with_lean_steer(&bike, 0.05, 0.0, 0.0, 0.0).unwrap();
    let mut loads = Loads::gravity_only(9.81);
    loads.drive = Drive::SpeedHold { target_mps: v, gain_nm_per_mps: 200.0, max_torque_nm: 400.0 };
    let params = IntegratorParams { substep_s: h, ..Default::default() };
    let mut out = vec![];
    for k in 0..125 {
        let o = BikeOutputs::read(&bike, &s, &loads).unwrap();
        let t = k as f64 * 0.04;
        loads.steer_torque_nm = (60.0 * o.roll_rad + 15.0 * o.roll_rate_radps - o.steer_rate_radps
            + 8.0 * (3.0 * t).sin())
        .clamp(-10.0, 10.0);
        s = advance(&bike, &s, &loads, 0.04, &params).unwrap();
        out.push((s.q[idx::ROLL], s.q[idx::Y], s.q[idx::STEER]));
    }
    out
}

fn main() {
    let reference = run(0.0005);
    for h in [0.02, 0.01, 0.008, 0.005, 0.0025] {
        let r = run(h);
        let (mut roll, mut y, mut steer) = (0.0_f64, 0.0_f64, 0.0_f64);
        for (a, b) in r.iter().zip(&reference) {
            roll = roll.max((a.0 - b.0).abs());
            y = y.max((a.1 - b.1).abs());
            steer = steer.max((a.2 - b.2).abs());
        }
        println!("substep {:5.1} ms: max error roll {roll:.2e} rad, steer {steer:.2e} rad, lateral {y:.2e} m", h * 1e3);
    }
}
