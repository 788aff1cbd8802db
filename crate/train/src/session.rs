//! One training session as `sttw train` runs it, for every front end: the
//! command line and `sttw.train` in Python call this, so a recipe and seed
//! give the same run folder (logs, checkpoints, snapshots) from either.
//!
//! [`Session::open`] is [`open_run`] with the terrain names read by
//! [`terrain_source`](crate::terrain_source); [`Session::run`] trains to the
//! config's `episodes`, telling the caller about every episode with the
//! progress line `sttw train` prints, and stops at an episode boundary
//! (with a checkpoint) when the caller says so: how Ctrl-C in Python ends a
//! run without losing its finished episodes.

use crate::setup::{open_run, RunRequest};
use crate::terrain_source::load_terrain;
use crate::{EpisodeRecord, EvalRecord, Learner, TrainError, TrainState, Trainer};
use std::ops::ControlFlow;
use std::time::Instant;

/// Most episodes a run may be given (`--episodes`, `episodes=`): a few
/// times the paper's ~3000 per arm beyond the generalist recipe's 6000, and
/// an `episodes.csv` (~100 bytes a row) well inside the 64 MiB the plot
/// commands read.
pub const MAX_EPISODES: u64 = 500_000;

/// Most threads one update may use: 2 runs TD3's two critics side by side
/// (the same result bit for bit; the other algorithms use 1).
pub const MAX_THREADS: usize = 2;

/// How often, in episodes, the progress line is due without an evaluation.
pub const PROGRESS_EVERY_EPISODES: u64 = 10;

/// What the caller sees after each episode.
#[derive(Debug)]
pub struct EpisodeEvent<'a> {
    pub record: &'a EpisodeRecord,
    /// The deterministic evaluation run after this episode, if one was due.
    pub eval: Option<&'a EvalRecord>,
    pub state: &'a TrainState,
    /// The short status (`sttw train`'s progress bar message).
    pub message: String,
    /// The full progress line, every [`PROGRESS_EVERY_EPISODES`] episodes
    /// and after each evaluation (what `sttw train` prints when stderr is
    /// not a terminal).
    pub line: Option<String>,
}

/// How a session ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SessionEnd {
    /// The config's `episodes` are done.
    Finished,
    /// The caller asked to stop; the run is checkpointed where it stopped
    /// and resumes from there.
    Stopped,
}

/// A run opened for training.
pub struct Session {
    trainer: Trainer<Box<dyn Learner>>,
}

impl Session {
    /// Opens the run `req` asks for (fresh or resumed, see [`open_run`]);
    /// `note` receives the set-up's lines (the resumed position, each start
    /// pool).
    pub fn open(req: &RunRequest, note: &mut dyn FnMut(&str)) -> Result<Self, TrainError> {
        if req.threads == 0 || req.threads > MAX_THREADS {
            return Err(TrainError::Threads { threads: req.threads, max: MAX_THREADS });
        }
        let loader = |name: &str| load_terrain(name).map_err(|e| e.to_string());
        Ok(Self { trainer: open_run(req, &loader, note)? })
    }

    /// The run's state as opened (or as trained so far).
    pub fn state(&self) -> &TrainState {
        &self.trainer.state
    }

    /// Trains to the config's `episodes`; `on_episode` sees each episode and
    /// says whether to go on.
    pub fn run(
        &mut self,
        on_episode: &mut dyn FnMut(&EpisodeEvent) -> ControlFlow<()>,
    ) -> Result<SessionEnd, TrainError> {
        let until = self.trainer.state.config.episodes;
        let mut progress = Progress::start(&self.trainer.state);
        let finished = self.trainer.run_while(until, &mut |record, eval, state| {
            let message = progress.message(record, eval, state);
            let line = (state.episodes.is_multiple_of(PROGRESS_EVERY_EPISODES) || eval.is_some())
                .then(|| progress.line(&message, state));
            on_episode(&EpisodeEvent { record, eval, state, message, line })
        })?;
        Ok(if finished { SessionEnd::Finished } else { SessionEnd::Stopped })
    }
}

/// The session's throughput and update shares: of this session only (a
/// resumed run's earlier sessions may have run on another machine).
struct Progress {
    t0: Instant,
    steps0: u64,
    wall0_s: f64,
    update0_s: f64,
    learner0_s: f64,
    last_eval: String,
}

