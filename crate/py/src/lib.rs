//! The native half of the Python package `sttw` (imported as `sttw._sttw`;
//! the Gymnasium classes around it are Python, in `python/sttw/`).
//!
//! It only binds: the environment, terrains and the ONNX actor are
//! sttw-core's, the same code as `sttw run` and the playground, so a seed
//! gives the same episode in all three. What is here is what Python needs
//! on top: conversion to NumPy, errors as Python exceptions (never a panic
//! across the boundary), a vector env that steps in Rust threads with the
//! GIL released ([`vector`]), the core's evaluation for `sttw.evaluate`
//! and `sttw.eval_suite` ([`eval`]), a software top-down view
//! ([`top_view`]), a native stepping loop for the benchmark ([`bench`]) and
//! sttw-nn's learners, for checking and timing them against PyTorch
//! ([`learner`]), and sttw-train's trainer, the session `sttw train` runs
//! ([`train`]).

use pyo3::prelude::*;

mod bench;
mod env;
mod errors;
mod eval;
mod info;
mod learner;
mod policy;
mod terrain;
mod top_view;
mod train;
mod vector;

#[pymodule]
fn _sttw(m: &Bound<'_, PyModule>) -> PyResult<()> {
    use sttw_core::env::observation::{GRID_COLS, GRID_ROWS};
    use sttw_core::env::{EnvParams, S_B_NAMES};
    errors::register(m)?;
    m.add_class::<terrain::PyTerrain>()?;
    m.add_class::<env::PyEnv>()?;
    m.add_class::<vector::PyVectorEnv>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_function(wrap_pyfunction!(bench::native_steps, m)?)?;
    m.add_function(wrap_pyfunction!(vector::max_concurrent_steps, m)?)?;
    m.add_function(wrap_pyfunction!(learner::reference_updates, m)?)?;
    m.add_function(wrap_pyfunction!(learner::native_update_ms, m)?)?;
    m.add("LEARNERS", learner::ALGOS.to_vec())?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::episodes_done, m)?)?;
    m.add_function(wrap_pyfunction!(train::plan_study, m)?)?;
    m.add("STUDY_NAMES", sttw_train::study_plan::STUDY_NAMES.to_vec())?;
    m.add("MAX_EPISODES", sttw_train::session::MAX_EPISODES)?;
    m.add("MAX_THREADS", sttw_train::session::MAX_THREADS)?;
    m.add_function(wrap_pyfunction!(eval::evaluate_terrains, m)?)?;
    m.add_function(wrap_pyfunction!(eval::suite_runway_files, m)?)?;
    m.add_function(wrap_pyfunction!(eval::evaluate_suite_texts, m)?)?;
    m.add("GRID_ROWS", GRID_ROWS)?;
    m.add("GRID_COLS", GRID_COLS)?;
    m.add("STATE_NAMES", S_B_NAMES.to_vec())?;
    m.add("MAX_STEER_TORQUE_NM", EnvParams::default().max_steer_torque_nm)?;
    m.add("BUILTIN_TERRAINS", sttw_core::terrain::BUILTIN_NAMES.to_vec())?;
    m.add("REWARDS", sttw_core::env::RewardKind::ALL.map(|r| r.as_str()).to_vec())?;
    m.add("CONTROLLERS", sttw_core::controllers::CONTROLLERS.map(|c| c.name).to_vec())?;
    m.add("SUITE_INDEX_FILE", sttw_core::eval::INDEX_FILE)?;
    m.add("MAX_SUITE_INDEX_BYTES", sttw_core::eval::MAX_INDEX_BYTES)?;
    m.add("MAX_RUNWAY_BYTES", sttw_core::eval::MAX_RUNWAY_BYTES)?;
    m.add("SCENARIOS", sttw_core::env::Scenario::ALL.map(|s| s.as_str()).to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
