//! One DQN gradient step on candle (CPU, f32, autograd): TD target from the target net, MSE loss
//! with the PER weighting mode, backward, global-norm clip, Adam on the host mirror. The
//! reference of the host kernel (`mlp_grad.rs`), which repeats its float operations, and the
//! `learner = "candle"` option.
//!
//! The host `QMlp`s are the source of truth for the parameters; the candle variables are
//! refreshed from them before a step when stale, so checkpoints and decisions never read candle.

use candle_core::{D, Device, Tensor};

use crate::adam::{Adam, clip_grad_norm};
use crate::config::IsWeights;
use crate::error::DqnError;
use crate::loss::{LossConfig, PriorityError, StepResult};
use crate::mlp_infer::QMlp;
use crate::params::{ONLINE_PREFIX, TARGET_PREFIX, dims_of, param_values_mut, sorted_params};
use crate::qnet::QNet;
use crate::replay::Batch;

/// The MSE TD loss. `Scalar`: mean(w) * mean((q-y)^2) (the original's quirk);
/// `PerSample`: mean(w_i (q_i-y_i)^2). `q`, `y`, `w` are `[B]`.
pub(crate) fn td_loss(
    q: &Tensor,
    y: &Tensor,
    w: &Tensor,
    mode: IsWeights,
) -> Result<Tensor, DqnError> {
    let sq = (q - y)?.sqr()?;
    Ok(match mode {
        IsWeights::Scalar => {
            let mean_w = w.mean_all()?.to_scalar::<f32>()?;
            sq.mean_all()?.affine(f64::from(mean_w), 0.0)?
        }
        IsWeights::PerSample => (sq * w)?.mean_all()?,
    })
}

/// The online and target networks in candle variables.
pub(crate) struct CandleNets {
    device: Device,
    online: QNet,
    target: QNet,
}

impl CandleNets {
    /// Variables holding the values of `online` and `target`.
    pub(crate) fn new(online: &QMlp, target: &QMlp) -> Result<Self, DqnError> {
        let device = Device::Cpu;
        Ok(CandleNets {
            online: QNet::new(online, ONLINE_PREFIX, &device)?,
            target: QNet::new(target, TARGET_PREFIX, &device)?,
            device,
        })
    }

    /// Overwrites the target variables (after a target copy).
    pub(crate) fn set_target(&self, target: &QMlp) -> Result<(), DqnError> {
        self.target.set_from(target)
    }

    /// Overwrites both networks' variables.
    pub(crate) fn set_both(&self, online: &QMlp, target: &QMlp) -> Result<(), DqnError> {
        self.online.set_from(online)?;
        self.target.set_from(target)
    }

    /// One gradient step on `batch`.
    /// Updates `online_host` and `adam`, then the online variables from `online_host`.
    pub(crate) fn step(
        &self,
        online_host: &mut QMlp,
        adam: &mut Adam,
        batch: &Batch,
        loss: LossConfig,
        priorities: Option<PriorityError>,
    ) -> Result<StepResult, DqnError> {
        let (n, d) = (batch.n, batch.obs_dim);
        let dev = &self.device;
        let obs = Tensor::from_slice(&batch.obs, (n, d), dev)?;
        let next_obs = Tensor::from_slice(&batch.next_obs, (n, d), dev)?;
        let actions = Tensor::from_slice(&batch.actions, (n, 1), dev)?;
        let rewards = Tensor::from_slice(&batch.rewards, n, dev)?;
        let not_done: Vec<f32> = batch.dones.iter().map(|&x| 1.0 - x).collect();
        let not_done = Tensor::from_slice(&not_done, n, dev)?;
        let w = Tensor::from_slice(&batch.weights, n, dev)?;

        // y = r + (1 - done (1 - timeout)) gamma max_a Q_target(s', a), no gradient; Double
        // DQN takes Q_target at argmax_a Q_online(s', a); an n-step batch has a discount per
        // sample instead of gamma
        let next_q = if loss.double_q {
            let greedy = self
                .online
                .forward(&next_obs)?
                .detach()
                .argmax_keepdim(D::Minus1)?;
            self.target
                .forward(&next_obs)?
                .gather(&greedy, 1)?
                .squeeze(1)?
                .detach()
        } else {
            self.target.forward(&next_obs)?.max(D::Minus1)?.detach()
        };
        let bootstrap = if batch.discounts.is_empty() {
            (not_done * next_q)?.affine(loss.gamma, 0.0)?
        } else {
            let g = Tensor::from_slice(&batch.discounts, n, dev)?;
            ((not_done * next_q)? * g)?.affine(1.0, 0.0)?
        };
        let y = (rewards + bootstrap)?.detach();

        let q_all = self.online.forward(&obs)?;
        let q = q_all.gather(&actions, 1)?.squeeze(1)?;

        let priority_errors = match priorities {
            None => Vec::new(),
            Some(PriorityError::QDiff) => q_all
                .detach()
                .to_vec2::<f32>()?
                .iter()
                .map(|r| f64::from((r[0] - r[1]).abs()))
                .collect(),
            Some(PriorityError::Td) => {
                let (qv, yv) = (q.detach().to_vec1::<f32>()?, y.to_vec1::<f32>()?);
                qv.iter()
                    .zip(&yv)
                    .map(|(a, b)| f64::from((a - b).abs()))
                    .collect()
            }
        };

        let l = td_loss(&q, &y, &w, loss.is_weights)?;
        let loss_value = l.to_scalar::<f32>()?;
        let grads = l.backward()?;
        let mut g: Vec<Vec<f32>> = Vec::with_capacity(self.online.vars().len());
        for (p, var) in self.online.vars() {
            let gi = match grads.get(var.as_tensor()) {
                Some(t) => t.flatten_all()?.to_vec1::<f32>()?,
                None => vec![0.0; p.shape.iter().product()],
            };
            g.push(gi);
        }
        clip_grad_norm(&mut g, loss.max_grad_norm);
        let dims = dims_of(online_host);
        let params = sorted_params(&dims, ONLINE_PREFIX);
        // Adam over the host mirror, in sorted-name order
        adam.tick();
        for (k, p) in params.iter().enumerate() {
            adam.update(k, param_values_mut(online_host, p), &g[k]);
        }
        self.online.set_from(online_host)?;
        Ok(StepResult {
            loss: loss_value,
            priority_errors,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_loss_is_mean_weight_times_mse() {
        let dev = Device::Cpu;
        let q = Tensor::new(&[1.0f32, 2.0, 3.0, 4.0], &dev).unwrap();
        let y = Tensor::new(&[0.0f32, 2.5, 3.0, 6.0], &dev).unwrap();
        let w = Tensor::new(&[1.0f32, 0.5, 0.25, 0.25], &dev).unwrap();
        let mse = (1.0 + 0.25 + 0.0 + 4.0) / 4.0;
        let mean_w = 2.0 / 4.0;
        let scalar = td_loss(&q, &y, &w, IsWeights::Scalar)
            .unwrap()
            .to_scalar::<f32>()
            .unwrap();
        assert!((scalar - mean_w * mse).abs() < 1e-6, "{scalar}");
        let per = td_loss(&q, &y, &w, IsWeights::PerSample)
            .unwrap()
            .to_scalar::<f32>()
            .unwrap();
        let expect = (1.0 * 1.0 + 0.5 * 0.25 + 0.0 + 0.25 * 4.0) / 4.0;
        assert!((per - expect).abs() < 1e-6, "{per}");
        assert!((per - scalar).abs() > 0.01);
    }
}
