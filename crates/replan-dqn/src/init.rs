//! PyTorch's default `nn.Linear` initialisation from our own seeded stream.
//!
//! `reset_parameters` uses kaiming_uniform(a = sqrt(5)) for the weight and U(+-1/sqrt(fan_in))
//! for the bias; both bounds equal 1/sqrt(fan_in). candle's CPU RNG cannot be seeded, so values
//! come from `stream_rng(seed, stream::WEIGHT_INIT)`, drawn in this documented order:
//! parameters sorted by name (`q_net.q_net.0.bias`, `0.weight`, `2.bias`, ...), each tensor in
//! row-major order, one `uniform(-b, b)` f64 draw per value rounded to f32.
//! The target network starts as a copy (SB3 loads the online state dict into it).

use nav_world::rng::{stream, stream_rng, uniform};

use crate::mlp_infer::{Dense, QMlp};
use crate::params::{ONLINE_PREFIX, param_values_mut, sorted_params};

/// A freshly initialised MLP with layer sizes `dims` = [in, hidden.., out].
pub fn pytorch_default_init(dims: &[usize], seed: u64) -> QMlp {
    assert!(
        dims.len() >= 2,
        "an MLP needs at least input and output sizes"
    );
    let layers = dims
        .windows(2)
        .map(|w| Dense {
            out_dim: w[1],
            in_dim: w[0],
            weight: vec![0.0; w[0] * w[1]],
            bias: vec![0.0; w[1]],
        })
        .collect();
    let mut m = QMlp::new(layers).expect("dims chain by construction");
    let mut rng = stream_rng(seed, stream::WEIGHT_INIT);
    for p in sorted_params(dims, ONLINE_PREFIX) {
        let bound = 1.0 / (dims[p.layer] as f64).sqrt();
        for v in param_values_mut(&mut m, &p) {
            *v = uniform(&mut rng, -bound, bound) as f32;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_seed_dependence_and_spread() {
        let a = pytorch_default_init(&[62, 128, 128, 2], 3);
        let b = pytorch_default_init(&[62, 128, 128, 2], 3);
        let c = pytorch_default_init(&[62, 128, 128, 2], 4);
        assert_eq!(a, b);
        assert_ne!(a, c);
        let b0 = 1.0 / 62f32.sqrt();
        let w0 = &a.layers()[0].weight;
        assert!(w0.iter().all(|v| v.abs() <= b0));
        // uniform on [-b, b]: the max magnitude gets close to the bound, the mean close to 0
        let maxabs = w0.iter().fold(0f32, |m, v| m.max(v.abs()));
        assert!(maxabs > 0.98 * b0, "{maxabs}");
        let mean: f32 = w0.iter().sum::<f32>() / w0.len() as f32;
        assert!(mean.abs() < 0.01, "{mean}");
        let b1 = 1.0 / 128f32.sqrt();
        assert!(a.layers()[2].bias.iter().all(|v| v.abs() <= b1));
    }
}
