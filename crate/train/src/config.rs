//! Every hyperparameter of training, once, with the paper's value (§4.3) as
//! the default where the paper gives one and our choice, argued, where it
//! does not.

use serde::{Deserialize, Serialize};

/// TD3 (§3.5) with the settings of §4.3.
///
/// Actions inside the learner are normalised to [−1, 1]; the environment
/// receives `action × max_steer_torque_nm` (the paper's "information
/// processing module converts the action into the steering torque", §3.5).
/// Noise levels are given in N m and scaled by the same bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Td3Config {
    /// Discount factor γ of eq. (5) (§4.3: 0.998).
    pub gamma: f64,
    /// Mini-batch size K of eqs. (4) and (6) (§4.3: 250).
    pub batch_size: usize,
    /// Soft target update factor τ of eqs. (7)–(8) (§4.3: 1e-3).
    pub tau: f64,
    /// Actor learning rate (§4.3: 1e-4).
    pub actor_lr: f64,
    /// Learning rate of critic 1 (§4.3: 1e-3).
    pub critic1_lr: f64,
    /// Learning rate of critic 2 (§4.3: 1.5e-3).
    pub critic2_lr: f64,
    /// Actor and target updates happen every `policy_delay` critic updates
    /// (§3.5 steps 6–7: every 2 steps).
    pub policy_delay: u64,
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
    #[serde(default)]
    pub noise_ou_theta: f64,
    /// Target policy smoothing noise ε of eq. (5), std, N m (not in the
    /// paper; MATLAB's TD3 default, 0.2 in action units).
    pub target_noise_std_nm: f64,
    /// ε is clipped to ±this, N m, before it is added (MATLAB's default
    /// ±0.5); the sum is then clipped to the action bounds as eq. (5) says.
    pub target_noise_clip_nm: f64,
    /// Replay buffer capacity, transitions (not in the paper). Grids are
    /// stored bit-packed (≈ 0.45 kB per transition with both grids), so
    /// 10⁶ transitions take ≈ 450 MB.
    pub replay_capacity: usize,
    /// Env steps with uniformly random actions before learning starts (not
    /// in the paper): enough to fill several mini-batches with crashes and
    /// short runs of every kind.
    pub warmup_steps: u64,
    /// Gradient updates per env step (the paper: 1). Fractions mean one
    /// update every 1/x steps: our compute budget may need that.
    pub updates_per_step: f64,
    /// Behaviour-cloning weight α of TD3+BC (Fujimoto & Gu 2021): the
    /// actor minimises −λ·Q(s, μ(s)) + (μ(s) − a)² with λ = α / mean|Q|
    /// and `a` the replay's action (the actor's own transitions only, not
    /// demonstrations). Online it keeps the actor near what it recently did
    /// (a trust region), for a fine-tune from an exported actor whose fresh
    /// critics would otherwise pull it off (in our first
    /// such run the deterministic evaluation on the training terrain went
    /// from passing to falling off within 100 episodes of the actor's
    /// release, and the validation score to 0). 0, the default and the paper's:
    /// plain TD3.
    #[serde(default)]
    pub bc_alpha: f64,
    /// Share of each mini-batch drawn from the seeded transitions of other
    /// runs (`--seed-replay`), kept apart from the run's own ring and never
    /// overwritten; the rest from the ring (RLPD's symmetric sampling, Ball
    /// et al. 2023, at 0.5). 0, the default: the seeded transitions go into
    /// the ring and are drawn uniformly with the run's own.
    #[serde(default)]
    pub foreign_share: f64,
}

impl Default for Td3Config {
    fn default() -> Self {
        Self {
            gamma: 0.998,
            batch_size: 250,
            tau: 1e-3,
            actor_lr: 1e-4,
            critic1_lr: 1e-3,
            critic2_lr: 1.5e-3,
            policy_delay: 2,
            noise_std_nm: 0.35,
            noise_decay_per_step: 1e-6,
            noise_std_min_nm: 0.01,
            noise_ou_theta: 0.0,
            target_noise_std_nm: 0.2,
            target_noise_clip_nm: 0.5,
            replay_capacity: 1_000_000,
            warmup_steps: 5_000,
            updates_per_step: 1.0,
            bc_alpha: 0.0,
            foreign_share: 0.0,
        }
    }
}

/// Adam's constants (PyTorch's and MATLAB's defaults; the paper names only
/// the learning rates).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdamConfig {
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self { beta1: 0.9, beta2: 0.999, eps: 1e-8 }
    }
}

