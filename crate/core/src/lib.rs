//! sttw-core: a single-track two-wheeled robot crossing narrow elevated
//! terrain, as the paper defines it (`docs/` has a page for each room).
//!
//! Rooms: [`dynamics`] (the Whipple–Carvallo bike, docs/bike-model.md),
//! [`terrain`] (runways, obstacles, the occluded sensor, the page's edits;
//! docs/terrain-format.md), [`env`] (reset/step, reward, ends, scenarios;
//! docs/environment.md), [`control`] (controllers, the ONNX actor) and
//! [`planning`] (the classical baselines; docs/baselines.md), and
//! [`controllers`], the one registry of controllers by name, and [`eval`],
//! the one evaluation path (runways × seeds, the benchmark suite, its
//! report; docs/benchmark.md).
//!
//! No I/O, no clocks, no platform code: native, WASM, Python and tests all
//! run the same path.

pub mod control;
pub mod controllers;
pub mod dynamics;
pub mod env;
pub mod eval;
pub mod planning;
pub mod terrain;
