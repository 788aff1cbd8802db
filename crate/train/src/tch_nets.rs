//! The actor and critic networks of §3.4 in libtorch (tch), built from a
//! [`NetSpec`]. Only this file, [`super::adam`] and [`super::td3`] know the
//! DL library.

use super::net_spec::{ActorWeights, Dense, NetSpec, GRID_SIDE, STATE_LEN, STATE_SCALE};
use tch::nn;
use tch::{Device, Kind, Tensor};

/// Uniform bound of the last layer's initial weights: the actor starts
/// near zero torque and the critics near zero Q (the DDPG convention).
const LAST_LAYER_INIT: f64 = 3e-3;

/// Cross-channel (local response) normalisation, eq. (3), with ONNX `LRN`
/// semantics: `e' = e / (K + α/W · Σ_window e²)^η`, the window of channels
/// `c − ⌊(W−1)/2⌋ … c + ⌈(W−1)/2⌉`, zero-padded at the ends.
///
/// Written for speed (it runs ~6 times per update, on 250×4×13×13 values;
/// measured fwd + bwd on one thread): the window sum as one channel pad
/// and W shifted views added (an `avg_pool3d` over channels: 2.6× slower),
/// and the power as `exp(−η·ln(·))` (libtorch's `pow` costs as much as
/// everything else together). 8.5 ms → 3.3 ms per call.
pub fn local_response_norm(x: &Tensor, spec: &NetSpec) -> Tensor {
    let c = x.size()[1];
    let w = spec.lrn_size as i64;
    let (lo, hi) = ((w - 1) / 2, w / 2);
    let q = x.square().constant_pad_nd([0, 0, 0, 0, lo, hi]);
    let mut sum = q.narrow(1, 0, c);
    for k in 1..w {
        // Not `+=`: that would add in place into the view of `q`.
        #[allow(clippy::assign_op_pattern)]
        {
            sum = sum + q.narrow(1, k, c);
        }
    }
    let base = sum * (spec.lrn_alpha / spec.lrn_size as f64) + spec.lrn_k;
    x * (base.log() * -spec.lrn_beta).exp()
}

/// The same normalisation by its definition, channel by channel: the
/// reference the fast form is tested against.
pub fn local_response_norm_sliced(x: &Tensor, spec: &NetSpec) -> Tensor {
    let c = x.size()[1];
    let w = spec.lrn_size as i64;
    let (lo, hi) = ((w - 1) / 2, w / 2);
    let sq = x.square();
    let sums: Vec<Tensor> = (0..c)
        .map(|ch| {
            let a = (ch - lo).max(0);
            let b = (ch + hi).min(c - 1);
            sq.narrow(1, a, b - a + 1).sum_dim_intlist([1i64].as_slice(), true, Kind::Float)
        })
        .collect();
    let sum = Tensor::cat(&sums, 1);
    x / (sum * (spec.lrn_alpha / spec.lrn_size as f64) + spec.lrn_k).pow_tensor_scalar(spec.lrn_beta)
}

/// The part shared by actor and critics: `s_A` through the CNN, LRN and
/// FC1; `s_B` (plus the action, for critics) through FC2; concat; ReLU;
/// FC3; ReLU; FC4.
#[derive(Debug)]
pub struct TwoBranchNet {
    spec: NetSpec,
    conv: nn::Conv2D,
    fc1: nn::Linear,
    fc2: nn::Linear,
    fc3: nn::Linear,
    fc4: nn::Linear,
    scale: Tensor,
}

impl TwoBranchNet {
    /// `extra_inputs` are appended to the normalised `s_B` (1 for critics:
    /// the action); FC4 has `outputs` units (1 for actor and critics, 2 for
    /// SAC's mean and std, one per discrete action for DDQN).
    pub fn new(vs: &nn::Path, spec: NetSpec, extra_inputs: usize, outputs: usize) -> Self {
        let conv = nn::conv2d(
            vs / "conv",
            1,
            spec.conv_channels as i64,
            spec.conv_kernel as i64,
            nn::ConvConfig { stride: spec.conv_stride as i64, ..Default::default() },
        );
        let fc1 = nn::linear(vs / "fc1", spec.conv_out_len() as i64, spec.fc1 as i64, Default::default());
        let fc2 = nn::linear(vs / "fc2", (STATE_LEN + extra_inputs) as i64, spec.fc2 as i64, Default::default());
        let fc3 = nn::linear(vs / "fc3", (spec.fc1 + spec.fc2) as i64, spec.fc3 as i64, Default::default());
        let last = nn::Init::Uniform { lo: -LAST_LAYER_INIT, up: LAST_LAYER_INIT };
        let fc4 = nn::linear(
            vs / "fc4",
            spec.fc3 as i64,
            outputs as i64,
            nn::LinearConfig { ws_init: last, bs_init: Some(last), bias: true },
        );
        let scale = Tensor::from_slice(&STATE_SCALE).to_device(vs.device()).view([1, STATE_LEN as i64]);
        Self { spec, conv, fc1, fc2, fc3, fc4, scale }
    }

