//! One DQN gradient step on the host (f32, no candle, no allocation once the batch size is
//! known): target forward, online forward, TD loss, backward, clipping and Adam, in one
//! SIMD-enabled pass. Every float operation is the one candle's autograd performs, in the same
//! order (`learner_candle.rs`; products in [`crate::gemm`], `sum_all` in
//! [`crate::gemm::candle_sum`]), so both learners give the same bits:
//! - forward: `pre = round(A W^T) + b`, `h = max(pre, 0)`; target `y = r + (nd * max_a Q') * gamma`
//!   (Double DQN: `Q'` at the online network's first greedy action on s', candle's `argmax`;
//!   per-sample discounts `g_i` of an n-step batch: `((nd * Q') * g_i) * 1 + 0`);
//! - loss (`IsWeights::Scalar`): `mean(w) * (sum(e^2) * (1/n))`; gradient at Q(s, a)
//!   `2 (e * (mean(w) * (1/n)))`; (`PerSample`): `sum(e^2 w) * (1/n)`, `2 (e * ((1/n) w))`;
//! - backward: bias gradients summed over the batch left to right from 0, weight gradients
//!   `delta^T h` and input gradients `delta W` as products, ReLU' = 1 where `pre >= 0`;
//! - clipping and Adam: the same functions as the candle learner ([`crate::adam`]).
//!
//! Layouts: activations and deltas are kept transposed (`[features, batch]`, batch padded to
//! [`COL_MULTIPLE`]) for the forward and input-gradient products, which vectorise over samples,
//! and layer inputs also row-major (`[batch, features]`, features padded) for the weight
//! gradients, which vectorise over input features.

use pulp::Simd;

use crate::adam::{Adam, clip_grad_norm};
use crate::config::IsWeights;
use crate::gemm::{COL_MULTIPLE, MAX_INNER, Product, Sum, candle_sum, product};
use crate::loss::{LossConfig, PriorityError, StepResult};
use crate::mlp_infer::QMlp;
use crate::params::{ParamRef, param_values_mut};
use crate::replay::Batch;

/// Reusable buffers of the host gradient step.
#[derive(Debug, Clone, Default)]
pub(crate) struct GradKernel {
    /// [in, hidden.., out]
    dims: Vec<usize>,
    /// `dims` rounded up to `COL_MULTIPLE`.
    pad: Vec<usize>,
    /// Batch size the buffers are made for, and it rounded up.
    n: usize,
    bp: usize,
    /// Network input transposed, `[dims[0], bp]`.
    xt: Vec<f32>,
    /// Pre-activations of layer l transposed, `[dims[l + 1], bp]`.
    pre: Vec<Vec<f32>>,
    /// ReLU outputs of hidden layer l transposed, `[dims[l + 1], bp]`.
    act: Vec<Vec<f32>>,
    /// Layer l's input row-major, `[bp, pad[l]]` (pad columns stay 0).
    rows: Vec<Vec<f32>>,
    /// Loss gradient at layer l's pre-activation transposed, `[dims[l + 1], bp]`.
    delta: Vec<Vec<f32>>,
    /// Input-gradient scratch, `[max hidden, bp]`.
    dh: Vec<f32>,
    /// Weight-gradient scratch, `[dims[l + 1], pad[l]]` at most.
    dw: Vec<f32>,
    /// Double DQN: the online network's greedy action on s' per sample.
    greedy: Vec<u32>,
    /// Per-sample scratch: Q(s, a), TD targets, errors, squared errors.
    q: Vec<f32>,
    y: Vec<f32>,
    e: Vec<f32>,
    sq: Vec<f32>,
    /// Gradients in sorted-name order.
    grads: Vec<Vec<f32>>,
    /// Index in `grads` of layer l's (weight, bias).
    slot: Vec<(usize, usize)>,
}

fn round_up(x: usize) -> usize {
    x.div_ceil(COL_MULTIPLE) * COL_MULTIPLE
}

