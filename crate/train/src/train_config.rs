//! A training run as a file: one [`TrainConfig`] (TOML, `experiments/*.toml`)
//! holds everything a run does — the learner, the algorithm, the schedule,
//! the initialisation, the terrains, the reward, the seed and the episode
//! budget — so a recipe is a file, not a command line (docs/training.md).
//!
//! What a run may change when it is resumed is split from what it may not
//! *by type*: [`RunConfig`], [`LearnerConfig`] and [`InitConfig`] are fixed
//! for the life of a run ([`TrainConfig::fixed`]); the `episodes` budget,
//! [`TuningConfig`] and [`ScheduleConfig`] may change. A resumed run whose
//! fixed part differs is refused by one generic check,
//! [`TrainConfig::check_resume`]: "key learner.gamma differs: was 0.998,
//! now 0.99".
//!
//! Defaults live in one place: every key left out of a file takes the value
//! of the `Default` impls below (the paper's §4.3 values where the paper
//! gives one: see [`Td3Config`]). A file may start from another with
//! `extends = "other.toml"` (a path relative to the file); its own keys then
//! replace the other's, section by section.

use crate::algo::{Algo, AlgoConfig};
use crate::config::{ScheduleConfig, Td3Config};
use crate::trainer::TrainState;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use sttw_core::env::RewardKind;

/// Largest config file read, bytes (a recipe is a page of text).
pub const MAX_CONFIG_BYTES: u64 = 256 * 1024;
/// Deepest chain of `extends` followed (a loop is refused before this).
const MAX_EXTENDS_DEPTH: usize = 8;
/// The name of the config a run keeps in its directory.
pub const RUN_CONFIG_FILE: &str = "config.toml";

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
    pub init: InitConfig,
    pub tuning: TuningConfig,
    pub schedule: ScheduleConfig,
    pub select: SelectConfig,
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
}

impl Default for SelectConfig {
    fn default() -> Self {
        Self { suite: "bench/validation".into(), last_snapshots: 10, average_of: 5, gate: "bench/paper".into() }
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

/// The learner's structure and its settings that cannot change under a
/// live replay and optimiser state: fixed for the life of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfig {
    pub gamma: f64,
    pub batch_size: usize,
    pub critic1_lr: f64,
    pub critic2_lr: f64,
    pub policy_delay: u64,
    pub target_noise_std_nm: f64,
    pub target_noise_clip_nm: f64,
    /// Random-action steps before learning (0 where the run starts from an
    /// actor: it explores with that actor from the first step).
    pub warmup_steps: u64,
    /// The algorithms' own settings (SAC's temperature, DDQN's ε).
    pub algo: AlgoConfig,
}

/// Where a new run starts from; read only when the run starts, and fixed
/// for its life (a resumed run has its own networks and replay).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitConfig {
    /// An exported actor (`sttw export`'s ONNX) to start from, with fresh
    /// critics; hold it with `schedule.actor_frozen_updates`.
    pub actor: Option<PathBuf>,
    /// Other runs' experience to start the replay with: run or checkpoint
    /// directories (their replay.bin) or replay files, marked foreign so
    /// the TD3+BC anchor never pulls toward them.
    pub seed_replays: Vec<PathBuf>,
    /// Draw this share of every mini-batch from the seeded transitions,
    /// held apart from the run's own ring (RLPD's symmetric sampling at
    /// 0.5); 0: they go into the ring with the run's own.
    pub seed_replay_share: f64,
}

/// Settings a resumed run may change (to release a held actor, to shake a
/// run out of a plateau).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuningConfig {
    pub tau: f64,
    pub actor_lr: f64,
    /// Gradient updates per env step (the paper: 1).
    pub updates_per_step: f64,
    pub noise_std_nm: f64,
    pub noise_decay_per_step: f64,
    pub noise_std_min_nm: f64,
    /// Ornstein–Uhlenbeck θ per control step (0: white noise, the paper's).
    pub noise_ou_theta: f64,
    /// TD3+BC's weight α (0: plain TD3, the paper's).
    pub bc_alpha: f64,
    /// Replay capacity, transitions; on resume the buffer is resized,
    /// keeping the newest.
    pub replay_capacity: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self::from_parts(
            &Td3Config::default(),
            &ScheduleConfig::default(),
            Algo::default(),
            AlgoConfig::default(),
            RewardKind::default(),
            "training",
            0,
            DEFAULT_EPISODES,
        )
    }
}

