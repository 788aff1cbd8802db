//! sttw-nn's learners for Python, for checking and timing them against
//! PyTorch (`sttw.torch_reference`):
//!
//! * [`reference_updates`]: one learner (TD3, DDPG, SAC or DDQN) built
//!   from a seed, a seeded mini-batch and the noise the algorithm draws,
//!   and every weight and Adam moment before the first update and after
//!   each (tests/test_learner_reference.py rebuilds the nets in PyTorch
//!   and compares);
//! * [`native_update_ms`]: wall time of updates on this thread at a batch
//!   size (`python -m sttw.bench --learner`).
//!
//! Nothing here changes the learners: they are sttw-nn's, with its
//! default hyperparameters (the trainer's), one thread.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;
use sttw_nn::actor_critic::{BatchRef, UpdateStats};
use sttw_nn::ddpg::{Ddpg, DdpgParams};
use sttw_nn::ddqn::{Ddqn, DdqnParams};
use sttw_nn::sac::{Sac, SacParams, MIN_STD};
use sttw_nn::td3::{Td3, Td3Params};
use sttw_nn::{Adam, NetShape, Tensor, TwoBranchNet, GRID_LEN, GRID_SIDE, STATE_LEN};

/// The learners, by the names Python passes.
pub const ALGOS: [&str; 4] = ["td3", "ddpg", "sac", "ddqn"];

/// Most samples and updates [`reference_updates`] takes (it returns every
/// weight after each update).
const MAX_REFERENCE_BATCH: usize = 4096;
const MAX_REFERENCE_UPDATES: u64 = 64;

/// One of the four learners.
enum Learner {
    Td3(Box<Td3>),
    Ddpg(Box<Ddpg>),
    Sac(Box<Sac>),
    Ddqn(Box<Ddqn>),
}

/// A seeded mini-batch and its noise (`[K·n]`, n normals per sample).
struct OwnedBatch {
    grid: Vec<f32>,
    s_b: Vec<f32>,
    action: Vec<f32>,
    reward: Vec<f32>,
    next_grid: Vec<f32>,
    next_s_b: Vec<f32>,
    done: Vec<f32>,
    own: Vec<f32>,
    noise: Vec<f32>,
}

impl OwnedBatch {
    fn view(&self) -> BatchRef<'_> {
        BatchRef {
            grid: &self.grid,
            s_b: &self.s_b,
            action: &self.action,
            reward: &self.reward,
            next_grid: &self.next_grid,
            next_s_b: &self.next_s_b,
            done: &self.done,
            own: &self.own,
        }
    }
}

/// Box–Muller (crate/nn's test batches draw them so).
fn standard_normal(rng: &mut impl Rng) -> f32 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

impl Learner {
    fn new(algo: &str, batch: usize, bc_alpha: f64, rng: &mut ChaCha8Rng) -> PyResult<Self> {
        let shape = NetShape::default();
        if !ALGOS.contains(&algo) {
            let names = ALGOS.map(|a| format!("{a:?}")).join(", ");
            return Err(PyValueError::new_err(format!("unknown learner {algo:?}: one of {names}")));
        }
        if bc_alpha != 0.0 && algo != "td3" {
            return Err(PyValueError::new_err(format!("bc_alpha is TD3+BC's: {algo} takes none")));
        }
        if !(bc_alpha.is_finite() && bc_alpha >= 0.0) {
            return Err(PyValueError::new_err(format!("bc_alpha {bc_alpha}: must be finite and at least 0")));
        }
        Ok(match algo {
            "td3" => {
                let params = Td3Params { bc_alpha, ..Td3Params::default() };
                Self::Td3(Box::new(Td3::new(params, shape, batch, rng)))
            }
            "ddpg" => Self::Ddpg(Box::new(Ddpg::new(DdpgParams::default(), shape, batch, rng))),
            "sac" => Self::Sac(Box::new(Sac::new(SacParams::default(), shape, batch, rng))),
            "ddqn" => Self::Ddqn(Box::new(Ddqn::new(DdqnParams::default(), shape, batch, rng))),
            _ => unreachable!("checked against ALGOS"),
        })
    }

    /// Standard normals per sample an update reads.
    fn noise_per_sample(&self) -> usize {
        match self {
            Self::Td3(_) => 1,
            Self::Sac(_) => 2,
            Self::Ddpg(_) | Self::Ddqn(_) => 0,
        }
    }

