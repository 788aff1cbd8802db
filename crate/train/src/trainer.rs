//! The training loop of §3.5, steps 1–7, around any [`Learner`]:
//! act with decaying Gaussian noise, step the environment, store the
//! transition, update from random mini-batches; log every episode,
//! evaluate deterministically every few episodes, checkpoint atomically.
//!
//! All randomness after the networks' initialisation (warm-up actions,
//! exploration noise, mini-batch indices, target smoothing noise, episode
//! seeds) comes from one ChaCha8 stream whose position is checkpointed, so
//! a resumed run continues with exactly the numbers it would have drawn.
//!
//! A trainer has a run directory ([`Trainer::new`], [`Trainer::resume`]:
//! `sttw train`, with its logs and checkpoints) or none
//! ([`Trainer::in_memory`]: the playground's fine-tuning in WebAssembly,
//! which has no file system); the episodes, updates and evaluations are
//! the same code either way.

use super::backend::{ExploreDraw, Learner, UpdateStats};
use super::checkpoint::{self, REPLAY_BIN, STATE_FORMAT_VERSION};
use super::clock::Stopwatch;
use super::net_spec::NetSpec;
use super::replay_buffer::{Batch, ReplayBuffer, Transition};
use super::run_log::RunLog;
use super::train_config::TrainConfig;
use super::TrainError;
use rand::distr::weighted::WeightedIndex;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::io::{BufReader, BufWriter, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use sttw_core::control::{Controller, LaneKeeper};
use sttw_core::dynamics::{idx, BikeState};
use sttw_core::env::{Env, Episode, Termination};

/// Seed of every deterministic evaluation episode (no scenario noise is
/// used in training, so it only fixes the episode's identity).
const EVAL_SEED: u64 = 0;

/// Where a run keeps its actor snapshots (`schedule.actor_snapshot_every_episodes`).
pub const ACTORS_DIR: &str = "actors";

/// The file name of the actor snapshot taken after `episodes` episodes.
pub fn snapshot_name(episodes: u64) -> String {
    format!("actor-{episodes:06}.onnx")
}

/// What a snapshot's JSON records: the run's counters when it was taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SnapshotMeta {
    pub episodes: u64,
    pub total_steps: u64,
    pub updates: u64,
    pub wall_time_s: f64,
}

/// A ChaCha8 stream's exact position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RngState {
    pub seed: Vec<u8>,
    pub stream: u64,
    /// u128 as a decimal string (JSON numbers are not that wide).
    pub word_pos: String,
}

impl RngState {
    pub fn of(rng: &ChaCha8Rng) -> Self {
        Self { seed: rng.get_seed().to_vec(), stream: rng.get_stream(), word_pos: rng.get_word_pos().to_string() }
    }

    pub fn restore(&self) -> Result<ChaCha8Rng, TrainError> {
        let seed: [u8; 32] =
            self.seed.as_slice().try_into().map_err(|_| TrainError::Checkpoint("rng seed is not 32 bytes".into()))?;
        let pos: u128 =
            self.word_pos.parse().map_err(|_| TrainError::Checkpoint("rng word position is not a number".into()))?;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(pos);
        Ok(rng)
    }
}

/// Everything about a run that is not a tensor or the replay buffer
/// (`state.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// [`STATE_FORMAT_VERSION`] when written; a checkpoint of another is
    /// refused ([`checkpoint::read_state`]).
    pub format_version: u64,
    /// The recipe the run goes on with: its fixed part is the run's for
    /// life, the rest is the last start's or resume's.
    pub config: TrainConfig,
    pub net: NetSpec,
    /// The main terrain's name (what `run.terrain` read as at the start).
    pub terrain: String,
    /// Training episodes finished.
    pub episodes: u64,
    pub total_steps: u64,
    /// Critic updates done.
    pub updates: u64,
    /// Fractional updates owed (for `updates_per_step` < 1).
    pub update_credit: f64,
    /// Wall time spent in training so far, over all resumed sessions, s.
    pub wall_time_s: f64,
    /// Of it, in gradient updates (drawing the mini-batch included), s:
    /// the share the loop spends in learning (`sttw train`'s progress line).
    pub update_wall_s: f64,
    /// Of that, inside the learner's update alone (the mini-batch drawn), s.
    pub learner_update_wall_s: f64,
    /// First training episode that reached the finish line.
    pub first_pass_episode: Option<u64>,
    pub first_pass_wall_time_s: Option<f64>,
    /// First deterministic evaluation that reached the finish line (the
    /// training episode count when it ran).
    pub first_eval_pass_episode: Option<u64>,
    pub recent_returns: VecDeque<f64>,
    pub recent_max_distance_m: VecDeque<f64>,
    pub rng: RngState,
}

