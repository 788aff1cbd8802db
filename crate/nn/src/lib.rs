//! The paper's networks (§3.4) in pure Rust, forward and backward by
//! hand, on buffers allocated once: the learner's arithmetic without
//! libtorch, natively and in WebAssembly (issue 37).
//!
//! * [`matmul`]: matrix products through the `gemm` crate (why that one:
//!   its doc), the crate's only `unsafe`;
//! * the layers, each with its backward pass: [`conv`], [`lrn`] (eq. 3,
//!   ONNX semantics), [`dense`], [`activation`] (ReLU, tanh);
//! * [`two_branch`]: actor and critic networks (the two branches and
//!   their concatenation), parameters in PyTorch's order and layouts;
//! * [`adam`]: PyTorch's Adam on a flat parameter buffer, and the soft
//!   target update;
//! * the learners, each an update on a mini-batch of plain slices:
//!   [`td3`] (on [`actor_critic`]'s shared pieces), [`ddpg`], [`sac`],
//!   [`ddqn`].
//!
//! Element-wise loops and the convolution run in `pulp`'s dispatcher,
//! compiled for the CPU's vector extension at run time (AVX2 + FMA on
//! x86-64; plain scalar code on wasm32, where the crate builds as is).

pub mod activation;
pub mod actor_critic;
pub mod adam;
pub mod conv;
pub mod ddpg;
pub mod ddqn;
pub mod dense;
pub mod lrn;
pub mod matmul;
pub mod sac;
pub mod shape;
pub mod td3;
pub mod two_branch;

#[cfg(test)]
mod gradient_checks;
#[cfg(test)]
mod test_batch;

pub use adam::{Adam, AdamConfig};
pub use shape::{Arch, NetShape, ShapeError, GRID_LEN, GRID_SIDE, STATE_LEN};
pub use two_branch::{Activations, Backprop, Grids, Layout, Tensor, TwoBranchNet};
