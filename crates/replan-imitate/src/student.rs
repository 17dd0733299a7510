//! The student: a ReLU MLP of the DQN's shape fitted by weighted cross-entropy with Adam, on
//! standardised inputs; written as a DQN model with the standardisation folded into its first
//! layer, so it loads wherever a DQN model does and decides on raw observations.
//!
//! Every product is an element-wise `y += a * x` over contiguous rows in a fixed order (no
//! reductions split across lanes), run inside pulp's dispatch so it vectorises on AVX2 and
//! AVX-512 alike with the same bits; the softmax is in f64 through `libm`. Results depend on the
//! seed and the data only.

use replan_dqn::{Adam, Dense, QMlp, pytorch_default_init};

/// Per-column standardisation of the student's input.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardise {
    pub mean: Vec<f32>,
    /// 1 / std, and 1 where a column is constant.
    pub inv_std: Vec<f32>,
}

impl Standardise {
    /// The mean and spread of `rows` (each `dim` long), accumulated in f64 in row order.
    pub fn fit(rows: &[f32], dim: usize) -> Standardise {
        let n = (rows.len() / dim.max(1)).max(1) as f64;
        let mut sum = vec![0f64; dim];
        let mut sq = vec![0f64; dim];
        for r in rows.chunks_exact(dim) {
            for (j, &x) in r.iter().enumerate() {
                sum[j] += f64::from(x);
                sq[j] += f64::from(x) * f64::from(x);
            }
        }
        let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
        let inv_std = sq
            .iter()
            .zip(&mean)
            .map(|(s, m)| {
                let var = (s / n - m * m).max(0.0);
                if var > 1e-12 {
                    (1.0 / var.sqrt()) as f32
                } else {
                    1.0
                }
            })
            .collect();
        Standardise {
            mean: mean.iter().map(|&m| m as f32).collect(),
            inv_std,
        }
    }

    /// `(x - mean) / std` in place.
    pub fn apply(&self, x: &mut [f32]) {
        for (r, v) in x.iter_mut().enumerate() {
            let j = r % self.mean.len();
            *v = (*v - self.mean[j]) * self.inv_std[j];
        }
    }
}

/// A labelled, weighted batch (inputs raw; the student standardises them).
pub struct Batch<'a> {
    pub inputs: &'a [f32],
    pub labels: &'a [u8],
    pub weights: &'a [f32],
}

/// The student's parameters and its optimiser.
#[derive(Debug, Clone)]
pub struct Student {
    layers: Vec<Dense>,
    pub standardise: Standardise,
    adam: Adam,
}

/// Buffers of one gradient step.
#[derive(Default)]
struct Scratch {
    /// Layer inputs (standardised input first), `[n, width]` row-major.
    acts: Vec<Vec<f32>>,
    /// Transposed weights `[in, out]`.
    wt: Vec<Vec<f32>>,
}

#[inline(always)]
fn axpy(y: &mut [f32], a: f32, x: &[f32]) {
    for (y, &x) in y.iter_mut().zip(x) {
        *y += a * x;
    }
}

/// `out[b, :] = bias + sum_i x[b, i] * wt[i, :]` for every row b.
#[inline(always)]
fn forward_layer(x: &[f32], din: usize, wt: &[f32], bias: &[f32], out: &mut [f32], relu: bool) {
    let dout = bias.len();
    for (xr, yr) in x.chunks_exact(din).zip(out.chunks_exact_mut(dout)) {
        yr.copy_from_slice(bias);
        for (i, &xi) in xr.iter().enumerate() {
            if xi != 0.0 {
                axpy(yr, xi, &wt[i * dout..(i + 1) * dout]);
            }
        }
        if relu {
            for v in yr.iter_mut() {
                *v = v.max(0.0);
            }
        }
    }
}

/// The weighted cross-entropy of `logits` (`[n, 2]`), the count of correct argmax decisions,
/// and the gradient at the logits (`None` when the batch weighs nothing).
#[inline(always)]
fn loss_and_gradient(logits: &[f32], batch: &Batch<'_>) -> (f64, usize, Option<Vec<f32>>) {
    let n = batch.labels.len();
    let total_w: f64 = batch.weights.iter().map(|&w| f64::from(w)).sum();
    let mut correct = 0;
    let mut loss = 0f64;
    let mut d = vec![0f32; n * 2];
    for b in 0..n {
        let (z0, z1) = (logits[2 * b], logits[2 * b + 1]);
        let p1 = p_replan(z0, z1);
        let y = usize::from(batch.labels[b] == 1);
        correct += usize::from(usize::from(z1 > z0) == y);
        if total_w <= 0.0 {
            continue;
        }
        // Weights come normalised to a mean of 1 over the data, so a batch weighs as much
        // as its decisions matter, not as much as any other batch.
        let w = f64::from(batch.weights[b]) / n as f64;
        let py = if y == 1 { p1 } else { 1.0 - p1 };
        loss -= w * py.max(1e-300).ln();
        let g1 = (p1 - y as f64) * w;
        d[2 * b] = (-g1) as f32;
        d[2 * b + 1] = g1 as f32;
    }
    (loss, correct, (total_w > 0.0).then_some(d))
}