impl TrainState {
    /// A fresh run of `config` on the main terrain named `terrain`, its
    /// random stream seeded from `run.seed`.
    pub fn new(config: TrainConfig, net: NetSpec, terrain: &str) -> Self {
        let rng = RngState::of(&ChaCha8Rng::seed_from_u64(config.run.seed));
        Self {
            format_version: STATE_FORMAT_VERSION,
            config,
            net,
            terrain: terrain.into(),
            episodes: 0,
            total_steps: 0,
            updates: 0,
            update_credit: 0.0,
            wall_time_s: 0.0,
            update_wall_s: 0.0,
            learner_update_wall_s: 0.0,
            first_pass_episode: None,
            first_pass_wall_time_s: None,
            first_eval_pass_episode: None,
            recent_returns: VecDeque::new(),
            recent_max_distance_m: VecDeque::new(),
            rng,
        }
    }

    /// Mean return of the last `average_window` episodes.
    pub fn avg_return(&self) -> f64 {
        mean(&self.recent_returns)
    }

    /// Mean max distance of the last `average_window` episodes, m.
    pub fn avg_max_distance_m(&self) -> f64 {
        mean(&self.recent_max_distance_m)
    }
}

fn mean(v: &VecDeque<f64>) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// One training episode, as logged.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRecord {
    pub episode: u64,
    pub episode_return: f64,
    pub length: u64,
    pub max_distance_m: f64,
    pub termination: Termination,
    /// Means over the episode's updates (none before learning starts).
    pub critic_loss: Option<f32>,
    pub actor_loss: Option<f32>,
    pub mean_q: Option<f32>,
    pub wall_time_s: f64,
    pub total_steps: u64,
    /// Exploration std at the episode's start, N m.
    pub noise_std_nm: f64,
    /// Which terrain: 0 the main one, i ≥ 1 generated terrain i − 1.
    pub arena: usize,
    /// x of the rear contact at the start, m (the terrain's start unless an
    /// exploring start was drawn).
    pub start_x_m: f64,
    /// Started at the main terrain's start pose: the episodes that count
    /// as passes and enter the moving averages.
    pub from_start: bool,
    /// Driven by the arena's demonstrator, not the actor
    /// (`schedule.demo_episode_prob`).
    pub demo: bool,
}

/// One deterministic evaluation episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalRecord {
    pub episode: u64,
    pub total_steps: u64,
    pub episode_return: f64,
    pub length: u64,
    pub max_distance_m: f64,
    pub termination: Termination,
    pub completed: bool,
    pub wall_time_s: f64,
}

/// Running means of the update statistics within an episode.
#[derive(Default)]
struct StatSums {
    critic: (f64, u32),
    actor: (f64, u32),
    q: (f64, u32),
}

impl StatSums {
    fn add(&mut self, s: &UpdateStats) {
        self.critic = (self.critic.0 + s.critic_loss as f64, self.critic.1 + 1);
        self.q = (self.q.0 + s.mean_q as f64, self.q.1 + 1);
        if let Some(a) = s.actor_loss {
            self.actor = (self.actor.0 + a as f64, self.actor.1 + 1);
        }
    }

    fn mean(v: (f64, u32)) -> Option<f32> {
        (v.1 > 0).then(|| (v.0 / v.1 as f64) as f32)
    }
}

/// A terrain to train on and the states its episodes may start from.
pub struct Arena {
    pub env: Env,
    pub starts: Vec<BikeState>,
    /// The classical controller that drives demonstration episodes here
    /// (set only where it finishes the terrain).
    pub demonstrator: Option<LaneKeeper>,
    /// Gates on the terrain (for `schedule.generated_terrain_gate_prob`).
    pub gates: usize,
}

/// What [`Trainer::run_while`] calls after each episode: its record, the
/// evaluation's when one ran, and the state; `Break` stops the run there.
pub type EpisodeHook<'a> = dyn FnMut(&EpisodeRecord, Option<&EvalRecord>, &TrainState) -> ControlFlow<()> + 'a;

