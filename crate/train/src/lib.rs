//! Training (§3.5, §4.3).
//!
//! [`train_config`] (the one recipe schema), [`setup`] (a run from a
//! recipe: learner, trainer, start pools, demonstrators, generated
//! runways), [`session`] (a run as `sttw train` and `sttw.train` run it),
//! [`study_plan`] (a study's arms × seeds), [`terrain_source`] (what
//! `run.terrain` names), [`net_spec`], [`replay_buffer`], [`trainer`] (the
//! loop, logs, evaluation), [`checkpoint`], [`onnx_export`], [`fine_tune`]
//! (an exported actor fine-tuned on one runway, with no files: the
//! playground's, in WebAssembly) and [`critic_file`] (the critics it
//! starts from). The networks are
//! sttw-nn's (forward and backward by hand, no libtorch); the algorithms
//! ([`td3`], [`ddpg`], [`sac`], [`ddqn`], with their files in
//! [`net_files`]) sit on them behind the [`backend::Learner`] trait.

pub mod algo;
pub mod backend;
pub mod checkpoint;
pub mod clock;
pub mod critic_file;
pub mod ddpg;
pub mod ddqn;
pub mod error;
pub mod fine_tune;
pub mod learners;
pub mod net_files;
pub mod net_spec;
pub mod onnx_export;
pub mod onnx_import;
pub mod replay_buffer;
pub mod run_log;
pub mod sac;
pub mod session;
pub mod setup;
pub mod start_states;
pub mod study_plan;
pub mod td3;
pub mod terrain_source;
pub mod train_config;
pub mod trainer;
pub mod update_timing;
pub mod weight_average;

pub use algo::{build_learner, Algo, AlgoConfig, Backend};
pub use backend::{ExploreDraw, Learner, UpdateStats};
pub use ddpg::DdpgLearner;
pub use ddqn::DdqnLearner;
pub use error::TrainError;
pub use fine_tune::{FineTune, FineTuneEpisode, FineTuneParams};
pub use net_spec::{ActorWeights, NetSpec};
pub use replay_buffer::{Batch, ReplayBuffer, Transition};
pub use sac::SacLearner;
pub use session::{EpisodeEvent, Session, SessionEnd};
pub use setup::{open_run, RunRequest};
pub use start_states::{baseline_start_pool, StartPool, StartPoolParams};
pub use td3::Td3Learner;
pub use train_config::{
    ConfigError, LearnerConfig, RunConfig, ScheduleConfig, SelectConfig, TrainConfig, TuningConfig, RUN_CONFIG_FILE,
};
pub use trainer::{snapshot_name, Arena, EpisodeRecord, EvalRecord, SnapshotMeta, TrainState, Trainer, ACTORS_DIR};

#[cfg(test)]
mod fine_tune_tests;
#[cfg(test)]
mod learner_tests;
#[cfg(test)]
pub(crate) mod tests;