/// The softmax probability of class 1 from two logits, in f64.
fn p_replan(z0: f32, z1: f32) -> f64 {
    1.0 / (1.0 + libm::exp(f64::from(z0) - f64::from(z1)))
}

impl Student {
    /// PyTorch's default initialisation for `dims` (input first), seeded by `seed`.
    pub fn new(dims: &[usize], standardise: Standardise, learning_rate: f64, seed: u64) -> Self {
        let init = pytorch_default_init(dims, seed);
        let layers = init.layers().to_vec();
        let adam = Self::fresh_adam(&layers, learning_rate);
        Student {
            layers,
            standardise,
            adam,
        }
    }

    /// A student from stored layers (a resumed run).
    pub fn from_layers(layers: Vec<Dense>, standardise: Standardise, learning_rate: f64) -> Self {
        let adam = Self::fresh_adam(&layers, learning_rate);
        Student {
            layers,
            standardise,
            adam,
        }
    }

    fn fresh_adam(layers: &[Dense], lr: f64) -> Adam {
        let sizes: Vec<usize> = layers
            .iter()
            .flat_map(|l| [l.weight.len(), l.bias.len()])
            .collect();
        Adam::new(lr, 0.9, 0.999, 1e-8, &sizes)
    }

    /// Forgets the optimiser's moments (each DAgger iteration starts Adam afresh).
    pub fn reset_optimizer(&mut self) {
        self.adam = Self::fresh_adam(&self.layers, self.adam.lr);
    }