/// The loop.
pub struct Trainer<L: Learner> {
    pub learner: L,
    pub state: TrainState,
    /// `[0]` is the main terrain (evaluation runs there); each slot is
    /// `None` only while its episode runs.
    arenas: Vec<Option<Arena>>,
    buffer: ReplayBuffer,
    rng: ChaCha8Rng,
    batch: Batch,
    noise: Vec<f32>,
    /// The run directory and its logs; none for [`Trainer::in_memory`].
    files: Option<RunFiles>,
    started: Stopwatch,
    wall_at_start_s: f64,
}

/// Where a run with a directory keeps what it writes.
struct RunFiles {
    dir: PathBuf,
    log: RunLog,
}

impl<L: Learner> Trainer<L> {
    /// A fresh run in `dir` (its logs are started anew); `learner` is set
    /// to the state's tuning.
    pub fn new(mut learner: L, env: Env, state: TrainState, dir: &Path) -> Result<Self, TrainError> {
        state.config.validate()?;
        std::fs::create_dir_all(dir)?;
        let rng = state.rng.restore()?;
        let buffer = ReplayBuffer::new(state.config.tuning.replay_capacity);
        learner.retune(&state.config.tuning);
        let log = RunLog::open(dir, 0)?;
        let files = Some(RunFiles { dir: dir.into(), log });
        Ok(Self::assemble(learner, env, state, buffer, rng, files))
    }

    /// A fresh run with no directory: nothing is logged or written
    /// ([`checkpoint`](Self::checkpoint) and
    /// [`snapshot_actor`](Self::snapshot_actor) refuse), the caller keeps
    /// what [`train_episode`](Self::train_episode) and
    /// [`evaluate`](Self::evaluate) return. `learner` is set to the
    /// state's tuning.
    pub fn in_memory(mut learner: L, env: Env, state: TrainState) -> Result<Self, TrainError> {
        state.config.validate()?;
        let rng = state.rng.restore()?;
        let buffer = ReplayBuffer::new(state.config.tuning.replay_capacity);
        learner.retune(&state.config.tuning);
        Ok(Self::assemble(learner, env, state, buffer, rng, None))
    }

    fn assemble(
        learner: L,
        env: Env,
        state: TrainState,
        buffer: ReplayBuffer,
        rng: ChaCha8Rng,
        files: Option<RunFiles>,
    ) -> Self {
        let wall = state.wall_time_s;
        let arenas = vec![Some(Arena { env, starts: Vec::new(), demonstrator: None, gates: 0 })];
        Self {
            learner,
            state,
            arenas,
            buffer,
            rng,
            batch: Batch::default(),
            noise: Vec::new(),
            files,
            started: Stopwatch::start(),
            wall_at_start_s: wall,
        }
    }

    /// Continues the run in `dir` from its newest checkpoint; `learner` must
    /// have been built with the checkpoint's config and net (see
    /// [`checkpoint::read_state`]).
    pub fn resume(mut learner: L, env: Env, dir: &Path) -> Result<Self, TrainError> {
        let ck = checkpoint::find(dir)
            .ok_or_else(|| TrainError::Checkpoint(format!("no checkpoint in {}", dir.display())))?;
        let state = checkpoint::read_state(&ck)?;
        learner.load(&ck)?;
        learner.retune(&state.config.tuning);
        let buffer = ReplayBuffer::read_from(&mut BufReader::new(std::fs::File::open(ck.join(REPLAY_BIN))?))?;
        let rng = state.rng.restore()?;
        let log = RunLog::open(dir, state.episodes)?;
        let files = Some(RunFiles { dir: dir.into(), log });
        Ok(Self::assemble(learner, env, state, buffer, rng, files))
    }

    /// The states the main terrain's exploring starts are drawn from.
    pub fn set_main_starts(&mut self, starts: Vec<BikeState>) {
        if let Some(a) = self.arenas[0].as_mut() {
            a.starts = starts;
        }
    }

    /// Adds a terrain to train on (generated terrain `arenas() − 1`).
    pub fn add_arena(&mut self, env: Env, starts: Vec<BikeState>) {
        self.arenas.push(Some(Arena { env, starts, demonstrator: None, gates: 0 }));
    }

    /// Records how many gates arena `index` has (0 unless set); out-of-range
    /// indices are ignored.
    pub fn set_gates(&mut self, index: usize, gates: usize) {
        if let Some(Some(a)) = self.arenas.get_mut(index) {
            a.gates = gates;
        }
    }