/// `dst[c * ldd + r] = src[r * lds + c]` for r < rows, c < cols, in 16 x 16 blocks (a plain
/// column walk has a 512-byte stride at batch 128, which the L1 cache's sets cannot hold).
fn transpose(src: &[f32], lds: usize, dst: &mut [f32], ldd: usize, rows: usize, cols: usize) {
    const B: usize = 16;
    for r0 in (0..rows).step_by(B) {
        for c0 in (0..cols).step_by(B) {
            for r in r0..(r0 + B).min(rows) {
                let row = &src[r * lds + c0..r * lds + (c0 + B).min(cols)];
                for (k, &v) in row.iter().enumerate() {
                    dst[(c0 + k) * ldd + r] = v;
                }
            }
        }
    }
}

/// `out[o] = sum_i x[o * ld + i]` for i < n, left to right from 0 (candle's sum over the batch
/// dimension), 16 rows at a time so that 16 independent sums are in flight.
fn row_sums(x: &[f32], ld: usize, n: usize, out: &mut [f32]) {
    let mut o0 = 0;
    while o0 + 16 <= out.len() {
        let rows: [&[f32]; 16] = core::array::from_fn(|j| &x[(o0 + j) * ld..(o0 + j) * ld + n]);
        let mut acc = [0f32; 16];
        for i in 0..n {
            for j in 0..16 {
                acc[j] += rows[j][i];
            }
        }
        out[o0..o0 + 16].copy_from_slice(&acc);
        o0 += 16;
    }
    for (o, v) in out.iter_mut().enumerate().skip(o0) {
        *v = x[o * ld..o * ld + n].iter().fold(0.0, |a, &b| a + b);
    }
}

impl GradKernel {
    /// Whether this kernel reproduces candle for these layer sizes and batch size: it models
    /// gemm's packed, gevv and horizontal kernels, not its gemv (a dimension of 1) nor its depth
    /// blocking (an inner size above 512).
    pub(crate) fn supports(dims: &[usize], n: usize) -> bool {
        dims.len() >= 2
            && dims
                .iter()
                .chain([&n])
                .all(|&d| (2..=MAX_INNER).contains(&d))
    }

    /// Buffers for `dims` and the parameters in sorted-name order (allocated at the first step).
    pub(crate) fn new(dims: &[usize], params: &[ParamRef]) -> Self {
        let layers = dims.len() - 1;
        let find = |l: usize, bias: bool| {
            params
                .iter()
                .position(|p| p.layer == l && p.bias == bias)
                .expect("every layer has a weight and a bias")
        };
        GradKernel {
            dims: dims.to_vec(),
            pad: dims.iter().map(|&d| round_up(d)).collect(),
            grads: params
                .iter()
                .map(|p| vec![0.0; p.shape.iter().product()])
                .collect(),
            slot: (0..layers)
                .map(|l| (find(l, false), find(l, true)))
                .collect(),
            ..Default::default()
        }
    }

    fn ensure_batch(&mut self, n: usize) {
        if n == self.n && !self.xt.is_empty() {
            return;
        }
        let layers = self.dims.len() - 1;
        let bp = round_up(n);
        self.n = n;
        self.bp = bp;
        self.xt = vec![0.0; self.dims[0] * bp];
        self.pre = (0..layers)
            .map(|l| vec![0.0; self.dims[l + 1] * bp])
            .collect();
        self.act = self.pre[..layers - 1].to_vec();
        self.delta = self.pre.clone();
        self.rows = (0..layers).map(|l| vec![0.0; bp * self.pad[l]]).collect();
        let widest = self.dims[1..].iter().copied().max().unwrap_or(0);
        self.dh = vec![0.0; widest * bp];
        let dw = (0..layers)
            .map(|l| self.dims[l + 1] * self.pad[l])
            .max()
            .unwrap_or(0);
        self.dw = vec![0.0; dw];
        for v in [&mut self.q, &mut self.y, &mut self.e, &mut self.sq] {
            *v = vec![0.0; n];
        }
        self.greedy = vec![0; n];
    }

