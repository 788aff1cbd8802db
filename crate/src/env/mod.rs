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
pub use rollout::{run_episode, EpisodeOutcome, TraceRow};
pub use observation::{Observation, S_B_LEN, S_B_NAMES};
pub use scenario::Scenario;
pub use termination::Termination;
