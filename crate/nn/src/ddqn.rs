//! Double DQN (van Hasselt et al., the paper's ref. 14) over §5.4's 11
//! steering torques, as crate/train's ddqn.rs: the critic's network with
//! one Q value per discrete action (FC4: 128 → n) and no action input.
//! The online network picks the next action, the target network values
//! it: y = r + γ·(1 − done)·Q'(s', argmax_a Q(s', a)); the loss is the
//! squared error on the taken action's Q; the target follows with τ at
//! every update. Actions are stored normalised (−1 … 1 in steps of
//! 2/(n − 1)), like the continuous agents'. ε-greedy exploration is the
//! caller's (crate/train's `Learner::explore`).

use crate::actor_critic::{BatchRef, UpdateStats};
use crate::adam::{soft_update, Adam, AdamConfig};
use crate::shape::{Arch, NetShape};
use crate::two_branch::{Activations, Backprop, Grids, TwoBranchNet};
use rand::Rng;

/// DDQN's hyperparameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdqnParams {
    /// Discount γ (§4.3: 0.998).
    pub gamma: f64,
    /// Soft target update factor τ (§4.3: 1e-3).
    pub tau: f64,
    /// The Q network's learning rate: TD3's first critic's (1e-3).
    pub lr: f64,
    /// Discrete actions (§5.4: 11, −10 … 10 N m every 2 N m); at least 2.
    pub actions: usize,
    pub adam: AdamConfig,
}

impl Default for DdqnParams {
    fn default() -> Self {
        Self { gamma: 0.998, tau: 1e-3, lr: 1e-3, actions: 11, adam: AdamConfig::default() }
    }
}

/// DDQN's networks, optimiser and buffers.
#[derive(Debug, Clone)]
pub struct Ddqn {
    pub params: DdqnParams,
    pub q: TwoBranchNet,
    pub q_target: TwoBranchNet,
    pub opt: Adam,
    batch: usize,
    grids: Grids,
    next_grids: Grids,
    /// The online net (on s', then on s) and the target net (on s').
    online: Activations,
    target: Activations,
    grads: Vec<f32>,
    /// y, and the index of each sample's taken action.
    y: Vec<f32>,
    taken: Vec<usize>,
}

impl Ddqn {
    /// Fresh networks drawn from `rng` (the Q net, then its target), the
    /// target set equal to it, buffers for mini-batches of `batch`.
    pub fn new(params: DdqnParams, shape: NetShape, batch: usize, rng: &mut impl Rng) -> Self {
        let params = DdqnParams { actions: params.actions.max(2), ..params };
        let arch = Arch { shape, extra_inputs: 0, outputs: params.actions };
        let q = TwoBranchNet::new(arch, rng);
        let mut q_target = TwoBranchNet::new(arch, rng);
        q_target.params.copy_from_slice(&q.params);
        let opt = Adam::new(q.params.len(), params.lr, params.adam);
        Self {
            params,
            grids: Grids::new(&q.layout, batch),
            next_grids: Grids::new(&q.layout, batch),
            online: Activations::new(&q.layout, batch),
            target: Activations::new(&q.layout, batch),
            grads: vec![0.0; q.params.len()],
            y: vec![0.0; batch],
            taken: vec![0; batch],
            q,
            q_target,
            opt,
            batch,
        }
    }

    /// Normalised action of index `i`.
    pub fn action_of(&self, i: usize) -> f32 {
        -1.0 + 2.0 * i as f32 / (self.params.actions - 1) as f32
    }

    /// Index of the discrete action nearest the normalised `a` (PyTorch's
    /// `round`: half to even).
    pub fn index_of(&self, a: f32) -> usize {
        let n1 = (self.params.actions - 1) as f32;
        ((a + 1.0) * (n1 / 2.0)).round_ties_even().clamp(0.0, n1) as usize
    }

