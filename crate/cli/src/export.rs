//! `sttw export`: a run's actor as ONNX (plus a JSON of how it was made),
//! checked by loading it in tract and comparing with the learner's own actor.

use anyhow::{bail, Context, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use sttw_core::control::OnnxActor;
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::S_B_LEN;
use sttw_train::checkpoint;
use sttw_train::net_spec::STATE_SCALE;
use sttw_train::onnx_export::actor_to_onnx;
use sttw_train::{build_learner, Learner};

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// A run directory (runs/NAME) or a checkpoint directory in it.
    #[arg(long)]
    pub checkpoint: PathBuf,
    #[arg(long, default_value = "models/td3_actor.onnx")]
    pub out: PathBuf,
    /// Metadata JSON (default: --out with .json).
    #[arg(long)]
    pub meta: Option<PathBuf>,
    /// An `sttw eval --json` output to include as the evaluation table.
    #[arg(long)]
    pub eval_json: Option<PathBuf>,
    /// Export the mean of the actors of --checkpoint and these checkpoints
    /// (comma-separated; the same run's net) instead of --checkpoint's own:
    /// stochastic weight averaging. The metadata lists them.
    #[arg(long, value_delimiter = ',')]
    pub average_with: Vec<PathBuf>,
}

/// Largest |tract − the learner| allowed on random inputs, N m: 1e-5 of the
/// ±10 N m bound. (Both run f32; with trained weights the two libraries'
/// different summation orders in the 676-long FC1 dot products differ by
/// ~2e-5 N m, above an absolute 1e-5 — the tests hold fresh networks to
/// 1e-5 N m.)
pub const EXPORT_TOLERANCE_NM: f32 = 1e-4;

/// Largest `--eval-json` read, bytes (`sttw eval --json` writes a few KB).
const MAX_EVAL_JSON_BYTES: u64 = 16 * 1024 * 1024;

/// `n` random raw observations (grid, `s_B`): ±1 grids, `s_B` at up to
/// 1.5× the scales (all grids are drawn first, then all states).
pub fn random_inputs(n: usize, seed: u64) -> Vec<(Box<[f32; GRID_LEN]>, [f32; S_B_LEN])> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let grid: Vec<f32> = (0..n * GRID_LEN).map(|_| if rng.random_bool(0.5) { 1.0 } else { -1.0 }).collect();
    let s_b: Vec<f32> = (0..n * S_B_LEN).map(|i| rng.random_range(-1.5f32..1.5) * STATE_SCALE[i % S_B_LEN]).collect();
    grid.chunks_exact(GRID_LEN)
        .zip(s_b.chunks_exact(S_B_LEN))
        .map(|(g, s)| {
            let (mut grid, mut state) = (Box::new([0.0f32; GRID_LEN]), [0.0f32; S_B_LEN]);
            grid.copy_from_slice(g);
            state.copy_from_slice(s);
            (grid, state)
        })
        .collect()
}

/// Max |tract − the learner| over `n` random inputs for `learner`'s actor.
pub fn max_export_error_nm(learner: &dyn Learner, max_torque_nm: f64, onnx: &[u8], n: usize) -> Result<f32> {
    let mut actor = OnnxActor::from_bytes(onnx)?;
    let mut worst = 0.0f32;
    for (g, s) in &random_inputs(n, 7) {
        let reference = learner.act(g, s) * max_torque_nm as f32;
        worst = worst.max((actor.torque_nm(g, s)? - reference).abs());
    }
    Ok(worst)
}

/// The learner of the checkpoint `ck`, loaded.
pub fn load_learner(ck: &Path) -> Result<(sttw_train::TrainState, Box<dyn Learner>)> {
    let state = checkpoint::read_state(ck)?;
    let mut learner = build_learner(&state.config, state.net)?;
    learner.load(ck)?;
    Ok((state, learner))
}

/// `path` itself if it is a checkpoint directory, else the checkpoint of
/// the run directory `path`.
fn resolve_checkpoint(path: &Path) -> Result<PathBuf> {
    if path.join(checkpoint::STATE_JSON).is_file() {
        return Ok(path.to_path_buf());
    }
    checkpoint::find(path).with_context(|| format!("no checkpoint in {}", path.display()))
}