    /// Forward of `obs` (`[n, dims[0]]` row-major) through `m`: `pre` and `act` of every layer.
    #[inline(always)]
    fn forward<S: Simd>(&mut self, simd: S, m: &QMlp, obs: &[f32]) {
        let (n, bp, d0) = (self.n, self.bp, self.dims[0]);
        transpose(obs, d0, &mut self.xt, bp, n, d0);
        let layers = m.layers();
        for (l, layer) in layers.iter().enumerate() {
            let input: &[f32] = if l == 0 { &self.xt } else { &self.act[l - 1] };
            // candle (gemm) takes its dot-product kernel when the product has <= 256 elements
            let sum = if n * layer.out_dim <= 256 {
                Sum::Lanes8
            } else {
                Sum::Chain
            };
            product(
                simd,
                Product {
                    rows: layer.out_dim,
                    inner: layer.in_dim,
                    cols: bp,
                    a: &layer.weight,
                    a_rs: layer.in_dim,
                    a_cs: 1,
                    b: input,
                    ldb: bp,
                    c: &mut self.pre[l],
                    ldc: bp,
                    bias: Some(&layer.bias),
                    sum,
                },
            );
            if l + 1 < layers.len() {
                for (h, &p) in self.act[l].iter_mut().zip(&self.pre[l]) {
                    *h = p.max(0.0);
                }
            }
        }
    }

