//! The `sttw` command line: each subcommand in its own file. Native only.

pub mod bench;
pub mod eigen;
pub mod validate;
pub mod run;
pub mod table2;
pub mod terrain_arg;
pub mod bike;
pub mod eval;
pub mod plot_training;
pub mod plot_series;
pub mod study;
#[cfg(feature = "train")]
pub mod ensemble;
#[cfg(feature = "train")]
pub mod export;
#[cfg(feature = "train")]
pub mod train;
pub mod terrain_cmd;