/// The episode budget of a run that names none (the paper trained ~3000).
pub const DEFAULT_EPISODES: u64 = 3000;

impl Default for RunConfig {
    fn default() -> Self {
        TrainConfig::default().run
    }
}

impl Default for LearnerConfig {
    fn default() -> Self {
        TrainConfig::default().learner
    }
}

impl Default for TuningConfig {
    fn default() -> Self {
        TrainConfig::default().tuning
    }
}

/// The fixed part of a config, as one value to compare (see
/// [`TrainConfig::check_resume`]).
#[derive(Debug, Serialize)]
pub struct FixedConfig<'a> {
    pub run: &'a RunConfig,
    pub learner: &'a LearnerConfig,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub init: Option<&'a InitConfig>,
}

impl TrainConfig {
    #[allow(clippy::too_many_arguments)]
    fn from_parts(
        c: &Td3Config,
        schedule: &ScheduleConfig,
        algo: Algo,
        algo_config: AlgoConfig,
        reward: RewardKind,
        terrain: &str,
        seed: u64,
        episodes: u64,
    ) -> Self {
        Self {
            episodes,
            run: RunConfig { algo, reward, terrain: terrain.into(), seed },
            learner: LearnerConfig {
                gamma: c.gamma,
                batch_size: c.batch_size,
                critic1_lr: c.critic1_lr,
                critic2_lr: c.critic2_lr,
                policy_delay: c.policy_delay,
                target_noise_std_nm: c.target_noise_std_nm,
                target_noise_clip_nm: c.target_noise_clip_nm,
                warmup_steps: c.warmup_steps,
                algo: algo_config,
            },
            init: InitConfig { seed_replay_share: c.foreign_share, ..InitConfig::default() },
            tuning: TuningConfig {
                tau: c.tau,
                actor_lr: c.actor_lr,
                updates_per_step: c.updates_per_step,
                noise_std_nm: c.noise_std_nm,
                noise_decay_per_step: c.noise_decay_per_step,
                noise_std_min_nm: c.noise_std_min_nm,
                noise_ou_theta: c.noise_ou_theta,
                bc_alpha: c.bc_alpha,
                replay_capacity: c.replay_capacity,
            },
            schedule: *schedule,
            select: SelectConfig::default(),
        }
    }

    /// The config of a run as its checkpoint's state records it: what a
    /// run started before config files existed is compared against (its
    /// `init` is unknown, so left default).
    pub fn from_state(state: &TrainState) -> Self {
        Self::from_parts(
            &state.config,
            &state.schedule,
            state.algo,
            state.algo_config,
            state.reward,
            &state.terrain,
            state.seed,
            state.episodes,
        )
    }

    /// The learner's settings ([`Td3Config`], what the learners and the
    /// checkpoint's state hold).
    pub fn td3_config(&self) -> Td3Config {
        let (l, t) = (&self.learner, &self.tuning);
        Td3Config {
            gamma: l.gamma,
            batch_size: l.batch_size,
            tau: t.tau,
            actor_lr: t.actor_lr,
            critic1_lr: l.critic1_lr,
            critic2_lr: l.critic2_lr,
            policy_delay: l.policy_delay,
            noise_std_nm: t.noise_std_nm,
            noise_decay_per_step: t.noise_decay_per_step,
            noise_std_min_nm: t.noise_std_min_nm,
            noise_ou_theta: t.noise_ou_theta,
            target_noise_std_nm: l.target_noise_std_nm,
            target_noise_clip_nm: l.target_noise_clip_nm,
            replay_capacity: t.replay_capacity,
            warmup_steps: l.warmup_steps,
            updates_per_step: t.updates_per_step,
            bc_alpha: t.bc_alpha,
            foreign_share: self.init.seed_replay_share,
        }
    }