    /// The controller that drives demonstration episodes on arena `index`
    /// (0 the main terrain); out-of-range indices are ignored.
    pub fn set_demonstrator(&mut self, index: usize, controller: LaneKeeper) {
        if let Some(Some(a)) = self.arenas.get_mut(index) {
            a.demonstrator = Some(controller);
        }
    }

    /// Terrains trained on, the main one included.
    pub fn arenas(&self) -> usize {
        self.arenas.len()
    }

    /// Shrinks (or grows) the replay buffer, keeping the newest transitions.
    pub fn set_replay_capacity(&mut self, capacity: usize) {
        self.buffer.set_capacity_keep_newest(capacity);
        self.state.config.tuning.replay_capacity = self.buffer.capacity();
    }

    /// Goes on with `config`, a resumed run's (its fixed part checked
    /// against the run's by [`TrainConfig::check_resume`]): the budget,
    /// tuning, schedule and selection rule take its values, the replay is
    /// resized to its capacity (keeping the newest) and the learner is
    /// retuned.
    pub fn go_on_with(&mut self, config: TrainConfig) -> Result<(), TrainError> {
        config.validate()?;
        let capacity = config.tuning.replay_capacity;
        let had = self.state.config.tuning.replay_capacity;
        self.state.config = config;
        self.state.config.tuning.replay_capacity = had;
        if capacity != had {
            self.set_replay_capacity(capacity);
        }
        self.learner.retune(&self.state.config.tuning);
        Ok(())
    }

    /// Transitions in the replay.
    pub fn replay_len(&self) -> usize {
        self.buffer.len()
    }

    fn wall_time_s(&self) -> f64 {
        self.wall_at_start_s + self.started.elapsed_s()
    }

    /// One gradient update from a fresh mini-batch.
    fn update(&mut self) -> UpdateStats {
        let t0 = Stopwatch::start();
        let learner = self.state.config.learner;
        let k = learner.batch_size;
        self.buffer.sample(k, &mut self.rng, &mut self.batch);
        let mirror_prob = self.state.config.schedule.mirror_prob;
        if mirror_prob > 0.0 {
            for b in 0..self.batch.len {
                if self.rng.random::<f64>() < mirror_prob {
                    self.batch.mirror_sample(b);
                }
            }
        }
        self.noise.clear();
        for _ in 0..k * self.learner.noise_per_sample() {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            self.noise.push(z as f32);
        }
        let delay = self.state.config.run.algo.policy_delay(&learner).max(1);
        let update_actor = self.state.updates % delay == delay - 1;
        self.state.updates += 1;
        let t1 = Stopwatch::start();
        let stats = self.learner.update(&self.batch, &self.noise, update_actor);
        self.state.learner_update_wall_s += t1.elapsed_s();
        self.state.update_wall_s += t0.elapsed_s();
        stats
    }

    /// Runs one training episode (§3.5 steps 1–7 at every control step):
    /// on the main terrain from its start unless the schedule draws a
    /// generated terrain or an exploring start (no draw is made for a
    /// probability of 0, so runs without them keep their random stream).
    pub fn train_episode(&mut self) -> Result<EpisodeRecord, TrainError> {
        let sched = self.state.config.schedule;
        let mut index = 0;
        if sched.generated_terrain_prob > 0.0
            && self.arenas.len() > 1
            && self.rng.random::<f64>() < sched.generated_terrain_prob
        {
            index = self.draw_generated();
        }
        let rec = self.in_arena(index, |t, arena| {
            let start = t.draw_start(&arena.starts);
            // No draw without demonstrations, so runs without them keep their stream.
            let demo = match arena.demonstrator.as_mut() {
                Some(d) if sched.demo_episode_prob > 0.0 && t.rng.random::<f64>() < sched.demo_episode_prob => Some(d),
                _ => None,
            };
            t.episode_in(&mut arena.env, index, start, demo)
        })?;
        Ok(rec)
    }

