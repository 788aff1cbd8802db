//! `sttw study`: the comparisons of §5.4–5.6 — algorithms (Fig. 16),
//! rewards (Fig. 17), discount factors (Fig. 18) — as a grid of training
//! runs (arms × seeds) under one directory, resumable arm by arm, and a
//! report that draws each figure (mean over seeds with a min–max band) and
//! writes a table.
//!
//! Runs are interleaved seed-major (every arm's seed 0, then every arm's
//! seed 1, …), so a study stopped early still compares every arm.

use super::plot_training::{moving_average, read_columns};
use anyhow::{bail, Result};
use plotters::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use sttw_train::study_plan::{record_path, run_dir, StudyArm, StudyPlan};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyName {
    /// TD3, DDPG, SAC, DDQN (§5.4, Fig. 16).
    Algorithms,
    /// r0, r1, r2 (§5.5, Fig. 17).
    Rewards,
    /// γ = 0.995, 0.998, 0.999 (§5.6, Fig. 18).
    Gamma,
}

impl StudyName {
    fn as_str(self) -> &'static str {
        match self {
            StudyName::Algorithms => "algorithms",
            StudyName::Rewards => "rewards",
            StudyName::Gamma => "gamma",
        }
    }

    fn figure(self) -> &'static str {
        match self {
            StudyName::Algorithms => "Fig. 16",
            StudyName::Rewards => "Fig. 17",
            StudyName::Gamma => "Fig. 18",
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    #[arg(long, value_enum)]
    pub name: StudyName,
    /// Episodes per run, 1 to 500000 (the paper trained ~3000; say so when
    /// fewer; at the top a run's episodes.csv is still under the 64 MiB the
    /// report reads).
    #[arg(long, default_value_t = 400, value_parser = crate::train::episodes)]
    pub episodes: u64,
    /// Seeds per arm (0, 1, …), 1 to 100 (a grid of arms × seeds runs, each
    /// trained one after another).
    #[arg(long, default_value_t = 3, value_parser = seeds)]
    pub seeds: u64,
    /// Study directory (one run per configuration and seed:
    /// OUT/ALGO-REWARD-gGAMMA/seed-S; studies may share it).
    #[arg(long)]
    pub out: PathBuf,
    /// Draw the figure and write the table from the runs so far instead of
    /// training.
    #[arg(long)]
    pub report: bool,
    /// Where the report goes (default: OUT).
    #[arg(long)]
    pub report_dir: Option<PathBuf>,
    /// The arms: a directory of training configs, one per arm, run in the
    /// order of their file names (`NN-name.toml`; default
    /// experiments/study-NAME).
    #[arg(long)]
    pub arms: Option<PathBuf>,
    /// Replace a key in every arm's config (`section.key=value`, repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Moving-average window of the figures, 1 to 100000 episodes (the
    /// paper's 30).
    #[arg(long, default_value_t = 30, value_parser = crate::plot_training::window)]
    pub window: usize,
}

/// `--seeds`: 1 to 100.
fn seeds(text: &str) -> Result<u64, String> {
    crate::files::count_in(text, 1, 100, "seeds")
}

pub fn run(args: &StudyArgs) -> Result<()> {
    if args.seeds == 0 || args.episodes == 0 {
        bail!("--seeds and --episodes must be at least 1");
    }
    if args.report {
        return report(args);
    }
    train_grid(args)
}

/// The study's record of its arms in `out` (written when it trains, read by
/// the report).
fn study_file(args: &StudyArgs) -> PathBuf {
    record_path(&args.out, args.name.as_str())
}

/// The grid, planned by sttw-train ([`StudyPlan`], what `python -m
/// sttw.study` runs on Ray), trained one run after another.
fn train_grid(args: &StudyArgs) -> Result<()> {
    use super::train::{train, TrainArgs};
    use anyhow::Context;
    let plan =
        StudyPlan::new(args.name.as_str(), args.arms.as_deref(), args.episodes, args.seeds, &args.sets, &args.out)?;
    crate::files::create_output_dir(&args.out, "--out")?;
    plan.write_record()?;
    let trials = plan.trials();
    let total = trials.len();
    for (i, trial) in trials.iter().enumerate() {
        let (k, seed, dir) = (i + 1, trial.seed, &trial.dir);
        let done = sttw_train::setup::episodes_done(dir);
        if done >= args.episodes {
            eprintln!("[{k}/{total}] {} seed {seed}: done ({done} episodes)", trial.arm);
            continue;
        }
        eprintln!(
            "[{k}/{total}] {} seed {seed}: training from episode {done} to {} in {}",
            trial.arm,
            args.episodes,
            dir.display()
        );
        let targs = TrainArgs {
            sets: plan.sets.clone(),
            seed: Some(seed),
            resume: done > 0,
            ..TrainArgs::of(&trial.config, dir)
        };
        let st = train(&targs, true).with_context(|| format!("{} seed {seed}", trial.arm))?;
        eprintln!(
            "[{k}/{total}] {} seed {seed}: {} episodes, {:.0} s, avg30 max distance {:.1} m, first full pass {:?}",
            trial.arm,
            st.episodes,
            st.wall_time_s,
            st.avg_max_distance_m(),
            st.first_pass_episode
        );
    }
    eprintln!(
        "study {} done: `sttw study --name {} --out {} --report` draws it",
        args.name.as_str(),
        args.name.as_str(),
        args.out.display()
    );
    Ok(())
}

