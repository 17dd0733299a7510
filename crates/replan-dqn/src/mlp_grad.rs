//! One DQN gradient step on the host (f32, no candle): target and online forward for a batch,
//! the TD loss, backward, global-norm clipping and Adam, in one SIMD-enabled pass with buffers
//! that are reused from step to step (no allocation once the batch size is known).
//!
//! Same mathematics and update schedule as the candle learner (`learner_candle.rs`), different
//! float sums (documented in docs/fidelity.md, "host learner"):
//! - matrix products: each element is `bias` (forward) or 0, then one fused multiply-add per
//!   inner index in ascending order ([`crate::gemm`]); candle's gemm blocks and does not start
//!   from the bias;
//! - sums over the batch (loss, mean weight, bias gradients) and over a parameter (the clipping
//!   norm) use 16 interleaved accumulators (element i goes to lane i mod 16) folded pairwise
//!   (lane j + lane j+8, then +4, +2, +1); the candle learner sums them its own way, and its
//!   clipping norm sums each parameter left to right.
//!
//! The results do not depend on the CPU's vector width (AVX-512, AVX2 or none) or thread count.
//!
//! Layouts: activations are kept transposed (`[features, batch]`, padded to
//! [`gemm::COL_MULTIPLE`] samples) for the forward and input-gradient products, which vectorise
//! over samples, and row-major (`[batch, features]`, features padded) for the weight gradients,
//! which vectorise over input features. Weights stay in PyTorch's `[out, in]` layout in the
//! host `QMlp`, which Adam updates in place.

use pulp::Simd;

use crate::adam::Adam;
use crate::config::IsWeights;
use crate::gemm::{COL_MULTIPLE, Init, Product, product};
use crate::learner::{LossSettings, PriorityError, StepResult};
use crate::mlp_infer::QMlp;
use crate::params::{ParamRef, param_values_mut};
use crate::replay::Batch;

/// Interleaved accumulators of [`lane_sum`].
const LANES: usize = 16;

/// Reusable buffers of the host gradient step.
#[derive(Debug, Clone, Default)]
pub struct GradKernel {
    /// [in, hidden.., out]
    dims: Vec<usize>,
    /// `dims` rounded up to `COL_MULTIPLE`.
    pad: Vec<usize>,
    /// Batch size these buffers were made for, and it rounded up.
    n: usize,
    bp: usize,
    /// Input transposed, `[dims[0], bp]`.
    xt: Vec<f32>,
    /// Layer outputs transposed (after ReLU for hidden layers), `[dims[l + 1], bp]`.
    out_t: Vec<Vec<f32>>,
    /// Layer inputs row-major, `[bp, pad[l]]` (pad columns stay 0).
    act: Vec<Vec<f32>>,
    /// Loss gradient at layer l's pre-activation, transposed, `[dims[l + 1], bp]`.
    delta_t: Vec<Vec<f32>>,
    /// Weight-gradient scratch, `[dims[l + 1], pad[l]]` at most.
    dw: Vec<f32>,
    /// Gradients in sorted-name order.
    grads: Vec<Vec<f32>>,
}

fn round_up(x: usize) -> usize {
    x.div_ceil(COL_MULTIPLE) * COL_MULTIPLE
}

/// Sum with element i on lane i mod 16, lanes folded pairwise (j + 8, + 4, + 2, + 1).
#[inline(always)]
pub fn lane_sum(x: &[f32]) -> f32 {
    lane_sum_by(x, |v| v)
}

#[inline(always)]
fn lane_sum_by(x: &[f32], f: impl Fn(f32) -> f32) -> f32 {
    let mut acc = [0f32; LANES];
    let chunks = x.chunks_exact(LANES);
    let tail = chunks.remainder();
    for c in chunks {
        for j in 0..LANES {
            acc[j] += f(c[j]);
        }
    }
    for (j, &v) in tail.iter().enumerate() {
        acc[j] += f(v);
    }
    let mut w = LANES / 2;
    while w > 0 {
        for j in 0..w {
            acc[j] += acc[j + w];
        }
        w /= 2;
    }
    acc[0]
}

