//! A training run as a file: one [`TrainConfig`] (TOML, `experiments/*.toml`)
//! holds every setting of a run — what it is, the learner, its tuning, the
//! schedule, the selection rule and the episode budget — so a recipe is a
//! file, not a command line (docs/training.md). It is the only schema: the
//! learners take its sections, the trainer's checkpoint state stores it
//! whole ([`crate::TrainState::config`]), and one validator checks it.
//!
//! What a run may change when it is resumed is split from what it may not
//! *by type*: [`RunConfig`] and [`LearnerConfig`] are fixed for the life of
//! a run ([`TrainConfig::fixed`]); the `episodes` budget, [`TuningConfig`],
//! [`ScheduleConfig`] and [`SelectConfig`] may change. A resumed run whose
//! fixed part differs is refused by one generic check,
//! [`TrainConfig::check_resume`]: "key learner.gamma differs: was 0.998,
//! now 0.99".
//!
//! Defaults live in one place: every key left out of a file takes the value
//! of the `Default` impls below, the paper's §4.3 values where the paper
//! gives one and our choice, argued, where it does not. A file may start
//! from another with `extends = "other.toml"` (a path relative to the file);
//! its own keys then replace the other's, section by section.

use crate::algo::{Algo, AlgoConfig, Backend};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use sttw_core::env::RewardKind;

/// Largest config file read, bytes (a recipe is a page of text).
pub const MAX_CONFIG_BYTES: u64 = 256 * 1024;
/// Deepest chain of `extends` followed (a loop is refused before this).
const MAX_EXTENDS_DEPTH: usize = 8;
/// The name of the config a run keeps in its directory.
pub const RUN_CONFIG_FILE: &str = "config.toml";
/// The episode budget of a run that names none (the paper trained ~3000).
pub const DEFAULT_EPISODES: u64 = 3000;
/// Range the generated training runways' difficulties spread evenly over
/// (the top is `schedule.generated_terrain_max_difficulty`'s default).
pub const GENERATED_DIFFICULTY: (f64, f64) = (0.2, 0.9);

/// Why a config could not be read, merged or accepted. Every variant names
/// the key (`section.key`) or the file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: not valid TOML: {message}")]
    Parse { path: String, message: String },
    #[error("{origin}: {message}")]
    Shape { origin: String, message: String },
    #[error("--set {assignment}: {message}")]
    Set { assignment: String, message: String },
    #[error("key {key} = {value}: {rule}")]
    Invalid { key: String, value: String, rule: String },
    #[error("key {key} differs: was {was}, now {now} (a resumed run keeps its {section} settings; start a new run to change it)")]
    Differs { key: String, was: String, now: String, section: String },
}

/// One training run's recipe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Train until this many episodes are done, resumed ones included
    /// (may change on resume: that is how a run is extended).
    pub episodes: u64,
    pub run: RunConfig,
    pub learner: LearnerConfig,
    pub tuning: TuningConfig,
    pub schedule: ScheduleConfig,
    pub select: SelectConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            episodes: DEFAULT_EPISODES,
            run: RunConfig::default(),
            learner: LearnerConfig::default(),
            tuning: TuningConfig::default(),
            schedule: ScheduleConfig::default(),
            select: SelectConfig::default(),
        }
    }
}

/// What the run is: fixed for its life.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    pub algo: Algo,
    /// §4.3 eq. 9 = r0; §5.5 eqs. 13–14: r1 = C1, r2 = 1 − C2.
    pub reward: RewardKind,
    /// The main terrain: a built-in name or a terrain JSON file.
    pub terrain: String,
    /// Seeds everything: network initialisation, exploration, sampling.
    pub seed: u64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self { algo: Algo::default(), reward: RewardKind::default(), terrain: "training".into(), seed: 0 }
    }
}

