//! `sttw ensemble`: several exported actors as one ONNX actor whose torque
//! is the mean of theirs (plus a JSON naming the members), checked by
//! loading it in tract and comparing with the members run one by one.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use sttw_core::control::OnnxActor;
use sttw_train::net_spec::NetSpec;
use sttw_train::onnx_export::ensemble_to_onnx;
use sttw_train::onnx_import::actor_from_onnx;

#[derive(Debug, clap::Args)]
pub struct EnsembleArgs {
    /// The exported actors (`sttw export` ONNX files of this build's net),
    /// comma-separated; at least one.
    #[arg(long, value_delimiter = ',', required = true)]
    pub members: Vec<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
    /// Metadata JSON (default: --out with .json).
    #[arg(long)]
    pub meta: Option<PathBuf>,
}

/// Largest |ensemble − mean of the members| allowed on random inputs, N m:
/// both are tract in f32, the same ops in another order.
pub const ENSEMBLE_TOLERANCE_NM: f32 = 1e-5;

/// Random inputs the check runs on.
const CHECK_INPUTS: usize = 32;

/// Max |ensemble − mean of `members`| over `n` random inputs, N m.
pub fn max_ensemble_error_nm(ensemble: &[u8], members: &[Vec<u8>], n: usize) -> Result<f32> {
    let mut whole = OnnxActor::from_bytes(ensemble)?;
    let mut parts = members.iter().map(|b| OnnxActor::from_bytes(b)).collect::<Result<Vec<_>, _>>()?;
    let mut worst = 0.0f32;
    for (g, s) in &super::export::random_inputs(n, 11) {
        let mut sum = 0.0f32;
        for p in &mut parts {
            sum += p.torque_nm(g, s)?;
        }
        worst = worst.max((whole.torque_nm(g, s)? - sum / parts.len() as f32).abs());
    }
    Ok(worst)
}

pub fn run(args: &EnsembleArgs) -> Result<()> {
    let meta_path = args.meta.clone().unwrap_or_else(|| args.out.with_extension("json"));
    let inputs: Vec<(&str, &Path)> = args.members.iter().map(|m| ("member", m.as_path())).collect();
    crate::files::check_distinct(&inputs, &[("--out", &args.out), ("--meta", &meta_path)])?;
    let mut bytes = Vec::new();
    let mut weights = Vec::new();
    let mut described = Vec::new();
    for m in &args.members {
        let b = crate::files::read_bounded(m, crate::files::MAX_POLICY_BYTES, "--members")?;
        weights.push(actor_from_onnx(&b, NetSpec::default()).with_context(|| format!("--members {}", m.display()))?);
        // What `sttw export` wrote beside it, if anything.
        let meta = crate::files::read_text(&m.with_extension("json"), 16 * 1024 * 1024, "member metadata")
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
        described.push(serde_json::json!({"path": m.display().to_string(), "bytes": b.len(), "meta": meta}));
        bytes.push(b);
    }
    let onnx = ensemble_to_onnx(&weights)?;
    let err = max_ensemble_error_nm(&onnx, &bytes, CHECK_INPUTS)?;
    if err > ENSEMBLE_TOLERANCE_NM {
        bail!("the ensemble differs from the mean of its members by {err} N m (> {ENSEMBLE_TOLERANCE_NM})");
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        crate::files::create_output_dir(dir, "--out's folder")?;
    }
    crate::files::write_bytes(&args.out, &onnx, "the ensemble")?;
    let meta = serde_json::json!({
        "model": args.out.file_name().map(|n| n.to_string_lossy().to_string()),
        "inputs": {"grid": [1, 1, 41, 41], "state": [1, 10]},
        "output": {"torque_nm": [1, 1]},
        "ensemble": format!("the mean of the steering torques of {} actors, each as `sttw export` writes it", weights.len()),
        "members": described,
        "ensemble_max_error_nm": err,
    });
    crate::files::write_bytes(&meta_path, (serde_json::to_string_pretty(&meta)? + "\n").as_bytes(), "the metadata")?;
    println!(
        "wrote {} ({} members, {} bytes; tract matches the members' mean to {err:.1e} N m) and {}",
        args.out.display(),
        weights.len(),
        onnx.len(),
        meta_path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_train::onnx_export::actor_to_onnx;
    use sttw_train::{Learner, LearnerConfig, Td3Learner};

    fn scratch(name: &str) -> PathBuf {
        let d = crate::scratch(&format!("ensemble-{name}"));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn members_become_one_model_with_their_metadata_and_a_bad_member_is_named() {
        let dir = scratch("cli");
        let mut members = Vec::new();
        for seed in 0..2 {
            let w = Td3Learner::new(LearnerConfig::default(), NetSpec::default(), 200 + seed)
                .unwrap()
                .actor_weights()
                .unwrap();
            let p = dir.join(format!("a{seed}.onnx"));
            std::fs::write(&p, actor_to_onnx(&w)).unwrap();
            members.push(p);
        }
        std::fs::write(dir.join("a0.json"), r#"{"episodes": 3300}"#).unwrap();
        let out = dir.join("out/ens.onnx");
        run(&EnsembleArgs { members: members.clone(), out: out.clone(), meta: None }).unwrap();
        let bytes = std::fs::read(&out).unwrap();
        let all: Vec<Vec<u8>> = members.iter().map(|m| std::fs::read(m).unwrap()).collect();
        assert!(max_ensemble_error_nm(&bytes, &all, 8).unwrap() <= ENSEMBLE_TOLERANCE_NM);
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap()).unwrap();
        assert_eq!(meta["members"].as_array().unwrap().len(), 2);
        assert_eq!(meta["members"][0]["meta"]["episodes"], 3300);
        assert!(meta["members"][1]["meta"].is_null());

        let missing = dir.join("missing.onnx");
        let e = format!(
            "{:#}",
            run(&EnsembleArgs { members: vec![members[0].clone(), missing], out: dir.join("x.onnx"), meta: None })
                .unwrap_err()
        );
        assert!(e.contains("missing.onnx"), "{e}");
        let junk = dir.join("junk.onnx");
        std::fs::write(&junk, b"not a model").unwrap();
        let e = format!(
            "{:#}",
            run(&EnsembleArgs { members: vec![junk], out: dir.join("y.onnx"), meta: None }).unwrap_err()
        );
        assert!(e.contains("junk.onnx") && e.contains("not an ONNX model"), "{e}");
        assert!(!dir.join("x.onnx").exists() && !dir.join("y.onnx").exists(), "nothing is written on an error");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
