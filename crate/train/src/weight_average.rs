//! The elementwise mean of several checkpoints' actors: stochastic weight
//! averaging (Izmailov et al. 2018; for deep RL, Nikishin et al. 2018).
//! Neighbouring checkpoints of one run lie in one basin but their scores
//! swing (±5 of 34 validation runways between checkpoints 50 episodes
//! apart); the mean of their weights is one more candidate, often flatter
//! and steadier than any of them, chosen or not by the same validation rule.

use super::checkpoint::{self, REPLAY_BIN, STATE_JSON};
use super::TrainError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tch::Tensor;

/// The actor's parameter file in a checkpoint (TD3, DDPG and SAC alike).
pub const ACTOR_FILE: &str = "actor.ot";

fn load_named(path: &Path) -> Result<BTreeMap<String, Tensor>, TrainError> {
    let tensors =
        Tensor::load_multi(path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    Ok(tensors.into_iter().collect())
}

/// Writes to `out` a checkpoint that is `checkpoints[0]` (its state, net
/// and critics, without the replay buffer) with its actor replaced by the
/// mean of all their actors. Fails, writing nothing, unless every
/// checkpoint has an actor with the same parameter names and shapes (one
/// net), and refuses fewer than two.
pub fn average_actors(checkpoints: &[PathBuf], out: &Path) -> Result<(), TrainError> {
    if checkpoints.len() < 2 {
        return Err(TrainError::Checkpoint(format!(
            "averaging needs at least two checkpoints, got {}",
            checkpoints.len()
        )));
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
        // No replay buffer (training resumes from the run's own checkpoints,
        // never from an average); the actor and the state are written below.
        let skip = [REPLAY_BIN, ACTOR_FILE, STATE_JSON].iter().any(|s| name == *s);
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

/// The elementwise mean of exported actors' weights (`sttw select`'s
/// averaged candidates, read from the run's ONNX snapshots). Refuses an
/// empty list and actors of different nets.
pub fn mean_of_weights(actors: &[crate::ActorWeights]) -> Result<crate::ActorWeights, TrainError> {
    let Some(first) = actors.first() else {
        return Err(TrainError::Checkpoint("averaging needs at least one actor".into()));
    };
    if actors.iter().any(|a| a.spec != first.spec) {
        return Err(TrainError::Checkpoint("the actors to average are of different nets".into()));
    }
    let k = actors.len() as f32;
    let mut mean = first.clone();
    for (i, m) in layers_mut(&mut mean).into_iter().enumerate() {
        for a in &actors[1..] {
            let d = layers(a)[i];
            if d.shape != m.shape || d.values.len() != m.values.len() {
                return Err(TrainError::Checkpoint(format!(
                    "the actors to average differ in layer {i}'s shape: {:?} and {:?}",
                    d.shape, m.shape
                )));
            }
            for (s, v) in m.values.iter_mut().zip(&d.values) {
                *s += v;
            }
        }
        for s in &mut m.values {
            *s /= k;
        }
    }
    Ok(mean)
}

fn layers(w: &crate::ActorWeights) -> [&crate::net_spec::Dense; 10] {
    [&w.conv_w, &w.conv_b, &w.fc1_w, &w.fc1_b, &w.fc2_w, &w.fc2_b, &w.fc3_w, &w.fc3_b, &w.fc4_w, &w.fc4_b]
}

fn layers_mut(w: &mut crate::ActorWeights) -> [&mut crate::net_spec::Dense; 10] {
    [
        &mut w.conv_w,
        &mut w.conv_b,
        &mut w.fc1_w,
        &mut w.fc1_b,
        &mut w.fc2_w,
        &mut w.fc2_b,
        &mut w.fc3_w,
        &mut w.fc3_b,
        &mut w.fc4_w,
        &mut w.fc4_b,
    ]
}

#[cfg(test)]
mod mean_tests {
    use super::*;
    use crate::{Learner, LearnerConfig, NetSpec};

    #[test]
    fn the_mean_of_two_actors_is_elementwise_and_other_nets_are_refused() {
        tch::manual_seed(3);
        let a = crate::td3::TchTd3::new(LearnerConfig::default(), NetSpec::default(), tch::Device::Cpu)
            .actor_weights()
            .unwrap();
        let b = crate::td3::TchTd3::new(LearnerConfig::default(), NetSpec::default(), tch::Device::Cpu)
            .actor_weights()
            .unwrap();
        let m = mean_of_weights(&[a.clone(), b.clone()]).unwrap();
        for i in [0, 7, 1000] {
            assert!((m.fc1_w.values[i] - 0.5 * (a.fc1_w.values[i] + b.fc1_w.values[i])).abs() < 1e-7);
        }
        assert_eq!(mean_of_weights(std::slice::from_ref(&a)).unwrap(), a);
        let mut other = b;
        other.fc3_b.values.pop();
        other.fc3_b.shape = vec![other.fc3_b.values.len()];
        assert!(mean_of_weights(&[a, other]).unwrap_err().to_string().contains("shape"));
        assert!(mean_of_weights(&[]).is_err());
    }
}