/// The TD loss from the errors `e = q - y` and the importance weights, and the factor `s_i` with
/// dL/dq_i = 2 e_i s_i. `Scalar`: mean(w) * mean(e^2) (the original's quirk), s_i = mean(w) / n;
/// `PerSample`: mean(w e^2), s_i = w_i / n.
pub(crate) fn td_loss_scale(e: &[f32], w: &[f32], mode: IsWeights) -> (f32, Vec<f32>) {
    let n = e.len();
    let nf = n as f32;
    match mode {
        IsWeights::Scalar => {
            let mean_w = lane_sum(w) / nf;
            let mse = lane_sum_by(e, |v| v * v) / nf;
            (mse * mean_w, vec![mean_w / nf; n])
        }
        IsWeights::PerSample => {
            let we: Vec<f32> = e.iter().zip(w).map(|(e, w)| e * e * w).collect();
            (lane_sum(&we) / nf, w.iter().map(|w| w / nf).collect())
        }
    }
}

impl GradKernel {
    /// Buffers for `dims` (allocated lazily for the batch size of the first step).
    pub fn new(dims: &[usize], params: &[ParamRef]) -> Self {
        GradKernel {
            dims: dims.to_vec(),
            pad: dims.iter().map(|&d| round_up(d)).collect(),
            grads: params
                .iter()
                .map(|p| vec![0.0; p.shape.iter().product()])
                .collect(),
            ..Default::default()
        }
    }

    fn ensure_batch(&mut self, n: usize) {
        if n == self.n && !self.xt.is_empty() {
            return;
        }
        let layers = self.dims.len() - 1;
        self.n = n;
        self.bp = round_up(n.max(1));
        let bp = self.bp;
        self.xt = vec![0.0; self.dims[0] * bp];
        self.out_t = (0..layers)
            .map(|l| vec![0.0; self.dims[l + 1] * bp])
            .collect();
        self.delta_t = self.out_t.clone();
        self.act = (0..layers).map(|l| vec![0.0; bp * self.pad[l]]).collect();
        let dw = (0..layers)
            .map(|l| self.dims[l + 1] * self.pad[l])
            .max()
            .unwrap_or(0);
        self.dw = vec![0.0; dw];
    }

    /// Forward of `obs` (`[n, dims[0]]` row-major) through `m`; outputs in `self.out_t`.
    #[inline(always)]
    fn forward<S: Simd>(&mut self, simd: S, m: &QMlp, obs: &[f32]) {
        let (n, bp, d0) = (self.n, self.bp, self.dims[0]);
        for i in 0..n {
            for (k, &v) in obs[i * d0..(i + 1) * d0].iter().enumerate() {
                self.xt[k * bp + i] = v;
            }
        }
        let layers = m.layers();
        for (l, layer) in layers.iter().enumerate() {
            let (before, rest) = self.out_t.split_at_mut(l);
            let input: &[f32] = if l == 0 { &self.xt } else { &before[l - 1] };
            let out = &mut rest[0];
            product(
                simd,
                Product {
                    rows: layer.out_dim,
                    inner: layer.in_dim,
                    n: bp,
                    a: &layer.weight,
                    a_rs: layer.in_dim,
                    a_cs: 1,
                    b: input,
                    ldb: bp,
                    c: out,
                    ldc: bp,
                    init: Init::RowBias(&layer.bias),
                },
            );
            if l + 1 < layers.len() {
                for v in out.iter_mut() {
                    *v = if *v > 0.0 { *v } else { 0.0 };
                }
            }
        }
    }

