//! The two-branch network shared by actor and critics (§3.4):
//!
//! ```text
//! s_A [B,41,41] → Conv 1→4, 5×5, stride 3 → ReLU → LRN (eq. 3) → [B,676] → FC1 → [B,128] ┐
//! s_B [B,10] ÷ scale (‖ extra inputs) → FC2 → [B,64] ─────────────────────────────────────┴ concat [B,192] → ReLU
//! → FC3 [B,128] → ReLU → FC4 [B,outputs]
//! ```
//!
//! The parameters are one contiguous `f32` buffer in PyTorch's order and
//! layouts (`conv.weight [4,1,5,5]`, `conv.bias [4]`, `fc1.weight
//! [128,676]`, `fc1.bias`, `fc2.weight [64,10+extra]`, `fc2.bias`,
//! `fc3.weight [128,192]`, `fc3.bias`, `fc4.weight [outputs,128]`,
//! `fc4.bias`), so crate/train's tch nets copy in tensor by tensor, and
//! Adam and the soft target updates are one loop over the buffer. The
//! gradients have the same layout. Everything a batch needs lives in an
//! [`Activations`], allocated once for a batch size.

use crate::activation::{relu, relu_backward};
use crate::conv::Conv;
use crate::dense::Linear;
use crate::lrn::Lrn;
use crate::matmul::View;
use crate::shape::{Arch, GRID_LEN, GRID_SIDE, STATE_LEN};
use rand::Rng;

/// Uniform bound of FC4's initial weights and biases: the actor starts
/// near zero torque and the critics near zero Q (tch_nets.rs).
pub const LAST_LAYER_INIT: f32 = 3e-3;

/// The parameter tensors, in buffer order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tensor {
    ConvW,
    ConvB,
    Fc1W,
    Fc1B,
    Fc2W,
    Fc2B,
    Fc3W,
    Fc3B,
    Fc4W,
    Fc4B,
}

impl Tensor {
    pub const ALL: [Tensor; 10] = [
        Tensor::ConvW,
        Tensor::ConvB,
        Tensor::Fc1W,
        Tensor::Fc1B,
        Tensor::Fc2W,
        Tensor::Fc2B,
        Tensor::Fc3W,
        Tensor::Fc3B,
        Tensor::Fc4W,
        Tensor::Fc4B,
    ];

    /// PyTorch's parameter name (tch's `VarStore` names).
    pub fn name(self) -> &'static str {
        [
            "conv.weight",
            "conv.bias",
            "fc1.weight",
            "fc1.bias",
            "fc2.weight",
            "fc2.bias",
            "fc3.weight",
            "fc3.bias",
            "fc4.weight",
            "fc4.bias",
        ][self as usize]
    }
}

/// A network's layers and where each tensor lies in the buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub arch: Arch,
    pub conv: Conv,
    pub lrn: Lrn,
    pub fc1: Linear,
    pub fc2: Linear,
    pub fc3: Linear,
    pub fc4: Linear,
    /// Start of each [`Tensor`] and the end of the last.
    starts: [usize; 11],
}

impl Layout {
    pub fn new(arch: Arch) -> Self {
        let s = arch.shape;
        let conv = Conv::new(GRID_SIDE, s.conv_channels, s.conv_kernel, s.conv_stride);
        let lrn = Lrn {
            channels: s.conv_channels,
            plane: conv.plane(),
            size: s.lrn_size,
            alpha: s.lrn_alpha,
            beta: s.lrn_beta,
            k: s.lrn_k,
        };
        let fc1 = Linear { inputs: conv.out_len(), outputs: s.fc1 };
        let fc2 = Linear { inputs: arch.state_in(), outputs: s.fc2 };
        let fc3 = Linear { inputs: arch.concat(), outputs: s.fc3 };
        let fc4 = Linear { inputs: s.fc3, outputs: arch.outputs };
        let lens = [
            conv.weight_len(),
            conv.channels,
            fc1.weight_len(),
            fc1.outputs,
            fc2.weight_len(),
            fc2.outputs,
            fc3.weight_len(),
            fc3.outputs,
            fc4.weight_len(),
            fc4.outputs,
        ];
        let mut starts = [0; 11];
        for (i, l) in lens.iter().enumerate() {
            starts[i + 1] = starts[i] + l;
        }
        Self { arch, conv, lrn, fc1, fc2, fc3, fc4, starts }
    }

