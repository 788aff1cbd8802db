//! Why an episode ended.

use serde::{Deserialize, Serialize};

/// How an episode ends. All but `TimeLimit` are real ends (`terminated`:
/// no bootstrapping through them); `TimeLimit` is a truncation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// A wheel contact left the runway (into the canyon).
    FellOff,
    /// The bike's body box touched an obstacle.
    Collided,
    /// A wheel met a step up in the runway surface higher than
    /// [`super::EnvParams::max_step_m`] (a raised piece's vertical face):
    /// the knife-edge wheel model cannot climb it, so the run ends there
    /// instead of lifting the bike onto it. A step down that far is
    /// [`Termination::FellOff`].
    HitStep,
    /// Roll past the capsize limit (or the multibody model could not go on:
    /// the bike is on its side).
    Capsized,
    /// The rear contact crossed the finish line.
    Finished,
    /// The episode's time ran out.
    TimeLimit,
    /// The controller gave a torque that is not a number (NaN or ±∞): the
    /// run ends there, a failure ([`crate::env::run_episode`]; the
    /// environment itself refuses such a step with `EnvError::BadAction`).
    BadAction,
}

impl Termination {
    pub fn as_str(self) -> &'static str {
        match self {
            Termination::FellOff => "fell_off",
            Termination::Collided => "collided",
            Termination::HitStep => "hit_step",
            Termination::Capsized => "capsized",
            Termination::Finished => "finished",
            Termination::TimeLimit => "time_limit",
            Termination::BadAction => "bad_action",
        }
    }

    /// A real end (as opposed to the time limit).
    pub fn is_terminal(self) -> bool {
        !matches!(self, Termination::TimeLimit)
    }
}