    /// The actor updates every this many updates (crate/train's
    /// `Algo::policy_delay`: TD3's, 1 for the others).
    fn policy_delay(&self) -> u64 {
        match self {
            Self::Td3(l) => l.params.policy_delay.max(1),
            _ => 1,
        }
    }

    /// Whether update number `u` (from 0) is the actor's (the trainer's
    /// rule).
    fn actor_turn(&self, u: u64) -> bool {
        let d = self.policy_delay();
        u % d == d - 1
    }

    fn update(&mut self, b: &OwnedBatch, u: u64) -> UpdateStats {
        let turn = self.actor_turn(u);
        let view = b.view();
        match self {
            Self::Td3(l) => l.update(&view, &b.noise, turn),
            Self::Ddpg(l) => l.update(&view, turn),
            Self::Sac(l) => l.update(&view, &b.noise, turn),
            Self::Ddqn(l) => l.update(&view),
        }
    }

    /// Every network, by the name the Python side uses.
    fn nets(&self) -> Vec<(&'static str, &TwoBranchNet)> {
        match self {
            Self::Td3(l) => vec![
                ("actor", &l.actor),
                ("actor_target", &l.actor_target),
                ("critic1", &l.critics[0]),
                ("critic2", &l.critics[1]),
                ("critic1_target", &l.critic_targets[0]),
                ("critic2_target", &l.critic_targets[1]),
            ],
            Self::Ddpg(l) => vec![
                ("actor", &l.actor),
                ("actor_target", &l.actor_target),
                ("critic", &l.critic),
                ("critic_target", &l.critic_target),
            ],
            Self::Sac(l) => vec![
                ("actor", &l.actor),
                ("critic1", &l.critics[0]),
                ("critic2", &l.critics[1]),
                ("critic1_target", &l.critic_targets[0]),
                ("critic2_target", &l.critic_targets[1]),
            ],
            Self::Ddqn(l) => vec![("q", &l.q), ("q_target", &l.q_target)],
        }
    }

    /// Every optimiser with the net it steps (SAC's temperature: none).
    fn optimisers(&self) -> Vec<(&'static str, &Adam, Option<&TwoBranchNet>)> {
        match self {
            Self::Td3(l) => vec![
                ("actor", &l.actor_opt, Some(&l.actor)),
                ("critic1", &l.critic_opts[0], Some(&l.critics[0])),
                ("critic2", &l.critic_opts[1], Some(&l.critics[1])),
            ],
            Self::Ddpg(l) => vec![("actor", &l.actor_opt, Some(&l.actor)), ("critic", &l.critic_opt, Some(&l.critic))],
            Self::Sac(l) => vec![
                ("actor", &l.actor_opt, Some(&l.actor)),
                ("critic1", &l.critic_opts[0], Some(&l.critics[0])),
                ("critic2", &l.critic_opts[1], Some(&l.critics[1])),
                ("log_alpha", &l.alpha_opt, None),
            ],
            Self::Ddqn(l) => vec![("q", &l.opt, Some(&l.q))],
        }
    }

    /// Multiplies the trained nets' FC4 weights by `scale`, then sets the
    /// targets equal to them again.
    fn scale_last_layers(&mut self, scale: f32) {
        fn scale_fc4(net: &mut TwoBranchNet, scale: f32) {
            let r = net.layout.range(Tensor::Fc4W);
            net.params[r].iter_mut().for_each(|p| *p *= scale);
        }
        fn copy(to: &mut TwoBranchNet, from: &TwoBranchNet) {
            to.params.copy_from_slice(&from.params);
        }
        match self {
            Self::Td3(l) => {
                scale_fc4(&mut l.actor, scale);
                copy(&mut l.actor_target, &l.actor);
                for j in 0..2 {
                    scale_fc4(&mut l.critics[j], scale);
                    copy(&mut l.critic_targets[j], &l.critics[j]);
                }
            }
            Self::Ddpg(l) => {
                scale_fc4(&mut l.actor, scale);
                copy(&mut l.actor_target, &l.actor);
                scale_fc4(&mut l.critic, scale);
                copy(&mut l.critic_target, &l.critic);
            }
            Self::Sac(l) => {
                scale_fc4(&mut l.actor, scale);
                for j in 0..2 {
                    scale_fc4(&mut l.critics[j], scale);
                    copy(&mut l.critic_targets[j], &l.critics[j]);
                }
            }
            Self::Ddqn(l) => {
                scale_fc4(&mut l.q, scale);
                copy(&mut l.q_target, &l.q);
            }
        }
    }

