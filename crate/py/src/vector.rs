//! `sttw._sttw.CoreVectorEnv`: N environments stepped in one call, in
//! Rust threads with the GIL released, writing into NumPy arrays the
//! caller allocated once.
//!
//! Autoreset is Gymnasium's default (`AutoresetMode.NEXT_STEP`): the step
//! after an env's episode ended resets that env (its action is ignored)
//! and returns its first observation with reward 0 and neither flag set.
//! The reset seeds come from the caller (`seeds`, read only for those
//! envs), so the Python side draws them exactly as
//! `gymnasium.vector.SyncVectorEnv` of single envs would, and the two give
//! the same numbers (tested).

use crate::env::make_env;
use crate::errors::{env_error, ActionError, EnvConfigError};
use crate::terrain::PyTerrain;
use numpy::{PyReadonlyArray1, PyReadwriteArray1, PyReadwriteArray2, PyReadwriteArray3};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::{Env, EnvError, Observation, StepInfo, S_B_LEN};

/// How many vector-env steps are running now, in any thread, and the most
/// seen at once since the last [`max_concurrent_steps`]: with the GIL
/// released, steps called from two Python threads overlap (the test of
/// that is this counter reaching 2; holding the GIL it could not pass 1).
static STEPS_RUNNING: AtomicUsize = AtomicUsize::new(0);
static STEPS_RUNNING_MAX: AtomicUsize = AtomicUsize::new(0);

/// The most vector-env steps that ran at the same time since the last call
/// (then reset to 0).
#[pyfunction]
pub fn max_concurrent_steps() -> usize {
    STEPS_RUNNING_MAX.swap(0, Ordering::SeqCst)
}

/// Per-env scalar outputs, written into `info_out` in this column order.
pub const INFO_COLUMNS: [&str; 6] = ["distance_m", "max_distance_m", "t_s", "x_m", "y_m", "heading_rad"];

struct Slot {
    env: Env,
    /// Its episode ended on the last step: the next step resets it.
    needs_reset: bool,
    /// This step's results, written back under the GIL.
    reward: f64,
    terminated: bool,
    truncated: bool,
    ended: Option<&'static str>,
    info: [f64; INFO_COLUMNS.len()],
    error: Option<EnvError>,
}

impl Slot {
    fn write(&mut self, obs: &Observation, info: &StepInfo, grid: &mut [f32], state: &mut [f32]) {
        grid.copy_from_slice(&obs.grid[..]);
        state.copy_from_slice(&obs.s_b);
        self.info = [
            info.distance_m,
            info.max_distance_m,
            info.t_s,
            info.rear_contact_m.x,
            info.rear_contact_m.y,
            info.heading_rad,
        ];
    }

    fn reset(&mut self, seed: u64, grid: &mut [f32], state: &mut [f32]) {
        let (obs, info) = self.env.reset(seed);
        self.write(&obs, &info, grid, state);
        (self.reward, self.terminated, self.truncated, self.ended, self.needs_reset) = (0.0, false, false, None, false);
    }

    fn step(&mut self, action_nm: f64, seed: u64, grid: &mut [f32], state: &mut [f32]) {
        self.error = None;
        if self.needs_reset {
            self.reset(seed, grid, state);
            return;
        }
        match self.env.step(action_nm) {
            Ok(s) => {
                self.write(&s.obs, &s.info, grid, state);
                (self.reward, self.terminated, self.truncated) = (s.reward, s.terminated, s.truncated);
                self.ended = s.info.termination.map(|t| t.as_str());
                self.needs_reset = s.terminated || s.truncated;
            }
            Err(e) => self.error = Some(e),
        }
    }
}

#[pyclass(name = "CoreVectorEnv", module = "sttw._sttw")]
pub struct PyVectorEnv {
    slots: Vec<Slot>,
    /// `None`: step on the calling thread (one thread asked for).
    pool: Option<rayon::ThreadPool>,
}

/// The mutable slice of an array the caller passed, with its expected length.
fn slice_of<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    name: &str,
    a: &'a mut PyReadwriteArray<'_, T, D>,
    len: usize,
) -> PyResult<&'a mut [T]> {
    let s = a.as_slice_mut().map_err(|_| EnvConfigError::new_err(format!("`{name}` must be a C-contiguous array")))?;
    if s.len() != len {
        return Err(EnvConfigError::new_err(format!("`{name}` has {} elements; it must have {len}", s.len())));
    }
    Ok(s)
}

use numpy::PyReadwriteArray;

