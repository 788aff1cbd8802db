//! Training (§3.5, §4.3), native only, behind the `train` feature.
//!
//! Backend-neutral: [`train_config`] (the one recipe schema), [`setup`]
//! (a run from a recipe: learner, trainer, start pools, demonstrators,
//! generated runways), [`net_spec`], [`replay_buffer`], [`trainer`] (the
//! loop, logs, evaluation), [`checkpoint`], [`onnx_export`]. The DL library
//! (tch / libtorch) is confined to [`tch_nets`], [`adam`], [`actor_critic`]
//! and the algorithms ([`td3`], [`ddpg`], [`sac`], [`ddqn`]), behind the
//! [`backend::Learner`] trait.

pub mod actor_critic;
pub mod adam;
pub mod algo;
pub mod backend;
pub mod checkpoint;
pub mod ddpg;
pub mod ddqn;
pub mod error;
pub mod native;
pub mod net_spec;
pub mod onnx_export;
pub mod onnx_import;
pub mod replay_buffer;
pub mod run_log;
pub mod sac;
pub mod setup;
pub mod start_states;
pub mod tch_nets;
pub mod td3;
pub mod train_config;
pub mod trainer;
pub mod update_timing;
pub mod weight_average;

pub use algo::{build_learner, Algo, AlgoConfig, Backend};
pub use backend::{ExploreDraw, Learner, UpdateStats};
pub use error::TrainError;
pub use net_spec::{ActorWeights, NetSpec};
pub use replay_buffer::{Batch, ReplayBuffer, Transition};
pub use setup::{open_run, RunRequest};
pub use start_states::{baseline_start_pool, StartPool, StartPoolParams};
pub use td3::{TchTd3, NETWORK_FILES};
pub use train_config::{
    ConfigError, LearnerConfig, RunConfig, ScheduleConfig, SelectConfig, TrainConfig, TuningConfig, RUN_CONFIG_FILE,
};
pub use trainer::{snapshot_name, Arena, EpisodeRecord, EvalRecord, SnapshotMeta, TrainState, Trainer, ACTORS_DIR};

#[cfg(test)]
pub(crate) mod tests;