    /// The part a resumed run may not change; `with_init`: whether the
    /// initialisation is known (it is not for a run from before config
    /// files).
    pub fn fixed(&self, with_init: bool) -> FixedConfig<'_> {
        FixedConfig { run: &self.run, learner: &self.learner, init: with_init.then_some(&self.init) }
    }

    /// Refuses resuming the run whose config was `was` with this one where
    /// any fixed key differs, naming the first.
    pub fn check_resume(&self, was: &TrainConfig, was_has_init: bool) -> Result<(), ConfigError> {
        let old = flatten(&toml_value(&was.fixed(was_has_init)));
        let new = flatten(&toml_value(&self.fixed(was_has_init)));
        let keys: std::collections::BTreeSet<&String> = old.keys().chain(new.keys()).collect();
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

    /// Every rule a config must keep, each error naming its key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.episodes == 0 {
            return Err(invalid("episodes", 0, "must be at least 1"));
        }
        if self.run.terrain.trim().is_empty() {
            return Err(invalid("run.terrain", "\"\"", "must name a built-in terrain or a terrain file"));
        }
        if self.init.actor.is_some() && self.run.algo != Algo::Td3 {
            return Err(invalid(
                "init.actor",
                self.init.actor.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
                "only a TD3 run can start from an exported actor",
            ));
        }
        if self.select.last_snapshots == 0 {
            return Err(invalid("select.last_snapshots", 0, "must be at least 1"));
        }
        if self.select.average_of == 0 {
            return Err(invalid("select.average_of", 0, "must be at least 1 (1: no averaged candidates)"));
        }
        if self.select.suite.trim().is_empty() {
            return Err(invalid("select.suite", "\"\"", "must name a validation split (bench/validation)"));
        }
        if self.init.seed_replay_share > 0.0 && self.init.seed_replays.is_empty() {
            return Err(invalid("init.seed_replay_share", self.init.seed_replay_share, "needs init.seed_replays"));
        }
        let keyed = |field: &str| self.key_of(field);
        self.td3_config().validate().map_err(|e| match e {
            crate::TrainError::BadConfig { field, value, rule } => invalid(&keyed(field), value, rule),
            other => ConfigError::Invalid { key: "?".into(), value: String::new(), rule: other.to_string() },
        })?;
        self.schedule.validate().map_err(|e| match e {
            crate::TrainError::BadConfig { field, value, rule } => invalid(&format!("schedule.{field}"), value, rule),
            other => ConfigError::Invalid { key: "schedule".into(), value: String::new(), rule: other.to_string() },
        })?;
        Ok(())
    }

    /// The `section.key` of a [`Td3Config`] field in this file's layout.
    fn key_of(&self, field: &str) -> String {
        let table = toml_value(self);
        let sections = ["learner", "tuning", "init"];
        let alias = if field == "foreign_share" { "seed_replay_share" } else { field };
        sections
            .iter()
            .find(|s| table.get(**s).and_then(|t| t.get(alias)).is_some())
            .map(|s| format!("{s}.{alias}"))
            .unwrap_or_else(|| field.to_string())
    }

    /// The config as TOML text (what a run directory keeps).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# the config could not be written as TOML: {e}\n"))
    }

    /// Reads the config file at `path` (following `extends`), applies the
    /// `--set section.key=value` assignments in order, and validates the
    /// result. Paths inside (`run.terrain` when a file, `init.*`) are left
    /// as written: relative to where the command runs.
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

    fn from_table(table: toml::Table, origin: &str) -> Result<Self, ConfigError> {
        // Every key must be one of the layout's ([schedule] is also what
        // old checkpoints' states hold, so its type cannot refuse unknown
        // fields itself).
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
fn flatten(v: &toml::Value) -> std::collections::BTreeMap<String, toml::Value> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut std::collections::BTreeMap<String, toml::Value>) {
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
    let mut out = std::collections::BTreeMap::new();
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

/// Every `section.key` of the layout: the defaults' keys and the ones unset
/// by default.
fn known_keys() -> std::collections::BTreeSet<String> {
    let mut keys: std::collections::BTreeSet<String> =
        flatten(&toml_value(&TrainConfig::default())).into_keys().collect();
    keys.insert("init.actor".to_string());
    keys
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
            "sections: episodes, run, learner, init, tuning, schedule".to_string()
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
    fn the_defaults_are_the_papers_and_round_trip_through_toml() {
        let c = TrainConfig::default();
        assert_eq!(c.td3_config(), Td3Config::default(), "the config maps back onto the learner's defaults exactly");
        assert_eq!(
            (c.run.algo, c.run.reward, c.run.terrain.as_str(), c.episodes),
            (Algo::Td3, RewardKind::R0, "training", 3000)
        );
        let back = TrainConfig::parse(&c.to_toml(), "round trip", &[]).unwrap();
        assert_eq!(back, c);
        // An empty file is the defaults.
        assert_eq!(TrainConfig::parse("", "empty", &[]).unwrap(), c);
    }

    #[test]
    fn a_bad_value_or_an_unknown_key_is_named() {
        let e = TrainConfig::parse("[learner]\ngamma = 1.5\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("learner.gamma") && e.contains("1.5"), "{e}");
        let e = TrainConfig::parse("[tuning]\ntau = 0\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("tuning.tau"), "{e}");
        let e = TrainConfig::parse("[schedule]\nmirror_prob = 2.0\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("schedule.mirror_prob"), "{e}");
        let e = TrainConfig::parse("[learner]\ngama = 0.9\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("gama"), "{e}");
        let e = TrainConfig::parse("[init]\nseed_replay_share = 0.5\n", "f", &[]).unwrap_err().to_string();
        assert!(e.contains("init.seed_replay_share") && e.contains("needs init.seed_replays"), "{e}");
        let e = TrainConfig::parse("", "f", &["learner.gama=0.9".into()]).unwrap_err().to_string();
        assert!(e.contains("no key learner.gama") && e.contains("learner.gamma"), "{e}");
        let e = TrainConfig::parse("", "f", &["episodes".into()]).unwrap_err().to_string();
        assert!(e.contains("section.key=value"), "{e}");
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
    }

    #[test]
    fn a_resume_refuses_a_changed_fixed_key_by_name_and_accepts_a_tuning_change() {
        let was = TrainConfig::default();
        let now = TrainConfig { learner: LearnerConfig { gamma: 0.99, ..was.learner }, ..was.clone() };
        let e = now.check_resume(&was, true).unwrap_err().to_string();
        assert_eq!(e, "key learner.gamma differs: was 0.998, now 0.99 (a resumed run keeps its learner settings; start a new run to change it)");
        let now = TrainConfig { run: RunConfig { terrain: "test1".into(), ..was.run.clone() }, ..was.clone() };
        assert!(now.check_resume(&was, true).unwrap_err().to_string().contains("key run.terrain differs"));
        let now =
            TrainConfig { init: InitConfig { actor: Some("a.onnx".into()), ..Default::default() }, ..was.clone() };
        assert!(now
            .check_resume(&was, true)
            .unwrap_err()
            .to_string()
            .contains("key init.actor differs: was (unset), now \"a.onnx\""));
        // Unknown init (a run from before config files): not compared.
        assert!(now.check_resume(&was, false).is_ok());
        let now = TrainConfig {
            episodes: 9000,
            tuning: TuningConfig { tau: 0.01, ..was.tuning },
            schedule: ScheduleConfig { mirror_prob: 0.5, ..was.schedule },
            ..was.clone()
        };
        assert!(now.check_resume(&was, true).is_ok());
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
}