    /// `grid` `[B, 1, 41, 41]`, `s_b` `[B, 10]` raw, `extra` `[B, n]` or
    /// none → `[B, outputs]` before any output squashing.
    pub fn forward(&self, grid: &Tensor, s_b: &Tensor, extra: Option<&Tensor>) -> Tensor {
        let a = local_response_norm(&grid.apply(&self.conv).relu(), &self.spec).flatten(1, -1).apply(&self.fc1);
        let b = s_b / &self.scale;
        let b = match extra {
            Some(e) => Tensor::cat(&[b, e.shallow_clone()], 1),
            None => b,
        };
        let b = b.apply(&self.fc2);
        let x = Tensor::cat(&[a, b], 1);
        x.relu().apply(&self.fc3).relu().apply(&self.fc4)
    }

    pub fn spec(&self) -> &NetSpec {
        &self.spec
    }

    /// The weights in plain arrays, for the ONNX exporter, keeping output
    /// row `row` of FC4 (the exported graph is the actor's: tanh of one
    /// output).
    pub fn actor_weights(&self, row: i64) -> ActorWeights {
        let lin = |l: &nn::Linear| (dense(&l.ws), dense(l.bs.as_ref().expect("linear layers have a bias")));
        let (fc1_w, fc1_b) = lin(&self.fc1);
        let (fc2_w, fc2_b) = lin(&self.fc2);
        let (fc3_w, fc3_b) = lin(&self.fc3);
        let fc4_w = dense(&self.fc4.ws.narrow(0, row, 1));
        let fc4_b = dense(&self.fc4.bs.as_ref().expect("linear layers have a bias").narrow(0, row, 1));
        ActorWeights {
            spec: self.spec,
            conv_w: dense(&self.conv.ws),
            conv_b: dense(self.conv.bs.as_ref().expect("the convolution has a bias")),
            fc1_w,
            fc1_b,
            fc2_w,
            fc2_b,
            fc3_w,
            fc3_b,
            fc4_w,
            fc4_b,
        }
    }

    /// Overwrites the weights with `w` (the inverse of
    /// [`actor_weights`](Self::actor_weights) for a one-output net): a net
    /// given known weights, to check another implementation against this
    /// one on the same weights. A shape mismatch is an error, not a panic.
    pub fn set_actor_weights(&mut self, w: &ActorWeights) -> Result<(), String> {
        let pairs: [(&mut Tensor, &Dense); 10] = [
            (&mut self.conv.ws, &w.conv_w),
            (self.conv.bs.as_mut().ok_or("the convolution has no bias")?, &w.conv_b),
            (&mut self.fc1.ws, &w.fc1_w),
            (self.fc1.bs.as_mut().ok_or("fc1 has no bias")?, &w.fc1_b),
            (&mut self.fc2.ws, &w.fc2_w),
            (self.fc2.bs.as_mut().ok_or("fc2 has no bias")?, &w.fc2_b),
            (&mut self.fc3.ws, &w.fc3_w),
            (self.fc3.bs.as_mut().ok_or("fc3 has no bias")?, &w.fc3_b),
            (&mut self.fc4.ws, &w.fc4_w),
            (self.fc4.bs.as_mut().ok_or("fc4 has no bias")?, &w.fc4_b),
        ];
        for (t, d) in pairs {
            let want: Vec<i64> = d.shape.iter().map(|x| *x as i64).collect();
            if t.size() != want {
                return Err(format!("a layer of shape {:?} cannot take weights of shape {want:?}", t.size()));
            }
            let src = Tensor::from_slice(&d.values).view(want.as_slice()).to_device(t.device()).to_kind(t.kind());
            tch::no_grad(|| t.copy_(&src));
        }
        Ok(())
    }
}

/// μ(s): normalised steering action in [−1, 1].
#[derive(Debug)]
pub struct ActorNet(pub TwoBranchNet);

impl ActorNet {
    pub fn new(vs: &nn::Path, spec: NetSpec) -> Self {
        Self(TwoBranchNet::new(vs, spec, 0, 1))
    }

    pub fn forward(&self, grid: &Tensor, s_b: &Tensor) -> Tensor {
        self.0.forward(grid, s_b, None).tanh()
    }

    /// The weights in plain arrays, for the ONNX exporter.
    pub fn weights(&self) -> ActorWeights {
        self.0.actor_weights(0)
    }