#[pymethods]
impl PyVectorEnv {
    /// One env per terrain; `num_threads` worker threads (default: one per
    /// core, at most one per env).
    #[new]
    #[pyo3(signature = (terrains, reward = "r0", scenario = "none", num_threads = None))]
    fn new(
        terrains: Vec<PyRef<'_, PyTerrain>>,
        reward: &str,
        scenario: &str,
        num_threads: Option<usize>,
    ) -> PyResult<Self> {
        if terrains.is_empty() {
            return Err(EnvConfigError::new_err("`terrains` is empty; a vector env needs at least one env"));
        }
        let mut slots = Vec::with_capacity(terrains.len());
        for t in &terrains {
            let env = make_env(t, reward, scenario)?;
            slots.push(Slot {
                env,
                needs_reset: false,
                reward: 0.0,
                terminated: false,
                truncated: false,
                ended: None,
                info: [0.0; INFO_COLUMNS.len()],
                error: None,
            });
        }
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        let threads = num_threads.unwrap_or(cores).min(slots.len());
        if threads == 0 {
            return Err(EnvConfigError::new_err("`num_threads` is 0; it must be at least 1"));
        }
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| EnvConfigError::new_err(format!("starting {threads} threads failed: {e}")))?,
            )
        } else {
            None
        };
        Ok(Self { slots, pool })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.slots.len()
    }

    #[getter]
    fn num_threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    #[getter]
    fn info_columns(&self) -> Vec<&'static str> {
        INFO_COLUMNS.to_vec()
    }

    /// Resets every env (or those where `mask` is true) with its seed
    /// (`seeds[i]`), writing the first observations into `grid_out`
    /// (N, 41, 41), `state_out` (N, 10) and `info_out` (N,
    /// len(info_columns)); the other envs' rows are left as they are.
    #[pyo3(signature = (seeds, grid_out, state_out, info_out, mask = None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seeds: PyReadonlyArray1<'_, u64>,
        mut grid_out: PyReadwriteArray3<'_, f32>,
        mut state_out: PyReadwriteArray2<'_, f32>,
        mut info_out: PyReadwriteArray2<'_, f64>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
    ) -> PyResult<()> {
        let n = self.slots.len();
        let seeds = seeds.as_slice().map_err(|_| EnvConfigError::new_err("`seeds` must be a C-contiguous array"))?;
        if seeds.len() != n {
            return Err(EnvConfigError::new_err(format!(
                "`seeds` has {} entries; the vector env has {n} envs",
                seeds.len()
            )));
        }
        let mask = match &mask {
            Some(m) => {
                Some(m.as_slice().map_err(|_| EnvConfigError::new_err("`reset_mask` must be a C-contiguous array"))?)
            }
            None => None,
        };
        if let Some(m) = mask.filter(|m| m.len() != n) {
            return Err(EnvConfigError::new_err(format!(
                "`reset_mask` has {} entries; the vector env has {n} envs",
                m.len()
            )));
        }
        let grid = slice_of("grid_out", &mut grid_out, n * GRID_LEN)?;
        let state = slice_of("state_out", &mut state_out, n * S_B_LEN)?;
        let (slots, pool) = (&mut self.slots, self.pool.as_ref());
        py.detach(|| {
            for_each_slot(pool, slots, grid, state, |i, slot, g, s| {
                if mask.is_none_or(|m| m[i]) {
                    slot.reset(seeds[i], g, s)
                }
            })
        });
        write_info(&self.slots, &mut info_out)
    }

    /// Steps every env: `actions` (N,) N m; an env whose episode ended on
    /// the previous step is reset with `seeds[i]` instead. Writes the
    /// observations, `reward_out`, `terminated_out`, `truncated_out` (N,)
    /// and `info_out`; returns [(i, termination)] for the envs that ended.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray1<'_, f64>,
        seeds: PyReadonlyArray1<'_, u64>,
        mut grid_out: PyReadwriteArray3<'_, f32>,
        mut state_out: PyReadwriteArray2<'_, f32>,
        mut reward_out: PyReadwriteArray1<'_, f64>,
        mut terminated_out: PyReadwriteArray1<'_, bool>,
        mut truncated_out: PyReadwriteArray1<'_, bool>,
        mut info_out: PyReadwriteArray2<'_, f64>,
    ) -> PyResult<Vec<(usize, &'static str)>> {
        let n = self.slots.len();
        let actions = actions.as_slice().map_err(|_| ActionError::new_err("`actions` must be a C-contiguous array"))?;
        let seeds = seeds.as_slice().map_err(|_| EnvConfigError::new_err("`seeds` must be a C-contiguous array"))?;
        if actions.len() != n || seeds.len() != n {
            return Err(ActionError::new_err(format!(
                "`actions` has {} and `seeds` {} entries; the vector env has {n} envs",
                actions.len(),
                seeds.len()
            )));
        }
        // Checked before anything moves, so a bad action changes no env.
        if let Some((i, a)) = actions.iter().enumerate().find(|(i, a)| !a.is_finite() && !self.slots[*i].needs_reset) {
            return Err(ActionError::new_err(format!("actions[{i}] = {a} is not a finite steering torque (N m)")));
        }
        let grid = slice_of("grid_out", &mut grid_out, n * GRID_LEN)?;
        let state = slice_of("state_out", &mut state_out, n * S_B_LEN)?;
        let (slots, pool) = (&mut self.slots, self.pool.as_ref());
        py.detach(|| {
            let now = STEPS_RUNNING.fetch_add(1, Ordering::SeqCst) + 1;
            STEPS_RUNNING_MAX.fetch_max(now, Ordering::SeqCst);
            for_each_slot(pool, slots, grid, state, |i, slot, g, s| slot.step(actions[i], seeds[i], g, s));
            STEPS_RUNNING.fetch_sub(1, Ordering::SeqCst);
        });
        if let Some((i, e)) = self.slots.iter_mut().enumerate().find_map(|(i, s)| s.error.take().map(|e| (i, e))) {
            let err = env_error(e);
            let msg = format!("env {i}: {}", err.value(py));
            return Err(match err.is_instance_of::<crate::errors::EpisodeOverError>(py) {
                true => crate::errors::EpisodeOverError::new_err(msg),
                false => ActionError::new_err(msg),
            });
        }
        let reward = slice_of("reward_out", &mut reward_out, n)?;
        let terminated = slice_of("terminated_out", &mut terminated_out, n)?;
        let truncated = slice_of("truncated_out", &mut truncated_out, n)?;
        let mut ended = Vec::new();
        for (i, slot) in self.slots.iter().enumerate() {
            (reward[i], terminated[i], truncated[i]) = (slot.reward, slot.terminated, slot.truncated);
            if let Some(end) = slot.ended {
                ended.push((i, end));
            }
        }
        write_info(&self.slots, &mut info_out)?;
        Ok(ended)
    }
}