    /// One update on `batch`.
    pub fn update(&mut self, batch: &BatchRef) -> UpdateStats {
        let (k, n) = (self.batch, self.params.actions);
        batch.check(k);
        self.grids.set(batch.grid);
        self.next_grids.set(batch.next_grid);
        // y = r + γ·(1 − done)·Q'(s', argmax_a Q(s', a)).
        self.online.inputs(batch.next_s_b, &[]);
        self.q.infer(&mut self.online, &self.next_grids);
        self.target.inputs(batch.next_s_b, &[]);
        self.q_target.infer(&mut self.target, &self.next_grids);
        let gamma = self.params.gamma as f32;
        for i in 0..k {
            let best = argmax(&self.online.out[i * n..(i + 1) * n]);
            let q2 = self.target.out[i * n + best];
            self.y[i] = batch.reward[i] + (1.0 - batch.done[i]) * gamma * q2;
            self.taken[i] = self.index_of(batch.action[i]);
        }
        // The squared error on the taken action's Q.
        self.online.inputs(batch.s_b, &[]);
        self.q.forward(&mut self.online, &self.grids);
        let (mut loss, mut mean_q) = (0.0f64, 0.0f64);
        self.online.d_out.fill(0.0);
        for i in 0..k {
            let j = i * n + self.taken[i];
            let e = self.y[i] - self.online.out[j];
            loss += (e * e) as f64;
            mean_q += self.online.out[j] as f64;
            self.online.d_out[j] = -2.0 * e / k as f32;
        }
        self.q.backward(&mut self.online, &self.grids, Backprop::Params, &mut self.grads);
        self.opt.step(&mut self.q.params, &self.grads);
        soft_update(&mut self.q_target.params, &self.q.params, self.params.tau);
        UpdateStats { critic_loss: (loss / k as f64) as f32, actor_loss: None, mean_q: (mean_q / k as f64) as f32 }
    }
}

/// The first index of the largest value (PyTorch's `argmax`).
fn argmax(v: &[f32]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_batch::{OwnedBatch, LEARNING_BATCH, LEARNING_UPDATES};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn actions_and_indices_round_trip_and_round_as_pytorch() {
        let l = Ddqn::new(DdqnParams::default(), NetShape::default(), 1, &mut ChaCha8Rng::seed_from_u64(1));
        for i in 0..11 {
            assert_eq!(l.index_of(l.action_of(i)), i);
        }
        // (−0.5 + 1)·5 = 2.5 exactly: half to even gives 2 (half away
        // from zero would give 3); 0.5 → 7.5 → 8.
        assert_eq!((l.index_of(-0.5), l.index_of(0.5)), (2, 8));
        assert_eq!((l.index_of(-3.0), l.index_of(3.0)), (0, 10));
        assert_eq!(argmax(&[1.0, 3.0, 3.0, 2.0]), 1);
    }

    #[test]
    fn ddqn_updates_on_one_batch_lower_its_loss() {
        let k = LEARNING_BATCH;
        let mut l = Ddqn::new(DdqnParams::default(), NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(2));
        let mut b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(3));
        // Actions on the discrete set.
        for a in b.action.iter_mut() {
            *a = l.action_of(l.index_of(*a));
        }
        let first = l.update(&b.view());
        let mut last = first;
        for _ in 1..LEARNING_UPDATES {
            last = l.update(&b.view());
        }
        assert!(last.critic_loss < 0.5 * first.critic_loss, "loss {first:?} → {last:?}");
    }

    #[test]
    fn only_the_taken_actions_q_gets_a_gradient() {
        // FC4's rows of actions no sample took keep their weights after
        // one update (Adam moves nothing with a zero gradient).
        let k = 4;
        let mut l = Ddqn::new(DdqnParams::default(), NetShape::default(), k, &mut ChaCha8Rng::seed_from_u64(4));
        let mut b = OwnedBatch::new(k, &mut ChaCha8Rng::seed_from_u64(5));
        b.action = vec![-1.0, -1.0, 1.0, 0.0];
        let before = l.q.tensor(crate::Tensor::Fc4W).to_vec();
        l.update(&b.view());
        let after = l.q.tensor(crate::Tensor::Fc4W);
        for row in 0..11 {
            let moved = (0..128).any(|c| before[row * 128 + c] != after[row * 128 + c]);
            assert_eq!(moved, [0, 5, 10].contains(&row), "row {row}");
        }
    }
}
