//! The `sttw` command line: each subcommand in its own module, plots in
//! [`plot`]. Native only; the simulation is sttw-core's, training
//! sttw-train's (feature `train`).

pub mod app;
pub mod bench;
pub mod bike;
pub mod critics;
pub mod eigen;
pub mod ensemble;
pub mod eval;
pub mod export;
pub mod files;
pub mod plot;
pub mod plot_series;
pub mod plot_training;
pub mod run;
pub mod select;
pub mod study;
pub mod suite;
pub mod table2;
pub mod terrain_arg;
pub mod terrain_cmd;
pub mod train;
pub mod validate;

/// A fresh (removed, not created) scratch directory for one test, unique
/// to this process.
#[cfg(test)]
pub(crate) fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sttw-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}
