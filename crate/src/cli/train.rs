//! `sttw train`: TD3 on a terrain, with a progress bar, CSV logs,
//! periodic deterministic evaluation and atomic checkpoints (`--resume`
//! continues a killed run).

use super::terrain_arg::load_terrain;
use crate::env::{Env, EnvParams, Scenario};
use crate::train::checkpoint;
use crate::train::{NetSpec, ScheduleConfig, TchTd3, Td3Config, TrainState, Trainer};
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Algo {
    /// Twin delayed DDPG (§3.5).
    Td3,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum DeviceArg {
    Cpu,
    Cuda,
}

#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    #[arg(long, value_enum, default_value = "td3")]
    pub algo: Algo,
    /// Built-in terrain name or a terrain JSON file.
    #[arg(long, default_value = "training")]
    pub terrain: String,
    /// Train until this many episodes are done (counting resumed ones).
    #[arg(long, default_value_t = 3000)]
    pub episodes: u64,
    /// Seeds everything (network init, exploration, sampling).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run directory (logs, checkpoint).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the run in --out from its checkpoint.
    #[arg(long)]
    pub resume: bool,
    #[arg(long, value_enum, default_value = "cpu")]
    pub device: DeviceArg,
    /// Gradient updates per env step (paper: 1; 0.5 = one every 2 steps).
    /// Also applies on --resume.
    #[arg(long)]
    pub updates_per_step: Option<f64>,
    /// Soft target update factor τ (paper: 1e-3; Fujimoto et al.: 5e-3).
    /// Also applies on --resume.
    #[arg(long)]
    pub tau: Option<f64>,
    /// Exploration std at step 0, N m (paper: 0.35; decays 1e-6 per step).
    /// Also applies on --resume (to shake a run out of a plateau).
    #[arg(long)]
    pub noise_std_nm: Option<f64>,
    /// Random-action steps before learning (default: Td3Config's).
    #[arg(long)]
    pub warmup_steps: Option<u64>,
    /// Replay buffer capacity, transitions (default: Td3Config's).
    #[arg(long)]
    pub replay_capacity: Option<usize>,
    /// Multiply all three learning rates by this (paper: 1).
    #[arg(long)]
    pub lr_scale: Option<f64>,
    /// Deterministic evaluation every this many episodes.
    #[arg(long, default_value_t = 25)]
    pub eval_every: u64,
    /// Checkpoint every this many episodes.
    #[arg(long, default_value_t = 50)]
    pub checkpoint_every: u64,
    /// libtorch intra-op threads (1 when the CPU is shared: OpenMP spins).
    #[arg(long, default_value_t = 1)]
    pub threads: i32,
}

pub fn run(args: &TrainArgs) -> Result<()> {
    let Algo::Td3 = args.algo;
    tch::set_num_threads(args.threads.max(1));
    let device = match args.device {
        DeviceArg::Cpu => tch::Device::Cpu,
        DeviceArg::Cuda => {
            if !tch::Cuda::is_available() {
                bail!("--device cuda: libtorch sees no CUDA device");
            }
            tch::Device::Cuda(0)
        }
    };
    let terrain = load_terrain(&args.terrain)?;
    let terrain_name = terrain.name().to_string();
    let env = Env::new(terrain, EnvParams::default(), Scenario::None).context("setting up the environment")?;
    let existing = checkpoint::find(&args.out);
    let mut trainer = match (args.resume, existing) {
        (true, Some(ck)) => {
            let state = checkpoint::read_state(&ck)?;
            if state.terrain != terrain_name {
                bail!("the run in {} trains on `{}`, not `{terrain_name}`", args.out.display(), state.terrain);
            }
            let learner = TchTd3::new(state.config, state.net, device);
            let mut t = Trainer::resume(learner, env, &args.out)?;
            if let Some(u) = args.updates_per_step {
                t.state.config.updates_per_step = u;
            }
            if let Some(tau) = args.tau {
                t.state.config.tau = tau;
                t.learner.set_tau(tau);
            }
            if let Some(n) = args.noise_std_nm {
                t.state.config.noise_std_nm = n;
            }
            t.state.config.validate()?;
            eprintln!(
                "resuming {} at episode {} ({} steps, {} updates, {} transitions in replay)",
                args.out.display(),
                t.state.episodes,
                t.state.total_steps,
                t.state.updates,
                t.replay_len()
            );
            t
        }
        (false, Some(_)) => bail!("{} already holds a run; pass --resume to continue it", args.out.display()),
        (_, None) => {
            let mut cfg = Td3Config::default();
            if let Some(u) = args.updates_per_step {
                cfg.updates_per_step = u;
            }
            if let Some(tau) = args.tau {
                cfg.tau = tau;
            }
            if let Some(n) = args.noise_std_nm {
                cfg.noise_std_nm = n;
            }
            if let Some(w) = args.warmup_steps {
                cfg.warmup_steps = w;
            }
            if let Some(c) = args.replay_capacity {
                cfg.replay_capacity = c;
            }
            if let Some(s) = args.lr_scale {
                cfg.actor_lr *= s;
                cfg.critic1_lr *= s;
                cfg.critic2_lr *= s;
            }
            cfg.validate()?;
            let schedule = ScheduleConfig {
                eval_every_episodes: args.eval_every,
                checkpoint_every_episodes: args.checkpoint_every,
                ..Default::default()
            };
            tch::manual_seed(args.seed as i64);
            let learner = TchTd3::new(cfg, NetSpec::default(), device);
            let state = TrainState::new(cfg, NetSpec::default(), schedule, args.seed, &terrain_name);
            Trainer::new(learner, env, state, &args.out)?
        }
    };

    let interactive = std::io::stderr().is_terminal();
    let bar = if interactive { ProgressBar::new(args.episodes) } else { ProgressBar::hidden() };
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} ep | {msg}").unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar.set_position(trainer.state.episodes);
    let t0 = Instant::now();
    let steps0 = trainer.state.total_steps;
    let mut last_eval = String::from("-");
    trainer.run(args.episodes, &mut |rec, eval, st| {
        let sps = (st.total_steps - steps0) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        if let Some(e) = eval {
            last_eval = format!("{:.1} m {}", e.max_distance_m, e.termination.as_str());
        }
        let msg = format!(
            "{sps:.0} steps/s | avg30 return {:.1} | avg30 max dist {:.1} m | eval {last_eval} | noise {:.3} N m",
            st.avg_return(),
            st.avg_max_distance_m(),
            rec.noise_std_nm
        );
        bar.set_position(st.episodes);
        bar.set_message(msg.clone());
        if !interactive && (st.episodes.is_multiple_of(10) || eval.is_some()) {
            println!(
                "ep {} | steps {} | updates {} | {:.0} s | {msg} | first pass {:?}",
                st.episodes,
                st.total_steps,
                st.updates,
                st.wall_time_s,
                st.first_pass_episode
            );
        }
    })?;
    bar.finish();
    let st = &trainer.state;
    println!(
        "done: {} episodes, {} steps, {} updates, {:.0} s; avg30 max distance {:.1} m; first full pass: {}",
        st.episodes,
        st.total_steps,
        st.updates,
        st.wall_time_s,
        st.avg_max_distance_m(),
        st.first_pass_episode.map(|e| format!("episode {e}")).unwrap_or_else(|| "not yet".into())
    );
    Ok(())
}