impl Progress {
    fn start(st: &TrainState) -> Self {
        Self {
            t0: Instant::now(),
            steps0: st.total_steps,
            wall0_s: st.wall_time_s,
            update0_s: st.update_wall_s,
            learner0_s: st.learner_update_wall_s,
            last_eval: String::from("-"),
        }
    }

    fn message(&mut self, rec: &EpisodeRecord, eval: Option<&EvalRecord>, st: &TrainState) -> String {
        let sps = (st.total_steps - self.steps0) as f64 / self.t0.elapsed().as_secs_f64().max(1e-9);
        if let Some(e) = eval {
            self.last_eval = format!("{:.1} m {}", e.max_distance_m, e.termination.as_str());
        }
        format!(
            "{sps:.0} steps/s | avg30 return {:.1} | avg30 max dist {:.1} m | eval {} | noise {:.3} N m",
            st.avg_return(),
            st.avg_max_distance_m(),
            self.last_eval,
            rec.noise_std_nm
        )
    }

    fn line(&self, message: &str, st: &TrainState) -> String {
        let session_s = (st.wall_time_s - self.wall0_s).max(1e-9);
        format!(
            "ep {} | steps {} | updates {} | {:.0} s, {:.0}% in updates ({:.0}% in the learner's) | {message} | first pass {:?}",
            st.episodes,
            st.total_steps,
            st.updates,
            st.wall_time_s,
            100.0 * (st.update_wall_s - self.update0_s) / session_s,
            100.0 * (st.learner_update_wall_s - self.learner0_s) / session_s,
            st.first_pass_episode
        )
    }
}

/// The line a session ends with.
pub fn summary(st: &TrainState) -> String {
    format!(
        "done: {} episodes, {} steps, {} updates, {:.0} s; avg30 max distance {:.1} m; first full pass: {}",
        st.episodes,
        st.total_steps,
        st.updates,
        st.wall_time_s,
        st.avg_max_distance_m(),
        st.first_pass_episode.map(|e| format!("episode {e}")).unwrap_or_else(|| "not yet".into())
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_episode_recipe(dir: &std::path::Path, episodes: u64) -> RunRequest {
        std::fs::create_dir_all(dir).unwrap();
        let recipe = dir.join("r.toml");
        std::fs::write(
            &recipe,
            format!(
                "episodes = {episodes}\n[run]\nterrain = \"straight\"\n[learner]\nwarmup_steps = 40\nbatch_size = 16\n"
            ),
        )
        .unwrap();
        RunRequest { dir: dir.join("run"), config: Some(recipe), sets: Vec::new(), resume: false, threads: 1 }
    }

    #[test]
    fn a_stopped_session_checkpoints_where_it_stopped_and_resumes_to_the_same_state() {
        let base = crate::tests::scratch("session-stop");
        let straight = one_episode_recipe(&base.join("straight"), 3);
        let mut s = Session::open(&straight, &mut |_| {}).unwrap();
        assert_eq!(s.run(&mut |_| ControlFlow::Continue(())).unwrap(), SessionEnd::Finished);
        let whole = s.state().clone();

        let stopped = one_episode_recipe(&base.join("stopped"), 3);
        let mut s = Session::open(&stopped, &mut |_| {}).unwrap();
        let end =
            s.run(&mut |ev| if ev.state.episodes == 1 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) });
        assert_eq!(end.unwrap(), SessionEnd::Stopped);
        assert_eq!(crate::setup::episodes_done(&stopped.dir), 1, "the stop wrote a checkpoint at episode 1");
        let mut s = Session::open(&RunRequest { resume: true, ..stopped }, &mut |_| {}).unwrap();
        assert_eq!(s.run(&mut |_| ControlFlow::Continue(())).unwrap(), SessionEnd::Finished);
        let resumed = s.state().clone();
        let clockless = |st: &TrainState| TrainState {
            wall_time_s: 0.0,
            update_wall_s: 0.0,
            learner_update_wall_s: 0.0,
            first_pass_wall_time_s: None,
            ..st.clone()
        };
        assert_eq!(clockless(&resumed), clockless(&whole));
        let _ = std::fs::remove_dir_all(base);
    }

    #[test]
    fn a_thread_count_out_of_range_is_refused_by_name() {
        let base = crate::tests::scratch("session-threads");
        let req = RunRequest { threads: 3, ..one_episode_recipe(&base, 1) };
        let e = Session::open(&req, &mut |_| {}).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("threads is 3; it must be 1 to 2"), "{e}");
        let _ = std::fs::remove_dir_all(base);
    }
}