    /// Length of the parameter buffer.
    pub fn len(&self) -> usize {
        self.starts[10]
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Where tensor `t` lies in the buffer.
    pub fn range(&self, t: Tensor) -> std::ops::Range<usize> {
        self.starts[t as usize]..self.starts[t as usize + 1]
    }

    /// Tensor `t`'s shape, PyTorch's.
    pub fn shape(&self, t: Tensor) -> Vec<usize> {
        let k = self.conv.kernel;
        match t {
            Tensor::ConvW => vec![self.conv.channels, 1, k, k],
            Tensor::ConvB => vec![self.conv.channels],
            Tensor::Fc1W => vec![self.fc1.outputs, self.fc1.inputs],
            Tensor::Fc2W => vec![self.fc2.outputs, self.fc2.inputs],
            Tensor::Fc3W => vec![self.fc3.outputs, self.fc3.inputs],
            Tensor::Fc4W => vec![self.fc4.outputs, self.fc4.inputs],
            Tensor::Fc1B => vec![self.fc1.outputs],
            Tensor::Fc2B => vec![self.fc2.outputs],
            Tensor::Fc3B => vec![self.fc3.outputs],
            Tensor::Fc4B => vec![self.fc4.outputs],
        }
    }
}

/// A network: its layout and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoBranchNet {
    pub layout: Layout,
    /// All parameters, [`Layout`]'s order.
    pub params: Vec<f32>,
}

/// What a backward pass computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backprop {
    /// Every parameter's gradient (and the `s_B`-branch inputs').
    Params,
    /// Only the gradient of the `s_B`-branch inputs (an actor's loss
    /// through a frozen critic needs ∂Q/∂a, nothing of the grid branch).
    StateInputs,
}

impl TwoBranchNet {
    /// Fresh weights as tch initialises them (tch_nets.rs): Kaiming-uniform
    /// weights (bound √(6 / fan_in)), linear biases U(±1/√fan_in), the
    /// convolution's bias 0, FC4's weights and bias U(±3e-3).
    pub fn new(arch: Arch, rng: &mut impl Rng) -> Self {
        let layout = Layout::new(arch);
        let mut params = vec![0.0; layout.len()];
        let kaiming = |fan_in: usize| (6.0 / fan_in as f32).sqrt();
        let lin = |fan_in: usize| 1.0 / (fan_in as f32).sqrt();
        let conv_fan = layout.conv.kernel * layout.conv.kernel;
        let bounds = [
            (Tensor::ConvW, kaiming(conv_fan)),
            (Tensor::ConvB, 0.0),
            (Tensor::Fc1W, kaiming(layout.fc1.inputs)),
            (Tensor::Fc1B, lin(layout.fc1.inputs)),
            (Tensor::Fc2W, kaiming(layout.fc2.inputs)),
            (Tensor::Fc2B, lin(layout.fc2.inputs)),
            (Tensor::Fc3W, kaiming(layout.fc3.inputs)),
            (Tensor::Fc3B, lin(layout.fc3.inputs)),
            (Tensor::Fc4W, LAST_LAYER_INIT),
            (Tensor::Fc4B, LAST_LAYER_INIT),
        ];
        for (t, bound) in bounds {
            for p in &mut params[layout.range(t)] {
                *p = if bound > 0.0 { rng.random_range(-bound..bound) } else { 0.0 };
            }
        }
        Self { layout, params }
    }

    /// Tensor `t`'s values.
    pub fn tensor(&self, t: Tensor) -> &[f32] {
        &self.params[self.layout.range(t)]
    }

