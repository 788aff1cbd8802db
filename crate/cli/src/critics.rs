//! `sttw critics`: the two TD3 critics of an exported actor, fitted with
//! the actor frozen (policy evaluation) on one terrain, written as a
//! critics file (`sttw_train::critic_file`) with a JSON of how they were
//! made beside it. The committed model's run folder (and its critics) was
//! lost; this is what the playground's "Teach it this runway" starts from
//! (`models/td3_critics.bin`), so that the actor's first updates follow a
//! Q that already knows it. The fit is `sttw_train::FineTune`, the same
//! loop the page runs, with every episode's actor frozen.

use crate::files::{check_distinct, read_policy, write_bytes};
use crate::terrain_arg::load_terrain;
use anyhow::{Context, Result};
use std::path::PathBuf;
use sttw_train::{FineTune, FineTuneParams};

#[derive(Debug, clap::Args)]
pub struct CriticsArgs {
    /// The exported actor the critics evaluate.
    #[arg(long, default_value = "models/td3_actor.onnx")]
    pub policy: PathBuf,
    /// The terrain its episodes run on (a built-in name or a terrain file).
    #[arg(long, default_value = "training")]
    pub terrain: String,
    /// Training episodes (each followed by a noise-free run, logged).
    #[arg(long, default_value_t = 40)]
    pub episodes: u64,
    /// Gradient updates per environment step.
    #[arg(long, default_value_t = 1.0)]
    pub updates_per_step: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The critics file (its JSON note: the same path with .json).
    #[arg(long, default_value = "models/td3_critics.bin")]
    pub out: PathBuf,
}

pub fn run(a: &CriticsArgs) -> Result<()> {
    let meta_path = a.out.with_extension("json");
    check_distinct(
        &[("--policy", a.policy.as_path())],
        &[("--out", a.out.as_path()), ("its JSON", meta_path.as_path())],
    )?;
    let onnx = read_policy(&a.policy)?;
    let terrain = load_terrain(&a.terrain)?;
    let params = FineTuneParams {
        episodes: a.episodes,
        actor_frozen_episodes: a.episodes,
        seed: a.seed,
        updates_per_step: a.updates_per_step,
        ..FineTuneParams::default()
    };
    let mut ft = FineTune::new(terrain, &onnx, None, params).context("--policy")?;
    let mut last = None;
    while !ft.finished() {
        let e = ft.episode()?;
        println!(
            "episode {:>3}: {:>5} steps, {:>6} updates, critic loss {:>9}, mean Q {:>8}, noise-free run {:.1} m ({}), {:.0} s",
            e.episode,
            e.total_steps,
            e.updates,
            e.critic_loss.map(|l| format!("{l:.4}")).unwrap_or_else(|| "-".into()),
            e.mean_q.map(|q| format!("{q:.2}")).unwrap_or_else(|| "-".into()),
            e.eval_distance_m,
            e.eval_termination,
            e.wall_time_s
        );
        last = Some(e);
    }
    let command = format!(
        "sttw critics --policy {} --terrain {} --episodes {} --updates-per-step {} --seed {} --out {}",
        a.policy.display(),
        a.terrain,
        a.episodes,
        a.updates_per_step,
        a.seed,
        a.out.display()
    );
    let made_by = serde_json::json!({
        "how": "TD3's two critics fitted to the actor, which stays frozen (policy evaluation): sttw_train::FineTune with every episode's actor frozen",
        "command": command,
        "policy": a.policy.display().to_string(),
        "terrain": a.terrain,
        "recipe": ft.params(),
        "episodes": ft.episodes(),
        "total_steps": ft.state().total_steps,
        "updates": ft.state().updates,
        "wall_time_s": ft.state().wall_time_s,
        "last_episode": last,
    });
    let bytes = ft.critics_file(made_by.clone());
    write_bytes(&a.out, &bytes, "--out")?;
    let mut meta = made_by;
    meta["file"] = serde_json::json!(a.out.file_name().map(|n| n.to_string_lossy().into_owned()));
    meta["bytes"] = serde_json::json!(bytes.len());
    meta["format"] = serde_json::json!("sttw_train::critic_file: 8-byte magic `sttwQ\\0v1`, u32 header length, JSON header, then critic 1's and critic 2's f32 values (little-endian)");
    let text = serde_json::to_string_pretty(&meta)? + "\n";
    write_bytes(&meta_path, text.as_bytes(), "its JSON")?;
    println!("wrote {} ({} bytes) and {}", a.out.display(), bytes.len(), meta_path.display());
    Ok(())
}