    /// A seeded mini-batch of `k`: grids ±1 (30 % +1), raw s_B U(±3),
    /// actions U(±1) (DDQN's snapped to its discrete set), rewards U(±1),
    /// every fifth sample a real end, 80 % own actions (TD3+BC's anchor);
    /// TD3's normals U(±4), so that some smoothing noise is clipped, SAC's
    /// standard normals.
    fn batch(&self, k: usize, rng: &mut ChaCha8Rng) -> OwnedBatch {
        let grid = |r: &mut ChaCha8Rng| -> Vec<f32> {
            (0..k * GRID_LEN).map(|_| if r.random_bool(0.3) { 1.0 } else { -1.0 }).collect()
        };
        let uni =
            |r: &mut ChaCha8Rng, n: usize, a: f32| -> Vec<f32> { (0..n).map(|_| r.random_range(-a..a)).collect() };
        let (g, g2) = (grid(rng), grid(rng));
        let (s, s2) = (uni(rng, k * STATE_LEN, 3.0), uni(rng, k * STATE_LEN, 3.0));
        let (mut action, reward) = (uni(rng, k, 1.0), uni(rng, k, 1.0));
        if let Self::Ddqn(l) = self {
            action.iter_mut().for_each(|a| *a = l.action_of(l.index_of(*a)));
        }
        let own = (0..k).map(|_| if rng.random_bool(0.8) { 1.0 } else { 0.0 }).collect();
        let n = k * self.noise_per_sample();
        let noise = match self {
            Self::Td3(_) => uni(rng, n, 4.0),
            _ => (0..n).map(|_| standard_normal(rng)).collect(),
        };
        let done = (0..k).map(|i| if i % 5 == 0 { 1.0 } else { 0.0 }).collect();
        OwnedBatch { grid: g, s_b: s, action, reward, next_grid: g2, next_s_b: s2, done, own, noise }
    }

    /// The hyperparameters, as a dict.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("policy_delay", self.policy_delay())?;
        let adam = match self {
            Self::Td3(l) => {
                let p = l.params;
                d.set_item("gamma", p.gamma)?;
                d.set_item("tau", p.tau)?;
                d.set_item("actor_lr", p.actor_lr)?;
                d.set_item("critic_lrs", p.critic_lrs.to_vec())?;
                d.set_item("target_noise_std", p.target_noise_std)?;
                d.set_item("target_noise_clip", p.target_noise_clip)?;
                d.set_item("bc_alpha", p.bc_alpha)?;
                p.adam
            }
            Self::Ddpg(l) => {
                let p = l.params;
                d.set_item("gamma", p.gamma)?;
                d.set_item("tau", p.tau)?;
                d.set_item("actor_lr", p.actor_lr)?;
                d.set_item("critic_lr", p.critic_lr)?;
                p.adam
            }
            Self::Sac(l) => {
                let p = l.params;
                d.set_item("gamma", p.gamma)?;
                d.set_item("tau", p.tau)?;
                d.set_item("actor_lr", p.actor_lr)?;
                d.set_item("critic_lrs", p.critic_lrs.to_vec())?;
                d.set_item("init_alpha", p.init_alpha)?;
                d.set_item("alpha_lr", p.alpha_lr)?;
                d.set_item("target_entropy", p.target_entropy)?;
                d.set_item("min_std", MIN_STD)?;
                p.adam
            }
            Self::Ddqn(l) => {
                let p = l.params;
                d.set_item("gamma", p.gamma)?;
                d.set_item("tau", p.tau)?;
                d.set_item("lr", p.lr)?;
                let actions: Vec<f32> = (0..p.actions).map(|i| l.action_of(i)).collect();
                d.set_item("actions", PyArray1::from_vec(py, actions))?;
                p.adam
            }
        };
        d.set_item("beta1", adam.beta1)?;
        d.set_item("beta2", adam.beta2)?;
        d.set_item("eps", adam.eps)?;
        Ok(d)
    }

    /// Every weight, every Adam moment (cut as its net's tensors) and
    /// step count, SAC's log α.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let nets = PyDict::new(py);
        for (name, net) in self.nets() {
            nets.set_item(name, tensors(py, net, &net.params)?)?;
        }
        d.set_item("nets", nets)?;
        let moments = PyDict::new(py);
        for (name, opt, net) in self.optimisers() {
            let o = PyDict::new(py);
            match net {
                Some(net) => {
                    o.set_item("m", tensors(py, net, &opt.m)?)?;
                    o.set_item("v", tensors(py, net, &opt.v)?)?;
                }
                None => {
                    o.set_item("m", PyArray1::from_slice(py, &opt.m))?;
                    o.set_item("v", PyArray1::from_slice(py, &opt.v))?;
                }
            }
            o.set_item("steps", opt.steps)?;
            moments.set_item(name, o)?;
        }
        d.set_item("moments", moments)?;
        if let Self::Sac(l) = self {
            d.set_item("log_alpha", PyArray1::from_slice(py, &l.log_alpha))?;
        }
        Ok(d)
    }
}