/// How the training command schedules its side work.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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
    #[serde(default)]
    pub explore_start_prob: f64,
    /// An exploring start is shifted sideways by a uniform draw in ±this, m
    /// (0: none), so that states beside the baseline's line, where the
    /// policy's own runs go, are started from too.
    #[serde(default)]
    pub explore_start_offset_m: f64,
    /// … and turned by a uniform draw in ±this, rad.
    #[serde(default)]
    pub explore_start_yaw_rad: f64,
    /// Seeded generated terrains trained on besides the main one (0: the
    /// paper's single training terrain). Their seeds and difficulties are
    /// fixed by their index, so a resumed run rebuilds the same set.
    #[serde(default)]
    pub generated_terrains: u32,
    /// Probability that a training episode runs on one of the generated
    /// terrains (uniformly chosen).
    #[serde(default)]
    pub generated_terrain_prob: f64,
    /// Probability that a sampled transition is mirrored left ↔ right
    /// before an update (`env::observation::S_B_MIRROR_SIGN`): the task is
    /// symmetric, so this doubles the data and removes any left/right bias
    /// of the terrains trained on. 0 is the paper's (no augmentation).
    #[serde(default)]
    pub mirror_prob: f64,
    /// Generated terrains easier than this are not drawn (a curriculum on
    /// the hard end; difficulties run over [`GENERATED_DIFFICULTY`], so a
    /// floor above its top keeps only the hardest terrain). 0: all, the
    /// earlier runs' stream, unchanged.
    #[serde(default)]
    pub generated_terrain_min_difficulty: f64,
    /// Probability that a generated draw keeps to that minimum; the other
    /// draws take any generated terrain (a mixed curriculum: the hard end
    /// more often without losing the rest, which a run on the hard end
    /// alone partly forgot). 1, the default: every draw keeps to it.
    #[serde(default = "default_hard_prob")]
    pub generated_terrain_min_difficulty_prob: f64,
    /// Probability that a generated draw keeps to the runways with a gate
    /// (within the difficulty drawn for): on held-out runways the trained
    /// controller fails those most (docs/training.md, "Deviations"). 0, the default: no such draw,
    /// the earlier runs' stream, unchanged. Where no generated runway has
    /// a gate, the draw takes any.
    #[serde(default)]
    pub generated_terrain_gate_prob: f64,
    /// The actor stays as it is for the first this many updates of the run
    /// while the critics learn (see `Learner::set_actor_frozen`): for a run
    /// started from an exported actor with fresh critics. 0: never frozen.
    #[serde(default)]
    pub actor_frozen_updates: u64,
    /// Share of episodes driven by the classical baseline (Ryou's polygon
    /// decomposition + pure pursuit + lean PID, the one behind the
    /// exploring starts) instead of the actor, with the same exploration
    /// noise, on terrains it finishes; its transitions go into the replay
    /// like any other (demonstrations in the replay, as in DDPGfD, Večerík
    /// et al. 2017). Why: on the hard generated terrains the actor finishes
    /// about one in ten, so the critics hardly see what follows a narrow
    /// diagonal taken well. The TD3+BC anchor (`Td3Config::bc_alpha`) keeps
    /// to the actor's own transitions: pulled toward the baseline's actions
    /// too, the actor fell apart (docs/training.md, "Deviations"). Such episodes never count as
    /// passes nor enter the averages. 0, the default: the actor only.
    #[serde(default)]
    pub demo_episode_prob: f64,
    /// The hardest generated training runway's difficulty: the generated
    /// runways' difficulties spread evenly from [`GENERATED_DIFFICULTY`]'s
    /// low end up to this. 0.9, the default: the earlier runs' set.
    #[serde(default = "default_max_difficulty")]
    pub generated_terrain_max_difficulty: f64,
    /// Keep the actor as an exported ONNX file every this many episodes,
    /// `RUN/actors/actor-EEEEEE.onnx` (checkpoints are overwritten; these
    /// stay): what `sttw select` chooses among. 0, the default: none.
    #[serde(default)]
    pub actor_snapshot_every_episodes: u64,
}

fn default_max_difficulty() -> f64 {
    GENERATED_DIFFICULTY.1
}