    /// Overwrites tensor `t` (shape checked by length).
    pub fn set_tensor(&mut self, t: Tensor, values: &[f32]) -> Result<(), String> {
        let r = self.layout.range(t);
        if r.len() != values.len() {
            return Err(format!(
                "{} takes {:?} = {} values, not {}",
                t.name(),
                self.layout.shape(t),
                r.len(),
                values.len()
            ));
        }
        self.params[r].copy_from_slice(values);
        Ok(())
    }

    /// Runs a batch forward: its grids, prepared once for all the nets
    /// that read them ([`Grids::set`]), and the states and extra inputs set
    /// in `act` by [`Activations::inputs`]; the output is `act.out`
    /// `[B, outputs]`, before any squashing.
    pub fn forward(&self, act: &mut Activations, grids: &Grids) {
        self.run_forward(act, grids, true);
    }

    /// [`forward`](Self::forward) for a pass no backward pass through the
    /// grid branch follows (target networks, a frozen critic's ∂Q/∂a):
    /// the LRN keeps nothing.
    pub fn infer(&self, act: &mut Activations, grids: &Grids) {
        self.run_forward(act, grids, false);
    }

    fn run_forward(&self, act: &mut Activations, grids: &Grids, keep: bool) {
        let l = &self.layout;
        let b = act.batch;
        let p = &self.params;
        let w = |t| &p[l.range(t)];
        assert_eq!(grids.batch, b, "grids of {} samples for a batch of {b}", grids.batch);
        l.conv.forward(w(Tensor::ConvW), w(Tensor::ConvB), &grids.prepared, &mut act.conv, b);
        relu(&mut act.conv);
        if keep {
            l.lrn.forward(&act.conv, &mut act.lrn, &mut act.lrn_inv, &mut act.lrn_q, b);
        } else {
            l.lrn.infer(&act.conv, &mut act.lrn, b);
        }
        let cat = l.arch.concat();
        let (f1, f2) = (l.fc1.outputs, l.fc2.outputs);
        l.fc1.forward(
            w(Tensor::Fc1W),
            w(Tensor::Fc1B),
            &act.lrn,
            View::rows(b, l.fc1.inputs),
            &mut act.h1,
            View::columns(b, cat, 0, f1),
        );
        l.fc2.forward(
            w(Tensor::Fc2W),
            w(Tensor::Fc2B),
            &act.state_in,
            View::rows(b, l.fc2.inputs),
            &mut act.h1,
            View::columns(b, cat, f1, f2),
        );
        relu(&mut act.h1);
        l.fc3.forward(
            w(Tensor::Fc3W),
            w(Tensor::Fc3B),
            &act.h1,
            View::rows(b, cat),
            &mut act.h2,
            View::rows(b, l.fc3.outputs),
        );
        relu(&mut act.h2);
        l.fc4.forward(
            w(Tensor::Fc4W),
            w(Tensor::Fc4B),
            &act.h2,
            View::rows(b, l.fc3.outputs),
            &mut act.out,
            View::rows(b, l.fc4.outputs),
        );
    }