/// The learner's structure and its settings that cannot change under a
/// live replay and optimiser state: fixed for the life of a run. TD3 (§3.5)
/// with the settings of §4.3; the other algorithms (§5.4) share them.
///
/// Actions inside the learner are normalised to [−1, 1]; the environment
/// receives `action × max_steer_torque_nm` (the paper's "information
/// processing module converts the action into the steering torque", §3.5).
/// Noise levels are given in N m and scaled by the same bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfig {
    /// Discount factor γ of eq. (5) (§4.3: 0.998).
    pub gamma: f64,
    /// Mini-batch size K of eqs. (4) and (6) (§4.3: 250).
    pub batch_size: usize,
    /// Learning rate of critic 1 (§4.3: 1e-3).
    pub critic1_lr: f64,
    /// Learning rate of critic 2 (§4.3: 1.5e-3).
    pub critic2_lr: f64,
    /// Actor and target updates happen every `policy_delay` critic updates
    /// (§3.5 steps 6–7: every 2 steps).
    pub policy_delay: u64,
    /// Target policy smoothing noise ε of eq. (5), std, N m (not in the
    /// paper; MATLAB's TD3 default, 0.2 in action units).
    pub target_noise_std_nm: f64,
    /// ε is clipped to ±this, N m, before it is added (MATLAB's default
    /// ±0.5); the sum is then clipped to the action bounds as eq. (5) says.
    pub target_noise_clip_nm: f64,
    /// Env steps with uniformly random actions before learning starts (not
    /// in the paper): enough to fill several mini-batches with crashes and
    /// short runs of every kind.
    pub warmup_steps: u64,
    /// The algorithms' own settings (SAC's temperature, DDQN's ε).
    pub algo: AlgoConfig,
    /// `native` (sttw-nn), the only one left: see [`Backend`].
    pub backend: Backend,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        Self {
            gamma: 0.998,
            batch_size: 250,
            critic1_lr: 1e-3,
            critic2_lr: 1.5e-3,
            policy_delay: 2,
            target_noise_std_nm: 0.2,
            target_noise_clip_nm: 0.5,
            warmup_steps: 5_000,
            algo: AlgoConfig::default(),
            backend: Backend::Native,
        }
    }
}

impl LearnerConfig {
    /// The learning rate of critic `k` (from 0): `critic1_lr` for the
    /// first, third, …, `critic2_lr` for the second, fourth, ….
    pub fn critic_lr(&self, k: usize) -> f64 {
        if k.is_multiple_of(2) {
            self.critic1_lr
        } else {
            self.critic2_lr
        }
    }
}

/// Settings a resumed run may change (to shake a run out of a plateau, to
/// go on with less exploration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuningConfig {
    /// Soft target update factor τ of eqs. (7)–(8) (§4.3: 1e-3).
    pub tau: f64,
    /// Actor learning rate (§4.3: 1e-4).
    pub actor_lr: f64,
    /// Gradient updates per env step (the paper: 1). Fractions mean one
    /// update every 1/x steps: our compute budget may need that.
    pub updates_per_step: f64,
    /// Exploration noise at the start, standard deviation, N m (§4.3
    /// "noise variance 0.35"). MATLAB adds its Gaussian action noise to
    /// the actor's output in the action's own units (our actor ends in
    /// tanh × 10 N m) and applies its `Variance` as a standard deviation
    /// (the toolbox later renamed it `StandardDeviation`): 0.35 N m.
    /// (Read as 0.35 of the normalised range, i.e. 3.5 N m of white noise
    /// at 25 Hz, it knocked the bike off within a second whatever the
    /// policy did, and a first run saturated its actor at −10 N m.)
    pub noise_std_nm: f64,
    /// Per-step multiplicative decay of the exploration std (§4.3: 1e-6;
    /// MATLAB: std ← std·(1 − rate) every agent step).
    pub noise_decay_per_step: f64,
    /// Floor of the exploration std, N m (MATLAB's default minimum, 0.01).
    pub noise_std_min_nm: f64,
    /// Time correlation of the exploration noise: 0 draws it white (the
    /// paper's Gaussian noise); θ in (0, 1] makes it an Ornstein–Uhlenbeck
    /// process n ← (1 − θ)·n + √(2θ − θ²)·z per control step, with the same
    /// std but a correlation time of ≈ 1/θ steps, so that a bike at 25 Hz
    /// actually moves sideways under it (white torque noise averages out
    /// in the steering dynamics).
    pub noise_ou_theta: f64,
    /// Behaviour-cloning weight α of TD3+BC (Fujimoto & Gu 2021): the
    /// actor minimises −λ·Q(s, μ(s)) + (μ(s) − a)² with λ = α / mean|Q|
    /// and `a` the replay's action (the actor's own transitions only, not
    /// demonstrations): a trust region around what the actor recently did.
    /// 0, the default and the paper's: plain TD3.
    pub bc_alpha: f64,
    /// Replay buffer capacity, transitions (not in the paper). Grids are
    /// stored bit-packed (≈ 0.45 kB per transition with both grids), so
    /// 10⁶ transitions take ≈ 450 MB. On resume the buffer is resized,
    /// keeping the newest.
    pub replay_capacity: usize,
}

