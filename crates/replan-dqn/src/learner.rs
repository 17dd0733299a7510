//! One DQN gradient step: TD target from the target net, MSE loss with the PER weighting mode,
//! backward, global-norm clip, Adam, all on the host `QMlp`s ([`crate::mlp_grad`]) with the
//! widest SIMD the CPU offers. The candle version of the same step is
//! [`crate::learner_candle::CandleLearner`] (the reference; other float sums, see mlp_grad.rs).

use pulp::{Simd, WithSimd};

use crate::adam::Adam;
use crate::config::IsWeights;
use crate::error::DqnError;
use crate::gemm::dispatch;
use crate::mlp_grad::GradKernel;
use crate::mlp_infer::QMlp;
use crate::params::{ONLINE_PREFIX, ParamRef, dims_of, param_values, sorted_params};
use crate::replay::Batch;

/// Which error the PER priorities use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PriorityError {
    /// |Q(s,0) - Q(s,1)| (the paper's).
    QDiff,
    /// |Q(s,a) - target|.
    Td,
}

/// Loss settings of a gradient step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossSettings {
    pub gamma: f64,
    pub max_grad_norm: f64,
    pub is_weights: IsWeights,
}

/// Outcome of one gradient step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    pub loss: f32,
    /// Errors for the priorities, computed with the pre-step online net (empty if not asked).
    pub priority_errors: Vec<f64>,
}

/// Online + target networks with their optimiser.
pub struct Learner {
    /// The online parameters (what decisions and checkpoints read).
    pub online_host: QMlp,
    /// The target parameters.
    pub target_host: QMlp,
    /// Adam over the online parameters, sorted by name.
    pub adam: Adam,
    params: Vec<ParamRef>,
    kernel: GradKernel,
}

struct StepOp<'a> {
    learner: &'a mut Learner,
    batch: &'a Batch,
    loss: LossSettings,
    priorities: Option<PriorityError>,
}

impl WithSimd for StepOp<'_> {
    type Output = StepResult;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> StepResult {
        let l = self.learner;
        l.kernel.step(
            simd,
            &mut l.online_host,
            &l.target_host,
            &mut l.adam,
            &l.params,
            self.batch,
            self.loss,
            self.priorities,
        )
    }
}

impl Learner {
    /// Networks from an online and a target parameter set (same architecture).
    pub fn new(online: QMlp, target: QMlp, adam: Adam) -> Result<Self, DqnError> {
        let dims = dims_of(&online);
        if dims_of(&target) != dims {
            return Err(DqnError::Shape(
                "online and target networks differ in shape".into(),
            ));
        }
        let params = sorted_params(&dims, ONLINE_PREFIX);
        Ok(Learner {
            kernel: GradKernel::new(&dims, &params),
            params,
            online_host: online,
            target_host: target,
            adam,
        })
    }

    /// Hard copy online -> target (tau = 1).
    pub fn copy_target(&mut self) -> Result<(), DqnError> {
        self.target_host.clone_from(&self.online_host);
        Ok(())
    }

    /// One gradient step on `batch`.
    pub fn step(
        &mut self,
        batch: &Batch,
        loss: LossSettings,
        priorities: Option<PriorityError>,
    ) -> Result<StepResult, DqnError> {
        let dims = dims_of(&self.online_host);
        if batch.obs_dim != dims[0]
            || batch.obs.len() != batch.n * batch.obs_dim
            || batch.next_obs.len() != batch.obs.len()
            || batch
                .actions
                .iter()
                .any(|&a| a as usize >= dims[dims.len() - 1])
            || [&batch.rewards, &batch.dones, &batch.weights]
                .iter()
                .any(|v| v.len() != batch.n)
            || batch.actions.len() != batch.n
            || batch.n == 0
        {
            return Err(DqnError::Shape("batch does not match the network".into()));
        }
        Ok(dispatch(StepOp {
            learner: self,
            batch,
            loss,
            priorities,
        }))
    }