/// One run's curves.
struct RunCurves {
    avg_return: Vec<f64>,
    avg_max_distance_m: Vec<f64>,
    first_pass: Option<u64>,
    wall_time_s: f64,
}

fn read_run(dir: &Path, window: usize) -> Result<Option<RunCurves>> {
    let path = dir.join("episodes.csv");
    if !path.is_file() {
        return Ok(None);
    }
    let cols = read_columns(&path, &["episode", "return", "max_distance_m", "wall_time_s"])?;
    if cols[0].is_empty() {
        return Ok(None);
    }
    let text = crate::files::read_text(&path, crate::files::MAX_CSV_BYTES, "CSV")?;
    let term_col = text.lines().next().unwrap_or_default().split(',').position(|h| h == "termination").unwrap_or(4);
    let first_pass = text.lines().skip(1).find_map(|l| {
        let f: Vec<&str> = l.split(',').collect();
        (f.get(term_col) == Some(&"finished")).then(|| f[0].parse().ok()).flatten()
    });
    Ok(Some(RunCurves {
        avg_return: moving_average(&cols[1], window),
        avg_max_distance_m: moving_average(&cols[2], window),
        first_pass,
        wall_time_s: cols[3].last().copied().unwrap_or(0.0),
    }))
}

#[derive(Debug, Serialize)]
struct ArmRow {
    arm: String,
    seeds: usize,
    episodes: usize,
    first_full_pass: Vec<Option<u64>>,
    final_avg_return_mean: f64,
    final_avg_return_sd: f64,
    final_avg_max_distance_m_mean: f64,
    final_avg_max_distance_m_sd: f64,
    best_avg_max_distance_m: f64,
    wall_time_s_mean: f64,
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, var.sqrt())
}

