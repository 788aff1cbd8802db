//! Finite-difference checks of every hand-written backward pass: each
//! layer alone, the concatenation, and whole actors and critics.
//!
//! The loss is `L = Σ r ⊙ output` with fixed random `r`, summed in f64;
//! the numerical gradient is the central difference
//! `(L(θ + h) − L(θ − h)) / 2h`. The networks compute in f32, so `h` is
//! large enough (1e-2 on layers, 3e-3 or 1e-3 through whole nets) for f32's
//! rounding to stay far below the tolerance; layer tests keep ReLU
//! pre-activations away from the kink, and whole nets are checked at two
//! steps (see [`check`]).
//! [`check`] is shown to fail on a wrong gradient
//! (`the_check_rejects_a_gradient_missing_the_lrn_cross_term`).

use crate::activation::{relu, relu_backward, tanh, tanh_backward};
use crate::conv::Conv;
use crate::dense::Linear;
use crate::lrn::Lrn;
use crate::matmul::View;
use crate::shape::{Arch, NetShape, GRID_LEN, STATE_LEN};
use crate::two_branch::{Activations, Backprop, Grids, Tensor, TwoBranchNet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn uniform(rng: &mut ChaCha8Rng, n: usize, lo: f32, hi: f32) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(lo..hi)).collect()
}

fn dot(r: &[f32], y: &[f32]) -> f64 {
    r.iter().zip(y).map(|(a, b)| *a as f64 * *b as f64).sum()
}

/// Compares `analytic[k]` with the central difference of `loss` along
/// coordinate `k` of `x`, for each `k` in `coords`: passes where
/// `|a − n| ≤ abs_tol + rel_tol·max(|a|, |n|)` at the first of `steps`
/// where `loss` is smooth. `loss` returns `None` where the perturbed
/// input has moved a ReLU across its kink (there a finite difference
/// measures the kink, not the gradient): that step is skipped, and a
/// coordinate with no smooth step is not counted. Returns how many
/// coordinates were checked.
fn check(
    name: &str,
    x: &mut [f32],
    analytic: &[f32],
    coords: impl IntoIterator<Item = usize>,
    steps: &[f32],
    (abs_tol, rel_tol): (f64, f64),
    mut loss: impl FnMut(&[f32]) -> Option<f64>,
) -> Result<usize, String> {
    let mut n = 0;
    for k in coords {
        let ana = analytic[k] as f64;
        let x0 = x[k];
        let num = steps.iter().find_map(|&h| {
            x[k] = x0 + h;
            let up = loss(x);
            x[k] = x0 - h;
            let down = loss(x);
            x[k] = x0;
            Some((up? - down?) / (2.0 * (h as f64)))
        });
        let Some(num) = num else { continue };
        if (ana - num).abs() > abs_tol + rel_tol * ana.abs().max(num.abs()) {
            return Err(format!("{name}[{k}]: analytic {ana:.6e}, finite difference {num:.6e}"));
        }
        n += 1;
    }
    Ok(n)
}

/// Up to `n` coordinates spread over `0..len`.
fn spread(len: usize, n: usize) -> impl Iterator<Item = usize> {
    let step = (len / n.max(1)).max(1);
    (0..len).step_by(step).take(n)
}

const LAYER_TOL: (f64, f64) = (1e-4, 5e-3);

