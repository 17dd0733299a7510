//! The candle Q-network (online or target): Linear, ReLU, ..., Linear on CPU f32.
//!
//! The variables are named by SB3's state-dict keys. Values are always set from a
//! host `QMlp` (our seeded init, a checkpoint or an Adam step), never drawn by candle.

use candle_core::{Device, Tensor, Var};

use crate::error::DqnError;
use crate::mlp_infer::QMlp;
use crate::params::{ParamRef, dims_of, param_values, sorted_params};

/// A Q-network held in candle variables.
pub(crate) struct QNet {
    /// (parameter, variable), sorted by name.
    vars: Vec<(ParamRef, Var)>,
    /// [in, hidden.., out]
    dims: Vec<usize>,
}

impl QNet {
    /// Creates the variables under `prefix` with the values of `mlp`.
    pub(crate) fn new(mlp: &QMlp, prefix: &str, device: &Device) -> Result<Self, DqnError> {
        let dims = dims_of(mlp);
        let mut vars = Vec::new();
        for p in sorted_params(&dims, prefix) {
            let t = Tensor::from_slice(param_values(mlp, &p), p.shape.as_slice(), device)?;
            vars.push((p, Var::from_tensor(&t)?));
        }
        Ok(QNet { vars, dims })
    }

    /// Parameters and variables, sorted by name.
    pub(crate) fn vars(&self) -> &[(ParamRef, Var)] {
        &self.vars
    }

    /// Overwrites every variable with the values of `mlp` (same architecture).
    pub(crate) fn set_from(&self, mlp: &QMlp) -> Result<(), DqnError> {
        let device = self.vars[0].1.device().clone();
        for (p, var) in &self.vars {
            let t = Tensor::from_slice(param_values(mlp, p), p.shape.as_slice(), &device)?;
            var.set(&t)?;
        }
        Ok(())
    }

    /// Forward of a batch `x` `[B, in]` -> `[B, out]`.
    pub(crate) fn forward(&self, x: &Tensor) -> Result<Tensor, DqnError> {
        let n_layers = self.dims.len() - 1;
        let mut h = x.clone();
        for layer in 0..n_layers {
            // sorted order per layer index is (bias, weight) for indices < 5 layers; look up by field
            let w = self.param(layer, false);
            let b = self.param(layer, true);
            h = h.matmul(&w.t()?)?.broadcast_add(b)?;
            if layer + 1 < n_layers {
                h = h.relu()?;
            }
        }
        Ok(h)
    }

    fn param(&self, layer: usize, bias: bool) -> &Tensor {
        self.vars
            .iter()
            .find(|(p, _)| p.layer == layer && p.bias == bias)
            .map(|(_, v)| v.as_tensor())
            .expect("every layer has a weight and a bias")
    }

    /// Q-values of a batch of observations (row-major `[n, in]`) as host rows.
    #[cfg(test)]
    fn q_values(&self, obs: &[f32], n: usize) -> Result<Vec<Vec<f32>>, DqnError> {
        let device = self.vars[0].1.device().clone();
        let x = Tensor::from_slice(obs, (n, self.dims[0]), &device)?;
        Ok(self
            .forward(&x)?
            .to_dtype(candle_core::DType::F32)?
            .to_vec2::<f32>()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::init::pytorch_default_init;
    use crate::params::ONLINE_PREFIX;

    #[test]
    fn candle_forward_equals_qmlp() {
        let m = pytorch_default_init(&[62, 128, 128, 2], 11);
        let net = QNet::new(&m, ONLINE_PREFIX, &Device::Cpu).unwrap();
        let n = 16;
        let obs: Vec<f32> = (0..n * 62).map(|k| 3.0 * (0.37 * k as f32).sin()).collect();
        let q = net.q_values(&obs, n).unwrap();
        for i in 0..n {
            let r = m.q_values(&obs[i * 62..(i + 1) * 62]);
            for a in 0..2 {
                assert!((q[i][a] - r[a]).abs() < 1e-5, "{} vs {}", q[i][a], r[a]);
            }
        }
        let names: Vec<_> = net.vars().iter().map(|(p, _)| p.name.clone()).collect();
        assert_eq!(names[0], "q_net.q_net.0.bias");
        assert_eq!(names.len(), 6);
    }
}
