//! Where a policy goes at the training terrain's gate: upright starts on
//! platform 3 at several lateral offsets, no noise. `cargo run --release
//! --example gate_probe -- POLICY.onnx`
use sttw_core::control::{Controller, OnnxActor};
use sttw_core::dynamics::BikeState;
use sttw_core::env::{Env, EnvParams, Scenario};
use sttw_core::terrain::builtin;

fn main() {
    let path = std::env::args().nth(1).expect("usage: gate_probe POLICY.onnx");
    let bytes = std::fs::read(&path).expect("reading the policy");
    let mut actor = OnnxActor::from_bytes(&bytes).expect("loading the policy");
    let mut env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    for x0 in [52.0, 56.0] {
        for y0 in [-0.4, 0.0, 0.4, 0.8, 1.1] {
            let start = BikeState::upright(env.bike(), 6.944, x0, -y0, 0.0);
            let (mut obs, mut info) = env.reset_to(0, start);
            actor.reset();
            let mut at_gate = f64::NAN;
            let end = loop {
                let a = actor.act(&obs, &info);
                let s = env.step(a).unwrap();
                obs = s.obs;
                info = s.info;
                if info.rear_contact_m.x < 62.5 {
                    at_gate = info.rear_contact_m.y;
                }
                if let Some(e) = info.termination {
                    break e;
                }
            };
            println!(
                "start x {x0} y {y0:+.1}: {} at x {:.1}, y before the posts {at_gate:+.2}",
                end.as_str(),
                info.rear_contact_m.x
            );
        }
    }
}