impl Default for TuningConfig {
    fn default() -> Self {
        Self {
            tau: 1e-3,
            actor_lr: 1e-4,
            updates_per_step: 1.0,
            noise_std_nm: 0.35,
            noise_decay_per_step: 1e-6,
            noise_std_min_nm: 0.01,
            noise_ou_theta: 0.0,
            bc_alpha: 0.0,
            replay_capacity: 1_000_000,
        }
    }
}

impl TuningConfig {
    /// Exploration std after `steps` env steps, N m.
    pub fn noise_std_after(&self, steps: u64) -> f64 {
        (self.noise_std_nm * (1.0 - self.noise_decay_per_step).powf(steps as f64)).max(self.noise_std_min_nm)
    }
}

/// How the trainer schedules its side work and what it trains on besides
/// the main terrain from its start; may change on resume.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScheduleConfig {
    /// A deterministic evaluation episode every this many episodes.
    pub eval_every_episodes: u64,
    /// A checkpoint every this many episodes (and at the end).
    pub checkpoint_every_episodes: u64,
    /// Window of the moving averages shown and plotted (Fig. 16: 30).
    pub average_window: usize,
    /// Probability that a training episode starts from a state of the
    /// terrain's start pool (see `start_states`) instead of its start pose.
    /// 0 is the paper's fixed start.
    pub explore_start_prob: f64,
    /// An exploring start is shifted sideways by a uniform draw in ±this, m
    /// (0: none), so that states beside the baseline's line, where the
    /// policy's own runs go, are started from too.
    pub explore_start_offset_m: f64,
    /// … and turned by a uniform draw in ±this, rad.
    pub explore_start_yaw_rad: f64,
    /// Seeded generated terrains trained on besides the main one (0: the
    /// paper's single training terrain). Their seeds and difficulties are
    /// fixed by their index, so a resumed run rebuilds the same set.
    pub generated_terrains: u32,
    /// Probability that a training episode runs on one of the generated
    /// terrains (uniformly chosen).
    pub generated_terrain_prob: f64,
    /// The hardest generated training runway's difficulty: the generated
    /// runways' difficulties spread evenly from [`GENERATED_DIFFICULTY`]'s
    /// low end up to this. 0.9, the default: the old chain's set (the
    /// generalist recipe: 1.0).
    pub generated_terrain_max_difficulty: f64,
    /// Probability that a generated draw keeps to the runways with a gate:
    /// on held-out runways the trained controller fails those most
    /// (docs/training.md, "Deviations"). Never trained with so far; kept
    /// for the issue on beating the planners. 0, the default: no such
    /// draw. Where no generated runway has a gate, the draw takes any.
    pub generated_terrain_gate_prob: f64,
    /// Probability that a sampled transition is mirrored left ↔ right
    /// before an update (`env::observation::S_B_MIRROR_SIGN`): the task is
    /// symmetric, so this doubles the data and removes any left/right bias
    /// of the terrains trained on. 0 is the paper's (no augmentation).
    pub mirror_prob: f64,
    /// Share of episodes driven by the classical baseline (Ryou's polygon
    /// decomposition + pure pursuit + lean PID, the one behind the
    /// exploring starts) instead of the actor, with the same exploration
    /// noise, on terrains it finishes; its transitions go into the replay
    /// like any other (demonstrations in the replay, as in DDPGfD, Večerík
    /// et al. 2017). Why: on the hard generated terrains the actor finishes
    /// about one in ten, so the critics hardly see what follows a narrow
    /// diagonal taken well. The TD3+BC anchor (`tuning.bc_alpha`) keeps to
    /// the actor's own transitions: pulled toward the baseline's actions
    /// too, the actor fell apart (docs/training.md, "Deviations"). Such
    /// episodes never count as passes nor enter the averages. 0, the
    /// default: the actor only.
    pub demo_episode_prob: f64,
    /// Keep the actor as an exported ONNX file every this many episodes,
    /// `RUN/actors/actor-EEEEEE.onnx` (checkpoints are overwritten; these
    /// stay): what `sttw select` chooses among. 0, the default: none.
    pub actor_snapshot_every_episodes: u64,
    /// The generator version the generated training runways come from
    /// (`sttw_core::terrain::generator::GENERATOR_VERSION` is the newest;
    /// 2 adds the feature families of `terrain::families`). 1, the default:
    /// the runways every run so far trained on, so that a resumed run
    /// rebuilds its set.
    pub generator_version: u32,
}

