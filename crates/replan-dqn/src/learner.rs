//! One DQN gradient step: TD target from the target net, MSE loss with the PER weighting mode,
//! backward, global-norm clip, Adam. Two kernels with the same float operations, hence the
//! same bits ([`LearnerKind`]): the host kernel ([`crate::mlp_grad`], the default, SIMD, no
//! allocation per step) and candle's autograd ([`crate::learner_candle`], the reference).

use pulp::{Arch, Simd, WithSimd};

use crate::adam::Adam;
use crate::config::LearnerKind;
use crate::error::DqnError;
use crate::gemm::{arch, dispatch};
use crate::learner_candle::CandleNets;
pub use crate::loss::{LossConfig, PriorityError, StepResult};
use crate::mlp_grad::GradKernel;
use crate::mlp_infer::QMlp;
use crate::params::{ONLINE_PREFIX, ParamRef, dims_of, param_values, sorted_params};
use crate::replay::Batch;

/// Online + target networks with their optimiser.
pub struct Learner {
    /// The online parameters (what decisions and checkpoints read).
    pub online_host: QMlp,
    /// The target parameters.
    pub target_host: QMlp,
    /// Adam over the online parameters, sorted by name.
    pub adam: Adam,
    kind: LearnerKind,
    params: Vec<ParamRef>,
    kernel: GradKernel,
    arch: Arch,
    /// candle's variables, made at the first step that uses candle (`kind = Candle`, or a shape
    /// the host kernel does not model).
    candle: Option<CandleNets>,
    /// The host kernel stepped since candle's variables were last written.
    candle_stale: bool,
}