pub fn run(args: &ExportArgs) -> Result<()> {
    let meta_path = args.meta.clone().unwrap_or_else(|| args.out.with_extension("json"));
    let eval_dest = args.out.with_extension("eval.json");
    let mut outputs = vec![("--out", args.out.as_path()), ("--meta", meta_path.as_path())];
    let mut inputs = vec![("checkpoint", args.checkpoint.as_path())];
    if let Some(e) = &args.eval_json {
        outputs.push(("the evaluation copy (--out with .eval.json)", eval_dest.as_path()));
        inputs.push(("--eval-json", e.as_path()));
    }
    inputs.extend(args.average_with.iter().map(|p| ("--average-with checkpoint", p.as_path())));
    crate::files::check_distinct(&inputs, &outputs)?;
    let ck = resolve_checkpoint(&args.checkpoint)?;
    let (state, learner, averaged) = if args.average_with.is_empty() {
        let (state, learner) = load_learner(&ck)?;
        (state, learner, Vec::new())
    } else {
        let mut all = vec![ck.clone()];
        for a in &args.average_with {
            all.push(resolve_checkpoint(a)?);
        }
        // The averaged actor is loaded from a scratch checkpoint holding it.
        let scratch = std::env::temp_dir().join(format!("sttw-export-average-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&scratch);
        let loaded = sttw_train::weight_average::average_actors(&all, &scratch)
            .map_err(anyhow::Error::from)
            .and_then(|()| load_learner(&scratch));
        let _ = std::fs::remove_dir_all(&scratch);
        let (state, learner) = loaded?;
        (state, learner, all.iter().map(|p| p.display().to_string()).collect::<Vec<_>>())
    };
    let weights = learner.actor_weights()?;
    let bytes = actor_to_onnx(&weights);
    let err = max_export_error_nm(learner.as_ref(), state.net.max_torque_nm, &bytes, 32)?;
    if err > EXPORT_TOLERANCE_NM {
        bail!("the exported graph differs from the learner by {err} N m (> {EXPORT_TOLERANCE_NM})");
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        crate::files::create_output_dir(dir, "--out's folder")?;
    }
    crate::files::write_bytes(&args.out, &bytes, "the actor")?;
    // The evaluation goes beside the model, not into its metadata.
    let evaluation_file = match &args.eval_json {
        Some(p) => {
            let v = serde_json::from_str::<serde_json::Value>(&crate::files::read_text(
                p,
                MAX_EVAL_JSON_BYTES,
                "--eval-json",
            )?)
            .with_context(|| format!("reading {}", p.display()))?;
            let dest = &eval_dest;
            crate::files::write_bytes(dest, (serde_json::to_string_pretty(&v)? + "\n").as_bytes(), "the evaluation")?;
            dest.file_name().map(|n| n.to_string_lossy().to_string())
        }
        None => None,
    };
    // The recipe the checkpoint was trained with (its state keeps it).
    let recipe = &state.config;
    let s = state.net;
    let meta = serde_json::json!({
        "model": args.out.file_name().map(|n| n.to_string_lossy().to_string()),
        "inputs": {"grid": [1, 1, 41, 41], "state": [1, 10]},
        "output": {"torque_nm": [1, 1]},
        "state_scale": STATE_SCALE,
        "layers": format!(
            "actor: s_A 1x41x41 -> conv {}x{}x{} stride {} -> ReLU -> LRN(size {}, alpha {}, beta {}, k {}) -> {} -> FC1 {}; s_B/scale -> FC2 {}; concat {} -> ReLU -> FC3 {} -> ReLU -> FC4 1 -> tanh x {} N m (critics: FC2 takes s_B and the action)",
            s.conv_channels, s.conv_kernel, s.conv_kernel, s.conv_stride, s.lrn_size, s.lrn_alpha, s.lrn_beta, s.lrn_k,
            s.conv_out_len(), s.fc1, s.fc2, s.fc1 + s.fc2, s.fc3, s.max_torque_nm
        ),
        "net": s,
        "algo": recipe.run.algo,
        "reward": recipe.run.reward,
        "recipe": recipe,
        "seed": recipe.run.seed,
        "terrain": state.terrain,
        "episodes": state.episodes,
        "total_steps": state.total_steps,
        "updates": state.updates,
        "wall_time_s": state.wall_time_s,
        "first_full_pass_episode": state.first_pass_episode,
        "first_full_pass_wall_time_s": state.first_pass_wall_time_s,
        "first_eval_pass_episode": state.first_eval_pass_episode,
        "avg30_return": state.avg_return(),
        "avg30_max_distance_m": state.avg_max_distance_m(),
        "export_max_error_nm": err,
        "averaged_checkpoints": averaged,
        "evaluation_file": evaluation_file,
    });
    crate::files::write_bytes(&meta_path, (serde_json::to_string_pretty(&meta)? + "\n").as_bytes(), "the metadata")?;
    println!(
        "wrote {} ({} bytes; tract matches the learner to {err:.1e} N m) and {}",
        args.out.display(),
        bytes.len(),
        meta_path.display()
    );
    Ok(())
}