impl Default for ScheduleConfig {
    fn default() -> Self {
        Self {
            eval_every_episodes: 25,
            checkpoint_every_episodes: 50,
            average_window: 30,
            explore_start_prob: 0.0,
            explore_start_offset_m: 0.0,
            explore_start_yaw_rad: 0.0,
            generated_terrains: 0,
            generated_terrain_prob: 0.0,
            generated_terrain_max_difficulty: GENERATED_DIFFICULTY.1,
            generated_terrain_gate_prob: 0.0,
            mirror_prob: 0.0,
            demo_episode_prob: 0.0,
            actor_snapshot_every_episodes: 0,
            generator_version: 1,
        }
    }
}

/// How `sttw select` chooses the run's model: written into the recipe
/// before the run, applied by a command, never by hand. It trains nothing,
/// so a resumed run may change it (the run's `config.toml` says which rule
/// was applied).
///
/// The rule: the candidates are the last `last_snapshots` actor snapshots
/// (`schedule.actor_snapshot_every_episodes`) and, for each, the weight
/// mean of it and the `average_of − 1` snapshots before it. Each is driven
/// once, with no noise, on every runway of `suite`; they are ranked by
/// runways passed, ties to the later episode and then the single snapshot.
/// In rank order, the first that passes every terrain of `gate` (no noise)
/// is chosen; where none does, the top-ranked one is, and the selection
/// says the gate failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SelectConfig {
    /// The split ranked on: a validation split (a `test` split is refused).
    pub suite: String,
    pub last_snapshots: usize,
    /// Snapshots in each averaged candidate (1: no averaged candidates).
    pub average_of: usize,
    /// The last pass/fail gate ("" for none): the paper's five terrains.
    pub gate: String,
    /// More validation splits ranked on beside `suite`, their passes added
    /// to its (`["suites/handmade"]`: the hand-made runways of the kinds a
    /// person builds in the editor). A `test` split is refused. None by
    /// default.
    pub also: Vec<String>,
}

impl Default for SelectConfig {
    fn default() -> Self {
        Self {
            suite: "suites/validation".into(),
            last_snapshots: 10,
            average_of: 5,
            gate: "suites/paper".into(),
            also: Vec::new(),
        }
    }
}

impl SelectConfig {
    /// Every split the rule reads, each with its key: `select.suite`,
    /// `select.also[i]`, and `select.gate` where set.
    pub fn splits(&self) -> Vec<(String, &str)> {
        let mut out = vec![("select.suite".to_string(), self.suite.as_str())];
        out.extend(self.also.iter().enumerate().map(|(i, s)| (format!("select.also[{i}]"), s.as_str())));
        if !self.gate.trim().is_empty() {
            out.push(("select.gate".to_string(), self.gate.as_str()));
        }
        out
    }
}

/// The fixed part of a config, as one value to compare (see
/// [`TrainConfig::check_resume`]).
#[derive(Debug, Serialize)]
pub struct FixedConfig<'a> {
    pub run: &'a RunConfig,
    pub learner: &'a LearnerConfig,
}

