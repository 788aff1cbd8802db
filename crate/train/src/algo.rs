//! Which algorithm trains (§5.4 compares TD3 with DDPG, SAC and DDQN on the
//! same networks) and the settings only the others need. Every setting of
//! the shared machinery (γ, batch, τ, learning rates, replay, noise) stays
//! in the config's `[learner]` and `[tuning]` sections, so the arms of a
//! comparison differ only where the algorithms do (`learner.algo`).

use super::backend::Learner;
use super::net_spec::NetSpec;
use super::train_config::{LearnerConfig, TrainConfig};
use super::TrainError;
use super::{DdpgLearner, DdqnLearner, SacLearner, Td3Learner};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// Twin delayed DDPG (§3.5): the paper's.
    #[default]
    Td3,
    /// DDPG (Lillicrap et al.): one critic, no target smoothing, no delay.
    Ddpg,
    /// Soft actor-critic (Haarnoja et al.) with a tuned temperature.
    Sac,
    /// Double DQN (van Hasselt et al.) over 11 torques −10 … 10 N m.
    Ddqn,
}

impl Algo {
    pub const ALL: [Algo; 4] = [Algo::Td3, Algo::Ddpg, Algo::Sac, Algo::Ddqn];

    pub fn as_str(self) -> &'static str {
        match self {
            Algo::Td3 => "td3",
            Algo::Ddpg => "ddpg",
            Algo::Sac => "sac",
            Algo::Ddqn => "ddqn",
        }
    }

    /// Actor updates every this many critic updates: TD3's delay from the
    /// config (§3.5: 2); the others update both every time.
    pub fn policy_delay(self, learner: &LearnerConfig) -> u64 {
        match self {
            Algo::Td3 => learner.policy_delay,
            _ => 1,
        }
    }
}

/// Settings only SAC and DDQN have (none in the paper; the usual defaults):
/// the `[learner.algo]` subsection, fixed for the life of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AlgoConfig {
    /// SAC's initial temperature α.
    pub sac_init_alpha: f64,
    /// Learning rate of log α.
    pub sac_alpha_lr: f64,
    /// Target entropy of the policy (−dim(action) = −1, Haarnoja et al.).
    pub sac_target_entropy: f64,
    /// DDQN's discrete actions, spread evenly over ±max torque (§5.4: 11,
    /// −10 … 10 N m every 2 N m).
    pub ddqn_actions: usize,
    /// DDQN's ε-greedy: ε at the first learning step …
    pub ddqn_epsilon_start: f64,
    /// … falling linearly to this …
    pub ddqn_epsilon_end: f64,
    /// … over this many environment steps.
    pub ddqn_epsilon_decay_steps: u64,
}

impl Default for AlgoConfig {
    fn default() -> Self {
        Self {
            sac_init_alpha: 0.1,
            sac_alpha_lr: 3e-4,
            sac_target_entropy: -1.0,
            ddqn_actions: 11,
            ddqn_epsilon_start: 0.3,
            ddqn_epsilon_end: 0.02,
            ddqn_epsilon_decay_steps: 100_000,
        }
    }
}

/// A fresh learner of `cfg.run.algo` with `cfg`'s learner settings and
/// tuning, its networks drawn from `run.seed`. A network shape the
/// hand-written layers do not implement is refused by name.
pub fn build_learner(cfg: &TrainConfig, spec: NetSpec) -> Result<Box<dyn Learner>, TrainError> {
    let (l, seed) = (cfg.learner, cfg.run.seed);
    let mut learner: Box<dyn Learner> = match cfg.run.algo {
        Algo::Td3 => Box::new(Td3Learner::new(l, spec, seed)?),
        Algo::Ddpg => Box::new(DdpgLearner::new(l, spec, seed)?),
        Algo::Sac => Box::new(SacLearner::new(l, spec, seed)?),
        Algo::Ddqn => Box::new(DdqnLearner::new(l, spec, seed)?),
    };
    learner.retune(&cfg.tuning);
    Ok(learner)
}

/// Which implementation of the networks a run trains with. One is left:
/// sttw-nn's, with hand-written backward passes (issue 37). libtorch's
/// (`"libtorch"`, through tch) was compared with it and removed; the key
/// stays so that the recipes and run folders of that comparison read as
/// they were written (experiments/learner-equivalence/).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    #[default]
    Native,
}