#[test]
fn conv_weight_and_bias_gradients_match_finite_differences() {
    // The paper's shape, and one with five channels, stride 2 and an
    // output row longer than one block of 16 columns.
    for (side, channels, kernel, stride) in [(41, 4, 5, 3), (40, 5, 3, 2)] {
        let mut r = rng(1);
        let conv = Conv::new(side, channels, kernel, stride);
        let batch = 3;
        let x = uniform(&mut r, batch * side * side, -1.0, 1.0);
        let mut w = uniform(&mut r, conv.weight_len(), -0.3, 0.3);
        let mut b = uniform(&mut r, channels, -0.3, 0.3);
        let rw = uniform(&mut r, batch * conv.out_len(), -1.0, 1.0);
        let (mut dw, mut db) = (vec![0.0; w.len()], vec![0.0; channels]);
        let mut scratch = vec![0.0; conv.scratch_len()];
        let mut xp = vec![0.0; batch * conv.prepared_len()];
        conv.prepare(&x, &mut xp, batch);
        conv.backward(&xp, &rw, &mut dw, &mut db, batch, &mut scratch);
        let mut z = vec![0.0; batch * conv.out_len()];
        let bc = b.clone();
        let len = w.len();
        let n = check("conv.weight", &mut w, &dw, 0..len, &[1e-2], LAYER_TOL, |w| {
            conv.forward(w, &bc, &xp, &mut z, batch);
            Some(dot(&rw, &z))
        })
        .unwrap();
        assert_eq!(n, len);
        let wc = w.clone();
        check("conv.bias", &mut b, &db, 0..channels, &[1e-2], LAYER_TOL, |b| {
            conv.forward(&wc, b, &xp, &mut z, batch);
            Some(dot(&rw, &z))
        })
        .unwrap();
    }
}

#[test]
fn conv_equals_its_definition_for_five_channels() {
    // Five channels: one full lane group and one partial.
    let mut r = rng(2);
    let conv = Conv::new(11, 5, 3, 2);
    let x = uniform(&mut r, 2 * 121, -1.0, 1.0);
    let w = uniform(&mut r, conv.weight_len(), -1.0, 1.0);
    let b = uniform(&mut r, 5, -1.0, 1.0);
    let mut z = vec![0.0; 2 * conv.out_len()];
    let mut xp = vec![0.0; 2 * conv.prepared_len()];
    conv.prepare(&x, &mut xp, 2);
    conv.forward(&w, &b, &xp, &mut z, 2);
    let o = conv.out_side();
    for s in 0..2 {
        for c in 0..5 {
            for oy in 0..o {
                for ox in 0..o {
                    let mut want = b[c];
                    for ky in 0..3 {
                        for kx in 0..3 {
                            want += w[c * 9 + ky * 3 + kx] * x[s * 121 + (oy * 2 + ky) * 11 + ox * 2 + kx];
                        }
                    }
                    let got = z[s * conv.out_len() + c * o * o + oy * o + ox];
                    assert!((got - want).abs() < 1e-5, "sample {s} channel {c} ({oy}, {ox}): {got} vs {want}");
                }
            }
        }
    }
}

/// The LRN by its definition, element by element.
fn lrn_reference(l: &Lrn, x: &[f32], batch: usize) -> Vec<f32> {
    let (c_n, p) = (l.channels, l.plane);
    let (lo, hi) = ((l.size - 1) / 2, l.size / 2);
    let mut y = vec![0.0; x.len()];
    for s in 0..batch {
        for c in 0..c_n {
            for i in 0..p {
                let (a, b) = (c.saturating_sub(lo), (c + hi).min(c_n - 1));
                let sum: f64 = (a..=b).map(|c2| (x[(s * c_n + c2) * p + i] as f64).powi(2)).sum();
                let base = l.k as f64 + l.alpha as f64 / l.size as f64 * sum;
                y[(s * c_n + c) * p + i] = (x[(s * c_n + c) * p + i] as f64 / base.powf(l.beta as f64)) as f32;
            }
        }
    }
    y
}

fn lrn_of(size: usize, alpha: f32) -> Lrn {
    Lrn { channels: 4, plane: 7, size, alpha, beta: 0.75, k: 2.0 }
}

#[test]
fn lrn_equals_onnx_definition_for_odd_and_even_windows() {
    let mut r = rng(3);
    let x = uniform(&mut r, 3 * 4 * 7, -2.0, 2.0);
    for size in 1..=5 {
        for (alpha, beta) in [(1e-4, 0.75), (0.5, 0.75), (0.5, 0.6)] {
            let l = Lrn { beta, ..lrn_of(size, alpha) };
            let (mut y, mut inv, mut q) = (vec![0.0; x.len()], vec![0.0; x.len()], vec![0.0; x.len()]);
            l.forward(&x, &mut y, &mut inv, &mut q, 3);
            let want = lrn_reference(&l, &x, 3);
            for (g, w) in y.iter().zip(&want) {
                assert!((g - w).abs() <= 1e-6 * w.abs().max(1.0), "size {size} α {alpha} β {beta}: {g} vs {w}");
            }
        }
    }
}