fn default_hard_prob() -> f64 {
    1.0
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
            mirror_prob: 0.0,
            generated_terrain_min_difficulty: 0.0,
            generated_terrain_min_difficulty_prob: default_hard_prob(),
            generated_terrain_gate_prob: 0.0,
            actor_frozen_updates: 0,
            demo_episode_prob: 0.0,
            generated_terrain_max_difficulty: default_max_difficulty(),
            actor_snapshot_every_episodes: 0,
        }
    }
}

impl ScheduleConfig {
    /// Checks the probabilities; names the first that is wrong.
    pub fn validate(&self) -> Result<(), super::TrainError> {
        for (field, p) in [
            ("explore_start_prob", self.explore_start_prob),
            ("generated_terrain_prob", self.generated_terrain_prob),
            ("mirror_prob", self.mirror_prob),
            ("generated_terrain_min_difficulty_prob", self.generated_terrain_min_difficulty_prob),
            ("generated_terrain_gate_prob", self.generated_terrain_gate_prob),
            ("demo_episode_prob", self.demo_episode_prob),
        ] {
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(super::TrainError::BadConfig { field, value: p, rule: "must be a probability in [0, 1]" });
            }
        }
        for (field, v) in [
            ("explore_start_offset_m", self.explore_start_offset_m),
            ("explore_start_yaw_rad", self.explore_start_yaw_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(super::TrainError::BadConfig {
                    field,
                    value: v,
                    rule: "must be a non-negative finite number",
                });
            }
        }
        let top = self.generated_terrain_max_difficulty;
        if !(top.is_finite() && (GENERATED_DIFFICULTY.0..=1.0).contains(&top)) {
            return Err(super::TrainError::BadConfig {
                field: "generated_terrain_max_difficulty",
                value: top,
                rule: "must be a difficulty in [0.2, 1] (the set starts at 0.2)",
            });
        }
        let d = self.generated_terrain_min_difficulty;
        if !(d.is_finite() && (0.0..=1.0).contains(&d)) {
            return Err(super::TrainError::BadConfig {
                field: "generated_terrain_min_difficulty",
                value: d,
                rule: "must be a difficulty in [0, 1]",
            });
        }
        Ok(())
    }
}

/// Range the generated training terrains' difficulties spread evenly over.
pub const GENERATED_DIFFICULTY: (f64, f64) = (0.2, 0.9);

/// Seed and difficulty of generated training terrain `index` (of `count`):
/// difficulties spread evenly from [`GENERATED_DIFFICULTY`]'s low end to
/// `max_difficulty`, seeds far from the ones `sttw terrain gen` users pick
/// by hand (and from the benchmark's, `bench/`).
pub fn generated_terrain_seed(index: u32, count: u32, max_difficulty: f64) -> (u64, f64) {
    const SEED_BASE: u64 = 1_000_000;
    let (lo, hi) = (GENERATED_DIFFICULTY.0, max_difficulty);
    let d = if count <= 1 { lo } else { lo + (hi - lo) * index as f64 / (count - 1) as f64 };
    (SEED_BASE + index as u64, d)
}

/// Index of the first of `count` generated terrains at or above
/// `min_difficulty` (difficulty rises with the index), never past the last
/// one, so that a draw always has a terrain.
pub fn first_generated_at_difficulty(count: u32, min_difficulty: f64, max_difficulty: f64) -> u32 {
    if min_difficulty <= 0.0 {
        return 0;
    }
    (0..count)
        .find(|&i| generated_terrain_seed(i, count, max_difficulty).1 >= min_difficulty - 1e-12)
        .unwrap_or(count.saturating_sub(1))
}