    /// A generated terrain's arena index, uniform among them (or, for the
    /// gate share, among those with a gate).
    pub(super) fn draw_generated(&mut self) -> usize {
        let gate_prob = self.state.config.schedule.generated_terrain_gate_prob;
        // No draw unless asked for, so runs without it keep their stream.
        if gate_prob > 0.0 && self.rng.random::<f64>() < gate_prob {
            let gated: Vec<bool> = self.arenas.iter().map(|a| a.as_ref().is_some_and(|a| a.gates > 0)).collect();
            if gated[1..].contains(&true) {
                return self.draw_generated_among(|i| gated[i]);
            }
        }
        self.draw_generated_among(|_| true)
    }

    /// A generated terrain's arena index where `keep` holds, uniformly.
    fn draw_generated_among(&mut self, keep: impl Fn(usize) -> bool) -> usize {
        if (1..self.arenas.len()).all(&keep) {
            return self.rng.random_range(1..self.arenas.len());
        }
        let weights = (1..self.arenas.len()).map(|i| if keep(i) { 1.0 } else { 0.0 });
        match WeightedIndex::new(weights) {
            Ok(w) => 1 + w.sample(&mut self.rng),
            // Unreachable (gated draws only where a runway has a gate);
            // uniform rather than a panic.
            Err(_) => self.rng.random_range(1..self.arenas.len()),
        }
    }

    /// Runs `f` on arena `index`, taken out of its slot for the time (so
    /// `f` may use the rest of the trainer) and put back whatever `f` returns.
    fn in_arena<T>(
        &mut self,
        index: usize,
        f: impl FnOnce(&mut Self, &mut Arena) -> Result<T, TrainError>,
    ) -> Result<T, TrainError> {
        let mut arena = self.arenas[index].take().ok_or_else(|| TrainError::Checkpoint("arena in use".into()))?;
        let result = f(self, &mut arena);
        self.arenas[index] = Some(arena);
        result
    }

    /// An exploring start from `starts`, if the schedule draws one.
    fn draw_start(&mut self, starts: &[BikeState]) -> Option<BikeState> {
        let sched = self.state.config.schedule;
        if !(sched.explore_start_prob > 0.0
            && !starts.is_empty()
            && self.rng.random::<f64>() < sched.explore_start_prob)
        {
            return None;
        }
        let mut s = starts[self.rng.random_range(0..starts.len())];
        if sched.explore_start_offset_m > 0.0 {
            s.q[idx::Y] += self.rng.random_range(-1.0..=1.0) * sched.explore_start_offset_m;
        }
        if sched.explore_start_yaw_rad > 0.0 {
            s.q[idx::YAW] += self.rng.random_range(-1.0..=1.0) * sched.explore_start_yaw_rad;
        }
        Some(s)
    }