    /// The raw layers (inputs standardised).
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }

    /// Puts back layers taken from [`Student::layers`] (the best epoch's).
    ///
    /// # Panics
    /// When their shapes differ from the student's.
    pub fn restore(&mut self, layers: Vec<Dense>) {
        assert!(
            layers.len() == self.layers.len()
                && layers
                    .iter()
                    .zip(&self.layers)
                    .all(|(a, b)| a.in_dim == b.in_dim && a.out_dim == b.out_dim),
            "restored layers of another shape"
        );
        self.layers = layers;
    }

    /// Input width.
    pub fn in_dim(&self) -> usize {
        self.layers[0].in_dim
    }

    /// The network on raw inputs: the standardisation folded into the first layer,
    /// `W' = W diag(1/std)`, `b' = b - W' mean`.
    pub fn folded(&self) -> QMlp {
        let mut layers = self.layers.clone();
        let first = &mut layers[0];
        let s = &self.standardise;
        for o in 0..first.out_dim {
            let row = &mut first.weight[o * first.in_dim..(o + 1) * first.in_dim];
            let mut shift = 0f64;
            for (i, w) in row.iter_mut().enumerate() {
                *w *= s.inv_std[i];
                shift += f64::from(*w) * f64::from(s.mean[i]);
            }
            first.bias[o] -= shift as f32;
        }
        QMlp::new(layers).expect("the layers chain by construction")
    }

    /// One Adam step on the weighted cross-entropy of `batch`, `sum_b w_b CE_b / n` (the
    /// weights normalised to a mean of 1 over the data); returns that loss and the batch's
    /// count of correct argmax decisions. A batch of zero total weight is skipped.
    pub fn step(&mut self, batch: &Batch<'_>) -> (f64, usize) {
        let arch = pulp::Arch::new();
        arch.dispatch(|| self.step_inner(batch))
    }

    /// The weighted loss and correct count of `batch` without a step (held-out data).
    pub fn loss(&self, batch: &Batch<'_>) -> (f64, usize) {
        let arch = pulp::Arch::new();
        arch.dispatch(|| {
            let s = self.forward(batch.inputs, batch.labels.len());
            let (loss, correct, _) = loss_and_gradient(s.acts.last().expect("logits"), batch);
            (loss, correct)
        })
    }

    /// Every layer's input and the logits of `n` raw inputs.
    #[inline(always)]
    fn forward(&self, inputs: &[f32], n: usize) -> Scratch {
        let mut s = Scratch::default();
        let mut x0 = inputs.to_vec();
        self.standardise.apply(&mut x0);
        s.acts.push(x0);
        for l in &self.layers {
            let mut t = vec![0f32; l.weight.len()];
            for o in 0..l.out_dim {
                for i in 0..l.in_dim {
                    t[i * l.out_dim + o] = l.weight[o * l.in_dim + i];
                }
            }
            s.wt.push(t);
        }
        let last = self.layers.len() - 1;
        for (k, l) in self.layers.iter().enumerate() {
            let mut out = vec![0f32; n * l.out_dim];
            forward_layer(&s.acts[k], l.in_dim, &s.wt[k], &l.bias, &mut out, k < last);
            s.acts.push(out);
        }
        s
    }

    #[inline(always)]
    fn step_inner(&mut self, batch: &Batch<'_>) -> (f64, usize) {
        let n = batch.labels.len();
        let s = self.forward(batch.inputs, n);
        let (loss, correct, d) = loss_and_gradient(s.acts.last().expect("logits"), batch);
        let Some(d) = d else {
            return (loss, correct);
        };
        // Backward, last layer first.
        let mut grads: Vec<Vec<f32>> = Vec::with_capacity(2 * self.layers.len());
        let mut delta = d;
        let mut layer_grads: Vec<(Vec<f32>, Vec<f32>)> = Vec::new();
        for k in (0..self.layers.len()).rev() {
            let l = &self.layers[k];
            let (din, dout) = (l.in_dim, l.out_dim);
            let mut gw = vec![0f32; din * dout];
            let mut gb = vec![0f32; dout];
            let x = &s.acts[k];
            for b in 0..n {
                let dr = &delta[b * dout..(b + 1) * dout];
                axpy(&mut gb, 1.0, dr);
                let xr = &x[b * din..(b + 1) * din];
                for (o, &g) in dr.iter().enumerate() {
                    if g != 0.0 {
                        axpy(&mut gw[o * din..(o + 1) * din], g, xr);
                    }
                }
            }
            if k > 0 {
                let mut prev = vec![0f32; n * din];
                for b in 0..n {
                    let pr = &mut prev[b * din..(b + 1) * din];
                    for (o, &g) in delta[b * dout..(b + 1) * dout].iter().enumerate() {
                        if g != 0.0 {
                            axpy(pr, g, &l.weight[o * din..(o + 1) * din]);
                        }
                    }
                    // ReLU': the layer input is the previous layer's post-ReLU output.
                    for (g, &a) in pr.iter_mut().zip(&x[b * din..(b + 1) * din]) {
                        if a <= 0.0 {
                            *g = 0.0;
                        }
                    }
                }
                delta = prev;
            }
            layer_grads.push((gw, gb));
        }
        layer_grads.reverse();
        for (gw, gb) in layer_grads {
            grads.push(gw);
            grads.push(gb);
        }
        let mut params: Vec<&mut [f32]> = self
            .layers
            .iter_mut()
            .flat_map(|l| [l.weight.as_mut_slice(), l.bias.as_mut_slice()])
            .collect();
        self.adam.step(&mut params, &grads);
        (loss, correct)
    }

    /// The argmax decisions (1 = replan) of raw `inputs`, `in_dim` values each.
    pub fn predict(&self, inputs: &[f32]) -> Vec<u8> {
        let net = self.folded();
        inputs
            .chunks_exact(self.in_dim())
            .map(|x| net.act(x) as u8)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A separable rule of two inputs is learnt, and the folded net decides as the student.
    #[test]
    fn learns_a_threshold_rule_and_folding_keeps_decisions() {
        let dim = 4;
        let mut rng = nav_world::rng::stream_rng(7, 0);
        let n = 2048;
        let mut xs = Vec::with_capacity(n * dim);
        let mut ys = Vec::with_capacity(n);
        for _ in 0..n {
            let r: Vec<f32> = (0..dim)
                .map(|j| (nav_world::rng::uniform01(&mut rng) as f32) * (j as f32 + 1.0) + 3.0)
                .collect();
            ys.push(u8::from(r[1] - 3.0 > 2.0 * (r[2] - 3.0) - 1.0));
            xs.extend(r);
        }
        let st = Standardise::fit(&xs, dim);
        let mut s = Student::new(&[dim, 16, 2], st, 1e-2, 3);
        let w = vec![1f32; 64];
        for _ in 0..40 {
            for c in 0..n / 64 {
                s.step(&Batch {
                    inputs: &xs[c * 64 * dim..(c + 1) * 64 * dim],
                    labels: &ys[c * 64..(c + 1) * 64],
                    weights: &w,
                });
            }
        }
        let pred = s.predict(&xs);
        let acc = pred.iter().zip(&ys).filter(|(a, b)| a == b).count() as f64 / n as f64;
        assert!(acc > 0.97, "accuracy {acc}");
        // The folded network on raw inputs equals the raw network on standardised ones.
        let raw = QMlp::new(s.layers().to_vec()).unwrap();
        let folded = s.folded();
        for x in xs.chunks_exact(dim).take(200) {
            let mut z = x.to_vec();
            s.standardise.apply(&mut z);
            let (a, b) = (raw.q_values(&z), folded.q_values(x));
            assert!((a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4);
        }
    }

    #[test]
    fn zero_weight_batches_do_not_move_the_student() {
        let st = Standardise {
            mean: vec![0.0; 2],
            inv_std: vec![1.0; 2],
        };
        let mut s = Student::new(&[2, 4, 2], st, 1e-2, 1);
        let before = s.layers().to_vec();
        s.step(&Batch {
            inputs: &[1.0, 2.0],
            labels: &[1],
            weights: &[0.0],
        });
        assert_eq!(s.layers(), &before[..]);
    }
}
