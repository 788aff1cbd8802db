//! The `sttw` command line: each subcommand in its own file. Native only.

pub mod bench;
pub mod eigen;
pub mod validate;
pub mod run;
pub mod terrain_arg;
pub mod bike;
