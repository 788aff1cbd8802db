//! The environment, Gymnasium-shaped: `reset(seed) -> (obs, info)`,
//! `step(action) -> StepResult { obs, reward, terminated, truncated, info }`.
//! It owns the physics and the terrain, never any learning code.

pub mod body_box;
pub mod env_params;
pub mod episode;
pub mod observation;
pub mod reward;
pub mod rollout;
pub mod scenario;
pub mod termination;

pub use env_params::{EnvParams, RewardKind};
pub use episode::{surface_plane_axes, Env, EnvError, StepInfo, StepResult};
pub use observation::{Observation, S_B_LEN, S_B_NAMES};
pub use rollout::{run_episode, Episode, EpisodeOutcome, TraceRow};
pub use scenario::Scenario;
pub use termination::Termination;

/// A name that is none of a closed set's (a scenario, a reward): says
/// which set and what it holds.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{name}`; expected one of: {expected}")]
pub struct UnknownName {
    pub what: &'static str,
    pub name: String,
    pub expected: String,
}

impl UnknownName {
    pub fn new<const N: usize>(what: &'static str, name: &str, expected: [&'static str; N]) -> Self {
        Self { what, name: name.chars().take(64).collect(), expected: expected.join(", ") }
    }
}
