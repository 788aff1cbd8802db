//! Evaluation: a controller driven on runways × seeds under a scenario,
//! and the frozen benchmark suite (`suites/`) read from its index, with
//! pass rates, Wilson intervals and the summary by difficulty and by the
//! feature that ended failed runs.
//!
//! The one evaluation path: `sttw eval` (with and without `--suite`),
//! `sttw suite build`, `sttw select`, the page's worker and the Python
//! package (`sttw.evaluate`, `sttw.eval_suite`) all call [`evaluate`] or
//! [`evaluate_runway`], so a runway and a seed give the same run in every
//! one. No I/O here: a suite's index and runway files come in as text, read
//! by the caller with its own bounded reader.
//!
//! # Semantics
//! - The controller is built through the registry
//!   ([`crate::controllers::build_controller`]) once per runway, from the
//!   environment's start, and reset before each run. A controller whose
//!   build itself draws from the run's seed (RRT*, see
//!   [`build_draws_from_seed`]) is built again for every seed, as
//!   `sttw run --seed S` builds it. Every controller's reset forgets all
//!   it learnt in a run, so this gives the same runs as building afresh
//!   for every seed (a test pins it), without planning or loading an actor
//!   once per seed.
//! - A run's end point ([`Run::end_x_m`], [`Run::end_y_m`]) is the front
//!   wheel's contact: the failure feature is looked up around it (the
//!   front wheel meets a feature first), and the rear contact's x is
//!   already [`Run::distance_m`], the paper's `d`.

mod error;
mod runs;
mod suite_index;
mod suite_report;
mod summary;
mod terrain_report;
mod wilson;

pub use error::{EvalError, SuiteError};
pub use runs::{
    build_draws_from_seed, evaluate, evaluate_runway, Driver, Evaluation, NoObserver, Run, RunObserver, Seeds,
};
pub use suite_index::{
    parse_index, parse_runway, RunwaySource, Suite, SuiteIndex, SuiteRunway, BASELINES, INDEX_FILE, MAX_INDEX_BYTES,
    MAX_RUNWAYS, MAX_RUNWAY_BYTES, PLANNERS, SUITE_FORMAT_VERSION,
};
pub use suite_report::{evaluate_suite, SuiteReport, SuiteRun};
pub use summary::{summarise, GroupReport};
pub use terrain_report::{TerrainReport, TerrainRun};
pub use wilson::{wilson_95, Rate};