/// `buf` (in `net`'s layout) as `{PyTorch parameter name: array of its
/// shape}`.
fn tensors<'py>(py: Python<'py>, net: &TwoBranchNet, buf: &[f32]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for t in Tensor::ALL {
        let a = PyArray1::from_slice(py, &buf[net.layout.range(t)]).reshape(net.layout.shape(t))?;
        d.set_item(t.name(), a)?;
    }
    Ok(d)
}

/// `v` as an array of `shape`.
fn array<'py>(py: Python<'py>, v: &[f32], shape: Vec<usize>) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_slice(py, v).reshape(shape)?.into_any())
}

fn check_batch(batch_size: usize, most: usize) -> PyResult<()> {
    if batch_size == 0 || batch_size > most {
        return Err(PyValueError::new_err(format!("batch_size {batch_size}: must be 1 ..= {most}")));
    }
    Ok(())
}

/// The networks' sizes (NetShape's), for building the same nets.
fn shape_dict(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let s = NetShape::default();
    let d = PyDict::new(py);
    d.set_item("grid_side", GRID_SIDE)?;
    d.set_item("state_len", STATE_LEN)?;
    d.set_item("conv_channels", s.conv_channels)?;
    d.set_item("conv_kernel", s.conv_kernel)?;
    d.set_item("conv_stride", s.conv_stride)?;
    d.set_item("fc1", s.fc1)?;
    d.set_item("fc2", s.fc2)?;
    d.set_item("fc3", s.fc3)?;
    d.set_item("lrn_size", s.lrn_size)?;
    d.set_item("lrn_alpha", s.lrn_alpha)?;
    d.set_item("lrn_beta", s.lrn_beta)?;
    d.set_item("lrn_k", s.lrn_k)?;
    d.set_item("state_scale", PyArray1::from_slice(py, &s.state_scale))?;
    Ok(d)
}

