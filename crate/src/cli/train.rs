//! `sttw train`: TD3 on a terrain, with a progress bar, CSV logs,
//! periodic deterministic evaluation and atomic checkpoints (`--resume`
//! continues a killed run).

use super::terrain_arg::load_terrain;
use crate::control::LaneKeeper;
use crate::env::{Env, EnvParams, Scenario, Termination};
use crate::train::checkpoint;
use crate::terrain::generator::{generate_counting_gates, GeneratorParams};
use crate::train::config::generated_terrain_seed;
use crate::train::onnx_import::actor_from_onnx;
use crate::env::RewardKind;
use crate::train::{baseline_start_pool, build_learner, Algo, Learner, NetSpec, ScheduleConfig, StartPoolParams, Td3Config, TrainState, Trainer};
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AlgoArg {
    /// Twin delayed DDPG (§3.5): the paper's.
    Td3,
    /// DDPG on the same networks (§5.4).
    Ddpg,
    /// Soft actor-critic, softplus std head, tuned temperature (§5.4).
    Sac,
    /// Double DQN over 11 torques −10 … 10 N m (§5.4).
    Ddqn,
}

impl AlgoArg {
    pub fn algo(self) -> Algo {
        match self {
            AlgoArg::Td3 => Algo::Td3,
            AlgoArg::Ddpg => Algo::Ddpg,
            AlgoArg::Sac => Algo::Sac,
            AlgoArg::Ddqn => Algo::Ddqn,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeviceArg {
    Cpu,
    Cuda,
}

#[derive(Debug, Clone, clap::Args)]
pub struct TrainArgs {
    #[arg(long, value_enum, default_value = "td3")]
    pub algo: AlgoArg,
    /// Reward (§4.3 eq. 9 = r0; §5.5 eqs. 13–14: r1 = C1, r2 = 1 − C2).
    #[arg(long, value_enum, default_value = "r0")]
    pub reward: RewardKind,
    /// Discount factor γ (§4.3: 0.998).
    #[arg(long)]
    pub gamma: Option<f64>,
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
    /// Ornstein–Uhlenbeck θ of the exploration noise per control step (0:
    /// white, the paper's). Also applies on --resume.
    #[arg(long)]
    pub noise_ou_theta: Option<f64>,
    /// Random-action steps before learning (default: Td3Config's).
    #[arg(long)]
    pub warmup_steps: Option<u64>,
    /// Replay buffer capacity, transitions (default: Td3Config's). On
    /// --resume it resizes the buffer, keeping the newest transitions.
    #[arg(long)]
    pub replay_capacity: Option<usize>,
    /// The actor's learning rate (paper: 1e-4). Also applies on --resume
    /// (a fine-tune from an exported actor may release it at a lower one).
    #[arg(long)]
    pub actor_lr: Option<f64>,
    /// TD3+BC's behaviour-cloning weight α (0: plain TD3, the paper's):
    /// keeps the actor near the replay's actions, for a fine-tune from an
    /// exported actor. Also applies on --resume.
    #[arg(long)]
    pub bc_alpha: Option<f64>,
    /// Anchor the TD3+BC term to this fixed actor (an exported ONNX, e.g.
    /// models/td3_actor.onnx) on every sampled state instead of to the
    /// replay's actions, which follow a drifting actor. Needs --bc-alpha;
    /// kept in the checkpoint, so a resumed run keeps it; given on
    /// --resume, it replaces the run's.
    #[arg(long)]
    pub bc_reference: Option<PathBuf>,
    /// Layer normalisation in the critics (after the concatenation and
    /// after FC3; not the paper's). A new run only: a run keeps the
    /// critics it started with, so on --resume it must match the run's.
    #[arg(long)]
    pub critic_layer_norm: bool,
    /// Number of TD3 critics (the paper: 2); with more, the target and the
    /// actor's objective combine them as --critic-min says (not the
    /// paper's). A new run only: on --resume it must match the run's.
    #[arg(long, value_name = "N")]
    pub critics: Option<usize>,
    /// How --critics N combine into the target's and the actor's Q: `all`,
    /// the minimum over all N; `halves`, the minimum of the odd and the
    /// even critics' means (N even). Two critics: both are TD3's. A new
    /// run only, like --critics.
    #[arg(long, value_enum)]
    pub critic_min: Option<crate::train::CriticMin>,
    /// On --resume: anchor the TD3+BC term back to the replay's actions,
    /// dropping the run's --bc-reference (its checkpoint then holds none).
    #[arg(long, conflicts_with = "bc_reference")]
    pub drop_bc_reference: bool,
    /// Multiply all three learning rates by this (paper: 1).
    #[arg(long)]
    pub lr_scale: Option<f64>,
    /// Deterministic evaluation every this many episodes.
    #[arg(long, default_value_t = 25)]
    pub eval_every: u64,
    /// Checkpoint every this many episodes.
    #[arg(long, default_value_t = 50)]
    pub checkpoint_every: u64,
    /// Probability that a training episode starts from a state a classical
    /// baseline (Ryou + pure pursuit) visited on that terrain, instead of
    /// at its start (exploring starts; paper: 0). Evaluation always starts
    /// at the start. Also applies on --resume.
    #[arg(long)]
    pub explore_starts: Option<f64>,
    /// Shift each exploring start sideways by a uniform draw in ±this, m.
    /// Also applies on --resume.
    #[arg(long)]
    pub explore_start_offset_m: Option<f64>,
    /// Turn each exploring start by a uniform draw in ±this, degrees.
    /// Also applies on --resume.
    #[arg(long)]
    pub explore_start_yaw_deg: Option<f64>,
    /// On the main terrain, draw exploring starts only from states at or
    /// past this x, m (a curriculum on the hardest section). Also applies
    /// on --resume; a negative value removes the restriction.
    #[arg(long, allow_negative_numbers = true)]
    pub explore_start_min_x_m: Option<f64>,
    /// Also train on this many seeded generated terrains (paper: 0).
    /// Also applies on --resume.
    #[arg(long)]
    pub generated_terrains: Option<u32>,
    /// Probability that an episode runs on a generated terrain.
    /// Also applies on --resume.
    #[arg(long)]
    pub generated_terrain_prob: Option<f64>,
    /// Probability that each sampled transition is mirrored left ↔ right
    /// before an update (paper: 0). Also applies on --resume.
    #[arg(long)]
    pub mirror_prob: Option<f64>,
    /// Draw generated terrains by failure rate: weight = this floor +
    /// the terrain's failure rate (0: uniform, the default). Also
    /// applies on --resume.
    #[arg(long)]
    pub generated_terrain_priority: Option<f64>,
    /// Draw only generated terrains of at least this difficulty (they
    /// span 0.2–0.9; 0: all, the default). Also applies on --resume.
    #[arg(long)]
    pub generated_terrain_min_difficulty: Option<f64>,
    /// Probability that a generated draw keeps to that minimum; the rest
    /// take any generated terrain (a mixed curriculum; 1: all keep to it,
    /// the default). Also applies on --resume.
    #[arg(long)]
    pub generated_terrain_min_difficulty_prob: Option<f64>,
    /// Probability that a generated draw keeps to the runways with a gate
    /// (0, the default: none). Also applies on --resume.
    #[arg(long)]
    pub generated_terrain_gate_prob: Option<f64>,
    /// Start a new run (TD3) from this exported actor (`sttw export`'s
    /// ONNX, e.g. models/td3_actor.onnx) with fresh critics: the actor is
    /// held for --actor-frozen-updates while the critics learn its values,
    /// and the warm-up acts with it (plus noise) rather than at random
    /// unless --warmup-steps is given. Release it with --bc-alpha: plain
    /// TD3 wrecked a released actor here (README).
    #[arg(long)]
    pub init_actor: Option<PathBuf>,
    /// Start a new run (TD3) from every network of a checkpoint directory
    /// (a run's checkpoint/ or a copy of it, e.g.
    /// models/td3-training/networks/): the actor and the critics that
    /// learned beside it, with their targets; not its replay buffer,
    /// optimiser states or counters. Held and released as with
    /// --init-actor; the critics need not start from nothing, which is
    /// what wrecked fine-tunes from an exported actor alone (README).
    /// With --init-actor too, that actor replaces the checkpoint's (e.g.
    /// the committed weight average with its last checkpoint's critics).
    #[arg(long)]
    pub init_networks: Option<PathBuf>,
    /// The actor is held until the run has done this many updates (default
    /// with --init-actor: 20000; otherwise 0). Also applies on --resume:
    /// 0 releases a held actor (e.g. once the critics' mean Q has settled,
    /// after a first phase with a larger --tau).
    #[arg(long)]
    pub actor_frozen_updates: Option<u64>,
    /// Share of episodes driven by the Ryou baseline (the exploring
    /// starts' controller) with the same exploration noise, on the
    /// terrains it finishes, instead of the actor: demonstrations in the
    /// replay for the critics (--bc-alpha anchors the actor to its own
    /// transitions only). 0, the default: none. Also applies on --resume.
    #[arg(long)]
    pub demo_prob: Option<f64>,
    /// Start a new run's replay with other runs' experience: comma-separated
    /// run or checkpoint directories (their replay.bin) or replay files, appended
    /// in the order given and marked foreign, so that --bc-alpha never
    /// anchors the actor to them. What it is for: critics that have seen
    /// what other actors did near this one, falls included (README). A new
    /// run only; without --seed-replay-share they must fit in
    /// --replay-capacity together.
    #[arg(long, value_delimiter = ',')]
    pub seed_replay: Vec<PathBuf>,
    /// With --seed-replay: draw this share of every mini-batch from the
    /// seeded transitions, held apart from the run's own ring (which they
    /// then need not fit in) and kept in each checkpoint; the rest from the
    /// run's own (RLPD's symmetric sampling at 0.5). Without it they go
    /// into the ring and are drawn uniformly with the run's own.
    #[arg(long, requires = "seed_replay")]
    pub seed_replay_share: Option<f64>,
    /// libtorch intra-op threads (1 when the CPU is shared: OpenMP spins).
    #[arg(long, default_value_t = 1)]
    pub threads: i32,
}

impl TrainArgs {
    /// The command line's defaults for a run in `out` (what `sttw study`
    /// starts from).
    pub fn defaults(out: PathBuf) -> Self {
        Self {
            algo: AlgoArg::Td3,
            reward: RewardKind::R0,
            gamma: None,
            terrain: "training".into(),
            episodes: 3000,
            seed: 0,
            out,
            resume: false,
            device: DeviceArg::Cpu,
            updates_per_step: None,
            tau: None,
            noise_std_nm: None,
            noise_ou_theta: None,
            warmup_steps: None,
            replay_capacity: None,
            actor_lr: None,
            bc_alpha: None,
            bc_reference: None,
            drop_bc_reference: false,
            critic_layer_norm: false,
            critics: None,
            critic_min: None,
            lr_scale: None,
            eval_every: 25,
            checkpoint_every: 50,
            explore_starts: None,
            explore_start_offset_m: None,
            explore_start_yaw_deg: None,
            explore_start_min_x_m: None,
            generated_terrains: None,
            generated_terrain_prob: None,
            mirror_prob: None,
            generated_terrain_priority: None,
            generated_terrain_min_difficulty: None,
            generated_terrain_min_difficulty_prob: None,
            generated_terrain_gate_prob: None,
            init_actor: None,
            init_networks: None,
            actor_frozen_updates: None,
            demo_prob: None,
            seed_replay: Vec::new(),
            seed_replay_share: None,
            threads: 1,
        }
    }
}

/// Reads `--seed-replay`'s files (a run or checkpoint directory means its
/// replay.bin), each named with its transition count, refusing a set that
/// does not fit in `capacity` (the oldest would be overwritten unseen).
fn read_seed_replays(paths: &[PathBuf], capacity: usize) -> Result<Vec<(String, crate::train::ReplayBuffer)>> {
    let mut out = Vec::new();
    let mut total = 0usize;
    for path in paths {
        // A run's directory means its newest checkpoint's.
        let file = match (path.is_dir(), checkpoint::find(path)) {
            (true, Some(ck)) if !path.join(checkpoint::REPLAY_BIN).is_file() => ck.join(checkpoint::REPLAY_BIN),
            (true, _) => path.join(checkpoint::REPLAY_BIN),
            (false, _) => path.clone(),
        };
        let f = std::fs::File::open(&file).with_context(|| format!("--seed-replay {}", file.display()))?;
        let buffer = crate::train::ReplayBuffer::read_from(&mut std::io::BufReader::new(f)).with_context(|| format!("--seed-replay {}", file.display()))?;
        total += buffer.len();
        out.push((format!("{} ({} transitions)", file.display(), buffer.len()), buffer));
    }
    if total > capacity {
        bail!("--seed-replay: {total} transitions do not fit in a replay of {capacity}; raise --replay-capacity");
    }
    Ok(out)
}

/// Episodes finished by the run in `dir` as of its checkpoint (0: none).
pub fn episodes_done(dir: &std::path::Path) -> u64 {
    checkpoint::find(dir).and_then(|ck| checkpoint::read_state(&ck).ok()).map(|s| s.episodes).unwrap_or(0)
}

pub fn run(args: &TrainArgs) -> Result<()> {
    train(args, true).map(|_| ())
}

/// Trains as `args` say (fresh or resumed), with a progress bar when
/// `show_progress` and stderr is a terminal; returns the final state.
pub fn train(args: &TrainArgs, show_progress: bool) -> Result<TrainState> {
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
    let existing = checkpoint::find(&args.out);
    let mut trainer = match (args.resume, existing) {
        (true, Some(ck)) => {
            if args.init_actor.is_some() || args.init_networks.is_some() {
                bail!("--init-actor / --init-networks start a new run; the run in {} has its networks already", args.out.display());
            }
            if !args.seed_replay.is_empty() || args.seed_replay_share.is_some() {
                bail!("--seed-replay starts a new run's replay; the run in {} has its replay already", args.out.display());
            }
            let state = checkpoint::read_state(&ck)?;
            if args.critic_layer_norm && !state.config.critic_layer_norm {
                bail!("--critic-layer-norm: the run in {} has critics without layer norms, and a run keeps its critics' structure", args.out.display());
            }
            if args.critics.is_some_and(|n| n != state.config.critic_count) {
                bail!("--critics: the run in {} has {} critics, and a run keeps its critics", args.out.display(), state.config.critic_count);
            }
            if args.critic_min.is_some_and(|m| m != state.config.critic_min) {
                bail!("--critic-min: the run in {} combines its critics as {:?}, and a run keeps that", args.out.display(), state.config.critic_min);
            }
            if state.terrain != terrain_name {
                bail!("the run in {} trains on `{}`, not `{terrain_name}`", args.out.display(), state.terrain);
            }
            if state.algo != args.algo.algo() || state.reward != args.reward {
                bail!(
                    "the run in {} is {} with reward {:?}, not {} with {:?}",
                    args.out.display(),
                    state.algo.as_str(),
                    state.reward,
                    args.algo.algo().as_str(),
                    args.reward
                );
            }
            let env = env_for(terrain, state.reward)?;
            let learner = build_learner(state.algo, state.config, state.algo_config, state.net, device);
            let mut t = Trainer::resume(learner, env, &args.out)?;
            apply_resumable_args(args, &mut t.state.config);
            t.learner.set_tau(t.state.config.tau);
            t.learner.set_actor_lr(t.state.config.actor_lr);
            t.learner.set_bc_alpha(t.state.config.bc_alpha);
            if let Some(c) = args.replay_capacity {
                t.set_replay_capacity(c);
            }
            if let Some(g) = args.gamma {
                if g != t.state.config.gamma {
                    bail!("the run in {} uses γ = {}; γ cannot change on --resume", args.out.display(), t.state.config.gamma);
                }
            }
            apply_schedule_args(args, &mut t.state.schedule);
            t.state.config.validate()?;
            t.state.schedule.validate()?;
            if let Some(path) = &args.bc_reference {
                t.state.bc_reference = Some(set_bc_reference(&mut t.learner, path, t.state.config.bc_alpha)?);
            }
            if args.drop_bc_reference {
                match t.state.bc_reference.take() {
                    Some(what) => eprintln!("TD3+BC anchor moved from the actor of {what} back to the replay's actions"),
                    None => eprintln!("--drop-bc-reference: the run has no BC reference; its anchor stays the replay's actions"),
                }
                t.learner.clear_bc_reference();
            }
            eprintln!(
                "resuming {} at episode {} ({} steps, {} updates, {} transitions in replay{})",
                args.out.display(),
                t.state.episodes,
                t.state.total_steps,
                t.state.updates,
                t.replay_len(),
                match t.foreign_len() {
                    0 => String::new(),
                    n => format!(", {n} seeded held apart"),
                }
            );
            t
        }
        (false, Some(_)) => bail!("{} already holds a run; pass --resume to continue it", args.out.display()),
        (_, None) => {
            if args.drop_bc_reference {
                bail!("--drop-bc-reference: only a resumed run (--resume) has a BC reference to drop");
            }
            let starts_from_model = args.init_actor.is_some() || args.init_networks.is_some();
            if starts_from_model && args.algo != AlgoArg::Td3 {
                bail!("--init-actor / --init-networks: only a TD3 run can start from a model");
            }
            if (args.critics.is_some() || args.critic_min.is_some()) && args.algo != AlgoArg::Td3 {
                bail!("--critics / --critic-min: only a TD3 run has a choice of critics");
            }
            let mut cfg = Td3Config { critic_layer_norm: args.critic_layer_norm, ..Td3Config::default() };
            if let Some(n) = args.critics {
                cfg.critic_count = n;
            }
            if let Some(m) = args.critic_min {
                cfg.critic_min = m;
            }
            let init_networks = match &args.init_networks {
                Some(dir) => Some(networks_source(dir, cfg.critic_layer_norm, cfg.critic_count)?),
                None => None,
            };
            apply_resumable_args(args, &mut cfg);
            if starts_from_model {
                // The initial actor explores from the first step.
                cfg.warmup_steps = 0;
            }
            if let Some(w) = args.warmup_steps {
                cfg.warmup_steps = w;
            }
            if let Some(c) = args.replay_capacity {
                cfg.replay_capacity = c;
            }
            if let Some(g) = args.gamma {
                cfg.gamma = g;
            }
            if let Some(f) = args.seed_replay_share {
                cfg.foreign_share = f;
            }
            if let Some(s) = args.lr_scale {
                cfg.actor_lr *= s;
                cfg.critic1_lr *= s;
                cfg.critic2_lr *= s;
            }
            cfg.validate()?;
            let mut schedule = ScheduleConfig {
                eval_every_episodes: args.eval_every,
                checkpoint_every_episodes: args.checkpoint_every,
                ..Default::default()
            };
            apply_schedule_args(args, &mut schedule);
            if starts_from_model && args.actor_frozen_updates.is_none() {
                schedule.actor_frozen_updates = INIT_ACTOR_FROZEN_UPDATES;
            }
            schedule.validate()?;
            tch::manual_seed(args.seed as i64);
            let mut state = TrainState::new(cfg, NetSpec::default(), schedule, args.seed, &terrain_name);
            state.algo = args.algo.algo();
            state.reward = args.reward;
            let mut learner = build_learner(state.algo, cfg, state.algo_config, NetSpec::default(), device);
            if let (Some(dir), Some(source)) = (&args.init_networks, init_networks) {
                learner.init_networks(dir).with_context(|| format!("--init-networks {}", dir.display()))?;
                eprintln!("starting from the networks of {source}; actor held for {} updates", schedule.actor_frozen_updates);
                state.init_actor = Some(format!("networks of {source}"));
            }
            if let Some(path) = &args.init_actor {
                learner.init_actor(&read_exported_actor("--init-actor", path)?)?;
                let actor = describe_init_actor(path);
                state.init_actor = Some(match state.init_actor.take() {
                    Some(networks) => format!("{networks}, with the actor of {actor}"),
                    None => actor,
                });
                eprintln!("starting from the actor of {}; actor held for {} updates", path.display(), schedule.actor_frozen_updates);
            }
            if let Some(path) = &args.bc_reference {
                state.bc_reference = Some(set_bc_reference(&mut learner, path, cfg.bc_alpha)?);
            }
            // Held apart, the seeded transitions need not fit in the ring.
            let room = if cfg.foreign_share > 0.0 { usize::MAX } else { cfg.replay_capacity };
            let (names, seeds): (Vec<String>, Vec<_>) = read_seed_replays(&args.seed_replay, room)?.into_iter().unzip();
            state.seed_replay = names;
            let env = env_for(terrain, state.reward)?;
            let mut t = Trainer::new(learner, env, state, &args.out)?;
            if !seeds.is_empty() {
                t.seed_replay(&seeds);
                for what in &t.state.seed_replay {
                    eprintln!("replay seeded with {what}");
                }
                if cfg.foreign_share > 0.0 {
                    eprintln!("{} seeded transitions held apart, drawn as {} of each mini-batch", t.foreign_len(), cfg.foreign_share);
                }
            }
            t
        }
    };

    add_arenas(&mut trainer)?;

    let interactive = show_progress && std::io::stderr().is_terminal();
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
        if show_progress && !interactive && (st.episodes.is_multiple_of(10) || eval.is_some()) {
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
    eprintln!(
        "done: {} episodes, {} steps, {} updates, {:.0} s; avg30 max distance {:.1} m; first full pass: {}",
        st.episodes,
        st.total_steps,
        st.updates,
        st.wall_time_s,
        st.avg_max_distance_m(),
        st.first_pass_episode.map(|e| format!("episode {e}")).unwrap_or_else(|| "not yet".into())
    );
    Ok(trainer.state.clone())
}

/// Updates the actor is held by default in a run started from an exported
/// actor: the critics' targets follow them with τ every second update, a
/// time constant of 2/τ = 2000 updates at the paper's τ, so 10 of those
/// (20000 env steps at one update per step) before the critics' gradient
/// may move the actor. Measured (README, 2026-12-16): a held phase alone
/// was not enough for plain TD3, which wrecked the released actor within
/// 150 episodes; released with `--bc-alpha` it held.
const INIT_ACTOR_FROZEN_UPDATES: u64 = 20_000;

/// Gives the learner the exported actor at `path` as its fixed TD3+BC
/// anchor (`--bc-reference`); returns what it is, for the run's state.
fn set_bc_reference<L: Learner + ?Sized>(learner: &mut L, path: &std::path::Path, bc_alpha: f64) -> Result<String> {
    if bc_alpha <= 0.0 {
        bail!("--bc-reference {}: the anchor needs --bc-alpha > 0 (the run's is {bc_alpha})", path.display());
    }
    let w = read_exported_actor("--bc-reference", path)?;
    learner.set_bc_reference(&w).with_context(|| format!("--bc-reference {}", path.display()))?;
    let what = describe_init_actor(path);
    eprintln!("TD3+BC anchored to the actor of {what}");
    Ok(what)
}

/// The actor of an exported ONNX file of this build's net, for the
/// command-line `flag` that named it (in its errors).
fn read_exported_actor(flag: &str, path: &std::path::Path) -> Result<crate::train::ActorWeights> {
    let bytes = std::fs::read(path).with_context(|| format!("{flag}: reading {}", path.display()))?;
    actor_from_onnx(&bytes, NetSpec::default()).with_context(|| format!("{flag} {}", path.display()))
}

/// The initial actor's path and, from the metadata `sttw export` writes
/// beside it, what it is.
fn describe_init_actor(path: &std::path::Path) -> String {
    let meta = std::fs::read_to_string(path.with_extension("json")).ok().and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    match meta {
        Some(m) => format!(
            "{} ({} episode {}, seed {})",
            path.display(),
            m.get("algo").and_then(|v| v.as_str()).unwrap_or("?"),
            m.get("episodes").map(|v| v.to_string()).unwrap_or_else(|| "?".into()),
            m.get("seed").map(|v| v.to_string()).unwrap_or_else(|| "?".into())
        ),
        None => path.display().to_string(),
    }
}

/// Checks that `dir` holds a TD3 checkpoint's networks of this build's
/// structure (its state.json says so) and describes it: an error naming
/// what is missing or different, before anything is loaded. `layer_norm`:
/// whether the new run's critics have layer norms, and `critic_count` how
/// many it has (theirs must match).
fn networks_source(dir: &std::path::Path, layer_norm: bool, critic_count: usize) -> Result<String> {
    let state = checkpoint::read_state(dir).with_context(|| format!("--init-networks: {} is not a checkpoint directory (no readable state.json)", dir.display()))?;
    if state.algo != Algo::Td3 {
        bail!("--init-networks: {} holds a {} run; only TD3 networks can start a TD3 run", dir.display(), state.algo.as_str());
    }
    if state.net != NetSpec::default() {
        bail!("--init-networks: the networks in {} have another structure ({:?}) than this build's ({:?})", dir.display(), state.net, NetSpec::default());
    }
    if state.config.critic_layer_norm != layer_norm {
        let has = |b: bool| if b { "with" } else { "without" };
        bail!(
            "--init-networks: the critics in {} are {} layer norms; this run's would be {} (--critic-layer-norm)",
            dir.display(),
            has(state.config.critic_layer_norm),
            has(layer_norm)
        );
    }
    if state.config.critic_count != critic_count {
        bail!("--init-networks: {} has {} critics; this run would have {critic_count} (--critics)", dir.display(), state.config.critic_count);
    }
    for f in crate::train::network_files(critic_count) {
        if !dir.join(&f).is_file() {
            bail!("--init-networks: {} has no {f}", dir.display());
        }
    }
    Ok(format!("{} (episode {}, seed {})", dir.display(), state.episodes, state.seed))
}

fn env_for(terrain: crate::terrain::Terrain, reward: RewardKind) -> Result<Env> {
    Env::new(terrain, EnvParams { reward, ..EnvParams::default() }, Scenario::None).context("setting up the environment")
}

/// The settings a resumed run may change too (the others are fixed at the
/// run's start).
fn apply_resumable_args(args: &TrainArgs, cfg: &mut Td3Config) {
    if let Some(u) = args.updates_per_step {
        cfg.updates_per_step = u;
    }
    if let Some(tau) = args.tau {
        cfg.tau = tau;
    }
    if let Some(n) = args.noise_std_nm {
        cfg.noise_std_nm = n;
    }
    if let Some(th) = args.noise_ou_theta {
        cfg.noise_ou_theta = th;
    }
    if let Some(lr) = args.actor_lr {
        cfg.actor_lr = lr;
    }
    if let Some(a) = args.bc_alpha {
        cfg.bc_alpha = a;
    }
}

fn apply_schedule_args(args: &TrainArgs, schedule: &mut ScheduleConfig) {
    if let Some(p) = args.explore_starts {
        schedule.explore_start_prob = p;
    }
    if let Some(m) = args.explore_start_offset_m {
        schedule.explore_start_offset_m = m;
    }
    if let Some(d) = args.explore_start_yaw_deg {
        schedule.explore_start_yaw_rad = d.to_radians();
    }
    if let Some(x) = args.explore_start_min_x_m {
        schedule.explore_start_min_x_m = (x >= 0.0).then_some(x);
    }
    if let Some(n) = args.generated_terrains {
        schedule.generated_terrains = n;
    }
    if let Some(p) = args.generated_terrain_prob {
        schedule.generated_terrain_prob = p;
    }
    if let Some(p) = args.mirror_prob {
        schedule.mirror_prob = p;
    }
    if let Some(f) = args.generated_terrain_priority {
        schedule.generated_terrain_priority_floor = f;
    }
    if let Some(d) = args.generated_terrain_min_difficulty {
        schedule.generated_terrain_min_difficulty = d;
    }
    if let Some(p) = args.generated_terrain_min_difficulty_prob {
        schedule.generated_terrain_min_difficulty_prob = p;
    }
    if let Some(p) = args.generated_terrain_gate_prob {
        schedule.generated_terrain_gate_prob = p;
    }
    if let Some(n) = args.actor_frozen_updates {
        schedule.actor_frozen_updates = n;
    }
    if let Some(p) = args.demo_prob {
        schedule.demo_episode_prob = p;
    }
}

/// Start pools (for exploring starts) and the generated terrains the
/// schedule asks for, rebuilt identically on every resume.
fn add_arenas(trainer: &mut Trainer<Box<dyn Learner>>) -> Result<()> {
    let sched = trainer.state.schedule;
    let pool_params = StartPoolParams::default();
    let main_terrain = load_terrain(&trainer.state.terrain)?;
    // The start states, and the baseline where it finishes and
    // demonstrations are asked for.
    type Pool = (Vec<crate::dynamics::BikeState>, Option<LaneKeeper>);
    let pool_for = |env: &mut Env| -> Result<Pool> {
        if sched.explore_start_prob <= 0.0 && sched.demo_episode_prob <= 0.0 {
            return Ok((Vec::new(), None));
        }
        let pool = baseline_start_pool(env, &pool_params)?;
        eprintln!(
            "  start pool on {}: {} states (baseline {} at {:.1} m)",
            env.terrain().name(),
            pool.states.len(),
            pool.baseline_end.as_str(),
            pool.baseline_distance_m
        );
        let demonstrator = (sched.demo_episode_prob > 0.0 && pool.baseline_end == Termination::Finished).then_some(pool.controller);
        let states = if sched.explore_start_prob > 0.0 { pool.states } else { Vec::new() };
        Ok((states, demonstrator))
    };
    let mut main_env = env_for(main_terrain, trainer.state.reward)?;
    let (mut main_pool, main_demo) = pool_for(&mut main_env)?;
    if let Some(min_x) = sched.explore_start_min_x_m {
        main_pool.retain(|s| s.q[crate::dynamics::idx::X] >= min_x);
        eprintln!("  main terrain: {} exploring-start states at x >= {min_x} m", main_pool.len());
    }
    trainer.set_main_starts(main_pool);
    if let Some(d) = main_demo {
        trainer.set_demonstrator(0, d);
    }
    let mut gated = 0;
    for i in 0..sched.generated_terrains {
        let (seed, difficulty) = generated_terrain_seed(i, sched.generated_terrains);
        let (terrain, gates) = generate_counting_gates(&GeneratorParams::default(), seed, difficulty);
        let mut env = env_for(terrain, trainer.state.reward).with_context(|| format!("generated terrain {i}"))?;
        let (pool, demo) = pool_for(&mut env)?;
        trainer.add_arena(env, pool);
        trainer.set_gates(trainer.arenas() - 1, gates);
        gated += usize::from(gates > 0);
        if let Some(d) = demo {
            trainer.set_demonstrator(trainer.arenas() - 1, d);
        }
    }
    if sched.generated_terrain_gate_prob > 0.0 {
        eprintln!(
            "  {gated} of {} generated terrains have a gate; {:.0} % of generated draws keep to them",
            sched.generated_terrains,
            100.0 * sched.generated_terrain_gate_prob
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::CriticMin;

    fn scratch(name: &str) -> PathBuf {
        crate::train::tests::scratch(&format!("cli-{name}"))
    }

    fn one_episode(out: PathBuf, seed: u64) -> TrainArgs {
        TrainArgs { terrain: "straight".into(), episodes: 1, seed, ..TrainArgs::defaults(out) }
    }

    #[test]
    fn a_run_starts_from_a_checkpoints_networks_and_refuses_a_directory_that_is_not_one() {
        let (a, b, bad) = (scratch("nets-a"), scratch("nets-b"), scratch("nets-bad"));
        train(&one_episode(a.clone(), 3), false).unwrap();
        let ck = checkpoint::find(&a).unwrap();
        let st = train(&TrainArgs { init_networks: Some(ck.clone()), ..one_episode(b.clone(), 4) }, false).unwrap();
        assert!(st.init_actor.as_deref().is_some_and(|s| s.starts_with("networks of")), "{:?}", st.init_actor);
        assert_eq!(st.schedule.actor_frozen_updates, INIT_ACTOR_FROZEN_UPDATES, "held by default, as with --init-actor");
        // With an exported actor too: that actor (another seed's) replaces
        // the checkpoint's; held, it is still the run's actor at its end.
        use crate::train::td3::load_actor;
        let other = scratch("nets-other");
        train(&one_episode(other.clone(), 7), false).unwrap();
        let other_actor = load_actor(&checkpoint::find(&other).unwrap(), NetSpec::default()).unwrap();
        assert_ne!(other_actor, load_actor(&ck, NetSpec::default()).unwrap(), "two seeds, two actors");
        let onnx = other.join("actor.onnx");
        std::fs::write(&onnx, crate::train::onnx_export::actor_to_onnx(&other_actor)).unwrap();
        let both = scratch("nets-e");
        let st = train(&TrainArgs { init_networks: Some(ck.clone()), init_actor: Some(onnx.clone()), ..one_episode(both.clone(), 6) }, false).unwrap();
        let from = st.init_actor.unwrap_or_default();
        assert!(from.starts_with("networks of") && from.contains("with the actor of") && from.contains("actor.onnx"), "{from}");
        let ended = load_actor(&checkpoint::find(&both).unwrap(), NetSpec::default()).unwrap();
        assert!(ended == other_actor, "the run's actor is not the --init-actor one");
        // Not a checkpoint: no state.json, then a network file missing.
        std::fs::create_dir_all(&bad).unwrap();
        let e = train(&TrainArgs { init_networks: Some(bad.clone()), ..one_episode(scratch("nets-c"), 5) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("not a checkpoint directory"), "{e:#}");
        std::fs::copy(ck.join("state.json"), bad.join("state.json")).unwrap();
        let e = train(&TrainArgs { init_networks: Some(bad.clone()), ..one_episode(scratch("nets-d"), 5) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("has no actor.ot"), "{e:#}");
        for d in [a, b, bad, both, other, scratch("nets-c"), scratch("nets-d")] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn a_bc_reference_is_kept_by_a_resumed_run_and_refused_without_bc_alpha() {
        use crate::train::td3::{load_actor, BC_REFERENCE_FILE};
        let (src, run, bad) = (scratch("bcref-src"), scratch("bcref-run"), scratch("bcref-bad"));
        train(&one_episode(src.clone(), 3), false).unwrap();
        let onnx = src.join("actor.onnx");
        std::fs::write(&onnx, crate::train::onnx_export::actor_to_onnx(&load_actor(&checkpoint::find(&src).unwrap(), NetSpec::default()).unwrap())).unwrap();
        let e = train(&TrainArgs { bc_reference: Some(onnx.clone()), ..one_episode(bad.clone(), 4) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("needs --bc-alpha"), "{e:#}");
        let st = train(&TrainArgs { bc_reference: Some(onnx.clone()), bc_alpha: Some(0.1), ..one_episode(run.clone(), 4) }, false).unwrap();
        assert!(st.bc_reference.as_deref().is_some_and(|s| s.contains("actor.onnx")), "{:?}", st.bc_reference);
        assert!(checkpoint::find(&run).unwrap().join(BC_REFERENCE_FILE).is_file());
        // Resumed without the flag, the run keeps its reference.
        let st = train(&TrainArgs { resume: true, episodes: 2, ..one_episode(run.clone(), 4) }, false).unwrap();
        assert!(st.bc_reference.is_some());
        assert!(checkpoint::find(&run).unwrap().join(BC_REFERENCE_FILE).is_file(), "the resumed run dropped its reference");
        // Dropped on a resume, it is gone from the state and the checkpoint, and stays gone.
        let st = train(&TrainArgs { resume: true, episodes: 3, drop_bc_reference: true, ..one_episode(run.clone(), 4) }, false).unwrap();
        assert_eq!(st.bc_reference, None);
        assert!(!checkpoint::find(&run).unwrap().join(BC_REFERENCE_FILE).exists(), "the dropped reference is still in the checkpoint");
        let st = train(&TrainArgs { resume: true, episodes: 4, ..one_episode(run.clone(), 4) }, false).unwrap();
        assert_eq!(st.bc_reference, None);
        assert!(!checkpoint::find(&run).unwrap().join(BC_REFERENCE_FILE).exists());
        let e = train(&TrainArgs { drop_bc_reference: true, ..one_episode(bad.clone(), 4) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("only a resumed run"), "{e:#}");
        for d in [src, run, bad] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn a_run_keeps_its_number_of_critics_and_a_mismatch_is_refused() {
        let (run, other) = (scratch("n-critics-run"), scratch("n-critics-other"));
        let st = train(&TrainArgs { critics: Some(3), ..one_episode(run.clone(), 5) }, false).unwrap();
        assert_eq!(st.config.critic_count, 3);
        let st = train(&TrainArgs { resume: true, episodes: 2, ..one_episode(run.clone(), 5) }, false).unwrap();
        assert_eq!(st.config.critic_count, 3, "resumed without the flag, the run keeps its critics");
        let e = train(&TrainArgs { resume: true, episodes: 3, critics: Some(2), ..one_episode(run.clone(), 5) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("has 3 critics"), "{e:#}");
        let ck = checkpoint::find(&run).unwrap();
        let e = train(&TrainArgs { init_networks: Some(ck.clone()), ..one_episode(other.clone(), 7) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("has 3 critics; this run would have 2"), "{e:#}");
        let st = train(&TrainArgs { init_networks: Some(ck), critics: Some(3), ..one_episode(other.clone(), 7) }, false).unwrap();
        assert_eq!(st.config.critic_count, 3);
        let e = train(&TrainArgs { critics: Some(1), ..one_episode(scratch("n-critics-one"), 8) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("critic_count"), "{e:#}");
        let e = train(&TrainArgs { critics: Some(3), algo: AlgoArg::Sac, ..one_episode(scratch("n-critics-sac"), 8) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("only a TD3 run"), "{e:#}");
        let e = train(&TrainArgs { critics: Some(3), critic_min: Some(CriticMin::Halves), ..one_episode(scratch("n-critics-odd"), 8) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("must be even"), "{e:#}");
        let e = train(&TrainArgs { resume: true, episodes: 3, critic_min: Some(CriticMin::Halves), ..one_episode(run.clone(), 5) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("combines its critics as All"), "{e:#}");
        let halves = scratch("n-critics-halves");
        let st = train(&TrainArgs { critics: Some(4), critic_min: Some(CriticMin::Halves), ..one_episode(halves.clone(), 9) }, false).unwrap();
        assert_eq!((st.config.critic_count, st.config.critic_min), (4, CriticMin::Halves));
        let st = train(&TrainArgs { resume: true, episodes: 2, ..one_episode(halves.clone(), 9) }, false).unwrap();
        assert_eq!(st.config.critic_min, CriticMin::Halves, "kept on --resume");
        let _ = std::fs::remove_dir_all(halves);
        for d in [run, other] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn critic_layer_norms_stay_with_their_run_and_a_mismatch_is_refused() {
        let (run, plain, other) = (scratch("ln-run"), scratch("ln-plain"), scratch("ln-other"));
        let st = train(&TrainArgs { critic_layer_norm: true, ..one_episode(run.clone(), 5) }, false).unwrap();
        assert!(st.config.critic_layer_norm);
        // Resumed without the flag, the run keeps its critics (and loads them).
        let st = train(&TrainArgs { resume: true, episodes: 2, ..one_episode(run.clone(), 5) }, false).unwrap();
        assert!(st.config.critic_layer_norm);
        train(&one_episode(plain.clone(), 6), false).unwrap();
        let e = train(&TrainArgs { resume: true, episodes: 2, critic_layer_norm: true, ..one_episode(plain.clone(), 6) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("without layer norms"), "{e:#}");
        let ck = checkpoint::find(&run).unwrap();
        let e = train(&TrainArgs { init_networks: Some(ck.clone()), ..one_episode(other.clone(), 7) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("are with layer norms"), "{e:#}");
        let st = train(&TrainArgs { init_networks: Some(ck), critic_layer_norm: true, ..one_episode(other.clone(), 7) }, false).unwrap();
        assert!(st.config.critic_layer_norm);
        for d in [run, plain, other] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn a_new_run_starts_from_other_runs_replays_and_refuses_them_on_resume_or_past_capacity() {
        use crate::train::ReplayBuffer;
        let read = |dir: &PathBuf| ReplayBuffer::read_from(&mut std::io::BufReader::new(std::fs::File::open(checkpoint::find(dir).unwrap().join(checkpoint::REPLAY_BIN)).unwrap())).unwrap();
        let (a, b, run) = (scratch("seed-a"), scratch("seed-b"), scratch("seed-run"));
        // Enough transitions between them to refuse a capacity that still
        // holds a mini-batch.
        train(&TrainArgs { episodes: 6, ..one_episode(a.clone(), 3) }, false).unwrap();
        train(&TrainArgs { episodes: 6, ..one_episode(b.clone(), 4) }, false).unwrap();
        let (na, nb) = (read(&a).len(), read(&b).len());
        assert!(na > 0 && nb > 0 && na + nb > 260, "{na} + {nb}");
        // A checkpoint directory and a replay file alike.
        let b_file = checkpoint::find(&b).unwrap().join(checkpoint::REPLAY_BIN);
        let st = train(&TrainArgs { seed_replay: vec![checkpoint::find(&a).unwrap(), b_file], ..one_episode(run.clone(), 5) }, false).unwrap();
        assert_eq!(st.seed_replay.len(), 2);
        assert!(st.seed_replay[0].contains(&format!("({na} transitions)")), "{:?}", st.seed_replay);
        assert_eq!(read(&run).len() as u64, (na + nb) as u64 + st.total_steps, "the seeded transitions and the run's own");
        let e = train(&TrainArgs { resume: true, episodes: 2, seed_replay: vec![a.clone()], ..one_episode(run.clone(), 5) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("has its replay already"), "{e:#}");
        let small = scratch("seed-small");
        let e = train(&TrainArgs { seed_replay: vec![a.clone(), b.clone()], replay_capacity: Some(na + nb - 1), ..one_episode(small.clone(), 6) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("do not fit"), "{e:#}");
        let e = train(&TrainArgs { seed_replay: vec![small.join("nothing.bin")], ..one_episode(small.clone(), 6) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("nothing.bin"), "{e:#}");
        for d in [a, b, run, small] {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn seeded_transitions_held_apart_stay_with_their_run_and_a_bad_share_is_refused() {
        use crate::train::ReplayBuffer;
        let read = |file: PathBuf| ReplayBuffer::read_from(&mut std::io::BufReader::new(std::fs::File::open(file).unwrap())).unwrap();
        let (a, run) = (scratch("share-a"), scratch("share-run"));
        train(&TrainArgs { episodes: 6, ..one_episode(a.clone(), 3) }, false).unwrap();
        let na = read(checkpoint::find(&a).unwrap().join(checkpoint::REPLAY_BIN)).len();
        // Apart from the ring, they need not fit in it.
        let args = TrainArgs { seed_replay: vec![a.clone()], seed_replay_share: Some(0.5), replay_capacity: Some(250), ..one_episode(run.clone(), 5) };
        let st = train(&args, false).unwrap();
        assert_eq!(st.config.foreign_share, 0.5);
        let ck = checkpoint::find(&run).unwrap();
        assert_eq!(read(ck.join(checkpoint::FOREIGN_BIN)).len(), na);
        assert_eq!(read(ck.join(checkpoint::REPLAY_BIN)).len() as u64, st.total_steps.min(250), "the ring holds the run's own only");
        // Resumed, the run keeps them; without them it refuses to go on.
        let st = train(&TrainArgs { resume: true, episodes: 2, ..one_episode(run.clone(), 5) }, false).unwrap();
        assert_eq!(st.config.foreign_share, 0.5);
        assert_eq!(read(checkpoint::find(&run).unwrap().join(checkpoint::FOREIGN_BIN)).len(), na);
        std::fs::remove_file(checkpoint::find(&run).unwrap().join(checkpoint::FOREIGN_BIN)).unwrap();
        let e = train(&TrainArgs { resume: true, episodes: 3, ..one_episode(run.clone(), 5) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("foreign.bin is missing"), "{e:#}");
        let bad = scratch("share-bad");
        let e = train(&TrainArgs { seed_replay: vec![a.clone()], seed_replay_share: Some(1.0), ..one_episode(bad.clone(), 6) }, false).unwrap_err();
        assert!(format!("{e:#}").contains("foreign_share"), "{e:#}");
        for d in [a, run, bad] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}
