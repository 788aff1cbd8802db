//! Adam written out on tch tensors, because tch's optimiser (a C++ object)
//! cannot save its moment estimates: with them in a `VarStore` a resumed
//! run continues exactly, with nothing reset.

use super::TrainError;
use std::path::Path;
use tch::nn::VarStore;
use tch::Tensor;

/// Adam's constants (PyTorch's and MATLAB's defaults; the paper names only
/// the learning rates, which are config keys: `tuning.actor_lr`,
/// `learner.critic1_lr`, `learner.critic2_lr`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamParams {
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        Self { beta1: 0.9, beta2: 0.999, eps: 1e-8 }
    }
}

/// Adam over a fixed list of parameters.
#[derive(Debug)]
pub struct Adam {
    params: Vec<Tensor>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    /// Holds `m`, `v` and the step count so they save and load with the
    /// checkpoint.
    state: VarStore,
    steps_tensor: Tensor,
    lr: f64,
    constants: AdamParams,
    /// Steps taken (bias correction).
    pub steps: u64,
}

impl Adam {
    /// Adam for every trainable variable of `vs`.
    pub fn new(vs: &VarStore, lr: f64, constants: AdamParams) -> Self {
        let params = vs.trainable_variables();
        let state = VarStore::new(vs.device());
        let root = state.root();
        let mut m = Vec::with_capacity(params.len());
        let mut v = Vec::with_capacity(params.len());
        for (i, p) in params.iter().enumerate() {
            m.push(root.zeros_no_train(&format!("m{i}"), &p.size()));
            v.push(root.zeros_no_train(&format!("v{i}"), &p.size()));
        }
        let steps_tensor = root.add("steps", Tensor::zeros([1], (tch::Kind::Int64, vs.device())), false);
        Self { params, m, v, state, steps_tensor, lr, constants, steps: 0 }
    }

    /// Zeroes the gradients, back-propagates `loss`, takes one Adam step.
    /// Changes the learning rate; the moments and step count stay.
    pub fn set_lr(&mut self, lr: f64) {
        self.lr = lr;
    }

    pub fn minimize(&mut self, loss: &Tensor) {
        for p in self.params.iter_mut() {
            p.zero_grad();
        }
        loss.backward();
        self.steps += 1;
        let t = self.steps as i32;
        let bc1 = 1.0 - self.constants.beta1.powi(t);
        let bc2 = 1.0 - self.constants.beta2.powi(t);
        tch::no_grad(|| {
            for ((p, m), v) in self.params.iter_mut().zip(self.m.iter_mut()).zip(self.v.iter_mut()) {
                let g = p.grad();
                if !g.defined() {
                    continue;
                }
                // m ← β1 m + (1 − β1) g;  v ← β2 v + (1 − β2) g²
                let _ = m.lerp_(&g, 1.0 - self.constants.beta1);
                let _ = v.lerp_(&g.square(), 1.0 - self.constants.beta2);
                // p ← p − lr · m̂ / (√v̂ + ε)
                let denom = (&*v / bc2).sqrt() + self.constants.eps;
                let _ = p.addcdiv_(&(&*m * (-self.lr / bc1)), &denom);
            }
        });
    }

    pub fn save(&self, path: &Path) -> Result<(), TrainError> {
        let mut t = self.steps_tensor.shallow_clone();
        tch::no_grad(|| {
            let _ = t.fill_(self.steps as i64);
        });
        super::actor_critic::save_sorted(&self.state, path)
    }

    pub fn load(&mut self, path: &Path) -> Result<(), TrainError> {
        self.state
            .load(path)
            .map_err(|e| TrainError::Backend(format!("loading optimiser state {}: {e}", path.display())))?;
        self.steps = self.steps_tensor.int64_value(&[0]).max(0) as u64;
        Ok(())
    }
}