    /// One episode on `env`, driven by the actor or, given one, by the
    /// demonstrator; both with the schedule's exploration noise.
    fn episode_in(
        &mut self,
        env: &mut Env,
        arena: usize,
        start: Option<BikeState>,
        mut demo: Option<&mut LaneKeeper>,
    ) -> Result<EpisodeRecord, TrainError> {
        let (learner, tuning) = (self.state.config.learner, self.state.config.tuning);
        let max_torque = env.params().max_steer_torque_nm;
        let seed: u64 = self.rng.random();
        let (mut obs, first) = match start {
            Some(s) => env.reset_to(seed, s),
            None => env.reset(seed),
        };
        let from_start = arena == 0 && start.is_none() && demo.is_none();
        let is_demo = demo.is_some();
        if let Some(d) = demo.as_deref_mut() {
            d.reset();
        }
        let start_x_m = first.rear_contact_m.x;
        let mut info = first;
        let mut ret = 0.0;
        let mut sums = StatSums::default();
        let noise_std_nm = tuning.noise_std_after(self.state.total_steps);
        let theta = tuning.noise_ou_theta.clamp(0.0, 1.0);
        let mut ou = 0.0f64;
        loop {
            // Step 1: a = μ(s) + N (uniform random during the warm-up),
            // or the demonstrator's torque + N.
            let action = if demo.is_none() && self.state.total_steps < learner.warmup_steps {
                self.learner.project(self.rng.random_range(-1.0f32..=1.0))
            } else {
                let mut z: f64 = StandardNormal.sample(&mut self.rng);
                if theta > 0.0 {
                    // Unit stationary variance, like the white draw it replaces.
                    ou = (1.0 - theta) * ou + (2.0 * theta - theta * theta).sqrt() * z;
                    z = ou;
                }
                let u: f64 = self.rng.random();
                let noise_std = tuning.noise_std_after(self.state.total_steps) / max_torque;
                match demo.as_deref_mut() {
                    Some(d) => ((d.act(&obs, &info) / max_torque) as f32 + (noise_std * z) as f32).clamp(-1.0, 1.0),
                    None => {
                        let draw = ExploreDraw { z, u, noise_std, total_steps: self.state.total_steps };
                        self.learner.explore(&obs.grid, &obs.s_b, &draw)
                    }
                }
            };
            // Step 2: the environment.
            let step = env.step(action as f64 * max_torque)?;
            // Step 3: store; a time-limit end is not a real end.
            self.buffer.push(&Transition {
                grid: &obs.grid,
                s_b: &obs.s_b,
                action,
                reward: step.reward as f32,
                next_grid: &step.obs.grid,
                next_s_b: &step.obs.s_b,
                done: step.terminated,
                demo: is_demo,
            });
            self.state.total_steps += 1;
            ret += step.reward;
            // Steps 4–7.
            if self.state.total_steps > learner.warmup_steps && self.buffer.len() >= learner.batch_size {
                self.state.update_credit += tuning.updates_per_step;
                while self.state.update_credit >= 1.0 {
                    self.state.update_credit -= 1.0;
                    let s = self.update();
                    if !crate::learners::stats_are_finite(&s) {
                        let (what, value) = if !s.critic_loss.is_finite() {
                            ("critic loss", s.critic_loss)
                        } else if !s.mean_q.is_finite() {
                            ("mean Q", s.mean_q)
                        } else {
                            ("actor loss", s.actor_loss.unwrap_or(f32::NAN))
                        };
                        let (episode, update) = (self.state.episodes + 1, self.state.updates);
                        return Err(TrainError::NonFinite { episode, update, what, value });
                    }
                    sums.add(&s);
                }
            }
            obs = step.obs;
            info = step.info;
            if let Some(end) = info.termination {
                self.state.episodes += 1;
                let ep = self.state.episodes;
                let wall = self.wall_time_s();
                self.state.wall_time_s = wall;
                if from_start && end == Termination::Finished && self.state.first_pass_episode.is_none() {
                    self.state.first_pass_episode = Some(ep);
                    self.state.first_pass_wall_time_s = Some(wall);
                }
                if from_start {
                    let window = self.state.config.schedule.average_window.max(1);
                    push_window(&mut self.state.recent_returns, ret, window);
                    push_window(&mut self.state.recent_max_distance_m, info.max_distance_m, window);
                }
                self.state.rng = RngState::of(&self.rng);
                let rec = EpisodeRecord {
                    episode: ep,
                    episode_return: ret,
                    length: info.steps,
                    max_distance_m: info.max_distance_m,
                    termination: end,
                    critic_loss: StatSums::mean(sums.critic),
                    actor_loss: StatSums::mean(sums.actor),
                    mean_q: StatSums::mean(sums.q),
                    wall_time_s: wall,
                    total_steps: self.state.total_steps,
                    noise_std_nm,
                    arena,
                    start_x_m,
                    from_start,
                    demo: is_demo,
                };
                if let Some(files) = self.files.as_mut() {
                    files.log.episode(&rec)?;
                }
                return Ok(rec);
            }
        }
    }

    /// One deterministic (noise-free) episode on the training terrain.
    pub fn evaluate(&mut self) -> Result<EvalRecord, TrainError> {
        self.in_arena(0, |t, arena| t.evaluate_in(&mut arena.env))
    }

    fn evaluate_in(&mut self, env: &mut Env) -> Result<EvalRecord, TrainError> {
        let max_torque = env.params().max_steer_torque_nm;
        let mut ep = Episode::start(env, None, EVAL_SEED);
        loop {
            let a = self.learner.act(&ep.obs.grid, &ep.obs.s_b);
            ep.step_with(env, a as f64 * max_torque)?;
            if let Some(end) = ep.end {
                let completed = end == Termination::Finished;
                if completed && self.state.first_eval_pass_episode.is_none() {
                    self.state.first_eval_pass_episode = Some(self.state.episodes);
                }
                let rec = EvalRecord {
                    episode: self.state.episodes,
                    total_steps: self.state.total_steps,
                    episode_return: ep.episode_return,
                    length: ep.info.steps,
                    max_distance_m: ep.info.max_distance_m,
                    termination: end,
                    completed,
                    wall_time_s: self.wall_time_s(),
                };
                if let Some(files) = self.files.as_mut() {
                    files.log.eval(&rec)?;
                }
                return Ok(rec);
            }
        }
    }

