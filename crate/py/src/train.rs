//! The trainer for Python (`sttw.train`, `python -m sttw.study`): the same
//! session as `sttw train` ([`sttw_train::Session`]): one recipe and seed
//! give the same run folder from either, and a run started by one resumes
//! in the other.
//!
//! Training runs with the GIL released; after each episode the GIL is
//! taken back for a moment to run Python's signal handlers and the
//! caller's `on_episode`. A Ctrl-C (`KeyboardInterrupt`), or any exception
//! `on_episode` raises, stops the run at that episode boundary with a
//! checkpoint there and is then raised: only the episode in progress when
//! the key was pressed is lost, and `resume=True` continues exactly.
//!
//! [`plan_study`] is sttw-train's study plan ([`StudyPlan`]): the arms ×
//! seeds and their run folders that `sttw study` trains and `--report` reads.

use crate::errors::train_error;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::ops::ControlFlow;
use std::path::PathBuf;
use sttw_train::session::{summary, MAX_EPISODES};
use sttw_train::study_plan::StudyPlan;
use sttw_train::{EpisodeEvent, RunRequest, Session, SessionEnd, TrainState};

/// Writes a line to Python's `sys.stderr` (what a notebook shows; a write
/// that fails is no reason to stop training).
fn log_line(py: Python<'_>, line: &str) {
    if let Ok(stderr) = py.import("sys").and_then(|sys| sys.getattr("stderr")) {
        let _ = stderr.call_method1("write", (format!("{line}\n"),));
    }
}

/// What `on_episode` receives: the episode's row of `episodes.csv`, and the
/// evaluation's of `eval.csv` when one ran.
fn episode_dict<'py>(py: Python<'py>, ev: &EpisodeEvent) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let r = ev.record;
    d.set_item("episode", r.episode)?;
    d.set_item("return", r.episode_return)?;
    d.set_item("length", r.length)?;
    d.set_item("max_distance_m", r.max_distance_m)?;
    d.set_item("termination", r.termination.as_str())?;
    d.set_item("critic_loss", r.critic_loss)?;
    d.set_item("actor_loss", r.actor_loss)?;
    d.set_item("mean_q", r.mean_q)?;
    d.set_item("total_steps", r.total_steps)?;
    d.set_item("noise_std_nm", r.noise_std_nm)?;
    d.set_item("from_start", r.from_start)?;
    d.set_item("avg_return", ev.state.avg_return())?;
    d.set_item("avg_max_distance_m", ev.state.avg_max_distance_m())?;
    d.set_item("first_pass_episode", ev.state.first_pass_episode)?;
    d.set_item("message", &ev.message)?;
    let eval = match ev.eval {
        Some(e) => {
            let x = PyDict::new(py);
            x.set_item("episode", e.episode)?;
            x.set_item("return", e.episode_return)?;
            x.set_item("max_distance_m", e.max_distance_m)?;
            x.set_item("termination", e.termination.as_str())?;
            x.set_item("completed", e.completed)?;
            Some(x)
        }
        None => None,
    };
    d.set_item("eval", eval)?;
    Ok(d)
}

/// The run's state as `sttw.train` returns it.
fn state_dict<'py>(
    py: Python<'py>,
    st: &TrainState,
    finished: bool,
    out: &std::path::Path,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("out", out.display().to_string())?;
    d.set_item("finished", finished)?;
    d.set_item("episodes", st.episodes)?;
    d.set_item("budget_episodes", st.config.episodes)?;
    d.set_item("seed", st.config.run.seed)?;
    d.set_item("algo", st.config.run.algo.as_str())?;
    d.set_item("reward", st.config.run.reward.as_str())?;
    d.set_item("gamma", st.config.learner.gamma)?;
    d.set_item("terrain", &st.terrain)?;
    d.set_item("total_steps", st.total_steps)?;
    d.set_item("updates", st.updates)?;
    d.set_item("wall_time_s", st.wall_time_s)?;
    d.set_item("avg_return", st.avg_return())?;
    d.set_item("avg_max_distance_m", st.avg_max_distance_m())?;
    d.set_item("first_pass_episode", st.first_pass_episode)?;
    d.set_item("first_eval_pass_episode", st.first_eval_pass_episode)?;
    Ok(d)
}