    /// Sizes of the online parameters in sorted-name order (for a fresh Adam).
    pub fn param_sizes(m: &QMlp) -> Vec<usize> {
        sorted_params(&dims_of(m), ONLINE_PREFIX)
            .iter()
            .map(|p| param_values(m, p).len())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::init::pytorch_default_init;
    use crate::learner_candle::CandleLearner;
    use nav_world::rng::{below, stream_rng, uniform};

    fn batch(seed: u64, n: usize) -> Batch {
        let mut rng = stream_rng(seed, 77);
        let d = 62;
        let mut v = |k: usize, lo: f64, hi: f64| -> Vec<f32> {
            (0..k).map(|_| uniform(&mut rng, lo, hi) as f32).collect()
        };
        let obs = v(n * d, -5.0, 5.0);
        let next_obs = v(n * d, -5.0, 5.0);
        let rewards = v(n, -1.0, 1.0);
        let weights = v(n, 0.2, 1.0);
        let mut rng2 = stream_rng(seed, 78);
        Batch {
            n,
            obs_dim: d,
            obs,
            next_obs,
            actions: (0..n).map(|_| below(&mut rng2, 2) as u32).collect(),
            rewards,
            dones: (0..n)
                .map(|_| below(&mut rng2, 5).min(1) as f32)
                .map(|x| 1.0 - x)
                .collect(),
            weights,
            tree_idx: vec![0; n],
            slots: vec![(0, 0); n],
        }
    }

    fn max_rel(a: &QMlp, b: &QMlp) -> f32 {
        let mut worst = 0f32;
        for (la, lb) in a.layers().iter().zip(b.layers()) {
            for (x, y) in la
                .weight
                .iter()
                .chain(&la.bias)
                .zip(lb.weight.iter().chain(&lb.bias))
            {
                worst = worst.max((x - y).abs() / (1e-3 + x.abs().max(y.abs())));
            }
        }
        worst
    }

    #[test]
    fn host_step_agrees_with_candle_within_float_rounding() {
        for (mode, prio, n) in [
            (IsWeights::Scalar, Some(PriorityError::QDiff), 128),
            (IsWeights::PerSample, Some(PriorityError::Td), 37),
            (IsWeights::Scalar, None, 5),
        ] {
            let m = pytorch_default_init(&[62, 128, 128, 2], 5);
            let t = pytorch_default_init(&[62, 128, 128, 2], 6);
            let sizes = Learner::param_sizes(&m);
            let adam = Adam::new(1e-3, 0.9, 0.999, 1e-8, &sizes);
            let mut host = Learner::new(m.clone(), t.clone(), adam.clone()).unwrap();
            let mut cand = CandleLearner::new(m, t, adam).unwrap();
            // a small clip norm so that clipping is exercised on some steps
            let loss = LossSettings {
                gamma: 0.99,
                max_grad_norm: 1.0,
                is_weights: mode,
            };
            for step in 0..20 {
                let b = batch(step, n);
                let h = host.step(&b, loss, prio).unwrap();
                let c = cand.step(&b, loss, prio).unwrap();
                assert!(
                    (h.loss - c.loss).abs() <= 1e-5 * c.loss.abs().max(1e-3),
                    "{} {}",
                    h.loss,
                    c.loss
                );
                assert_eq!(h.priority_errors.len(), c.priority_errors.len());
                for (x, y) in h.priority_errors.iter().zip(&c.priority_errors) {
                    assert!((x - y).abs() < 1e-4, "{x} {y}");
                }
                if step == 9 {
                    host.copy_target().unwrap();
                    cand.copy_target().unwrap();
                }
            }
            let rel = max_rel(&host.online_host, &cand.online_host);
            assert!(rel < 1e-3, "relative parameter difference {rel}");
            assert_eq!(host.adam.t, 20);
            let mv = |a: &Adam| {
                a.m.iter()
                    .flatten()
                    .map(|x| f64::from(x.abs()))
                    .sum::<f64>()
            };
            let (hm, cm) = (mv(&host.adam), mv(&cand.adam));
            assert!((hm - cm).abs() < 1e-3 * cm, "{hm} {cm}");
        }
    }

    #[test]
    fn default_loss_is_mean_weight_times_mse() {
        // q - y for q = [1, 2, 3, 4], y = [0, 2.5, 3, 6]
        let e = [1.0f32, -0.5, 0.0, -2.0];
        let w = [1.0f32, 0.5, 0.25, 0.25];
        let mse = (1.0 + 0.25 + 0.0 + 4.0) / 4.0;
        let mean_w = 2.0 / 4.0;
        let (scalar, s) = crate::mlp_grad::td_loss_scale(&e, &w, IsWeights::Scalar);
        assert!((scalar - mean_w * mse).abs() < 1e-6, "{scalar}");
        assert!(s.iter().all(|&x| x == 0.125));
        let (per, s) = crate::mlp_grad::td_loss_scale(&e, &w, IsWeights::PerSample);
        let expect = (1.0 * 1.0 + 0.5 * 0.25 + 0.0 + 0.25 * 4.0) / 4.0;
        assert!((per - expect).abs() < 1e-6, "{per}");
        assert_eq!(s, vec![0.25, 0.125, 0.0625, 0.0625]);
        assert!((per - scalar).abs() > 0.01);
    }

    #[test]
    fn host_step_is_deterministic_and_checks_the_batch() {
        let m = pytorch_default_init(&[62, 128, 128, 2], 1);
        let adam = Adam::new(1e-4, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
        let loss = LossSettings {
            gamma: 0.99,
            max_grad_norm: 10.0,
            is_weights: IsWeights::Scalar,
        };
        let run = || {
            let mut l = Learner::new(m.clone(), m.clone(), adam.clone()).unwrap();
            let mut out = Vec::new();
            for s in 0..5 {
                out.push(
                    l.step(&batch(s, 128), loss, Some(PriorityError::QDiff))
                        .unwrap(),
                );
            }
            (l.online_host, out)
        };
        assert_eq!(run(), run());
        let mut l = Learner::new(m.clone(), m.clone(), adam).unwrap();
        let mut b = batch(0, 4);
        b.actions[0] = 2;
        assert!(l.step(&b, loss, None).is_err());
    }
}