impl Td3Config {
    /// Checks every field's range; names the first that is wrong.
    pub fn validate(&self) -> Result<(), super::TrainError> {
        let bad = |field: &'static str, value: f64, rule: &'static str| {
            Err(super::TrainError::BadConfig { field, value, rule })
        };
        let unit = |x: f64| x.is_finite() && x > 0.0 && x <= 1.0;
        if !unit(self.gamma) {
            return bad("gamma", self.gamma, "must be in (0, 1]");
        }
        if self.batch_size == 0 {
            return bad("batch_size", 0.0, "must be at least 1");
        }
        if !unit(self.tau) {
            return bad("tau", self.tau, "must be in (0, 1]");
        }
        for (field, lr) in
            [("actor_lr", self.actor_lr), ("critic1_lr", self.critic1_lr), ("critic2_lr", self.critic2_lr)]
        {
            if !(lr.is_finite() && lr > 0.0) {
                return bad(field, lr, "must be a positive learning rate");
            }
        }
        if self.policy_delay == 0 {
            return bad("policy_delay", 0.0, "must be at least 1");
        }
        if !(self.bc_alpha.is_finite() && self.bc_alpha >= 0.0) {
            return bad("bc_alpha", self.bc_alpha, "must be a finite non-negative weight");
        }
        for (field, v) in [
            ("noise_std_nm", self.noise_std_nm),
            ("noise_std_min_nm", self.noise_std_min_nm),
            ("target_noise_std_nm", self.target_noise_std_nm),
            ("target_noise_clip_nm", self.target_noise_clip_nm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v, "must be a finite non-negative std");
            }
        }
        if !(self.noise_ou_theta.is_finite() && (0.0..=1.0).contains(&self.noise_ou_theta)) {
            return bad("noise_ou_theta", self.noise_ou_theta, "must be in [0, 1] (0: white noise)");
        }
        if !(self.noise_decay_per_step.is_finite() && (0.0..1.0).contains(&self.noise_decay_per_step)) {
            return bad("noise_decay_per_step", self.noise_decay_per_step, "must be in [0, 1)");
        }
        if !(self.foreign_share.is_finite() && (0.0..1.0).contains(&self.foreign_share)) {
            return bad("foreign_share", self.foreign_share, "must be in [0, 1)");
        }
        if self.replay_capacity < self.batch_size {
            return bad("replay_capacity", self.replay_capacity as f64, "must hold at least one mini-batch");
        }
        if !(self.updates_per_step.is_finite() && self.updates_per_step > 0.0 && self.updates_per_step <= 64.0) {
            return bad("updates_per_step", self.updates_per_step, "must be in (0, 64]");
        }
        Ok(())
    }

    /// The learning rate of critic `k` (from 0): `critic1_lr` for the
    /// first, third, …, `critic2_lr` for the second, fourth, ….
    pub fn critic_lr(&self, k: usize) -> f64 {
        if k.is_multiple_of(2) {
            self.critic1_lr
        } else {
            self.critic2_lr
        }
    }

    /// Exploration std after `steps` env steps, N m.
    pub fn noise_std_after(&self, steps: u64) -> f64 {
        (self.noise_std_nm * (1.0 - self.noise_decay_per_step).powf(steps as f64)).max(self.noise_std_min_nm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_section_4_3_values() {
        let c = Td3Config::default();
        assert_eq!((c.batch_size, c.policy_delay), (250, 2));
        assert_eq!((c.gamma, c.tau, c.actor_lr, c.critic1_lr, c.critic2_lr), (0.998, 1e-3, 1e-4, 1e-3, 1.5e-3));
        assert_eq!((c.noise_std_nm, c.noise_decay_per_step, c.updates_per_step), (0.35, 1e-6, 1.0));
        assert!(c.validate().is_ok());
    }

    #[test]
    fn exploration_noise_decays_multiplicatively_to_its_floor() {
        let c = Td3Config::default();
        assert_eq!(c.noise_std_after(0), 0.35);
        let after = c.noise_std_after(1_000_000);
        assert!((after - 0.35 * (-1.0f64).exp()).abs() < 1e-6, "{after}");
        assert_eq!(c.noise_std_after(100_000_000), c.noise_std_min_nm);
    }

    #[test]
    fn a_state_from_before_the_removed_fields_still_reads() {
        // Checkpoints from before these settings were removed hold them;
        // a run that used them is refused by checkpoint::read_state.
        let mut v = serde_json::to_value(Td3Config::default()).unwrap();
        let o = v.as_object_mut().unwrap();
        for (k, x) in [
            ("critic_count", serde_json::json!(2)),
            ("critic_min", serde_json::json!("all")),
            ("critic_layer_norm", serde_json::json!(false)),
            ("control_hz", serde_json::json!(25.0)),
            ("episode_s", serde_json::json!(11.0)),
        ] {
            o.insert(k.into(), x);
        }
        assert_eq!(serde_json::from_value::<Td3Config>(v).unwrap(), Td3Config::default());
        assert_eq!([0, 1, 2].map(|k| Td3Config::default().critic_lr(k)), [1e-3, 1.5e-3, 1e-3]);
    }

    #[test]
    fn a_bad_field_is_named() {
        let c = Td3Config { gamma: 1.5, ..Default::default() };
        assert!(c.validate().unwrap_err().to_string().contains("gamma"));
    }
}
