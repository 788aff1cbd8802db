//! The reward of §4.3 (eq. 9) and §5.5 (eqs. 12–14).

use super::env_params::RewardKind;
use super::termination::Termination;

/// C2 (§4.3): 3 on falling off, 4 on a collision, else 0. Capsizing is not
/// in the paper (BikeSim's bike fell off the runway first); we count it as
/// a fall. Hitting a step is not in the paper either (its runways have
/// none); a wheel against a vertical face is a collision with the runway,
/// so it costs as one.
pub fn c2(end: Option<Termination>) -> f64 {
    match end {
        Some(Termination::FellOff) | Some(Termination::Capsized) => 3.0,
        Some(Termination::Collided) | Some(Termination::HitStep) => 4.0,
        _ => 0.0,
    }
}

/// The per-step reward given C1 at the current position and the step's end.
pub fn reward(kind: RewardKind, c1: f64, end: Option<Termination>) -> f64 {
    match kind {
        RewardKind::R0 => c1 - c2(end),
        RewardKind::R1 => c1,
        RewardKind::R2 => 1.0 - c2(end),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r0_penalises_collisions_more_than_falls() {
        assert_eq!(reward(RewardKind::R0, 1.2, Some(Termination::Collided)), 1.2 - 4.0);
        assert_eq!(reward(RewardKind::R0, 1.2, Some(Termination::FellOff)), 1.2 - 3.0);
        assert_eq!(reward(RewardKind::R0, 1.2, None), 1.2);
        assert_eq!(reward(RewardKind::R1, 1.2, Some(Termination::FellOff)), 1.2);
        assert_eq!(reward(RewardKind::R2, 1.2, Some(Termination::FellOff)), -2.0);
        assert_eq!(reward(RewardKind::R2, 0.0, Some(Termination::Finished)), 1.0);
    }
}