    /// Writes a checkpoint (networks, optimisers, replay buffer, RNG,
    /// counters) atomically.
    pub fn checkpoint(&mut self) -> Result<(), TrainError> {
        self.state.wall_time_s = self.wall_time_s();
        self.state.rng = RngState::of(&self.rng);
        let dir = self.run_dir()?;
        let (learner, buffer) = (&self.learner, &self.buffer);
        checkpoint::write_atomically(dir, &self.state, |d| {
            learner.save(d)?;
            let mut w = BufWriter::new(std::fs::File::create(d.join(REPLAY_BIN))?);
            buffer.write_to(&mut w)?;
            w.flush()?;
            Ok(())
        })
    }

    /// Writes the actor as an exported ONNX file into `RUN/actors/`, named by
    /// the episode, with a small JSON of the counters beside it (renamed
    /// into place, so a killed run never leaves half a file).
    pub fn snapshot_actor(&mut self) -> Result<PathBuf, TrainError> {
        let dir = self.run_dir()?.join(ACTORS_DIR);
        std::fs::create_dir_all(&dir)?;
        let bytes = crate::onnx_export::actor_to_onnx(&self.learner.actor_weights()?);
        let path = dir.join(snapshot_name(self.state.episodes));
        let meta = SnapshotMeta {
            episodes: self.state.episodes,
            total_steps: self.state.total_steps,
            updates: self.state.updates,
            wall_time_s: self.wall_time_s(),
        };
        let json = serde_json::to_string_pretty(&meta).map_err(|e| TrainError::Checkpoint(e.to_string()))?;
        for (target, data) in [(path.with_extension("json"), json.into_bytes()), (path.clone(), bytes)] {
            let tmp = target.with_extension("tmp");
            std::fs::write(&tmp, data)?;
            std::fs::rename(&tmp, &target)?;
        }
        Ok(path)
    }

    /// The run directory, or why there is none.
    fn run_dir(&self) -> Result<&Path, TrainError> {
        self.files.as_ref().map(|f| f.dir.as_path()).ok_or(TrainError::NoRunDir)
    }

    /// Trains until `until_episode` episodes are done, evaluating and
    /// checkpointing on the schedule (and checkpointing at the end);
    /// `on_episode` sees every episode and every evaluation.
    pub fn run(
        &mut self,
        until_episode: u64,
        on_episode: &mut dyn FnMut(&EpisodeRecord, Option<&EvalRecord>, &TrainState),
    ) -> Result<(), TrainError> {
        self.run_while(until_episode, &mut |rec, eval, st| {
            on_episode(rec, eval, st);
            ControlFlow::Continue(())
        })
        .map(|_| ())
    }

    /// [`Trainer::run`], asking `on_episode` after every episode whether to
    /// go on: on [`ControlFlow::Break`] (a Ctrl-C, a caller's stop) it
    /// checkpoints there and returns, so only the episode in progress when
    /// the stop was asked for is lost, and a resume continues exactly.
    /// Returns whether `until_episode` was reached.
    pub fn run_while(&mut self, until_episode: u64, on_episode: &mut EpisodeHook<'_>) -> Result<bool, TrainError> {
        let sched = self.state.config.schedule;
        while self.state.episodes < until_episode {
            let rec = self.train_episode()?;
            let ep = self.state.episodes;
            let eval = if sched.eval_every_episodes > 0 && ep.is_multiple_of(sched.eval_every_episodes) {
                Some(self.evaluate()?)
            } else {
                None
            };
            if sched.checkpoint_every_episodes > 0 && ep.is_multiple_of(sched.checkpoint_every_episodes) {
                self.checkpoint()?;
            }
            if sched.actor_snapshot_every_episodes > 0 && ep.is_multiple_of(sched.actor_snapshot_every_episodes) {
                self.snapshot_actor()?;
            }
            if on_episode(&rec, eval.as_ref(), &self.state).is_break() {
                self.checkpoint()?;
                return Ok(self.state.episodes >= until_episode);
            }
        }
        self.checkpoint()?;
        Ok(true)
    }
}

fn push_window(v: &mut VecDeque<f64>, x: f64, window: usize) {
    v.push_back(x);
    while v.len() > window {
        v.pop_front();
    }
}