impl TrainConfig {
    /// The part a resumed run may not change.
    pub fn fixed(&self) -> FixedConfig<'_> {
        FixedConfig { run: &self.run, learner: &self.learner }
    }

    /// Refuses resuming the run whose config was `was` with this one where
    /// any fixed key differs, naming the first.
    pub fn check_resume(&self, was: &TrainConfig) -> Result<(), ConfigError> {
        let old = flatten(&toml_value(&was.fixed()));
        let new = flatten(&toml_value(&self.fixed()));
        let keys: BTreeSet<&String> = old.keys().chain(new.keys()).collect();
        for key in keys {
            let (a, b) = (old.get(key), new.get(key));
            if a != b {
                let show = |v: Option<&toml::Value>| v.map(|v| v.to_string()).unwrap_or_else(|| "(unset)".into());
                let section = key.split('.').next().unwrap_or_default().to_string();
                return Err(ConfigError::Differs { key: key.clone(), was: show(a), now: show(b), section });
            }
        }
        Ok(())
    }

    /// Every rule a config must keep, each error naming its `section.key`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let (l, t, s) = (&self.learner, &self.tuning, &self.schedule);
        if self.episodes == 0 {
            return Err(invalid("episodes", 0, "must be at least 1"));
        }
        if self.run.terrain.trim().is_empty() {
            return Err(invalid("run.terrain", "\"\"", "must name a built-in terrain or a terrain file"));
        }
        let unit = |x: f64| x.is_finite() && x > 0.0 && x <= 1.0;
        if !unit(l.gamma) {
            return Err(invalid("learner.gamma", l.gamma, "must be in (0, 1]"));
        }
        if l.batch_size == 0 {
            return Err(invalid("learner.batch_size", 0, "must be at least 1"));
        }
        if !unit(t.tau) {
            return Err(invalid("tuning.tau", t.tau, "must be in (0, 1]"));
        }
        for (key, lr) in [
            ("tuning.actor_lr", t.actor_lr),
            ("learner.critic1_lr", l.critic1_lr),
            ("learner.critic2_lr", l.critic2_lr),
        ] {
            if !(lr.is_finite() && lr > 0.0) {
                return Err(invalid(key, lr, "must be a positive learning rate"));
            }
        }
        if l.policy_delay == 0 {
            return Err(invalid("learner.policy_delay", 0, "must be at least 1"));
        }
        if !(t.bc_alpha.is_finite() && t.bc_alpha >= 0.0) {
            return Err(invalid("tuning.bc_alpha", t.bc_alpha, "must be a finite non-negative weight"));
        }
        for (key, v) in [
            ("tuning.noise_std_nm", t.noise_std_nm),
            ("tuning.noise_std_min_nm", t.noise_std_min_nm),
            ("learner.target_noise_std_nm", l.target_noise_std_nm),
            ("learner.target_noise_clip_nm", l.target_noise_clip_nm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(key, v, "must be a finite non-negative std"));
            }
        }
        if !(t.noise_ou_theta.is_finite() && (0.0..=1.0).contains(&t.noise_ou_theta)) {
            return Err(invalid("tuning.noise_ou_theta", t.noise_ou_theta, "must be in [0, 1] (0: white noise)"));
        }
        if !(t.noise_decay_per_step.is_finite() && (0.0..1.0).contains(&t.noise_decay_per_step)) {
            return Err(invalid("tuning.noise_decay_per_step", t.noise_decay_per_step, "must be in [0, 1)"));
        }
        if t.replay_capacity < l.batch_size {
            return Err(invalid("tuning.replay_capacity", t.replay_capacity, "must hold at least one mini-batch"));
        }
        if !(t.updates_per_step.is_finite() && t.updates_per_step > 0.0 && t.updates_per_step <= 64.0) {
            return Err(invalid("tuning.updates_per_step", t.updates_per_step, "must be in (0, 64]"));
        }
        for (key, p) in [
            ("schedule.explore_start_prob", s.explore_start_prob),
            ("schedule.generated_terrain_prob", s.generated_terrain_prob),
            ("schedule.mirror_prob", s.mirror_prob),
            ("schedule.generated_terrain_gate_prob", s.generated_terrain_gate_prob),
            ("schedule.demo_episode_prob", s.demo_episode_prob),
        ] {
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(invalid(key, p, "must be a probability in [0, 1]"));
            }
        }
        for (key, v) in [
            ("schedule.explore_start_offset_m", s.explore_start_offset_m),
            ("schedule.explore_start_yaw_rad", s.explore_start_yaw_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(key, v, "must be a non-negative finite number"));
            }
        }
        let top = s.generated_terrain_max_difficulty;
        if !(top.is_finite() && (GENERATED_DIFFICULTY.0..=1.0).contains(&top)) {
            return Err(invalid(
                "schedule.generated_terrain_max_difficulty",
                top,
                "must be a difficulty in [0.2, 1] (the set starts at 0.2)",
            ));
        }
        if self.select.last_snapshots == 0 {
            return Err(invalid("select.last_snapshots", 0, "must be at least 1"));
        }
        if self.select.average_of == 0 {
            return Err(invalid("select.average_of", 0, "must be at least 1 (1: no averaged candidates)"));
        }
        if self.select.suite.trim().is_empty() {
            return Err(invalid("select.suite", "\"\"", "must name a validation split (suites/validation)"));
        }
        if let Some((i, _)) = self.select.also.iter().enumerate().find(|(_, s)| s.trim().is_empty()) {
            return Err(invalid(
                &format!("select.also[{i}]"),
                "\"\"",
                "must name a validation split (suites/handmade)",
            ));
        }
        let newest = sttw_core::terrain::GENERATOR_VERSION;
        if !(1..=newest).contains(&s.generator_version) {
            return Err(invalid(
                "schedule.generator_version",
                s.generator_version,
                &format!("must be a generator version this build has, 1 to {newest}"),
            ));
        }
        Ok(())
    }

    /// The config as TOML text (what a run directory keeps).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# the config could not be written as TOML: {e}\n"))
    }

    /// Reads the config file at `path` (following `extends`), applies the
    /// `--set section.key=value` assignments in order, and validates the
    /// result. A terrain file named in `run.terrain` is left as written:
    /// relative to where the command runs.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, ConfigError> {
        let mut table = read_table(path, 0)?;
        for s in sets {
            apply_set(&mut table, s)?;
        }
        Self::from_table(table, &path.display().to_string())
    }

    /// The config in `text` (no `extends`), then `sets`, validated.
    pub fn parse(text: &str, origin: &str, sets: &[String]) -> Result<Self, ConfigError> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| ConfigError::Parse {
            path: origin.into(),
            message: e.message().to_string(),
        })?;
        if table.contains_key("extends") {
            return Err(ConfigError::Shape {
                origin: origin.into(),
                message: "`extends` needs a file (use TrainConfig::load)".into(),
            });
        }
        for s in sets {
            apply_set(&mut table, s)?;
        }
        Self::from_table(table, origin)
    }

    /// This config with `sets` applied, validated (a resumed run's own
    /// config with the command line's changes).
    pub fn with_sets(&self, origin: &str, sets: &[String]) -> Result<Self, ConfigError> {
        let mut table = match toml_value(self) {
            toml::Value::Table(t) => t,
            _ => toml::Table::new(),
        };
        for s in sets {
            apply_set(&mut table, s)?;
        }
        Self::from_table(table, origin)
    }

    fn from_table(table: toml::Table, origin: &str) -> Result<Self, ConfigError> {
        // Every key must be one of the layout's (named here, with the
        // file, before serde's own refusal).
        let known = known_keys();
        if let Some(k) = flatten(&toml::Value::Table(table.clone())).into_keys().find(|k| !known.contains(k)) {
            return Err(ConfigError::Shape { origin: origin.into(), message: format!("unknown key {k}") });
        }
        let cfg: TrainConfig = toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| {
            ConfigError::Shape { origin: origin.into(), message: e.message().trim().to_string() }
        })?;
        cfg.validate()?;
        Ok(cfg)
    }
}