struct StepOp<'a> {
    learner: &'a mut Learner,
    batch: &'a Batch,
    loss: LossConfig,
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
    /// Networks from an online and a target parameter set (same architecture), stepped with
    /// the host kernel.
    pub fn new(online: QMlp, target: QMlp, adam: Adam) -> Result<Self, DqnError> {
        Self::with_kind(online, target, adam, LearnerKind::default())
    }

    /// The same with a chosen kernel.
    pub fn with_kind(
        online: QMlp,
        target: QMlp,
        adam: Adam,
        kind: LearnerKind,
    ) -> Result<Self, DqnError> {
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
            kind,
            arch: arch(),
            candle: None,
            candle_stale: true,
        })
    }

    /// The kernel chosen at construction.
    pub fn kind(&self) -> LearnerKind {
        self.kind
    }

    /// Hard copy online -> target (tau = 1).
    pub fn copy_target(&mut self) -> Result<(), DqnError> {
        self.target_host.clone_from(&self.online_host);
        if let (Some(c), false) = (&self.candle, self.candle_stale) {
            c.set_target(&self.target_host)?;
        }
        Ok(())
    }

    /// One gradient step on `batch`.
    pub fn step(
        &mut self,
        batch: &Batch,
        loss: LossConfig,
        priorities: Option<PriorityError>,
    ) -> Result<StepResult, DqnError> {
        let dims = dims_of(&self.online_host);
        let n_out = dims[dims.len() - 1];
        if batch.n == 0
            || batch.obs_dim != dims[0]
            || batch.obs.len() != batch.n * batch.obs_dim
            || batch.next_obs.len() != batch.obs.len()
            || batch.actions.len() != batch.n
            || batch.actions.iter().any(|&a| a as usize >= n_out)
            || [&batch.rewards, &batch.dones, &batch.weights]
                .iter()
                .any(|v| v.len() != batch.n)
            || !(batch.discounts.is_empty() || batch.discounts.len() == batch.n)
            || (priorities == Some(PriorityError::QDiff) && n_out != 2)
        {
            return Err(DqnError::Shape(format!(
                "batch of {} x {} does not match the network {dims:?}",
                batch.n, batch.obs_dim
            )));
        }
        if self.kind == LearnerKind::Host && GradKernel::supports(&dims, batch.n) {
            self.candle_stale = true;
            return Ok(dispatch(
                self.arch,
                StepOp {
                    learner: self,
                    batch,
                    loss,
                    priorities,
                },
            ));
        }
        let nets = match self.candle.take() {
            Some(c) => {
                if self.candle_stale {
                    c.set_both(&self.online_host, &self.target_host)?;
                }
                c
            }
            None => CandleNets::new(&self.online_host, &self.target_host)?,
        };
        let nets = self.candle.insert(nets);
        self.candle_stale = false;
        nets.step(
            &mut self.online_host,
            &mut self.adam,
            batch,
            loss,
            priorities,
        )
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
    use crate::config::IsWeights;
    use crate::init::pytorch_default_init;
    use crate::mlp_infer::Dense;
    use nav_world::rng::{below, stream_rng, uniform};

    fn batch(seed: u64, n: usize, d: usize) -> Batch {
        let mut rng = stream_rng(seed, 77);
        let mut v = |k: usize, lo: f64, hi: f64| -> Vec<f32> {
            (0..k).map(|_| uniform(&mut rng, lo, hi) as f32).collect()
        };
        let obs = v(n * d, -5.0, 5.0);
        let next_obs = v(n * d, -5.0, 5.0);
        let rewards = v(n, -1.0, 1.0);
        let weights = v(n, 0.2, 1.0);
        let mut rng2 = stream_rng(seed, 78);
        let mut obs = obs;
        // exact zeros and ReLU inputs at 0 happen in real observations (padding)
        for x in obs.iter_mut().step_by(7) {
            *x = 0.0;
        }
        Batch {
            n,
            obs_dim: d,
            obs,
            next_obs,
            actions: (0..n).map(|_| below(&mut rng2, 2) as u32).collect(),
            rewards,
            // about 1 in 5 terminal
            dones: (0..n)
                .map(|_| if below(&mut rng2, 5) == 0 { 1.0 } else { 0.0 })
                .collect(),
            discounts: Vec::new(),
            weights,
            tree_idx: vec![0; n],
            slots: vec![(0, 0); n],
        }
    }

    fn bits(m: &QMlp) -> Vec<u32> {
        m.layers()
            .iter()
            .flat_map(|l| l.weight.iter().chain(&l.bias))
            .map(|x| x.to_bits())
            .collect()
    }

    fn adam_bits(a: &Adam) -> Vec<u32> {
        a.m.iter()
            .chain(&a.v)
            .flatten()
            .map(|x| x.to_bits())
            .collect()
    }

    /// Host and candle learners from the same start, stepped on the same batches: loss,
    /// priorities, parameters and Adam moments equal bit for bit after every step.
    fn host_equals_candle(dims: &[usize], n: usize, mode: IsWeights, prio: Option<PriorityError>) {
        host_equals_candle_with(dims, n, mode, prio, Controls::default());
    }

    /// The RL controls a batch or a loss can carry (`DqnConfig::double_q`, `n_step`).
    #[derive(Debug, Clone, Copy, Default)]
    struct Controls {
        double_q: bool,
        /// Per-sample discounts as an n-step batch has them (gamma^k, k in 1..=3).
        discounts: bool,
    }

    fn host_equals_candle_with(
        dims: &[usize],
        n: usize,
        mode: IsWeights,
        prio: Option<PriorityError>,
        ctl: Controls,
    ) {
        let m = pytorch_default_init(dims, 5);
        let t = pytorch_default_init(dims, 6);
        let adam = Adam::new(1e-3, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
        let mut host =
            Learner::with_kind(m.clone(), t.clone(), adam.clone(), LearnerKind::Host).unwrap();
        let mut cand = Learner::with_kind(m, t, adam, LearnerKind::Candle).unwrap();
        for step in 0..30u64 {
            // a small clip norm on some steps so that clipping is exercised
            let loss = LossConfig {
                gamma: 0.99,
                max_grad_norm: if step % 3 == 0 { 0.05 } else { 10.0 },
                is_weights: mode,
                double_q: ctl.double_q,
            };
            let mut b = batch(step, n, dims[0]);
            if ctl.discounts {
                b.discounts = (0..n)
                    .map(|i| 0.99f64.powi(1 + (i % 3) as i32) as f32)
                    .collect();
            }
            let h = host.step(&b, loss, prio).unwrap();
            let c = cand.step(&b, loss, prio).unwrap();
            let ctx = format!("{dims:?} n={n} {mode:?} {prio:?} {ctl:?} step {step}");
            assert_eq!(
                h.loss.to_bits(),
                c.loss.to_bits(),
                "loss {ctx}: {} {}",
                h.loss,
                c.loss
            );
            assert_eq!(h.priority_errors, c.priority_errors, "priorities {ctx}");
            assert!(
                bits(&host.online_host) == bits(&cand.online_host),
                "params {ctx}"
            );
            assert!(adam_bits(&host.adam) == adam_bits(&cand.adam), "adam {ctx}");
            if step % 10 == 9 {
                host.copy_target().unwrap();
                cand.copy_target().unwrap();
            }
        }
        assert_eq!(host.adam.t, 30);
    }

    #[test]
    fn host_kernel_equals_candle_bit_for_bit_at_the_paper_shape() {
        let dims = [62, 128, 128, 2];
        host_equals_candle(&dims, 128, IsWeights::Scalar, Some(PriorityError::QDiff));
        host_equals_candle(&dims, 128, IsWeights::PerSample, Some(PriorityError::Td));
    }

    #[test]
    fn host_kernel_equals_candle_bit_for_bit_at_other_shapes() {
        // batch 200: no dot-product kernel for the last layer; 37 / 5 / 2: ragged columns and
        // gemm's gevv (batch 2); 8-32-32-2 as in the trainer tests
        host_equals_candle(&[62, 128, 128, 2], 200, IsWeights::Scalar, None);
        host_equals_candle(
            &[62, 128, 128, 2],
            37,
            IsWeights::PerSample,
            Some(PriorityError::QDiff),
        );
        host_equals_candle(
            &[8, 32, 32, 2],
            32,
            IsWeights::Scalar,
            Some(PriorityError::QDiff),
        );
        host_equals_candle(
            &[8, 32, 32, 2],
            5,
            IsWeights::Scalar,
            Some(PriorityError::Td),
        );
        host_equals_candle(&[8, 32, 32, 2], 2, IsWeights::PerSample, None);
        host_equals_candle(&[3, 20, 3], 16, IsWeights::Scalar, Some(PriorityError::Td));
    }

    #[test]
    fn host_kernel_equals_candle_bit_for_bit_with_double_q_and_n_step_discounts() {
        for ctl in [
            Controls {
                double_q: true,
                discounts: false,
            },
            Controls {
                double_q: false,
                discounts: true,
            },
            Controls {
                double_q: true,
                discounts: true,
            },
        ] {
            let dims = [62, 128, 128, 2];
            host_equals_candle_with(
                &dims,
                128,
                IsWeights::Scalar,
                Some(PriorityError::QDiff),
                ctl,
            );
            host_equals_candle_with(
                &dims,
                37,
                IsWeights::PerSample,
                Some(PriorityError::Td),
                ctl,
            );
            host_equals_candle_with(&[8, 32, 32, 2], 5, IsWeights::Scalar, None, ctl);
            // three actions: the greedy action is not just the larger of two
            host_equals_candle_with(
                &[3, 20, 3],
                16,
                IsWeights::Scalar,
                Some(PriorityError::Td),
                ctl,
            );
        }
    }

    /// Two samples, a linear network whose Q values are set by hand: the Double DQN target
    /// takes the target network's value at the online network's greedy action, the plain one
    /// the target network's maximum; per-sample (n-step) discounts replace gamma; a terminal
    /// sample does not bootstrap. The TD priority |Q(s, a) - y| shows y (Q(s, 0) = 0).
    #[test]
    fn double_q_target_on_a_hand_computed_example() {
        // Q(x) = W x + b, 2 inputs (the second always 0), 2 actions
        let net = |w: [f32; 2], b: [f32; 2]| {
            QMlp::new(vec![Dense {
                in_dim: 2,
                out_dim: 2,
                weight: vec![w[0], 0.0, w[1], 0.0],
                bias: b.to_vec(),
            }])
            .unwrap()
        };
        // online: Q(s) = (0, 0) at s = 0; Q(s') = (1, 3) at s' = 1: greedy action 1
        let online = net([1.0, 3.0], [0.0, 0.0]);
        // target: Q(s') = (5, 2): max 5, 2 at the greedy action
        let target = net([4.0, 1.0], [1.0, 1.0]);
        let adam = Adam::new(1e-3, 0.9, 0.999, 1e-8, &Learner::param_sizes(&online));
        let b = Batch {
            n: 2,
            obs_dim: 2,
            obs: vec![0.0; 4],
            next_obs: vec![1.0, 0.0, 1.0, 0.0],
            actions: vec![0, 0],
            rewards: vec![1.0, 1.0],
            // the second sample terminal: y = r
            dones: vec![0.0, 1.0],
            discounts: Vec::new(),
            weights: vec![1.0, 1.0],
            tree_idx: vec![0, 0],
            slots: vec![(0, 0); 2],
        };
        assert!(GradKernel::supports(&[2, 2], 2));
        for kind in [LearnerKind::Host, LearnerKind::Candle] {
            for (double_q, q_next) in [(false, 5.0), (true, 2.0)] {
                let loss = LossConfig {
                    gamma: 0.5,
                    max_grad_norm: 10.0,
                    is_weights: IsWeights::PerSample,
                    double_q,
                };
                let y = 1.0 + 0.5 * q_next;
                let mut l =
                    Learner::with_kind(online.clone(), target.clone(), adam.clone(), kind).unwrap();
                let r = l.step(&b, loss, Some(PriorityError::Td)).unwrap();
                assert_eq!(
                    r.priority_errors,
                    vec![y, 1.0],
                    "{kind:?} double_q {double_q}"
                );
                assert_eq!(r.loss, ((y * y + 1.0) / 2.0) as f32);
                // n-step discounts replace gamma: 0.25 on the first sample
                let mut bn = b.clone();
                bn.discounts = vec![0.25, 0.125];
                let mut l =
                    Learner::with_kind(online.clone(), target.clone(), adam.clone(), kind).unwrap();
                let r = l.step(&bn, loss, Some(PriorityError::Td)).unwrap();
                let yn = 1.0 + 0.25 * q_next;
                assert_eq!(r.priority_errors, vec![yn, 1.0], "{kind:?} n-step");
            }
        }
    }

    #[test]
    fn shapes_outside_the_host_kernel_fall_back_to_candle() {
        // batch 1 (gemm's gemv) and a 600-wide layer (depth blocking) are stepped by candle
        assert!(!GradKernel::supports(&[62, 128, 128, 2], 1));
        assert!(!GradKernel::supports(&[62, 600, 2], 128));
        assert!(GradKernel::supports(&[62, 128, 128, 2], 128));
        let m = pytorch_default_init(&[8, 16, 2], 1);
        let adam = Adam::new(1e-3, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
        let loss = LossConfig {
            gamma: 0.9,
            max_grad_norm: 10.0,
            is_weights: IsWeights::Scalar,
            double_q: false,
        };
        let mut host = Learner::new(m.clone(), m.clone(), adam.clone()).unwrap();
        let mut cand = Learner::with_kind(m.clone(), m, adam, LearnerKind::Candle).unwrap();
        for (s, n) in [(0, 16), (1, 1), (2, 16), (3, 1)] {
            let b = batch(s, n, 8);
            assert_eq!(
                host.step(&b, loss, Some(PriorityError::QDiff)).unwrap(),
                cand.step(&b, loss, Some(PriorityError::QDiff)).unwrap()
            );
            if s == 1 {
                host.copy_target().unwrap();
                cand.copy_target().unwrap();
            }
        }
        assert!(bits(&host.online_host) == bits(&cand.online_host));
    }

    #[test]
    fn default_loss_is_mean_weight_times_mse() {
        // one sample per action, zero gamma: the loss is a function of q - r alone
        let m = pytorch_default_init(&[3, 4, 2], 2);
        let adam = Adam::new(1e-3, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
        let mut b = batch(0, 4, 3);
        b.weights = vec![1.0, 0.5, 0.25, 0.25];
        let q: Vec<f32> = (0..4)
            .map(|i| m.q_values(&b.obs[i * 3..(i + 1) * 3])[b.actions[i] as usize])
            .collect();
        let e: Vec<f64> = (0..4).map(|i| f64::from(q[i] - b.rewards[i])).collect();
        let mse = e.iter().map(|x| x * x).sum::<f64>() / 4.0;
        let mean_w = 2.0 / 4.0;
        let per = (0..4)
            .map(|i| f64::from(b.weights[i]) * e[i] * e[i])
            .sum::<f64>()
            / 4.0;
        for (mode, expect) in [
            (IsWeights::Scalar, mean_w * mse),
            (IsWeights::PerSample, per),
        ] {
            let mut l = Learner::new(m.clone(), m.clone(), adam.clone()).unwrap();
            let loss = LossConfig {
                gamma: 0.0,
                max_grad_norm: 10.0,
                is_weights: mode,
                double_q: false,
            };
            let got = f64::from(l.step(&b, loss, None).unwrap().loss);
            assert!(
                (got - expect).abs() < 1e-5 * expect.max(1e-3),
                "{mode:?} {got} {expect}"
            );
        }
        assert!((per - mean_w * mse).abs() > 1e-3);
    }

    #[test]
    fn host_step_is_deterministic_and_checks_the_batch() {
        let m = pytorch_default_init(&[62, 128, 128, 2], 1);
        let adam = Adam::new(1e-4, 0.9, 0.999, 1e-8, &Learner::param_sizes(&m));
        let loss = LossConfig {
            gamma: 0.99,
            max_grad_norm: 10.0,
            is_weights: IsWeights::Scalar,
            double_q: false,
        };
        let run = || {
            let mut l = Learner::new(m.clone(), m.clone(), adam.clone()).unwrap();
            let out: Vec<StepResult> = (0..5)
                .map(|s| {
                    l.step(&batch(s, 128, 62), loss, Some(PriorityError::QDiff))
                        .unwrap()
                })
                .collect();
            (bits(&l.online_host), out)
        };
        assert_eq!(run(), run());
        let mut l = Learner::new(m.clone(), m, adam).unwrap();
        let mut b = batch(0, 4, 62);
        b.actions[0] = 2;
        assert!(matches!(l.step(&b, loss, None), Err(DqnError::Shape(_))));
        let mut b = batch(0, 4, 62);
        b.rewards.pop();
        assert!(matches!(l.step(&b, loss, None), Err(DqnError::Shape(_))));
    }
}