/// Runs `updates` updates of sttw-nn's learner `algo` ("td3", "ddpg",
/// "sac", "ddqn"; default hyperparameters, one thread) on one seeded
/// mini-batch of `batch_size` and returns a dict of NumPy arrays:
///
/// * `algo`, `shape` (layer sizes, LRN constants, s_B scales), `params`
///   (γ, τ, learning rates, policy delay, TD3's smoothing σ and clip and
///   TD3+BC's α, SAC's temperature settings, DDQN's action values, Adam's
///   β1, β2, ε);
/// * `batch` (`grid` `[K,41,41]`, `s_b` `[K,10]`, `action`, `reward`,
///   `next_grid`, `next_s_b`, `done`, `own` `[K]`) and `noise` (`[K]` for
///   TD3, `[K,2]` for SAC: the next state's normal, then this state's;
///   `[K,0]` for the others);
/// * `actor_turns` (per update) and `stats` (per update: critic loss,
///   mean Q, actor loss or None);
/// * `states`: `updates + 1` dicts, before the first update and after
///   each: `nets` (`{net: {PyTorch parameter name: array}}`), `moments`
///   (`{optimiser: {m, v, steps}}`), SAC's `log_alpha`;
/// * TD3 only, `grads`: the two critics' and the actor's loss gradients at
///   the initial weights (`{critic1, critic2, actor}`).
///
/// `fc4_scale` multiplies the trained nets' last-layer weights (their
/// init is ±3e-3) and resets the targets to them, so that every layer's
/// gradient is well above f32 rounding; `bc_alpha` > 0 makes TD3 TD3+BC.
#[pyfunction]
#[pyo3(signature = (algo, seed = 0, batch_size = 16, updates = 2, fc4_scale = 100.0, bc_alpha = 0.0))]
pub fn reference_updates<'py>(
    py: Python<'py>,
    algo: &str,
    seed: u64,
    batch_size: usize,
    updates: u64,
    fc4_scale: f32,
    bc_alpha: f64,
) -> PyResult<Bound<'py, PyDict>> {
    check_batch(batch_size, MAX_REFERENCE_BATCH)?;
    if updates > MAX_REFERENCE_UPDATES {
        return Err(PyValueError::new_err(format!("updates {updates}: at most {MAX_REFERENCE_UPDATES}")));
    }
    if !fc4_scale.is_finite() {
        return Err(PyValueError::new_err(format!("fc4_scale {fc4_scale}: must be finite")));
    }
    let k = batch_size;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut l = Learner::new(algo, k, bc_alpha, &mut rng)?;
    l.scale_last_layers(fc4_scale);
    let b = l.batch(k, &mut rng);
    let out = PyDict::new(py);
    out.set_item("algo", algo)?;
    out.set_item("shape", shape_dict(py)?)?;
    out.set_item("params", l.params(py)?)?;
    let batch = PyDict::new(py);
    let grid = vec![k, GRID_SIDE, GRID_SIDE];
    batch.set_item("grid", array(py, &b.grid, grid.clone())?)?;
    batch.set_item("next_grid", array(py, &b.next_grid, grid)?)?;
    batch.set_item("s_b", array(py, &b.s_b, vec![k, STATE_LEN])?)?;
    batch.set_item("next_s_b", array(py, &b.next_s_b, vec![k, STATE_LEN])?)?;
    for (name, v) in [("action", &b.action), ("reward", &b.reward), ("done", &b.done), ("own", &b.own)] {
        batch.set_item(name, PyArray1::from_slice(py, v))?;
    }
    out.set_item("batch", batch)?;
    let per = l.noise_per_sample();
    out.set_item("noise", if per == 1 { array(py, &b.noise, vec![k])? } else { array(py, &b.noise, vec![k, per])? })?;
    if let Learner::Td3(t) = &l {
        // On a copy: the gradients touch only the update's buffers, but
        // the updates below then start from exactly what they would.
        let [c1, c2, a] = (**t).clone().gradients(&b.view(), &b.noise);
        let grads = PyDict::new(py);
        grads.set_item("critic1", tensors(py, &t.critics[0], &c1)?)?;
        grads.set_item("critic2", tensors(py, &t.critics[1], &c2)?)?;
        grads.set_item("actor", tensors(py, &t.actor, &a)?)?;
        out.set_item("grads", grads)?;
    }
    let states = PyList::empty(py);
    let stats = PyList::empty(py);
    let turns = PyList::empty(py);
    states.append(l.state(py)?)?;
    for u in 0..updates {
        turns.append(l.actor_turn(u))?;
        let s = l.update(&b, u);
        let d = PyDict::new(py);
        d.set_item("critic_loss", s.critic_loss)?;
        d.set_item("mean_q", s.mean_q)?;
        d.set_item("actor_loss", s.actor_loss)?;
        stats.append(d)?;
        states.append(l.state(py)?)?;
    }
    out.set_item("actor_turns", turns)?;
    out.set_item("stats", stats)?;
    out.set_item("states", states)?;
    Ok(out)
}

/// Times sttw-nn's learner `algo` at `batch_size` on this thread (the GIL
/// released): `warmup` untimed cycles, then `cycles` timed ones, a cycle
/// being one policy delay of updates (TD3: a critics-only update and an
/// actor update; the others: one update). Returns each timed cycle's wall
/// milliseconds per update. One seeded mini-batch throughout (an update's
/// cost does not depend on the values).
#[pyfunction]
#[pyo3(signature = (algo, batch_size = 250, cycles = 20, warmup = 2, seed = 0, bc_alpha = 0.0))]
pub fn native_update_ms(
    py: Python<'_>,
    algo: &str,
    batch_size: usize,
    cycles: usize,
    warmup: usize,
    seed: u64,
    bc_alpha: f64,
) -> PyResult<Vec<f64>> {
    check_batch(batch_size, 1 << 16)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut l = Learner::new(algo, batch_size, bc_alpha, &mut rng)?;
    let b = l.batch(batch_size, &mut rng);
    let d = l.policy_delay();
    Ok(py.detach(move || {
        let mut u = 0;
        let mut cycle = |l: &mut Learner| {
            let t0 = Instant::now();
            for _ in 0..d {
                l.update(&b, u);
                u += 1;
            }
            t0.elapsed().as_secs_f64() * 1e3 / d as f64
        };
        for _ in 0..warmup {
            cycle(&mut l);
        }
        (0..cycles).map(|_| cycle(&mut l)).collect()
    }))
}