/// Per-episode mean, min and max over runs, up to the shortest run.
fn band(series: &[&Vec<f64>]) -> Vec<(f64, f64, f64)> {
    let n = series.iter().map(|s| s.len()).min().unwrap_or(0);
    (0..n)
        .map(|i| {
            let v: Vec<f64> = series.iter().map(|s| s[i]).collect();
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (m, v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        })
        .collect()
}

fn report(args: &StudyArgs) -> Result<()> {
    let file = study_file(args);
    let text = crate::files::read_text(&file, 16 * 1024 * 1024, "study record")
        .map_err(|e| anyhow::anyhow!("{e:#} (a study is reported from what its training wrote)"))?;
    #[derive(serde::Deserialize)]
    struct Record {
        arms: Vec<StudyArm>,
    }
    let arms = serde_json::from_str::<Record>(&text).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?.arms;
    let out_dir = args.report_dir.clone().unwrap_or_else(|| args.out.clone());
    crate::files::create_output_dir(&out_dir, if args.report_dir.is_some() { "--report-dir" } else { "--out" })?;
    let mut rows = Vec::new();
    let mut bands: Vec<(String, Band, Band)> = Vec::new();
    for arm in &arms {
        let mut runs = Vec::new();
        for seed in 0..args.seeds {
            if let Some(r) = read_run(&run_dir(&args.out, arm, seed), args.window)? {
                runs.push(r);
            }
        }
        if runs.is_empty() {
            eprintln!("{}: no runs yet", arm.name);
            continue;
        }
        let rets: Vec<&Vec<f64>> = runs.iter().map(|r| &r.avg_return).collect();
        let dists: Vec<&Vec<f64>> = runs.iter().map(|r| &r.avg_max_distance_m).collect();
        let (b_ret, b_dist) = (band(&rets), band(&dists));
        let final_ret: Vec<f64> = runs.iter().map(|r| *r.avg_return.last().unwrap_or(&0.0)).collect();
        let final_dist: Vec<f64> = runs.iter().map(|r| *r.avg_max_distance_m.last().unwrap_or(&0.0)).collect();
        let (rm, rs) = mean_sd(&final_ret);
        let (dm, ds) = mean_sd(&final_dist);
        // Past the first two windows: before that every arm of a seed drives
        // the same warm-up episodes (uniform random actions from the same
        // stream), which would make this the same number for all.
        let best = b_dist.iter().skip(2 * args.window).map(|b| b.0).fold(0.0, f64::max);
        rows.push(ArmRow {
            arm: arm.name.clone(),
            seeds: runs.len(),
            episodes: b_ret.len(),
            first_full_pass: runs.iter().map(|r| r.first_pass).collect(),
            final_avg_return_mean: rm,
            final_avg_return_sd: rs,
            final_avg_max_distance_m_mean: dm,
            final_avg_max_distance_m_sd: ds,
            best_avg_max_distance_m: best,
            wall_time_s_mean: mean_sd(&runs.iter().map(|r| r.wall_time_s).collect::<Vec<_>>()).0,
        });
        bands.push((arm.name.clone(), b_ret, b_dist));
    }
    if rows.is_empty() {
        bail!("no runs in {} yet", args.out.display());
    }
    let name = args.name.as_str();
    let png = out_dir.join(format!("{name}.png"));
    draw(&png, args, &bands)?;
    let mut csv = String::from("arm,seeds,episodes,first_full_pass,final_avg_return_mean,final_avg_return_sd,final_avg_max_distance_m_mean,final_avg_max_distance_m_sd,best_avg_max_distance_m,wall_time_s_mean\n");
    let mut md = format!(
        "| arm | seeds | episodes | first full pass (per seed) | final avg{w} reward | final avg{w} max distance, m | best avg{w} max distance after episode {w2}, m | wall time per run, s |\n|---|---|---|---|---|---|---|---|\n",
        w = args.window,
        w2 = 2 * args.window
    );
    for r in &rows {
        let passes = r.first_pass_list();
        csv += &format!(
            "{},{},{},{},{:.2},{:.2},{:.2},{:.2},{:.2},{:.0}\n",
            r.arm,
            r.seeds,
            r.episodes,
            passes.replace(", ", ";"),
            r.final_avg_return_mean,
            r.final_avg_return_sd,
            r.final_avg_max_distance_m_mean,
            r.final_avg_max_distance_m_sd,
            r.best_avg_max_distance_m,
            r.wall_time_s_mean
        );
        md += &format!(
            "| {} | {} | {} | {} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} | {:.0} |\n",
            r.arm,
            r.seeds,
            r.episodes,
            passes,
            r.final_avg_return_mean,
            r.final_avg_return_sd,
            r.final_avg_max_distance_m_mean,
            r.final_avg_max_distance_m_sd,
            r.best_avg_max_distance_m,
            r.wall_time_s_mean
        );
    }
    crate::files::write_bytes(&out_dir.join(format!("{name}.csv")), csv.as_bytes(), "the study table")?;
    crate::files::write_bytes(&out_dir.join(format!("{name}.md")), md.as_bytes(), "the study table")?;
    print!("{md}");
    println!("wrote {} and {}", png.display(), out_dir.join(format!("{name}.csv")).display());
    Ok(())
}

impl ArmRow {
    fn first_pass_list(&self) -> String {
        self.first_full_pass
            .iter()
            .map(|p| p.map(|e| e.to_string()).unwrap_or_else(|| "–".into()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

type Band = Vec<(f64, f64, f64)>;

fn draw(out: &Path, args: &StudyArgs, bands: &[(String, Band, Band)]) -> Result<()> {
    crate::plot::ensure_font();
    crate::plot::write_png(out, (1000, 820), |root| draw_on(&root, out, args, bands))
}

/// The two panels on `root`, presented; errors name `out`.
fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    out: &Path,
    args: &StudyArgs,
    bands: &[(String, Band, Band)],
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing {}: {e}", out.display());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(410);
    let w = args.window;
    let colours = [BLUE, RED, RGBColor(0, 150, 0), RGBColor(200, 120, 0), MAGENTA];
    let x_max = bands.iter().map(|b| b.1.len()).max().unwrap_or(1).max(2) as f64;
    let seeds = args.seeds;
    for (panel, area) in [&top, &bottom].into_iter().enumerate() {
        let pick = |b: &(String, Band, Band)| if panel == 0 { b.1.clone() } else { b.2.clone() };
        let all: Vec<(f64, f64, f64)> = bands.iter().flat_map(pick).collect();
        let (lo, hi) =
            crate::plot::finite_extent(all.iter().flat_map(|v| [v.1, v.2]).chain([0.0])).unwrap_or((0.0, 0.0));
        let y_range = crate::plot::axis_range(lo, hi, 0.05, 0.5);
        let y = |v: f64| crate::plot::clamp_to(v, y_range);
        let caption = if panel == 0 {
            format!(
                "{} (a): average reward of the last {w} episodes ({} study, mean and min–max over {seeds} seeds)",
                args.name.figure(),
                args.name.as_str()
            )
        } else {
            format!("{} (b): average max distance of the last {w} episodes", args.name.figure())
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..x_max, y_range.0..y_range.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc(if panel == 0 { "reward" } else { "distance [m]" })
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, b) in bands.iter().enumerate() {
            let c = colours[i % colours.len()];
            let ys = pick(b);
            let mut poly: Vec<(f64, f64)> = ys.iter().enumerate().map(|(k, v)| ((k + 1) as f64, y(v.2))).collect();
            poly.extend(ys.iter().enumerate().rev().map(|(k, v)| ((k + 1) as f64, y(v.1))));
            chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.15).filled()))).map_err(|e| err(&e))?;
            chart
                .draw_series(LineSeries::new(
                    ys.iter().enumerate().map(|(k, v)| ((k + 1) as f64, y(v.0))),
                    c.stroke_width(2),
                ))
                .map_err(|e| err(&e))?
                .label(b.0.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        crate::plot::draw_legend(&mut chart, Some(SeriesLabelPosition::UpperLeft), 13).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_spans_the_runs_and_stops_at_the_shortest() {
        let (a, b) = (vec![1.0, 2.0, 3.0], vec![3.0, 4.0]);
        assert_eq!(band(&[&a, &b]), vec![(2.0, 1.0, 3.0), (3.0, 2.0, 4.0)]);
    }

    #[test]
    fn every_study_has_the_papers_arms() {
        let arms = |name: StudyName| -> Vec<sttw_train::TrainConfig> {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../experiments/study-{}", name.as_str()));
            sttw_train::study_plan::arm_files(&dir)
                .unwrap()
                .iter()
                .map(|p| sttw_train::TrainConfig::load(p, &[]).unwrap())
                .collect()
        };
        assert_eq!(
            arms(StudyName::Algorithms).iter().map(|a| a.run.algo.as_str()).collect::<Vec<_>>(),
            ["td3", "ddpg", "sac", "ddqn"]
        );
        assert_eq!(arms(StudyName::Gamma).iter().map(|a| a.learner.gamma).collect::<Vec<_>>(), [0.995, 0.998, 0.999]);
        assert_eq!(
            arms(StudyName::Rewards).iter().map(|a| a.run.reward.as_str()).collect::<Vec<_>>(),
            ["r0", "r1", "r2"]
        );
        // The arms differ only where their study does.
        let algos = arms(StudyName::Algorithms);
        assert!(algos.iter().all(|a| a.tuning == algos[0].tuning && a.learner.gamma == 0.998));
        assert_eq!(sttw_train::study_plan::arm_name(Path::new("x/02-ddpg.toml")), "ddpg");
    }

    fn report_args(out: PathBuf) -> StudyArgs {
        StudyArgs {
            name: StudyName::Rewards,
            episodes: 40,
            seeds: 2,
            out,
            report: true,
            report_dir: None,
            arms: None,
            sets: Vec::new(),
            window: 30,
        }
    }

    #[test]
    fn a_report_reads_runs_and_writes_the_table() {
        let dir = std::env::temp_dir().join(format!("sttw-study-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (arm, pass) in [("td3-r0-g0.998", true), ("td3-r1-g0.998", false)] {
            for seed in 0..2 {
                let d = dir.join(arm).join(format!("seed-{seed}"));
                std::fs::create_dir_all(&d).unwrap();
                let mut csv = String::from("episode,return,length,max_distance_m,termination,critic_loss,actor_loss,mean_q,wall_time_s,total_steps,noise_std_nm\n");
                for e in 1..=40 {
                    let term = if pass && e == 30 + seed { "finished" } else { "fell_off" };
                    csv += &format!("{e},{},10,{},{term},,,,{},100,0.35\n", e as f64, e as f64 * 0.5, e as f64 * 2.0);
                }
                std::fs::write(d.join("episodes.csv"), csv).unwrap();
            }
        }
        let args = report_args(dir.clone());
        let e = report(&args).unwrap_err().to_string();
        assert!(e.contains("study-rewards.json"), "{e}");
        let arm = |name: &str, reward: &str| StudyArm {
            name: name.into(),
            algo: "td3".into(),
            reward: reward.into(),
            gamma: 0.998,
        };
        std::fs::write(
            study_file(&args),
            serde_json::json!({"arms": [arm("r0", "r0"), arm("r1", "r1"), arm("r2", "r2")]}).to_string(),
        )
        .unwrap();
        report(&args).unwrap();
        let csv = std::fs::read_to_string(dir.join("rewards.csv")).unwrap();
        assert!(csv.contains("r0,2,40,30;31,"), "{csv}");
        assert!(csv.contains("r1,2,40,–;–,"), "{csv}");
        assert!(dir.join("rewards.png").is_file());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