/// The LRN's analytic input gradient for the loss `Σ r ⊙ lrn(x)`.
fn lrn_gradient(l: &Lrn, x: &[f32], rw: &[f32], batch: usize) -> Vec<f32> {
    let n = x.len();
    let (mut y, mut inv, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    l.forward(x, &mut y, &mut inv, &mut q, batch);
    let (mut dx, mut u) = (vec![0.0; n], vec![0.0; l.channels * l.plane]);
    l.backward(x, &inv, &q, rw, &mut dx, &mut u, batch);
    dx
}

fn lrn_loss<'a>(l: &'a Lrn, rw: &'a [f32], batch: usize) -> impl FnMut(&[f32]) -> Option<f64> + 'a {
    let n = rw.len();
    let (mut y, mut inv, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    move |x| {
        l.forward(x, &mut y, &mut inv, &mut q, batch);
        Some(dot(rw, &y))
    }
}

#[test]
fn lrn_input_gradient_matches_finite_differences() {
    let mut r = rng(4);
    for size in 1..=5 {
        // α = 0.5 makes the cross-channel term large enough to be seen;
        // α = 1e-4 is the paper's.
        for alpha in [0.5, 1e-4] {
            let l = lrn_of(size, alpha);
            let mut x = uniform(&mut r, 2 * 4 * 7, -2.0, 2.0);
            let rw = uniform(&mut r, x.len(), -1.0, 1.0);
            let dx = lrn_gradient(&l, &x, &rw, 2);
            let len = x.len();
            check(&format!("lrn size {size} α {alpha}"), &mut x, &dx, 0..len, &[1e-2], LAYER_TOL, lrn_loss(&l, &rw, 2))
                .unwrap();
        }
    }
}

#[test]
fn the_check_rejects_a_gradient_missing_the_lrn_cross_term() {
    // The backward pass without its cross-channel sum (dx = dy·s^−β
    // only) is a plausible bug: the check must catch it.
    let mut r = rng(5);
    let l = lrn_of(3, 0.5);
    let mut x = uniform(&mut r, 2 * 4 * 7, -2.0, 2.0);
    let rw = uniform(&mut r, x.len(), -1.0, 1.0);
    let n = x.len();
    let (mut y, mut inv, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    l.forward(&x, &mut y, &mut inv, &mut q, 2);
    let wrong: Vec<f32> = rw.iter().zip(&inv).map(|(d, s)| d * s).collect();
    assert!(
        check("lrn without the cross term", &mut x, &wrong, 0..n, &[1e-2], LAYER_TOL, lrn_loss(&l, &rw, 2)).is_err()
    );
    // And a gradient 1% off.
    let right = lrn_gradient(&l, &x, &rw, 2);
    let off: Vec<f32> = right.iter().map(|g| g * 1.01).collect();
    assert!(check("lrn 1% off", &mut x, &off, 0..n, &[1e-2], LAYER_TOL, lrn_loss(&l, &rw, 2)).is_err());
}

#[test]
fn dense_gradients_match_finite_differences() {
    let mut r = rng(6);
    let lin = Linear { inputs: 9, outputs: 5 };
    let batch = 4;
    let mut x = uniform(&mut r, batch * 9, -1.0, 1.0);
    let mut w = uniform(&mut r, 45, -0.5, 0.5);
    let mut b = uniform(&mut r, 5, -0.5, 0.5);
    let rw = uniform(&mut r, batch * 5, -1.0, 1.0);
    let (xv, yv) = (View::rows(batch, 9), View::rows(batch, 5));
    let (mut dw, mut db, mut dx) = (vec![0.0; 45], vec![0.0; 5], vec![0.0; batch * 9]);
    lin.backward(&w, &x, xv, &rw, yv, Some((&mut dw, &mut db)), Some((&mut dx, xv)));
    let mut y = vec![0.0; batch * 5];
    let (w0, b0, x0) = (w.clone(), b.clone(), x.clone());
    check("dense.weight", &mut w, &dw, 0..45, &[1e-2], LAYER_TOL, |w| {
        lin.forward(w, &b0, &x0, xv, &mut y, yv);
        Some(dot(&rw, &y))
    })
    .unwrap();
    check("dense.bias", &mut b, &db, 0..5, &[1e-2], LAYER_TOL, |b| {
        lin.forward(&w0, b, &x0, xv, &mut y, yv);
        Some(dot(&rw, &y))
    })
    .unwrap();
    check("dense input", &mut x, &dx, 0..batch * 9, &[1e-2], LAYER_TOL, |x| {
        lin.forward(&w0, &b0, x, xv, &mut y, yv);
        Some(dot(&rw, &y))
    })
    .unwrap();
}

#[test]
fn concatenated_branches_write_and_read_their_own_columns() {
    // Two layers writing side by side into one [B, 5 + 3] buffer (the
    // concatenation) give each its separate output, and the backward pass
    // through the column blocks gives each its separate gradients.
    let mut r = rng(7);
    let (a, b) = (Linear { inputs: 6, outputs: 5 }, Linear { inputs: 2, outputs: 3 });
    let batch = 3;
    let (xa, xb) = (uniform(&mut r, batch * 6, -1.0, 1.0), uniform(&mut r, batch * 2, -1.0, 1.0));
    let (wa, ba) = (uniform(&mut r, 30, -1.0, 1.0), uniform(&mut r, 5, -1.0, 1.0));
    let (wb, bb) = (uniform(&mut r, 6, -1.0, 1.0), uniform(&mut r, 3, -1.0, 1.0));
    let mut cat = vec![0.0; batch * 8];
    a.forward(&wa, &ba, &xa, View::rows(batch, 6), &mut cat, View::columns(batch, 8, 0, 5));
    b.forward(&wb, &bb, &xb, View::rows(batch, 2), &mut cat, View::columns(batch, 8, 5, 3));
    let (mut ya, mut yb) = (vec![0.0; batch * 5], vec![0.0; batch * 3]);
    a.forward(&wa, &ba, &xa, View::rows(batch, 6), &mut ya, View::rows(batch, 5));
    b.forward(&wb, &bb, &xb, View::rows(batch, 2), &mut yb, View::rows(batch, 3));
    for i in 0..batch {
        let want: Vec<f32> = ya[i * 5..(i + 1) * 5].iter().chain(&yb[i * 3..(i + 1) * 3]).copied().collect();
        assert_eq!(&cat[i * 8..(i + 1) * 8], want.as_slice());
    }
    // Backward: dcat's blocks against each layer's own dy.
    let dcat = uniform(&mut r, batch * 8, -1.0, 1.0);
    let (mut dwa, mut dba, mut dxa) = (vec![0.0; 30], vec![0.0; 5], vec![0.0; batch * 6]);
    a.backward(
        &wa,
        &xa,
        View::rows(batch, 6),
        &dcat,
        View::columns(batch, 8, 0, 5),
        Some((&mut dwa, &mut dba)),
        Some((&mut dxa, View::rows(batch, 6))),
    );
    let dyb: Vec<f32> = (0..batch).flat_map(|i| dcat[i * 8 + 5..i * 8 + 8].to_vec()).collect();
    let (mut dwb, mut dbb, mut dxb) = (vec![0.0; 6], vec![0.0; 3], vec![0.0; batch * 2]);
    b.backward(
        &wb,
        &xb,
        View::rows(batch, 2),
        &dyb,
        View::rows(batch, 3),
        Some((&mut dwb, &mut dbb)),
        Some((&mut dxb, View::rows(batch, 2))),
    );
    let (mut dwb2, mut dbb2, mut dxb2) = (vec![0.0; 6], vec![0.0; 3], vec![0.0; batch * 2]);
    b.backward(
        &wb,
        &xb,
        View::rows(batch, 2),
        &dcat,
        View::columns(batch, 8, 5, 3),
        Some((&mut dwb2, &mut dbb2)),
        Some((&mut dxb2, View::rows(batch, 2))),
    );
    assert_eq!((dwb, dbb, dxb), (dwb2, dbb2, dxb2));
    // And branch a's through finite differences of Σ dcat ⊙ cat.
    let mut xa2 = xa.clone();
    check("concat branch input", &mut xa2, &dxa, 0..batch * 6, &[1e-2], LAYER_TOL, |x| {
        a.forward(&wa, &ba, x, View::rows(batch, 6), &mut cat, View::columns(batch, 8, 0, 5));
        Some(dot(&dcat, &cat))
    })
    .unwrap();
}

#[test]
fn relu_and_tanh_gradients_match_finite_differences() {
    let mut r = rng(8);
    // Away from ReLU's kink: |x| ≥ 0.1 ≫ h.
    let mut x: Vec<f32> =
        uniform(&mut r, 40, 0.1, 2.0).into_iter().enumerate().map(|(i, v)| if i % 2 == 0 { v } else { -v }).collect();
    let rw = uniform(&mut r, 40, -1.0, 1.0);
    for (name, fwd, bwd) in
        [("relu", relu as fn(&mut [f32]), relu_backward as fn(&mut [f32], &[f32])), ("tanh", tanh, tanh_backward)]
    {
        let mut y = x.clone();
        fwd(&mut y);
        let mut d = rw.clone();
        bwd(&mut d, &y);
        check(name, &mut x, &d, 0..40, &[1e-2], LAYER_TOL, |x| {
            let mut y = x.to_vec();
            fwd(&mut y);
            Some(dot(&rw, &y))
        })
        .unwrap();
    }
}

/// A batch of inputs: grids of ±1 as `s_A` is, `s_B` around its scales.
fn batch_inputs(r: &mut ChaCha8Rng, batch: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let grid = (0..batch * GRID_LEN).map(|_| if r.random_bool(0.3) { 1.0 } else { -1.0 }).collect();
    let s_b = uniform(r, batch * STATE_LEN, -3.0, 3.0);
    let action = uniform(r, batch, -1.0, 1.0);
    (grid, s_b, action)
}

/// Which ReLUs are on, through the whole net.
fn kinks(a: &Activations) -> Vec<bool> {
    a.conv.iter().chain(&a.h1).chain(&a.h2).map(|v| *v > 0.0).collect()
}

const NET_TOL: (f64, f64) = (2e-4, 1e-2);
/// Share of a tensor's largest gradient added to the absolute tolerance.
const NET_ABS_SHARE: f64 = 2e-3;
/// Coordinates checked per tensor of a whole net (fewer in an
/// unoptimised build, ~30× slower).
const NET_COORDS: usize = if cfg!(debug_assertions) { 12 } else { 40 };
/// Steps through whole nets: see [`check`].
const NET_STEPS: &[f32] = &[3e-3, 1e-3];

/// [`check_net_once`] on nets drawn from `seed`, `seed + 1`, … until one
/// has few enough ReLUs near their kink for most coordinates to be
/// checked (one unit of the concatenation within 1e-3 of zero blocks
/// every grid-branch coordinate); a wrong gradient fails at once.
fn check_whole_net(arch: Arch, squash: bool, seed: u64) {
    for s in seed..seed + 8 {
        match check_net_once(arch, squash, s) {
            Ok(true) => return,
            Ok(false) => continue,
            Err(e) => panic!("seed {s}: {e}"),
        }
    }
    panic!("eight nets from seed {seed} all had ReLUs at their kinks");
}

/// Every tensor of a fresh net (and, for a critic, the action input)
/// against finite differences of `Σ r ⊙ output` (the actor's output
/// tanh'd): `Ok(false)` where too few coordinates could be checked.
fn check_net_once(arch: Arch, squash: bool, seed: u64) -> Result<bool, String> {
    let mut r = rng(seed);
    let batch = 3;
    let mut net = TwoBranchNet::new(arch, &mut r);
    // Larger last-layer weights than the init's ±3e-3, so that the
    // gradients below FC4 are not tiny.
    for p in &mut net.params[net.layout.range(Tensor::Fc4W)] {
        *p *= 100.0;
    }
    let (grid, s_b, action) = batch_inputs(&mut r, batch);
    let extra: Vec<f32> = if arch.extra_inputs == 1 { action } else { vec![] };
    let rw = uniform(&mut r, batch * arch.outputs, -1.0, 1.0);
    let mut act = Activations::new(&net.layout, batch);
    let mut grids = Grids::new(&net.layout, batch);
    grids.set(&grid);
    act.inputs(&s_b, &extra);
    net.forward(&mut act, &grids);
    if squash {
        tanh(&mut act.out);
    }
    act.d_out.copy_from_slice(&rw);
    if squash {
        tanh_backward(&mut act.d_out, &act.out);
    }
    let mut grads = vec![0.0; net.layout.len()];
    net.backward(&mut act, &grids, Backprop::Params, &mut grads);
    let layout = net.layout.clone();
    let base = kinks(&act);
    // `None` where a ReLU changed sides (see `check`).
    let loss_of = |params: &[f32], extra: &[f32]| {
        let n = TwoBranchNet { layout: layout.clone(), params: params.to_vec() };
        let mut a = Activations::new(&n.layout, batch);
        a.inputs(&s_b, extra);
        n.forward(&mut a, &grids);
        if squash {
            tanh(&mut a.out);
        }
        (kinks(&a) == base).then(|| dot(&rw, &a.out))
    };
    let mut params = net.params.clone();
    for t in Tensor::ALL {
        let range = layout.range(t);
        let coords = spread(range.len(), NET_COORDS).map(|k| range.start + k);
        let ex = extra.clone();
        // f32's rounding through a whole net is relative to the largest
        // gradients: the absolute tolerance scales with the tensor's.
        let largest = grads[range.clone()].iter().fold(0.0f32, |m, g| m.max(g.abs())) as f64;
        let tol = (NET_TOL.0 + NET_ABS_SHARE * largest, NET_TOL.1);
        let n = check(t.name(), &mut params, &grads, coords, NET_STEPS, tol, |p| loss_of(p, &ex))?;
        if n * 4 < range.len().min(NET_COORDS) * 3 {
            return Ok(false);
        }
    }
    if arch.extra_inputs == 1 {
        let d_a: Vec<f32> = (0..batch).map(|i| act.d_extra(i, 0)).collect();
        let mut a = extra.clone();
        let p = net.params.clone();
        if check("∂/∂action", &mut a, &d_a, 0..batch, NET_STEPS, NET_TOL, |a| loss_of(&p, a))? < batch {
            return Ok(false);
        }
        // The inputs-only backward pass gives the same ∂/∂action.
        act.d_out.copy_from_slice(&rw);
        net.backward(&mut act, &grids, Backprop::StateInputs, &mut []);
        let d_a2: Vec<f32> = (0..batch).map(|i| act.d_extra(i, 0)).collect();
        assert_eq!(d_a, d_a2);
    }
    Ok(true)
}

#[test]
fn whole_actor_gradients_match_finite_differences() {
    check_whole_net(Arch::actor(NetShape::default()), true, 10);
}

#[test]
fn whole_critic_gradients_match_finite_differences() {
    check_whole_net(Arch::critic(NetShape::default()), false, 11);
}

#[test]
fn a_net_with_several_outputs_and_the_lrn_nonlinear_has_right_gradients() {
    // SAC's actor (2 outputs) and DDQN's Q net (11) share the code; α = 0.5
    // makes the LRN's cross-channel term matter inside the whole net.
    let shape = NetShape { lrn_alpha: 0.5, ..NetShape::default() };
    check_whole_net(Arch { shape, extra_inputs: 0, outputs: 2 }, false, 12);
    check_whole_net(Arch { shape, extra_inputs: 0, outputs: 11 }, false, 13);
}
