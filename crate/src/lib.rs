//! sttw: a single-track two-wheeled robot crossing narrow elevated terrain.
//!
//! Rooms: [`dynamics`] (the bike), [`terrain`] (runways, obstacles, sensor),
//! and, as they land, `env`, `control`, `planning`, `train`, `render`, `wasm`.
//! The core (dynamics, terrain, env, control) does no I/O and uses no
//! platform code, so native, WASM and tests run the same path.

pub mod dynamics;
pub mod terrain;
pub mod env;
pub mod control;
pub mod render;
pub mod wasm;
pub mod planning;
#[cfg(feature = "cli")]
pub mod plot;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "train")]
pub mod train;
