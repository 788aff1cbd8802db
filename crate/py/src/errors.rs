//! Python exceptions for every way the core refuses input, each naming
//! the problem (the core's messages name the field and the rule), and the
//! one mapping from each error type of the core and the trainer to them.
//!
//! They subclass `ValueError` (bad input) or `RuntimeError` (misuse of an
//! episode), so code that catches the builtin kinds keeps working.

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sttw_core::controllers::ControllerError;
use sttw_core::env::EnvError;
use sttw_core::eval::EvalError;
use sttw_train::TrainError;

create_exception!(
    sttw,
    TerrainError,
    PyValueError,
    "A terrain that fails to load or validate; the message names the field and the rule."
);
create_exception!(
    sttw,
    ActionError,
    PyValueError,
    "An action that is not a finite steering torque, or of the wrong shape."
);
create_exception!(
    sttw,
    EnvConfigError,
    PyValueError,
    "An unknown reward or scenario name, or a bad environment parameter."
);
create_exception!(
    sttw,
    SuiteError,
    PyValueError,
    "A benchmark split whose index or runway files are malformed; the message names the file and the field."
);
create_exception!(
    sttw,
    TrainConfigError,
    PyValueError,
    "A training recipe or request that cannot run: an unknown or invalid key (named `section.key`), a terrain that cannot be read, a resume that would change a key the run keeps."
);
create_exception!(
    sttw,
    RunError,
    PyRuntimeError,
    "A run folder that cannot be started or resumed (one already there, another checkpoint format), or training that cannot go on (a non-finite update)."
);
create_exception!(sttw, EpisodeOverError, PyRuntimeError, "A step after the episode ended: call reset first.");
create_exception!(
    sttw,
    PolicyError,
    PyValueError,
    "An ONNX file that is not an actor the project accepts (input names, shapes, ops)."
);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TerrainError", py.get_type::<TerrainError>())?;
    m.add("ActionError", py.get_type::<ActionError>())?;
    m.add("EnvConfigError", py.get_type::<EnvConfigError>())?;
    m.add("EpisodeOverError", py.get_type::<EpisodeOverError>())?;
    m.add("PolicyError", py.get_type::<PolicyError>())?;
    m.add("SuiteError", py.get_type::<SuiteError>())?;
    m.add("TrainConfigError", py.get_type::<TrainConfigError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    Ok(())
}

/// The Python exception for an environment error.
pub fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::BadAction { .. } => ActionError::new_err(e.to_string()),
        EnvError::EpisodeOver(_) => EpisodeOverError::new_err(e.to_string()),
        EnvError::StartOffRunway { .. } => TerrainError::new_err(e.to_string()),
        EnvError::BadParam { .. } | EnvError::Model(_) => EnvConfigError::new_err(e.to_string()),
    }
}

/// The Python exception for an evaluation error.
pub fn eval_error(e: EvalError) -> PyErr {
    let message = e.to_string();
    match e {
        EvalError::NoRuns | EvalError::SeedsOverflow { .. } => PyValueError::new_err(message),
        EvalError::Controller { error: ControllerError::Unknown { .. }, .. } => EnvConfigError::new_err(message),
        EvalError::Controller { .. } => PolicyError::new_err(message),
        // The runway is too large for the planner: what was asked cannot run.
        EvalError::PlannerBudget { .. } => EnvConfigError::new_err(message),
        EvalError::Env { error, .. } => env_error(error),
        EvalError::Panicked => PyRuntimeError::new_err(message),
    }
}

/// The Python exception for a training error: bad input is a
/// `TrainConfigError` (a `ValueError`), a run folder or training that
/// cannot go on a `RunError` (a `RuntimeError`), I/O an `OSError`.
pub fn train_error(e: TrainError) -> PyErr {
    let text = e.to_string();
    match e {
        TrainError::Config(_)
        | TrainError::Resume { .. }
        | TrainError::TerrainChanged { .. }
        | TrainError::Terrain { .. }
        | TrainError::NoRecipe
        | TrainError::Threads { .. }
        | TrainError::Split { .. }
        | TrainError::Teacher { .. }
        | TrainError::Critics(_)
        | TrainError::Study(_) => TrainConfigError::new_err(text),
        TrainError::Io(_) => PyOSError::new_err(text),
        TrainError::Format { .. }
        | TrainError::RunExists { .. }
        | TrainError::Env(_)
        | TrainError::Checkpoint(_)
        | TrainError::Backend(_)
        | TrainError::NonFinite { .. }
        | TrainError::NoRunDir
        | TrainError::Json { .. } => RunError::new_err(text),
    }
}
