//! Adam (PyTorch semantics, no weight decay) and global gradient-norm clipping, on host f32.
//!
//! Our own optimiser because candle's AdamW keeps its moments private, and a resumable run must
//! save and restore them. Update per parameter (torch.optim.Adam, non-foreach):
//! m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2; step_size = lr / (1 - b1^t);
//! p -= step_size * m / (sqrt(v) / sqrt(1 - b2^t) + eps). Scalars in f64, tensors in f32.

/// Adam state over a fixed list of parameters (sorted by name).
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    /// Learning rate (default 1e-4).
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    /// Steps taken.
    pub t: u64,
    /// First moments, one buffer per parameter.
    pub m: Vec<Vec<f32>>,
    /// Second moments.
    pub v: Vec<Vec<f32>>,
}

impl Adam {
    /// Zero moments for parameters of the given sizes.
    pub fn new(lr: f64, beta1: f64, beta2: f64, eps: f64, sizes: &[usize]) -> Self {
        Adam {
            lr,
            beta1,
            beta2,
            eps,
            t: 0,
            m: sizes.iter().map(|&n| vec![0.0; n]).collect(),
            v: sizes.iter().map(|&n| vec![0.0; n]).collect(),
        }
    }

    /// Starts one optimiser step (increments t); then call [`Adam::update`] for every parameter.
    pub fn tick(&mut self) {
        self.t += 1;
    }

    /// Updates parameter number `k` (sorted-name order) with its gradient, at step `t`.
    /// Inlined so that it vectorises inside the host learner's SIMD context (element-wise, so
    /// the values do not depend on the vector width).
    #[inline(always)]
    pub fn update(&mut self, k: usize, p: &mut [f32], g: &[f32]) {
        let t = self.t.max(1) as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2 = 1.0 - self.beta2.powi(t);
        let step_size = (self.lr / bc1) as f32;
        let bc2_sqrt = bc2.sqrt() as f32;
        let (b1, b2, eps) = (self.beta1 as f32, self.beta2 as f32, self.eps as f32);
        let (c1, c2) = ((1.0 - self.beta1) as f32, (1.0 - self.beta2) as f32);
        let (m, v) = (&mut self.m[k], &mut self.v[k]);
        assert!(m.len() == p.len() && v.len() == p.len() && g.len() == p.len());
        for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            *m = *m * b1 + g * c1;
            *v = *v * b2 + g * g * c2;
            let denom = v.sqrt() / bc2_sqrt + eps;
            *p -= step_size * (*m / denom);
        }
    }

    /// One full step over all parameters (same order and sizes as at construction).
    pub fn step(&mut self, params: &mut [&mut [f32]], grads: &[Vec<f32>]) {
        self.tick();
        for (k, p) in params.iter_mut().enumerate() {
            self.update(k, p, &grads[k]);
        }
    }
}

/// Scales all gradients so their global L2 norm is at most `max_norm`
/// (`torch.nn.utils.clip_grad_norm_`: coef = max_norm / (norm + 1e-6), clamped to 1).
/// Returns the norm before clipping.
pub(crate) fn clip_grad_norm(grads: &mut [Vec<f32>], max_norm: f64) -> f32 {
    let norms: Vec<f32> = grads
        .iter()
        .map(|g| g.iter().map(|x| x * x).sum::<f32>().sqrt())
        .collect();
    let total = norms.iter().map(|n| n * n).sum::<f32>().sqrt();
    let coef = (max_norm as f32 / (total + 1e-6)).min(1.0);
    if coef < 1.0 {
        for g in grads.iter_mut() {
            for x in g.iter_mut() {
                *x *= coef;
            }
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_adam_step_moves_by_lr_times_sign() {
        // After one step m_hat = g, v_hat = g^2, so the update is lr * g / (|g| + eps).
        let mut a = Adam::new(0.1, 0.9, 0.999, 1e-8, &[3]);
        let mut p = vec![1.0f32, 2.0, 3.0];
        a.step(&mut [&mut p], &[vec![0.5, -2.0, 0.0]]);
        assert!((p[0] - 0.9).abs() < 1e-6, "{p:?}");
        assert!((p[1] - 2.1).abs() < 1e-6);
        assert_eq!(p[2], 3.0);
        // Second step with the same gradient: m_hat = g, v_hat = g^2 again.
        a.step(&mut [&mut p], &[vec![0.5, -2.0, 0.0]]);
        assert!((p[0] - 0.8).abs() < 1e-5, "{p:?}");
        assert_eq!(a.t, 2);
    }

    #[test]
    fn clipping_scales_to_the_max_norm() {
        let mut g = vec![vec![3.0f32], vec![4.0f32]];
        let n = clip_grad_norm(&mut g, 1.0);
        assert!((n - 5.0).abs() < 1e-6);
        assert!((g[0][0] - 0.6).abs() < 1e-5 && (g[1][0] - 0.8).abs() < 1e-5);
        let mut h = vec![vec![0.3f32]];
        clip_grad_norm(&mut h, 10.0);
        assert_eq!(h[0][0], 0.3);
    }
}