/// Trains the run in `out` as `sttw train --config CONFIG --out OUT
/// [--set ...] [--seed S] [--episodes N] [--resume] [--threads T]` does;
/// see the module's doc for the GIL and Ctrl-C.
#[pyfunction]
#[pyo3(signature = (out, config=None, *, sets=Vec::new(), seed=None, episodes=None, resume=false, threads=1, on_episode=None, verbose=true))]
#[allow(clippy::too_many_arguments)]
pub fn train<'py>(
    py: Python<'py>,
    out: PathBuf,
    config: Option<PathBuf>,
    sets: Vec<String>,
    seed: Option<u64>,
    episodes: Option<u64>,
    resume: bool,
    threads: usize,
    on_episode: Option<Py<PyAny>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut sets = sets;
    if let Some(s) = seed {
        sets.push(format!("run.seed={s}"));
    }
    if let Some(n) = episodes {
        if !(1..=MAX_EPISODES).contains(&n) {
            return Err(PyValueError::new_err(format!("episodes is {n}; it must be 1 to {MAX_EPISODES}")));
        }
        sets.push(format!("episodes={n}"));
    }
    let req = RunRequest { dir: out.clone(), config, sets, resume, threads };
    let result = py.detach(move || -> Result<(TrainState, bool), PyErr> {
        let mut note = |line: &str| {
            if verbose {
                Python::attach(|py| log_line(py, line));
            }
        };
        let mut session = Session::open(&req, &mut note).map_err(train_error)?;
        let mut raised: Option<PyErr> = None;
        let end = session
            .run(&mut |ev| {
                Python::attach(|py| -> ControlFlow<()> {
                    let step = || -> PyResult<()> {
                        if let (true, Some(line)) = (verbose, &ev.line) {
                            log_line(py, line);
                        }
                        if let Some(cb) = &on_episode {
                            cb.call1(py, (episode_dict(py, ev)?,))?;
                        }
                        // Ctrl-C: Python's handler raises KeyboardInterrupt here.
                        py.check_signals()
                    };
                    match step() {
                        Ok(()) => ControlFlow::Continue(()),
                        Err(e) => {
                            raised = Some(e);
                            ControlFlow::Break(())
                        }
                    }
                })
            })
            .map_err(train_error)?;
        if let Some(e) = raised {
            if verbose {
                let st = session.state();
                Python::attach(|py| {
                    log_line(py, &format!("stopped at episode {} with a checkpoint (resume=True goes on)", st.episodes))
                });
            }
            return Err(e);
        }
        if verbose {
            Python::attach(|py| log_line(py, &summary(session.state())));
        }
        Ok((session.state().clone(), end == SessionEnd::Finished))
    });
    let (state, finished) = result?;
    state_dict(py, &state, finished, &out)
}

/// Episodes finished by the run in `out` as of its checkpoint (0: none yet,
/// or none this build reads).
#[pyfunction]
pub fn episodes_done(out: PathBuf) -> u64 {
    sttw_train::setup::episodes_done(&out)
}

/// The study `name` planned as `sttw study` plans it: its arms (from
/// `arms`, default `experiments/study-NAME`), every arm × seed as
/// `{"arm", "config", "seed", "dir"}` (seed-major), the `sets` each run
/// gets (the caller's, then `episodes=N`), and the study record written
/// into `out` when `write_record` (what `sttw study --report` reads).
#[pyfunction]
#[pyo3(signature = (name, out, *, episodes, seeds, sets=Vec::new(), arms=None, write_record=false))]
#[allow(clippy::too_many_arguments)] // the Python keywords, one each
pub fn plan_study<'py>(
    py: Python<'py>,
    name: &str,
    out: PathBuf,
    episodes: u64,
    seeds: u64,
    sets: Vec<String>,
    arms: Option<PathBuf>,
    write_record: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let plan = StudyPlan::new(name, arms.as_deref(), episodes, seeds, &sets, &out).map_err(train_error)?;
    let record = if write_record { Some(plan.write_record().map_err(train_error)?) } else { None };
    let d = PyDict::new(py);
    d.set_item("name", &plan.name)?;
    d.set_item("episodes", plan.episodes)?;
    d.set_item("seeds", plan.seeds)?;
    d.set_item("sets", &plan.sets)?;
    d.set_item("arms", plan.arms.iter().map(|a| a.name.clone()).collect::<Vec<_>>())?;
    d.set_item("record", record.map(|p| p.display().to_string()))?;
    let trials = plan
        .trials()
        .into_iter()
        .map(|t| {
            let x = PyDict::new(py);
            x.set_item("arm", t.arm)?;
            x.set_item("config", t.config.display().to_string())?;
            x.set_item("seed", t.seed)?;
            x.set_item("dir", t.dir.display().to_string())?;
            Ok(x)
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("trials", trials)?;
    Ok(d)
}