fn invalid(key: &str, value: impl std::fmt::Display, rule: &str) -> ConfigError {
    ConfigError::Invalid { key: key.into(), value: value.to_string(), rule: rule.into() }
}

fn toml_value<T: Serialize>(v: &T) -> toml::Value {
    toml::Value::try_from(v).unwrap_or(toml::Value::Table(toml::Table::new()))
}

/// `section.key` → value for every leaf (arrays are leaves).
fn flatten(v: &toml::Value) -> BTreeMap<String, toml::Value> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, toml::Value>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    walk(&key, v, out);
                }
            }
            leaf => {
                out.insert(prefix.to_string(), leaf.clone());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk("", v, &mut out);
    out
}

/// The file's table with its `extends` chain merged in (the file's own keys
/// win, section by section).
fn read_table(path: &Path, depth: usize) -> Result<toml::Table, ConfigError> {
    let shown = path.display().to_string();
    if depth > MAX_EXTENDS_DEPTH {
        return Err(ConfigError::Shape {
            origin: shown,
            message: format!("`extends` goes deeper than {MAX_EXTENDS_DEPTH} files (a loop?)"),
        });
    }
    let meta =
        std::fs::metadata(path).map_err(|e| ConfigError::Read { path: shown.clone(), message: e.to_string() })?;
    if !meta.is_file() {
        return Err(ConfigError::Read { path: shown, message: "not a regular file".into() });
    }
    if meta.len() > MAX_CONFIG_BYTES {
        return Err(ConfigError::Read {
            path: shown,
            message: format!("{} bytes; a config may have at most {MAX_CONFIG_BYTES}", meta.len()),
        });
    }
    let text =
        std::fs::read_to_string(path).map_err(|e| ConfigError::Read { path: shown.clone(), message: e.to_string() })?;
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse { path: shown.clone(), message: e.message().to_string() })?;
    match table.remove("extends") {
        None => Ok(table),
        Some(toml::Value::String(base)) => {
            let base_path = path.parent().unwrap_or(Path::new(".")).join(base);
            let mut merged = read_table(&base_path, depth + 1)?;
            merge(&mut merged, table);
            Ok(merged)
        }
        Some(other) => {
            Err(ConfigError::Shape { origin: shown, message: format!("`extends` must be a file name, not {other}") })
        }
    }
}

