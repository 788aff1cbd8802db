//! The run's CSV logs: `episodes.csv` (every training episode) and
//! `eval.csv` (every deterministic evaluation), appended row by row and
//! flushed, so a killed run leaves them readable; on resume the rows past
//! the checkpoint are dropped (those episodes are run again).

use super::trainer::{EpisodeRecord, EvalRecord};
use super::TrainError;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

pub const EPISODES_CSV: &str = "episodes.csv";
pub const EVAL_CSV: &str = "eval.csv";
pub const EPISODES_HEADER: &str =
    "episode,return,length,max_distance_m,termination,critic_loss,actor_loss,mean_q,wall_time_s,total_steps,noise_std_nm,arena,start_x_m,from_start,demo";
pub const EVAL_HEADER: &str = "episode,total_steps,return,length,max_distance_m,termination,completed,wall_time_s";

/// The two logs of a run directory.
#[derive(Debug)]
pub struct RunLog {
    episodes: File,
    eval: File,
}

fn opt(v: Option<f32>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

impl RunLog {
    /// Opens (creating with headers) the logs in `dir`, keeping only rows
    /// of episodes ≤ `keep_through` (0 keeps none).
    pub fn open(dir: &Path, keep_through: u64) -> Result<Self, TrainError> {
        Ok(Self {
            episodes: open_truncated(&dir.join(EPISODES_CSV), EPISODES_HEADER, keep_through)?,
            eval: open_truncated(&dir.join(EVAL_CSV), EVAL_HEADER, keep_through)?,
        })
    }

    pub fn episode(&mut self, r: &EpisodeRecord) -> Result<(), TrainError> {
        writeln!(
            self.episodes,
            "{},{},{},{},{},{},{},{},{:.3},{},{},{},{:.2},{},{}",
            r.episode,
            r.episode_return,
            r.length,
            r.max_distance_m,
            r.termination.as_str(),
            opt(r.critic_loss),
            opt(r.actor_loss),
            opt(r.mean_q),
            r.wall_time_s,
            r.total_steps,
            r.noise_std_nm,
            r.arena,
            r.start_x_m,
            r.from_start,
            r.demo
        )?;
        self.episodes.flush()?;
        Ok(())
    }

    pub fn eval(&mut self, r: &EvalRecord) -> Result<(), TrainError> {
        writeln!(
            self.eval,
            "{},{},{},{},{},{},{},{:.3}",
            r.episode,
            r.total_steps,
            r.episode_return,
            r.length,
            r.max_distance_m,
            r.termination.as_str(),
            r.completed,
            r.wall_time_s
        )?;
        self.eval.flush()?;
        Ok(())
    }
}

fn open_truncated(path: &PathBuf, header: &str, keep_through: u64) -> Result<File, TrainError> {
    let mut kept = vec![header.to_string()];
    if keep_through > 0 && path.exists() {
        for line in BufReader::new(File::open(path)?).lines().skip(1) {
            let line = line?;
            let episode = line.split(',').next().and_then(|s| s.parse::<u64>().ok());
            if episode.is_some_and(|e| e <= keep_through) {
                kept.push(line);
            }
        }
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, kept.join("\n") + "\n")?;
    std::fs::rename(&tmp, path)?;
    Ok(OpenOptions::new().append(true).open(path)?)
}
