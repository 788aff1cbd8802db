//! libtorch plumbing every algorithm shares: a network with its variables,
//! target copies and their soft updates (eqs. 7–8), freezing a network
//! while another's loss flows through it, and saving named stores.

use super::adam::Adam;
use super::net_spec::NetSpec;
use super::tch_nets::{ActorNet, CriticNet};
use super::TrainError;
use std::path::Path;
use tch::nn::VarStore;
use tch::{Device, Tensor};

/// One network with its variables.
#[derive(Debug)]
pub struct Owned<N> {
    pub vs: VarStore,
    pub net: N,
}

impl<N> Owned<N> {
    /// A network built by `make` in a fresh store on `device`.
    pub fn build(device: Device, make: impl FnOnce(&tch::nn::Path) -> N) -> Self {
        let vs = VarStore::new(device);
        let net = make(&vs.root());
        Self { vs, net }
    }
}

pub fn actor(device: Device, spec: NetSpec) -> Owned<ActorNet> {
    Owned::build(device, |p| ActorNet::new(p, spec))
}

/// A critic.
pub fn critic(device: Device, spec: NetSpec) -> Owned<CriticNet> {
    Owned::build(device, |p| CriticNet::new(p, spec))
}

/// A target network: its (target, source) variable pairs, matched by name,
/// already copied from the source (θ' = θ, §3.5) and frozen.
#[derive(Debug)]
pub struct Target {
    pairs: Vec<(Tensor, Tensor)>,
}

impl Target {
    pub fn of(target: &VarStore, source: &VarStore) -> Self {
        set_trainable(target, false);
        let src = source.variables();
        let mut names: Vec<_> = target.variables().into_iter().collect();
        names.sort_by(|a, b| a.0.cmp(&b.0));
        let pairs = names.into_iter().filter_map(|(name, t)| src.get(&name).map(|s| (t, s.shallow_clone()))).collect();
        let mut t = Self { pairs };
        t.soft_update(1.0);
        t
    }

    /// θ' ← τ θ + (1 − τ) θ' (eqs. 7–8); `tau = 1` copies.
    pub fn soft_update(&mut self, tau: f64) {
        tch::no_grad(|| {
            for (t, s) in self.pairs.iter_mut() {
                let _ = t.lerp_(s, tau);
            }
        });
    }
}

pub fn set_trainable(vs: &VarStore, on: bool) {
    for v in vs.trainable_variables() {
        let _ = v.set_requires_grad(on);
    }
}

/// Runs `f` with the stores in `frozen` excluded from gradients (an actor's
/// loss through the critics must not train the critics).
pub fn with_frozen<T>(frozen: &[&VarStore], f: impl FnOnce() -> T) -> T {
    for vs in frozen {
        set_trainable(vs, false);
    }
    let out = f();
    for vs in frozen {
        set_trainable(vs, true);
    }
    out
}

/// Saves each store under its file name in `dir`.
pub fn save_stores(dir: &Path, stores: &[(&VarStore, &str)], opts: &[(&Adam, &str)]) -> Result<(), TrainError> {
    for (vs, name) in stores {
        let path = dir.join(name);
        save_sorted(vs, &path)?;
    }
    for (opt, name) in opts {
        opt.save(&dir.join(name))?;
    }
    Ok(())
}

/// Saves `vs` as `VarStore::save` does (the same file, read back by
/// `VarStore::load`), but with its tensors in name order: `VarStore::save`
/// takes a hash map's order, so two equal runs wrote different bytes, and
/// "same config, seed and threads, same checkpoint bytes" could not be
/// checked.
pub fn save_sorted(vs: &VarStore, path: &Path) -> Result<(), TrainError> {
    let mut named: Vec<(String, tch::Tensor)> = vs.variables().into_iter().collect();
    named.sort_by(|a, b| a.0.cmp(&b.0));
    tch::Tensor::save_multi(&named, path).map_err(|e| TrainError::Backend(format!("saving {}: {e}", path.display())))
}

/// Loads what [`save_stores`] wrote.
pub fn load_stores(
    dir: &Path,
    stores: &mut [(&mut VarStore, &str)],
    opts: &mut [(&mut Adam, &str)],
) -> Result<(), TrainError> {
    for (vs, name) in stores.iter_mut() {
        let path = dir.join(*name);
        vs.load(&path).map_err(|e| TrainError::Backend(format!("loading {}: {e}", path.display())))?;
    }
    for (opt, name) in opts.iter_mut() {
        opt.load(&dir.join(*name))?;
    }
    Ok(())
}

/// Each critic regresses onto the target `y` (eq. 4), one Adam step each;
/// returns the critics' mean loss and the first critic's mean Q(s, a).
pub fn regress_critics(critics: &[Owned<CriticNet>], opts: &mut [Adam], t: &BatchTensors, y: &Tensor) -> (f32, f32) {
    let n = critics.len() as f32;
    let mut critic_loss = 0.0;
    let mut mean_q = 0.0;
    for (k, (c, opt)) in critics.iter().zip(opts.iter_mut()).enumerate() {
        let q = c.net.forward(&t.s_a, &t.s_b, &t.a);
        let loss = (y - &q).square().mean(None);
        opt.minimize(&loss);
        critic_loss += loss.double_value(&[]) as f32 / n;
        if k == 0 {
            mean_q = q.mean(None).double_value(&[]) as f32;
        }
    }
    (critic_loss, mean_q)
}

/// The mini-batch as tensors.
pub struct BatchTensors {
    pub s_a: Tensor,
    pub s_b: Tensor,
    pub a: Tensor,
    pub r: Tensor,
    pub s2_a: Tensor,
    pub s2_b: Tensor,
    pub done: Tensor,
    /// 1 where the actor acted, 0 for a demonstration.
    pub own: Tensor,
}

impl BatchTensors {
    pub fn of(batch: &super::replay_buffer::Batch, d: Device) -> Self {
        use super::net_spec::STATE_LEN;
        use super::tch_nets::{grid_tensor, rows_tensor};
        Self {
            s_a: grid_tensor(&batch.grid, d),
            s_b: rows_tensor(&batch.s_b, STATE_LEN, d),
            a: rows_tensor(&batch.action, 1, d),
            r: rows_tensor(&batch.reward, 1, d),
            s2_a: grid_tensor(&batch.next_grid, d),
            s2_b: rows_tensor(&batch.next_s_b, STATE_LEN, d),
            done: rows_tensor(&batch.done, 1, d),
            own: rows_tensor(&batch.own, 1, d),
        }
    }
}