    /// Overwrites the weights (see [`TwoBranchNet::set_actor_weights`]).
    pub fn set_weights(&mut self, w: &ActorWeights) -> Result<(), String> {
        self.0.set_actor_weights(w)
    }
}

/// SAC's stochastic actor (§5.4: the actor "adds the soft plus layer"):
/// FC4 gives a mean and a raw scale; std = softplus(raw) + a floor; the
/// action is tanh(mean + std·z). Its deterministic action, tanh(mean), is
/// what the exported graph computes (FC4's first row).
#[derive(Debug)]
pub struct GaussianActorNet(pub TwoBranchNet);

/// Smallest std of SAC's Gaussian (keeps log π finite).
const MIN_STD: f64 = 1e-4;

impl GaussianActorNet {
    pub fn new(vs: &nn::Path, spec: NetSpec) -> Self {
        Self(TwoBranchNet::new(vs, spec, 0, 2))
    }

    /// `(mean, std)`, each `[B, 1]`, before the tanh.
    pub fn forward(&self, grid: &Tensor, s_b: &Tensor) -> (Tensor, Tensor) {
        let out = self.0.forward(grid, s_b, None);
        let mean = out.narrow(1, 0, 1);
        let std = out.narrow(1, 1, 1).softplus() + MIN_STD;
        (mean, std)
    }

    /// A reparameterised sample `tanh(mean + std·z)` for the raw normals
    /// `z` `[B, 1]`, and its log density (tanh change of variables).
    pub fn sample(&self, grid: &Tensor, s_b: &Tensor, z: &Tensor) -> (Tensor, Tensor) {
        let (mean, std) = self.forward(grid, s_b);
        let a = (&mean + &std * z).tanh();
        let log_2pi = (2.0 * std::f64::consts::PI).ln();
        let squash: Tensor = (a.square() * -1.0 + (1.0 + 1e-6)).log();
        let logp = (z.square() * -0.5) - std.log() - 0.5 * log_2pi - squash;
        (a, logp)
    }

    pub fn weights(&self) -> ActorWeights {
        self.0.actor_weights(0)
    }
}

/// DDQN's value network: the critic's structure (§5.4) with one Q value
/// per discrete action out of FC4 instead of the action as an input.
#[derive(Debug)]
pub struct QValuesNet(pub TwoBranchNet);

impl QValuesNet {
    pub fn new(vs: &nn::Path, spec: NetSpec, actions: usize) -> Self {
        Self(TwoBranchNet::new(vs, spec, 0, actions))
    }

    /// `[B, actions]`.
    pub fn forward(&self, grid: &Tensor, s_b: &Tensor) -> Tensor {
        self.0.forward(grid, s_b, None)
    }
}

/// Q(s, a).
#[derive(Debug)]
pub struct CriticNet(pub TwoBranchNet);

impl CriticNet {
    pub fn new(vs: &nn::Path, spec: NetSpec) -> Self {
        Self(TwoBranchNet::new(vs, spec, 1, 1))
    }

    /// `action` `[B, 1]`, normalised.
    pub fn forward(&self, grid: &Tensor, s_b: &Tensor, action: &Tensor) -> Tensor {
        self.0.forward(grid, s_b, Some(action))
    }
}

fn dense(t: &Tensor) -> Dense {
    let t = t.detach().to_device(Device::Cpu).to_kind(Kind::Float).contiguous();
    let shape = t.size().iter().map(|d| *d as usize).collect();
    let values = Vec::<f32>::try_from(&t.flatten(0, -1)).unwrap_or_default();
    Dense { shape, values }
}

/// A batch of grids `[B, 1, 41, 41]` from a flat slice.
pub fn grid_tensor(values: &[f32], device: Device) -> Tensor {
    let b = (values.len() / (GRID_SIDE * GRID_SIDE)) as i64;
    Tensor::from_slice(values).view([b, 1, GRID_SIDE as i64, GRID_SIDE as i64]).to_device(device)
}

/// A batch of `[B, n]` rows from a flat slice.
pub fn rows_tensor(values: &[f32], n: usize, device: Device) -> Tensor {
    Tensor::from_slice(values).view([(values.len() / n) as i64, n as i64]).to_device(device)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_lrn_equals_the_definition_for_odd_and_even_windows() {
        tch::set_num_threads(1);
        tch::manual_seed(0);
        let x = Tensor::randn([3, 4, 5, 5], (Kind::Float, Device::Cpu));
        for size in [1, 2, 3, 4, 5] {
            let spec = NetSpec { lrn_alpha: 0.5, lrn_size: size, ..Default::default() };
            let d =
                (local_response_norm(&x, &spec) - local_response_norm_sliced(&x, &spec)).abs().max().double_value(&[]);
            assert!(d < 1e-6, "size {size}: {d}");
        }
    }
}