    /// One gradient step: updates `online` in place with `adam` (parameters `params` in
    /// sorted-name order); `target` gives the TD targets. The batch must have been checked
    /// against the network and [`GradKernel::supports`] must hold. Call inside
    /// [`crate::gemm::dispatch`].
    #[inline(always)]
    pub(crate) fn step<S: Simd>(
        &mut self,
        simd: S,
        online: &mut QMlp,
        target: &QMlp,
        adam: &mut Adam,
        params: &[ParamRef],
        batch: &Batch,
        loss: LossConfig,
        priorities: Option<PriorityError>,
    ) -> StepResult {
        let n = batch.n;
        self.ensure_batch(n);
        let bp = self.bp;
        let layers = self.dims.len() - 1;
        let n_out = self.dims[layers];

        if loss.double_q {
            // the online network's greedy action on s': candle's argmax keeps the first of equal
            // maxima (it replaces only on `best < v`)
            self.forward(simd, online, &batch.next_obs);
            let qo = &self.pre[layers - 1];
            for i in 0..n {
                let (mut best, mut arg) = (qo[i], 0);
                for a in 1..n_out {
                    let v = qo[a * bp + i];
                    if best < v {
                        (best, arg) = (v, a as u32);
                    }
                }
                self.greedy[i] = arg;
            }
        }
        // y = r + (1 - done) gamma max_a Q_target(s', a), or at the greedy action (Double DQN)
        self.forward(simd, target, &batch.next_obs);
        let gamma = loss.gamma as f32;
        {
            let qt = &self.pre[layers - 1];
            for i in 0..n {
                let best = if loss.double_q {
                    qt[self.greedy[i] as usize * bp + i]
                } else {
                    let mut best = qt[i];
                    for a in 1..n_out {
                        best = best.max(qt[a * bp + i]);
                    }
                    best
                };
                let not_done = 1.0 - batch.dones[i];
                self.y[i] = if batch.discounts.is_empty() {
                    batch.rewards[i] + ((not_done * best) * gamma + 0.0)
                } else {
                    batch.rewards[i] + (((not_done * best) * batch.discounts[i]) * 1.0 + 0.0)
                };
            }
        }

        self.forward(simd, online, &batch.obs);
        let q_all = &self.pre[layers - 1];
        for i in 0..n {
            self.q[i] = q_all[batch.actions[i] as usize * bp + i];
            self.e[i] = self.q[i] - self.y[i];
            self.sq[i] = self.e[i] * self.e[i];
        }
        let priority_errors = match priorities {
            None => Vec::new(),
            Some(PriorityError::QDiff) => (0..n)
                .map(|i| f64::from((q_all[i] - q_all[bp + i]).abs()))
                .collect(),
            Some(PriorityError::Td) => (0..n)
                .map(|i| f64::from((self.q[i] - self.y[i]).abs()))
                .collect(),
        };

        // loss and dL/dQ(s_i, a_i), as candle's mean_all / affine / sqr and their backward
        let inv_n = (1.0 / n as f64) as f32;
        let top = &mut self.delta[layers - 1];
        top.fill(0.0);
        let loss_value = match loss.is_weights {
            IsWeights::Scalar => {
                let mean_w = candle_sum(&batch.weights) * inv_n + 0.0;
                let mse = candle_sum(&self.sq) * inv_n + 0.0;
                let g = mean_w * inv_n + 0.0;
                for i in 0..n {
                    top[batch.actions[i] as usize * bp + i] = (self.e[i] * g) * 2.0 + 0.0;
                }
                mse * mean_w + 0.0
            }
            IsWeights::PerSample => {
                for (s, w) in self.sq.iter_mut().zip(&batch.weights) {
                    *s *= w;
                }
                for i in 0..n {
                    let g = inv_n * batch.weights[i];
                    top[batch.actions[i] as usize * bp + i] = (self.e[i] * g) * 2.0 + 0.0;
                }
                candle_sum(&self.sq) * inv_n + 0.0
            }
        };

        // row-major layer inputs for the weight gradients
        let (d0, p0) = (self.dims[0], self.pad[0]);
        for (i, row) in batch.obs.chunks_exact(d0).take(n).enumerate() {
            self.rows[0][i * p0..i * p0 + d0].copy_from_slice(row);
        }
        for l in 1..layers {
            let (d, p) = (self.dims[l], self.pad[l]);
            transpose(&self.act[l - 1], bp, &mut self.rows[l], p, d, n);
        }

        for l in (0..layers).rev() {
            let layer = &online.layers()[l];
            let (out_d, in_d, p) = (layer.out_dim, layer.in_dim, self.pad[l]);
            let (wk, bk) = self.slot[l];
            let delta = &self.delta[l];
            // bias: candle's sum over dim 0
            row_sums(delta, bp, n, &mut self.grads[bk]);
            // weight: dW[o, k] = sum_i delta[o, i] x[i, k]
            product(
                simd,
                Product {
                    rows: out_d,
                    inner: n,
                    cols: p,
                    a: delta,
                    a_rs: bp,
                    a_cs: 1,
                    b: &self.rows[l],
                    ldb: p,
                    c: &mut self.dw,
                    ldc: p,
                    bias: None,
                    sum: Sum::Chain,
                },
            );
            let gw = &mut self.grads[wk];
            for o in 0..out_d {
                gw[o * in_d..(o + 1) * in_d].copy_from_slice(&self.dw[o * p..o * p + in_d]);
            }
            if l > 0 {
                // input: dh[k, i] = sum_o W[o, k] delta[o, i], then ReLU' of the layer below
                product(
                    simd,
                    Product {
                        rows: in_d,
                        inner: out_d,
                        cols: bp,
                        a: &layer.weight,
                        a_rs: 1,
                        a_cs: in_d,
                        b: delta,
                        ldb: bp,
                        c: &mut self.dh,
                        ldc: bp,
                        bias: None,
                        sum: Sum::Chain,
                    },
                );
                let below = &mut self.delta[l - 1];
                for ((g, &d), &pre) in below.iter_mut().zip(&self.dh).zip(&self.pre[l - 1]) {
                    let mask = if pre >= 0.0 { 1.0 } else { 0.0 };
                    *g = 0.0 + d * mask;
                }
            }
        }

        clip_grad_norm(&mut self.grads, loss.max_grad_norm);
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
