//! Fine-tuning an exported TD3 actor on one runway: the playground's
//! "Teach it this runway" (in a Web Worker, through crate/wasm) and, with
//! the actor frozen throughout, `sttw critics`, which fits the critics the
//! page starts from (`models/td3_critics.bin`).
//!
//! It is [`Trainer`]'s loop, unchanged: the same episodes, replay,
//! exploration noise, mini-batches and TD3 update as `sttw train`, on a
//! trainer with no run directory ([`Trainer::in_memory`]). What differs is
//! only where it starts (the actor's weights from its `.onnx`, the critics
//! from a critics file or fresh) and the recipe, [`FineTuneParams`]: the
//! committed model's learner settings, no random warm-up (the actor drives
//! from the first step), the one runway from its start, and a
//! deterministic evaluation after every episode for the learning curve.

use crate::critic_file;
use crate::net_spec::{ActorWeights, NetSpec};
use crate::onnx_export::actor_to_onnx;
use crate::onnx_import::actor_from_onnx;
use crate::train_config::{LearnerConfig, RunConfig, ScheduleConfig, TrainConfig, TuningConfig};
use crate::{EvalRecord, Learner, Td3Learner, TrainError, TrainState, Trainer};
use serde::{Deserialize, Serialize};
use sttw_core::env::{Env, EnvParams, RewardKind, Scenario};
use sttw_core::terrain::Terrain;

/// A fine-tune's recipe. The learner's settings are the committed model's
/// (`models/td3_actor.json`'s recipe, experiments/generalist.toml: γ 0.998,
/// critic learning rates 1e-3 and 1.5e-3, policy delay 2, target noise
/// 0.2 N m clipped at 0.5, τ 5e-3, OU noise θ 0.1); the rest is chosen for
/// a few minutes in a browser.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FineTuneParams {
    /// Training episodes, each followed by a deterministic evaluation.
    pub episodes: u64,
    /// The first this many episodes train the critics only, the actor
    /// frozen: a warm-up for fresh critics (none is needed with the
    /// committed model's), or all of them for a critic fit.
    pub actor_frozen_episodes: u64,
    /// Seeds the exploration, the mini-batches and fresh critics.
    pub seed: u64,
    /// Mini-batch size (the committed model's run: 250).
    pub batch_size: usize,
    /// Gradient updates per environment step (the committed model's
    /// run: 0.5).
    pub updates_per_step: f64,
    /// The actor's learning rate (the committed model's run: 1e-4).
    pub actor_lr: f64,
    /// Exploration noise, std, N m: the floor the committed model's run
    /// decayed toward (0.2 N m), kept constant.
    pub noise_std_nm: f64,
    /// Replay capacity, transitions (≈ 0.45 kB each): a page's fine-tune
    /// is a few thousand steps.
    pub replay_capacity: usize,
}

impl Default for FineTuneParams {
    fn default() -> Self {
        Self {
            episodes: 20,
            actor_frozen_episodes: 0,
            seed: 0,
            batch_size: 250,
            updates_per_step: 0.5,
            actor_lr: 1e-4,
            noise_std_nm: 0.2,
            replay_capacity: 100_000,
        }
    }
}

/// The committed model's τ and OU correlation (experiments/generalist.toml).
const COMMITTED_TAU: f64 = 5e-3;
const COMMITTED_OU_THETA: f64 = 0.1;

impl FineTuneParams {
    /// The trainer's recipe for a fine-tune on the runway named `terrain`.
    pub fn config(&self, terrain: &str) -> TrainConfig {
        TrainConfig {
            episodes: self.episodes,
            run: RunConfig { terrain: terrain.into(), seed: self.seed, reward: RewardKind::R0, ..RunConfig::default() },
            // No random warm-up: the actor drives from the first step, and
            // updates start once the replay holds one mini-batch.
            learner: LearnerConfig { batch_size: self.batch_size, warmup_steps: 0, ..LearnerConfig::default() },
            tuning: TuningConfig {
                tau: COMMITTED_TAU,
                actor_lr: self.actor_lr,
                updates_per_step: self.updates_per_step,
                noise_std_nm: self.noise_std_nm,
                noise_std_min_nm: self.noise_std_nm,
                noise_decay_per_step: 0.0,
                noise_ou_theta: COMMITTED_OU_THETA,
                replay_capacity: self.replay_capacity,
                ..TuningConfig::default()
            },
            // Evaluations are the caller's (after every episode); nothing
            // is written.
            schedule: ScheduleConfig {
                eval_every_episodes: 0,
                checkpoint_every_episodes: 0,
                ..ScheduleConfig::default()
            },
            ..TrainConfig::default()
        }
    }
}

/// What one fine-tuning episode did: its training run (with exploration
/// noise), the deterministic run after it, and the counters so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FineTuneEpisode {
    pub episode: u64,
    pub train_return: f64,
    pub train_distance_m: f64,
    pub train_termination: String,
    /// The noise-free run after the episode's updates (what "drive it" drives).
    pub eval_return: f64,
    pub eval_distance_m: f64,
    pub eval_termination: String,
    pub eval_completed: bool,
    /// Environment steps and gradient updates so far.
    pub total_steps: u64,
    pub updates: u64,
    /// Whether the actor was frozen in this episode (critics only).
    pub actor_frozen: bool,
    /// Means over the episode's updates (none before the replay holds a
    /// mini-batch).
    pub critic_loss: Option<f32>,
    pub actor_loss: Option<f32>,
    pub mean_q: Option<f32>,
    /// ‖θ − θ₀‖ / ‖θ₀‖ of the actor's parameters against the start's.
    pub actor_change: f64,
    /// Wall time so far, s, and of it in the learner's updates.
    pub wall_time_s: f64,
    pub update_wall_s: f64,
}

