//! The elementwise mean of several checkpoints' actors: stochastic weight
//! averaging (Izmailov et al. 2018; for deep RL, Nikishin et al. 2018).
//! Neighbouring checkpoints of one run lie in one basin but their scores
//! swing (±5 of 34 validation runways between checkpoints 50 episodes
//! apart); the mean of their weights is one more candidate, often flatter
//! and steadier than any of them, chosen or not by the same validation rule.

use super::checkpoint::{self, REPLAY_BIN, STATE_JSON};
use super::net_files::{self, Reader};
use super::TrainError;
use std::path::{Path, PathBuf};

/// The actor's set in a checkpoint's files (TD3, DDPG and SAC alike).
pub const ACTOR_SET: &str = "actor";

/// Writes to `out` a checkpoint that is `checkpoints[0]` (its state and
/// every network and optimiser file, without the replay buffer) with its
/// actor replaced by the mean of all their actors. Fails, writing
/// nothing, unless every checkpoint is of the same learner and holds an
/// actor of the same tensors (one net), and refuses fewer than two.
pub fn average_actors(checkpoints: &[PathBuf], out: &Path) -> Result<(), TrainError> {
    if checkpoints.len() < 2 {
        return Err(TrainError::Checkpoint(format!(
            "averaging needs at least two checkpoints, got {}",
            checkpoints.len()
        )));
    }
    let learner = checkpoint::read_state(&checkpoints[0])?.config.run.algo.as_str();
    let first = Reader::open(&checkpoints[0], learner)?;
    let tensors = first.tensors(ACTOR_SET)?;
    let actor_file = first.file(ACTOR_SET)?;
    let mut sum: Vec<f64> = first.set(ACTOR_SET, &tensors)?.iter().map(|&v| f64::from(v)).collect();
    for ck in &checkpoints[1..] {
        // Reader::set refuses another learner's files and other tensors,
        // naming the checkpoint.
        let values = Reader::open(ck, learner)?.set(ACTOR_SET, &tensors)?;
        for (s, v) in sum.iter_mut().zip(values) {
            *s += f64::from(v);
        }
    }
    let k = checkpoints.len() as f64;
    let mean: Vec<f32> = sum.into_iter().map(|s| (s / k) as f32).collect();
    std::fs::create_dir_all(out)?;
    for entry in std::fs::read_dir(&checkpoints[0])? {
        let entry = entry?;
        let name = entry.file_name();
        // No replay buffer (training resumes from the run's own checkpoints,
        // never from an average); the actor and the state are written below.
        let skip = name == REPLAY_BIN || name == STATE_JSON || name == actor_file.as_str();
        if entry.file_type()?.is_file() && !skip {
            std::fs::copy(entry.path(), out.join(&name))?;
        }
    }
    net_files::write_values(&out.join(&actor_file), &mean)?;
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
        let actor = |seed| crate::Td3Learner::new(LearnerConfig::default(), NetSpec::default(), seed).unwrap();
        let (a, b) = (actor(3).actor_weights().unwrap(), actor(4).actor_weights().unwrap());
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
