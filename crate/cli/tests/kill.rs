//! A training run killed with SIGKILL at random points (checkpoint writes
//! included) and resumed loses nothing: its log holds every episode once,
//! and its final actor is, byte for byte, an uninterrupted run's.
//! `npm test` kills it a few times; `STTW_KILL_SOAK=N` kills it N times
//! (docs/training.md, "Killed runs").
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const RECIPE: &str = "episodes = 8\n[run]\nterrain = \"straight\"\nseed = 11\n[learner]\nwarmup_steps = 60\n[tuning]\nreplay_capacity = 5000\n[schedule]\ncheckpoint_every_episodes = 2\neval_every_episodes = 4\n";

fn sttw() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sttw"));
    c.env("OMP_NUM_THREADS", "1").stdout(Stdio::null()).stderr(Stdio::null());
    c
}

fn train(config: &Path, out: &Path, resume: bool) -> Command {
    let mut c = sttw();
    c.args(["train", "--config"]).arg(config).arg("--out").arg(out);
    if resume {
        c.arg("--resume");
    }
    c
}

/// The log's rows without the wall-clock column.
fn episodes(run: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(run.join("episodes.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_time_s").unwrap();
    lines
        .map(|l| l.split(',').enumerate().filter(|(i, _)| *i != wall).map(|(_, f)| f).collect::<Vec<_>>().join(","))
        .collect()
}

fn exported(run: &Path) -> Vec<u8> {
    let out = run.join("actor.onnx");
    let ok = sttw().args(["export", "--checkpoint"]).arg(run).arg("--out").arg(&out).status().unwrap().success();
    assert!(ok, "export of {}", run.display());
    std::fs::read(out).unwrap()
}

#[test]
fn a_run_killed_at_random_points_resumes_to_the_uninterrupted_runs_networks() {
    let base: PathBuf = std::env::temp_dir().join(format!("sttw-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let config = base.join("recipe.toml");
    std::fs::write(&config, RECIPE).unwrap();
    let (whole, killed) = (base.join("whole"), base.join("killed"));
    let t0 = Instant::now();
    assert!(train(&config, &whole, false).status().unwrap().success());
    let whole_ms = t0.elapsed().as_millis() as u64;
    let kills: u32 = std::env::var("STTW_KILL_SOAK").ok().and_then(|v| v.parse().ok()).unwrap_or(3);
    // Seeded kill times: a failing soak can be replayed.
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed ^ kills as u64);
    let (want_log, want_actor) = (episodes(&whole), exported(&whole));
    assert_eq!(want_log.len(), 8, "the uninterrupted run logs 8 episodes");
    let (mut landed, mut rounds) = (0, 0);
    // Rounds: a fresh run killed at random points until it finishes, then
    // compared with the uninterrupted one; as many rounds as the kills need.
    while landed < kills {
        rounds += 1;
        let _ = std::fs::remove_dir_all(&killed);
        let mut in_round = 0;
        loop {
            // `--resume` with no checkpoint yet starts the run afresh.
            let mut child = train(&config, &killed, true).spawn().unwrap();
            // Anywhere in the run: early, mid-episode, mid-checkpoint.
            std::thread::sleep(Duration::from_millis(rng.random_range(20..whole_ms.max(40))));
            if child.try_wait().unwrap().is_none() {
                child.kill().unwrap(); // SIGKILL
                let _ = child.wait();
                landed += 1;
                in_round += 1;
                continue;
            }
            assert!(child.wait().unwrap().success(), "round {rounds}: the run failed after {in_round} kills");
            break;
        }
        assert_eq!(episodes(&killed), want_log, "round {rounds}, {in_round} kills: the log differs from the uninterrupted run's (every episode once, the same values)");
        assert_eq!(
            exported(&killed),
            want_actor,
            "round {rounds}, {in_round} kills: the final actor differs from the uninterrupted run's"
        );
    }
    eprintln!("{landed} kills landed over {rounds} runs; every resumed run equals the uninterrupted one");
    let _ = std::fs::remove_dir_all(&base);
}