/// Runs `f(i, slot, its grid rows, its state row)` for every env: on the
/// pool's threads, or in order on this thread when there is no pool.
fn for_each_slot(
    pool: Option<&rayon::ThreadPool>,
    slots: &mut [Slot],
    grid: &mut [f32],
    state: &mut [f32],
    f: impl Fn(usize, &mut Slot, &mut [f32], &mut [f32]) + Send + Sync,
) {
    match pool {
        Some(p) => p.install(|| {
            slots
                .par_iter_mut()
                .zip(grid.par_chunks_exact_mut(GRID_LEN))
                .zip(state.par_chunks_exact_mut(S_B_LEN))
                .enumerate()
                .for_each(|(i, ((slot, g), s))| f(i, slot, g, s))
        }),
        None => {
            for (i, ((slot, g), s)) in
                slots.iter_mut().zip(grid.chunks_exact_mut(GRID_LEN)).zip(state.chunks_exact_mut(S_B_LEN)).enumerate()
            {
                f(i, slot, g, s);
            }
        }
    }
}

fn write_info(slots: &[Slot], info_out: &mut PyReadwriteArray2<'_, f64>) -> PyResult<()> {
    let info = slice_of("info_out", info_out, slots.len() * INFO_COLUMNS.len())?;
    for (row, slot) in info.chunks_exact_mut(INFO_COLUMNS.len()).zip(slots) {
        row.copy_from_slice(&slot.info);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::env::{EnvParams, Scenario};
    use sttw_core::terrain::builtin;

    fn slot() -> Slot {
        let env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::None).unwrap();
        Slot {
            env,
            needs_reset: false,
            reward: 0.0,
            terminated: false,
            truncated: false,
            ended: None,
            info: [0.0; INFO_COLUMNS.len()],
            error: None,
        }
    }

    #[test]
    fn the_step_after_an_end_resets_and_ignores_its_action() {
        let (mut s, mut grid, mut state) = (slot(), vec![0.0; GRID_LEN], vec![0.0; S_B_LEN]);
        s.reset(0, &mut grid, &mut state);
        let mut steps = 0;
        while !s.needs_reset {
            s.step(0.0, 0, &mut grid, &mut state);
            steps += 1;
            assert!(s.error.is_none() && steps < 1000);
        }
        // Straight ahead on the training terrain falls off at its first offset.
        assert_eq!((s.terminated, s.truncated, s.ended), (true, false, Some("fell_off")));
        // NaN would be refused by Env::step: here it is ignored, the env resets.
        s.step(f64::NAN, 7, &mut grid, &mut state);
        assert!(s.error.is_none() && !s.needs_reset && !s.terminated && s.reward == 0.0);
        assert_eq!(s.info[2], 0.0, "t_s after the reset");
        assert_eq!(state[1], (25.0_f64 / 3.6) as f32, "the first observation's speed");
    }

    #[test]
    fn a_step_after_the_end_without_the_flag_is_an_error_not_a_panic() {
        let (mut s, mut grid, mut state) = (slot(), vec![0.0; GRID_LEN], vec![0.0; S_B_LEN]);
        while !s.needs_reset {
            s.step(0.0, 0, &mut grid, &mut state);
        }
        s.needs_reset = false;
        s.step(0.0, 0, &mut grid, &mut state);
        assert!(matches!(s.error, Some(EnvError::EpisodeOver(_))));
    }
}
