//! The elementwise mean of several checkpoints' actors: stochastic weight
//! averaging (Izmailov et al. 2018; for deep RL, Nikishin et al. 2018).
//! Neighbouring checkpoints of one run lie in one basin but their scores
//! swing (±5 of 34 validation runways between checkpoints 50 episodes
//! apart); the mean of their weights is one more candidate, often flatter
//! and steadier than any of them, chosen or not by the same validation rule.

use super::checkpoint::{self, FOREIGN_BIN, REPLAY_BIN, STATE_JSON};
use super::TrainError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tch::Tensor;

/// The actor's parameter file in a checkpoint (TD3, DDPG and SAC alike).
pub const ACTOR_FILE: &str = "actor.ot";

fn load_named(path: &Path) -> Result<BTreeMap<String, Tensor>, TrainError> {
    let tensors = Tensor::load_multi(path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    Ok(tensors.into_iter().collect())
}

/// Writes to `out` a checkpoint that is `checkpoints[0]` (its state, net
/// and critics, without the replay buffer) with its actor replaced by the
/// mean of all their actors. Fails, writing nothing, unless every
/// checkpoint has an actor with the same parameter names and shapes (one
/// net), and refuses fewer than two.
pub fn average_actors(checkpoints: &[PathBuf], out: &Path) -> Result<(), TrainError> {
    if checkpoints.len() < 2 {
        return Err(TrainError::Checkpoint(format!("averaging needs at least two checkpoints, got {}", checkpoints.len())));
    }
    checkpoint::read_state(&checkpoints[0])?;
    let mut sum = load_named(&checkpoints[0].join(ACTOR_FILE))?;
    for ck in &checkpoints[1..] {
        let other = load_named(&ck.join(ACTOR_FILE))?;
        let same_names = other.len() == sum.len() && other.keys().all(|k| sum.contains_key(k));
        if !same_names {
            return Err(TrainError::Checkpoint(format!(
                "{} has other actor parameters than {} (another net?)",
                ck.display(),
                checkpoints[0].display()
            )));
        }
        for (name, t) in other {
            let acc = &sum[&name];
            if acc.size() != t.size() {
                return Err(TrainError::Checkpoint(format!(
                    "{}: `{name}` is {:?}, {:?} in {}",
                    ck.display(),
                    t.size(),
                    acc.size(),
                    checkpoints[0].display()
                )));
            }
            let added = acc + t;
            sum.insert(name, added);
        }
    }
    let k = checkpoints.len() as f64;
    let mean: Vec<(String, Tensor)> = sum.into_iter().map(|(n, t)| (n, t / k)).collect();
    std::fs::create_dir_all(out)?;
    for entry in std::fs::read_dir(&checkpoints[0])? {
        let entry = entry?;
        let name = entry.file_name();
        // No replay buffers (training resumes from the run's own checkpoints,
        // never from an average); the actor and the state are written below.
        let skip = [REPLAY_BIN, FOREIGN_BIN, ACTOR_FILE, STATE_JSON].iter().any(|s| name == *s);
        if entry.file_type()?.is_file() && !skip {
            std::fs::copy(entry.path(), out.join(&name))?;
        }
    }
    let path = out.join(ACTOR_FILE);
    Tensor::save_multi(&mean, &path).map_err(|e| TrainError::Backend(format!("saving {}: {e}", path.display())))?;
    // The state last: a directory with a state.json is a whole checkpoint.
    std::fs::copy(checkpoints[0].join(STATE_JSON), out.join(STATE_JSON))?;
    Ok(())
}