    /// Back-propagates `act.d_out` (`∂L/∂out`, `[B, outputs]`) through the
    /// last [`forward`](Self::forward) of `act` (on the same `grids`). `Backprop::Params` writes
    /// every parameter's gradient into `grads` (overwritten, the buffer's
    /// layout); both modes leave `∂L/∂(FC2's input)` in `act.d_state_in`
    /// `[B, 10 + extra]` (its last columns: the extra inputs', e.g. ∂L/∂a).
    pub fn backward(&self, act: &mut Activations, grids: &Grids, mode: Backprop, grads: &mut [f32]) {
        let l = &self.layout;
        let b = act.batch;
        let p = &self.params;
        let w = |t| &p[l.range(t)];
        let want = mode == Backprop::Params;
        assert!(!want || grads.len() == l.len(), "backward: {} gradients for {} parameters", grads.len(), l.len());
        let cat = l.arch.concat();
        let (f1, f2, f3) = (l.fc1.outputs, l.fc2.outputs, l.fc3.outputs);
        let [_, _, _, _, fc2w, fc2b, fc3w, fc3b, fc4w, fc4b] = split(grads, &l.starts, want);
        l.fc4.backward(
            w(Tensor::Fc4W),
            &act.h2,
            View::rows(b, f3),
            &act.d_out,
            View::rows(b, l.fc4.outputs),
            fc4w.zip(fc4b),
            Some((&mut act.d_h2, View::rows(b, f3))),
        );
        relu_backward(&mut act.d_h2, &act.h2);
        l.fc3.backward(
            w(Tensor::Fc3W),
            &act.h1,
            View::rows(b, cat),
            &act.d_h2,
            View::rows(b, f3),
            fc3w.zip(fc3b),
            Some((&mut act.d_h1, View::rows(b, cat))),
        );
        relu_backward(&mut act.d_h1, &act.h1);
        l.fc2.backward(
            w(Tensor::Fc2W),
            &act.state_in,
            View::rows(b, l.fc2.inputs),
            &act.d_h1,
            View::columns(b, cat, f1, f2),
            fc2w.zip(fc2b),
            Some((&mut act.d_state_in, View::rows(b, l.fc2.inputs))),
        );
        if !want {
            return;
        }
        let [convw, convb, fc1w, fc1b, ..] = split(grads, &l.starts, true);
        l.fc1.backward(
            w(Tensor::Fc1W),
            &act.lrn,
            View::rows(b, l.fc1.inputs),
            &act.d_h1,
            View::columns(b, cat, 0, f1),
            fc1w.zip(fc1b),
            Some((&mut act.d_lrn, View::rows(b, l.fc1.inputs))),
        );
        l.lrn.backward(&act.conv, &act.lrn_inv, &act.lrn_q, &act.d_lrn, &mut act.d_conv, &mut act.lrn_scratch, b);
        relu_backward(&mut act.d_conv, &act.conv);
        let (convw, convb) = (convw.expect("asked for"), convb.expect("asked for"));
        l.conv.backward(&grids.prepared, &act.d_conv, convw, convb, b, &mut act.conv_scratch);
    }
}

