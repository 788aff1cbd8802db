//! Why an evaluation or a suite could not be run or read.

use crate::controllers::ControllerError;
use crate::env::EnvError;
use crate::planning::PlanError;
use crate::terrain::TerrainError;

/// Why an evaluation could not run (an episode's own end is never an
/// error: it is a [`super::Run`]'s termination). The inner errors are
/// fields, not sources: each message already says all of it once.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Zero runs per runway were asked for.
    #[error("runs per runway must be at least 1, not 0")]
    NoRuns,
    /// The last seed would pass u64's largest.
    #[error("{runs} runs from seed {first}: the seeds would pass {} (u64's largest)", u64::MAX)]
    SeedsOverflow { first: u64, runs: u64 },
    /// The controller could not be built (unknown name, no actor, a bad
    /// actor): the registry's message, the one every caller shows.
    #[error("{controller} on runway {runway}: {error}")]
    Controller { controller: String, runway: usize, error: ControllerError },
    /// A planner refused the runway as larger than its budget
    /// ([`PlanError::TooLarge`]): a run on it would only follow the line
    /// ahead, and counting it as the planner's would say nothing of it.
    #[error("{controller} on runway {runway}: {error}")]
    PlannerBudget { controller: String, runway: usize, error: PlanError },
    /// The environment refused the runway or a step.
    #[error("runway {runway}: {error}")]
    Env { runway: usize, error: EnvError },
    /// An evaluation thread panicked (a bug, never an input).
    #[error("an evaluation thread panicked")]
    Panicked,
}

/// Why a suite's index or one of its runway files could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("{origin}: {message}")]
    Index { origin: String, message: String },
    #[error("{origin}: runway {index} (`{file}`): {message}")]
    Runway { origin: String, index: usize, file: String, message: String },
    #[error("{origin}: runway {index}: {error}")]
    Terrain { origin: String, index: usize, error: TerrainError },
}
