//! `QMlp`: a plain-Rust f32 MLP (Linear, ReLU, ..., Linear) used for every decision.
//!
//! candle pays thread and allocation overhead that dominates a single 62x128x128x2 forward
//! (docs/design.md §5); this loop does one observation in a few microseconds and is also the host
//! mirror of the trained parameters.

/// One linear layer; `weight` is row-major `[out_dim, in_dim]` (PyTorch's layout).
#[derive(Debug, Clone, PartialEq)]
pub struct Dense {
    pub out_dim: usize,
    pub in_dim: usize,
    pub weight: Vec<f32>,
    pub bias: Vec<f32>,
}

/// A ReLU MLP: ReLU after every layer except the last.
#[derive(Debug, Clone, PartialEq)]
pub struct QMlp {
    layers: Vec<Dense>,
}

/// Hidden widths up to this use stack buffers (no allocation per decision).
const STACK_WIDTH: usize = 256;

impl QMlp {
    /// Builds the network, checking that the layer shapes chain. Returns a description of the
    /// first inconsistency on error.
    pub fn new(layers: Vec<Dense>) -> Result<Self, String> {
        if layers.is_empty() {
            return Err("no layers".into());
        }
        for (k, l) in layers.iter().enumerate() {
            if l.weight.len() != l.out_dim * l.in_dim || l.bias.len() != l.out_dim {
                return Err(format!(
                    "layer {k}: buffer sizes do not match [{}, {}]",
                    l.out_dim, l.in_dim
                ));
            }
            if k > 0 && layers[k - 1].out_dim != l.in_dim {
                return Err(format!(
                    "layer {k}: input {} does not match previous output {}",
                    l.in_dim,
                    layers[k - 1].out_dim
                ));
            }
        }
        Ok(QMlp { layers })
    }

    /// Input dimension (62 for the replanning POMDP).
    pub fn in_dim(&self) -> usize {
        self.layers[0].in_dim
    }

    /// Number of outputs (actions).
    pub fn out_dim(&self) -> usize {
        self.layers[self.layers.len() - 1].out_dim
    }

    /// The layers, input first.
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }

    pub(crate) fn layers_mut(&mut self) -> &mut [Dense] {
        &mut self.layers
    }

    fn max_width(&self) -> usize {
        self.layers.iter().map(|l| l.out_dim).max().unwrap_or(0)
    }

    /// Q-values of one observation into `out` (length `out_dim`). `x` must have `in_dim` values.
    pub fn q_values_into(&self, x: &[f32], out: &mut [f32]) {
        assert_eq!(x.len(), self.in_dim(), "QMlp input length");
        assert_eq!(out.len(), self.out_dim(), "QMlp output length");
        if self.max_width() <= STACK_WIDTH {
            let mut a = [0f32; STACK_WIDTH];
            let mut b = [0f32; STACK_WIDTH];
            self.forward(x, &mut a, &mut b, out);
        } else {
            let w = self.max_width();
            self.forward(x, &mut vec![0.0; w], &mut vec![0.0; w], out);
        }
    }

    fn forward<'a>(&self, x: &[f32], mut a: &'a mut [f32], mut b: &'a mut [f32], out: &mut [f32]) {
        let n = self.layers.len();
        let mut cur_len = x.len();
        a[..cur_len].copy_from_slice(x);
        for (k, l) in self.layers.iter().enumerate() {
            let last = k + 1 == n;
            let input = &a[..cur_len];
            for (o, (row, &bias)) in l.weight.chunks_exact(l.in_dim).zip(&l.bias).enumerate() {
                let v = dot(row, input) + bias;
                if last {
                    out[o] = v;
                } else {
                    b[o] = if v > 0.0 { v } else { 0.0 };
                }
            }
            cur_len = l.out_dim;
            std::mem::swap(&mut a, &mut b);
        }
    }

    /// Q-values of one observation.
    pub fn q_values(&self, x: &[f32]) -> Vec<f32> {
        let mut out = vec![0.0; self.out_dim()];
        self.q_values_into(x, &mut out);
        out
    }

    /// Greedy action: the argmax, ties (and NaN) to the lowest index like `torch.argmax`.
    pub fn act(&self, x: &[f32]) -> usize {
        if self.out_dim() == 2 {
            let mut q = [0f32; 2];
            self.q_values_into(x, &mut q);
            return usize::from(q[1] > q[0]);
        }
        argmax(&self.q_values(x))
    }
}

/// Index of the first maximum (NaN never wins).
pub(crate) fn argmax(q: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in q.iter().enumerate().skip(1) {
        if v > q[best] {
            best = i;
        }
    }
    best
}

/// Dot product with 8 independent accumulators, so the compiler vectorises it.
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0f32; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0f32;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_forward_and_ties() {
        // 2 -> 2 (ReLU) -> 2
        let l0 = Dense {
            out_dim: 2,
            in_dim: 2,
            weight: vec![1.0, -1.0, 0.5, 0.5],
            bias: vec![0.0, -10.0],
        };
        let l1 = Dense {
            out_dim: 2,
            in_dim: 2,
            weight: vec![2.0, 1.0, 1.0, 1.0],
            bias: vec![0.0, 1.0],
        };
        let m = QMlp::new(vec![l0, l1]).unwrap();
        // h = relu([3-1, 2-10]) = [2, 0]; q = [4, 3]
        assert_eq!(m.q_values(&[3.0, 1.0]), vec![4.0, 3.0]);
        assert_eq!(m.act(&[3.0, 1.0]), 0);
        // h = relu([-1, ..]) = [0, 0] -> q = [0, 1]
        assert_eq!(m.act(&[0.0, 1.0]), 1);
        assert_eq!(argmax(&[1.0, 1.0]), 0);
        assert_eq!(argmax(&[f32::NAN, 1.0]), 0);
    }

    #[test]
    fn shape_mismatch_is_reported() {
        let l0 = Dense {
            out_dim: 3,
            in_dim: 2,
            weight: vec![0.0; 6],
            bias: vec![0.0; 3],
        };
        let l1 = Dense {
            out_dim: 2,
            in_dim: 4,
            weight: vec![0.0; 8],
            bias: vec![0.0; 2],
        };
        assert!(QMlp::new(vec![l0, l1]).unwrap_err().contains("layer 1"));
    }
}