/// Every `section.key` of the layout: the defaults' keys (no key is unset
/// by default).
fn known_keys() -> BTreeSet<String> {
    flatten(&toml_value(&TrainConfig::default())).into_keys().collect()
}

/// `over`'s keys into `base`, tables merged key by key.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// `section.key=value`: the value as TOML (a number, a boolean, a quoted
/// string, an array), or as a bare string when it is none of them.
fn apply_set(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let err = |message: String| ConfigError::Set { assignment: assignment.chars().take(200).collect(), message };
    let (key, raw) = assignment.split_once('=').ok_or_else(|| err("expected section.key=value".into()))?;
    let parts: Vec<&str> = key.trim().split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err("empty key part".into()));
    }
    let value: toml::Value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(raw.into())),
        Err(_) => toml::Value::String(raw.into()),
    };
    let known = known_keys();
    let joined = parts.join(".");
    if !known.contains(&joined) {
        let section = parts[0];
        let mut near: Vec<&str> =
            known.iter().filter(|k| k.starts_with(&format!("{section}."))).map(String::as_str).collect();
        near.truncate(40);
        let hint = if near.is_empty() {
            "sections: episodes, run, learner, tuning, schedule, select".to_string()
        } else {
            format!("keys of [{section}]: {}", near.join(", "))
        };
        return Err(err(format!("no key {joined}; {hint}")));
    }
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| err(format!("{p} is not a section")))?;
    }
    t.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_papers_section_4_3_values_and_round_trip_through_toml() {
        let c = TrainConfig::default();
        let (l, t) = (c.learner, c.tuning);
        assert_eq!((l.batch_size, l.policy_delay), (250, 2));
        assert_eq!((l.gamma, t.tau, t.actor_lr, l.critic1_lr, l.critic2_lr), (0.998, 1e-3, 1e-4, 1e-3, 1.5e-3));
        assert_eq!((t.noise_std_nm, t.noise_decay_per_step, t.updates_per_step), (0.35, 1e-6, 1.0));
        assert_eq!(
            (c.run.algo, c.run.reward, c.run.terrain.as_str(), c.episodes),
            (Algo::Td3, RewardKind::R0, "training", 3000)
        );
        assert!(c.validate().is_ok());
        let back = TrainConfig::parse(&c.to_toml(), "round trip", &[]).unwrap();
        assert_eq!(back, c);
        // An empty file is the defaults.
        assert_eq!(TrainConfig::parse("", "empty", &[]).unwrap(), c);
        assert_eq!([0, 1, 2].map(|k| l.critic_lr(k)), [1e-3, 1.5e-3, 1e-3]);
    }

    #[test]
    fn exploration_noise_decays_multiplicatively_to_its_floor() {
        let t = TuningConfig::default();
        assert_eq!(t.noise_std_after(0), 0.35);
        let after = t.noise_std_after(1_000_000);
        assert!((after - 0.35 * (-1.0f64).exp()).abs() < 1e-6, "{after}");
        assert_eq!(t.noise_std_after(100_000_000), t.noise_std_min_nm);
    }

    #[test]
    fn a_bad_value_or_an_unknown_key_is_named() {
        let e = TrainConfig::parse("[learner]\ngamma = 1.5\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("learner.gamma") && e.contains("1.5"), "{e}");
        let e = TrainConfig::parse("[tuning]\ntau = 0\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("tuning.tau"), "{e}");
        let e = TrainConfig::parse("[schedule]\nmirror_prob = 2.0\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("schedule.mirror_prob"), "{e}");
        let e = TrainConfig::parse("[schedule]\ngenerated_terrain_gate_prob = 1.5\n", "f", &[]).unwrap_err();
        assert!(e.to_string().contains("schedule.generated_terrain_gate_prob"), "{e}");
        let e = TrainConfig::parse("[schedule]\ndemo_episode_prob = -0.1\n", "f", &[]).unwrap_err();
        assert!(e.to_string().contains("schedule.demo_episode_prob"), "{e}");
        let e = TrainConfig::parse("[tuning]\nreplay_capacity = 10\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("tuning.replay_capacity") && e.contains("one mini-batch"), "{e}");
        let e = TrainConfig::parse("[learner]\ngama = 0.9\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("gama"), "{e}");
        let e = TrainConfig::parse("", "f", &["learner.gama=0.9".into()]).unwrap_err().to_string();
        assert!(e.contains("no key learner.gama") && e.contains("learner.gamma"), "{e}");
        let e = TrainConfig::parse("", "f", &["episodes".into()]).unwrap_err().to_string();
        assert!(e.contains("section.key=value"), "{e}");
    }

    #[test]
    fn the_old_chains_keys_are_refused_by_name() {
        for (text, key) in [
            ("[init]\nactor = \"a.onnx\"\n", "init.actor"),
            ("[init]\nseed_replays = [\"runs/ft-A\"]\n", "init.seed_replays"),
            ("[schedule]\nactor_frozen_updates = 10\n", "schedule.actor_frozen_updates"),
            ("[schedule]\ngenerated_terrain_min_difficulty = 0.6\n", "schedule.generated_terrain_min_difficulty"),
        ] {
            let e = TrainConfig::parse(text, "f", &[]).unwrap_err().to_string();
            assert!(e.contains(&format!("unknown key {key}")), "{e}");
        }
    }

    #[test]
    fn set_overrides_a_key_with_a_typed_value() {
        let c = TrainConfig::parse(
            "[tuning]\ntau = 0.005\n",
            "f",
            &["tuning.tau=0.002".into(), "run.terrain=test1".into(), "run.algo=\"sac\"".into(), "episodes=7".into()],
        )
        .unwrap();
        assert_eq!((c.tuning.tau, c.run.terrain.as_str(), c.run.algo, c.episodes), (0.002, "test1", Algo::Sac, 7));
        let d = c.with_sets("kept", &["tuning.tau=0.003".into()]).unwrap();
        assert_eq!(d, TrainConfig { tuning: TuningConfig { tau: 0.003, ..c.tuning }, ..c.clone() });
    }

    #[test]
    fn a_resume_refuses_a_changed_fixed_key_by_name_and_accepts_a_tuning_change() {
        let was = TrainConfig::default();
        let now = TrainConfig { learner: LearnerConfig { gamma: 0.99, ..was.learner }, ..was.clone() };
        let e = now.check_resume(&was).unwrap_err().to_string();
        assert_eq!(e, "key learner.gamma differs: was 0.998, now 0.99 (a resumed run keeps its learner settings; start a new run to change it)");
        let now = TrainConfig { run: RunConfig { terrain: "test1".into(), ..was.run.clone() }, ..was.clone() };
        assert!(now.check_resume(&was).unwrap_err().to_string().contains("key run.terrain differs"));
        let now = TrainConfig {
            episodes: 9000,
            tuning: TuningConfig { tau: 0.01, ..was.tuning },
            schedule: ScheduleConfig { mirror_prob: 0.5, ..was.schedule },
            ..was.clone()
        };
        assert!(now.check_resume(&was).is_ok());
    }

    #[test]
    fn a_file_extends_another_and_its_keys_win() {
        let dir = std::env::temp_dir().join(format!("sttw-config-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("base.toml"), "episodes = 100\n[tuning]\ntau = 0.005\nactor_lr = 2e-4\n").unwrap();
        std::fs::write(dir.join("arm.toml"), "extends = \"base.toml\"\n[tuning]\ntau = 0.002\n").unwrap();
        let c = TrainConfig::load(&dir.join("arm.toml"), &[]).unwrap();
        assert_eq!((c.episodes, c.tuning.tau, c.tuning.actor_lr), (100, 0.002, 2e-4));
        std::fs::write(dir.join("loop.toml"), "extends = \"loop.toml\"\n").unwrap();
        let e = TrainConfig::load(&dir.join("loop.toml"), &[]).unwrap_err().to_string();
        assert!(e.contains("deeper than"), "{e}");
        let e = TrainConfig::load(&dir.join("missing.toml"), &[]).unwrap_err().to_string();
        assert!(e.contains("missing.toml"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn every_committed_recipe_reads() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
        let mut files = vec![root.join("generalist.toml"), root.join("paper.toml"), root.join("study-base.toml")];
        for study in ["study-algorithms", "study-gamma", "study-rewards"] {
            for e in std::fs::read_dir(root.join(study)).unwrap() {
                files.push(e.unwrap().path());
            }
        }
        for f in &files {
            TrainConfig::load(f, &[]).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        }
        assert!(files.len() >= 13, "{files:?}");
    }
}