/// The gradient buffer cut into its tensors (`None` each when not wanted).
fn split<'a>(grads: &'a mut [f32], starts: &[usize; 11], want: bool) -> [Option<&'a mut [f32]>; 10] {
    let mut out: [Option<&'a mut [f32]>; 10] = Default::default();
    if !want {
        return out;
    }
    let mut rest = grads;
    for (i, o) in out.iter_mut().enumerate() {
        let (head, tail) = rest.split_at_mut(starts[i + 1] - starts[i]);
        *o = Some(head);
        rest = tail;
    }
    out
}

/// A batch of grids `s_A`, prepared for the convolution
/// ([`crate::conv::Conv::prepare`]: split by column phase), once per
/// batch for every net that reads it.
#[derive(Debug, Clone)]
pub struct Grids {
    pub batch: usize,
    /// `[B, Conv::prepared_len]`; its padding stays zero.
    prepared: Vec<f32>,
    conv: crate::conv::Conv,
}

impl Grids {
    /// Room for `batch` grids of `layout`'s convolution.
    pub fn new(layout: &Layout, batch: usize) -> Self {
        Self { batch, prepared: vec![0.0; batch * layout.conv.prepared_len()], conv: layout.conv }
    }

    /// Prepares `grid` `[B, 41·41]` (±1 cells, row-major).
    ///
    /// # Panics
    /// If `grid` is not this batch's length.
    pub fn set(&mut self, grid: &[f32]) {
        assert_eq!(grid.len(), self.batch * GRID_LEN, "grids for a batch of {}", self.batch);
        self.conv.prepare(grid, &mut self.prepared, self.batch);
    }
}

/// Every buffer one batch needs through one network, forward and
/// backward, allocated once for a batch size (all batch-major, row-major).
#[derive(Debug, Clone)]
pub struct Activations {
    pub batch: usize,
    /// FC2's input: `s_B ÷ scale` then the extra inputs, `[B, 10 + extra]`.
    pub state_in: Vec<f32>,
    /// Convolution output after ReLU, `[B, C, 13·13]`.
    pub conv: Vec<f32>,
    /// LRN output (FC1's input), `[B, C·169]`.
    pub lrn: Vec<f32>,
    /// LRN's `s^−β` and its base s, `[B, C·169]`.
    pub lrn_inv: Vec<f32>,
    pub lrn_q: Vec<f32>,
    /// The concatenation FC1 ‖ FC2 after ReLU, `[B, fc1 + fc2]`.
    pub h1: Vec<f32>,
    /// FC3 after ReLU, `[B, fc3]`.
    pub h2: Vec<f32>,
    /// FC4, `[B, outputs]`.
    pub out: Vec<f32>,
    /// `∂L/∂out`, set by the caller before a backward pass.
    pub d_out: Vec<f32>,
    pub d_h2: Vec<f32>,
    pub d_h1: Vec<f32>,
    pub d_lrn: Vec<f32>,
    pub d_conv: Vec<f32>,
    /// `∂L/∂(FC2's input)`, `[B, 10 + extra]`.
    pub d_state_in: Vec<f32>,
    lrn_scratch: Vec<f32>,
    conv_scratch: Vec<f32>,
    state_scale: [f32; STATE_LEN],
}

impl Activations {
    pub fn new(layout: &Layout, batch: usize) -> Self {
        let a = &layout.arch;
        let conv = batch * layout.conv.out_len();
        Self {
            batch,
            state_in: vec![0.0; batch * a.state_in()],
            conv: vec![0.0; conv],
            lrn: vec![0.0; conv],
            lrn_inv: vec![0.0; conv],
            lrn_q: vec![0.0; conv],
            h1: vec![0.0; batch * a.concat()],
            h2: vec![0.0; batch * a.shape.fc3],
            out: vec![0.0; batch * a.outputs],
            d_out: vec![0.0; batch * a.outputs],
            d_h2: vec![0.0; batch * a.shape.fc3],
            d_h1: vec![0.0; batch * a.concat()],
            d_lrn: vec![0.0; conv],
            d_conv: vec![0.0; conv],
            d_state_in: vec![0.0; batch * a.state_in()],
            lrn_scratch: vec![0.0; layout.conv.out_len()],
            conv_scratch: vec![0.0; layout.conv.scratch_len()],
            state_scale: a.shape.state_scale,
        }
    }

    /// FC2's inputs: raw `s_b` `[B, 10]` (scaled on the way in) and
    /// `extra` `[B, n]` (empty for none).
    ///
    /// # Panics
    /// If the lengths are not this batch's.
    pub fn inputs(&mut self, s_b: &[f32], extra: &[f32]) {
        self.set_state(s_b);
        self.set_extra(extra);
    }

    /// Raw `s_B` `[B, 10]`, divided by the scales.
    pub fn set_state(&mut self, s_b: &[f32]) {
        assert_eq!(s_b.len(), self.batch * STATE_LEN, "s_B for a batch of {}", self.batch);
        let w = self.state_in.len() / self.batch.max(1);
        for (row, s) in self.state_in.chunks_exact_mut(w).zip(s_b.chunks_exact(STATE_LEN)) {
            for ((r, &v), &k) in row.iter_mut().zip(s).zip(&self.state_scale) {
                *r = v / k;
            }
        }
    }

    /// The extra inputs `[B, n]` after `s_B` (critics: the action).
    pub fn set_extra(&mut self, extra: &[f32]) {
        let w = self.state_in.len() / self.batch.max(1);
        let n = w - STATE_LEN;
        assert_eq!(extra.len(), self.batch * n, "{n} extra inputs per sample for a batch of {}", self.batch);
        if n == 0 {
            return;
        }
        for (row, e) in self.state_in.chunks_exact_mut(w).zip(extra.chunks_exact(n)) {
            row[STATE_LEN..].copy_from_slice(e);
        }
    }

    /// `∂L/∂(extra input j)` of sample `i` after a backward pass.
    pub fn d_extra(&self, i: usize, j: usize) -> f32 {
        let w = self.state_in.len() / self.batch.max(1);
        self.d_state_in[i * w + STATE_LEN + j]
    }
}