/// A fine-tune in progress.
pub struct FineTune {
    trainer: Trainer<Td3Learner>,
    params: FineTuneParams,
    /// The actor's parameters at the start.
    start: Vec<f32>,
}

impl FineTune {
    /// A fine-tune of the exported actor `actor_onnx` on `terrain`,
    /// starting from the critics file `critics` (or fresh critics, drawn
    /// from the seed). A model or critics file that is not of the
    /// learner's net is refused by what differs.
    pub fn new(
        terrain: Terrain,
        actor_onnx: &[u8],
        critics: Option<&[u8]>,
        params: FineTuneParams,
    ) -> Result<Self, TrainError> {
        let spec = NetSpec::default();
        let actor = actor_from_onnx(actor_onnx, spec)?;
        Self::from_weights(terrain, &actor, critics, params)
    }

    /// As [`new`](Self::new), from weights already read.
    pub fn from_weights(
        terrain: Terrain,
        actor: &ActorWeights,
        critics: Option<&[u8]>,
        params: FineTuneParams,
    ) -> Result<Self, TrainError> {
        let cfg = params.config(terrain.name());
        cfg.validate()?;
        let spec = actor.spec;
        let mut learner = Td3Learner::new(cfg.learner, spec, params.seed)?;
        learner.set_actor(actor)?;
        if let Some(bytes) = critics {
            let (_, values) = critic_file::read(bytes, &spec, &learner.inner().critics[0].layout)?;
            learner.set_critics(&values)?;
        }
        let env = Env::new(terrain.clone(), EnvParams::default(), Scenario::None)?;
        let state = TrainState::new(cfg, spec, terrain.name());
        let start = learner.inner().actor.params.clone();
        let trainer = Trainer::in_memory(learner, env, state)?;
        Ok(Self { trainer, params, start })
    }

    pub fn params(&self) -> &FineTuneParams {
        &self.params
    }

    /// Episodes done.
    pub fn episodes(&self) -> u64 {
        self.trainer.state.episodes
    }

    /// Whether every episode of the recipe is done.
    pub fn finished(&self) -> bool {
        self.episodes() >= self.params.episodes
    }

    /// Runs one training episode and the deterministic run after it.
    pub fn episode(&mut self) -> Result<FineTuneEpisode, TrainError> {
        let frozen = self.episodes() < self.params.actor_frozen_episodes;
        self.trainer.learner.set_actor_frozen(frozen);
        let rec = self.trainer.train_episode()?;
        let eval = self.trainer.evaluate()?;
        let s = &self.trainer.state;
        Ok(FineTuneEpisode {
            episode: rec.episode,
            train_return: rec.episode_return,
            train_distance_m: rec.max_distance_m,
            train_termination: rec.termination.as_str().into(),
            eval_return: eval.episode_return,
            eval_distance_m: eval.max_distance_m,
            eval_termination: eval.termination.as_str().into(),
            eval_completed: eval.completed,
            total_steps: s.total_steps,
            updates: s.updates,
            actor_frozen: frozen,
            critic_loss: rec.critic_loss,
            actor_loss: rec.actor_loss,
            mean_q: rec.mean_q,
            actor_change: self.actor_change(),
            wall_time_s: rec.wall_time_s,
            update_wall_s: s.update_wall_s,
        })
    }

    /// A noise-free run of the actor now (no training): the learning
    /// curve's point before the first episode.
    pub fn evaluate(&mut self) -> Result<EvalRecord, TrainError> {
        self.trainer.evaluate()
    }

    /// ‖θ − θ₀‖ / ‖θ₀‖ of the actor against its start (0: unchanged).
    pub fn actor_change(&self) -> f64 {
        let now = &self.trainer.learner.inner().actor.params;
        let (mut d2, mut n2) = (0.0f64, 0.0f64);
        for (a, b) in now.iter().zip(&self.start) {
            d2 += f64::from(a - b).powi(2);
            n2 += f64::from(*b).powi(2);
        }
        if n2 > 0.0 {
            (d2 / n2).sqrt()
        } else {
            d2.sqrt()
        }
    }

    /// The actor now, as `sttw export` writes it (`sttw eval --policy`
    /// and the page load it).
    pub fn actor_onnx(&self) -> Result<Vec<u8>, TrainError> {
        Ok(actor_to_onnx(&self.trainer.learner.actor_weights()?))
    }

    /// The critics now, as a critics file with `made_by` in its header.
    pub fn critics_file(&self, made_by: serde_json::Value) -> Vec<u8> {
        let l = &self.trainer.learner;
        critic_file::write(*l.spec(), &l.inner().critics[0].layout, l.critic_params(), made_by)
    }

    /// The trainer's counters (steps, updates, wall times).
    pub fn state(&self) -> &TrainState {
        &self.trainer.state
    }

    /// The learner (for tests that compare weights).
    pub fn learner(&self) -> &Td3Learner {
        &self.trainer.learner
    }
}