    /// One gradient step: updates `online` in place with `adam` (parameters `params` in sorted-name
    /// order); `target` gives the TD targets. Call inside [`crate::gemm::dispatch`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn step<S: Simd>(
        &mut self,
        simd: S,
        online: &mut QMlp,
        target: &QMlp,
        adam: &mut Adam,
        params: &[ParamRef],
        batch: &Batch,
        loss: LossSettings,
        priorities: Option<PriorityError>,
    ) -> StepResult {
        let n = batch.n;
        self.ensure_batch(n);
        let bp = self.bp;
        let layers = self.dims.len() - 1;
        let n_out = self.dims[layers];

        // TD target y = r + (1 - done) gamma max_a Q_target(s', a), as the candle learner
        self.forward(simd, target, &batch.next_obs);
        let gamma = loss.gamma as f32;
        let mut y = vec![0f32; n];
        {
            let q_t = &self.out_t[layers - 1];
            for i in 0..n {
                let mut best = q_t[i];
                for a in 1..n_out {
                    best = best.max(q_t[a * bp + i]);
                }
                let t = (1.0 - batch.dones[i]) * best;
                y[i] = batch.rewards[i] + (t * gamma + 0.0);
            }
        }

        self.forward(simd, online, &batch.obs);
        let q_all = &self.out_t[layers - 1];
        let q: Vec<f32> = (0..n)
            .map(|i| q_all[batch.actions[i] as usize * bp + i])
            .collect();
        let priority_errors = match priorities {
            None => Vec::new(),
            Some(PriorityError::QDiff) => (0..n)
                .map(|i| f64::from((q_all[i] - q_all[bp + i]).abs()))
                .collect(),
            Some(PriorityError::Td) => (0..n).map(|i| f64::from((q[i] - y[i]).abs())).collect(),
        };
        let e: Vec<f32> = q.iter().zip(&y).map(|(q, y)| q - y).collect();
        let (loss_value, scale) = td_loss_scale(&e, &batch.weights, loss.is_weights);
        let top = &mut self.delta_t[layers - 1];
        top.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            top[batch.actions[i] as usize * bp + i] = (2.0 * e[i]) * scale[i];
        }

        // row-major layer inputs for the weight gradients
        let d0 = self.dims[0];
        let p0 = self.pad[0];
        for i in 0..n {
            self.act[0][i * p0..i * p0 + d0].copy_from_slice(&batch.obs[i * d0..(i + 1) * d0]);
        }
        for l in 1..layers {
            let (d, p) = (self.dims[l], self.pad[l]);
            let src = &self.out_t[l - 1];
            let dst = &mut self.act[l];
            for j in 0..d {
                let row = &src[j * bp..j * bp + n];
                for (i, &v) in row.iter().enumerate() {
                    dst[i * p + j] = v;
                }
            }
        }

        // backward, last layer first
        let sorted = |layer: usize, bias: bool| {
            params
                .iter()
                .position(|p| p.layer == layer && p.bias == bias)
                .expect("every layer has a weight and a bias")
        };
        for l in (0..layers).rev() {
            let layer = &online.layers()[l];
            let (out_d, in_d, p) = (layer.out_dim, layer.in_dim, self.pad[l]);
            let (lower, upper) = self.delta_t.split_at_mut(l);
            let delta = &upper[0];
            product(
                simd,
                Product {
                    rows: out_d,
                    inner: n,
                    n: p,
                    a: delta,
                    a_rs: bp,
                    a_cs: 1,
                    b: &self.act[l],
                    ldb: p,
                    c: &mut self.dw,
                    ldc: p,
                    init: Init::Zero,
                },
            );
            let gw = &mut self.grads[sorted(l, false)];
            for o in 0..out_d {
                gw[o * in_d..(o + 1) * in_d].copy_from_slice(&self.dw[o * p..o * p + in_d]);
            }
            let gb = &mut self.grads[sorted(l, true)];
            for o in 0..out_d {
                gb[o] = lane_sum(&delta[o * bp..o * bp + n]);
            }
            if l > 0 {
                let below = &mut lower[l - 1];
                product(
                    simd,
                    Product {
                        rows: in_d,
                        inner: out_d,
                        n: bp,
                        a: &layer.weight,
                        a_rs: 1,
                        a_cs: in_d,
                        b: delta,
                        ldb: bp,
                        c: below,
                        ldc: bp,
                        init: Init::Zero,
                    },
                );
                // ReLU': the layer input (a ReLU output) is positive
                for (g, &h) in below.iter_mut().zip(&self.out_t[l - 1]) {
                    if h <= 0.0 {
                        *g = 0.0;
                    }
                }
            }
        }

        // torch.nn.utils.clip_grad_norm_: norm of the per-parameter norms
        let norms: Vec<f32> = self
            .grads
            .iter()
            .map(|g| lane_sum_by(g, |v| v * v).sqrt())
            .collect();
        let total = norms.iter().map(|x| x * x).sum::<f32>().sqrt();
        let coef = (loss.max_grad_norm as f32 / (total + 1e-6)).min(1.0);
        if coef < 1.0 {
            for g in self.grads.iter_mut() {
                for x in g.iter_mut() {
                    *x *= coef;
                }
            }
        }
        adam.tick();
        for (k, p) in params.iter().enumerate() {
            adam.update(k, param_values_mut(online, p), &self.grads[k]);
        }
        StepResult {
            loss: loss_value,
            priority_errors,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_sum_order_is_the_documented_one() {
        let x: Vec<f32> = (0..37).map(|i| 1.0 + i as f32 * 1e-3).collect();
        let mut acc = [0f32; 16];
        for (i, v) in x.iter().enumerate() {
            acc[i % 16] += v;
        }
        for w in [8, 4, 2, 1] {
            for j in 0..w {
                acc[j] += acc[j + w];
            }
        }
        assert_eq!(lane_sum(&x).to_bits(), acc[0].to_bits());
        assert_eq!(lane_sum(&[]), 0.0);
        assert_eq!(lane_sum(&[2.5]), 2.5);
    }
}
