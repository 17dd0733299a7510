//! Parameter naming (SB3's state-dict keys) and the one fixed visiting order: sorted by name.
//!
//! Online net: `q_net.q_net.{2k}.{weight,bias}`; target net: `q_net_target.q_net.{2k}.{..}`
//! (the odd indices are SB3's ReLU modules). Weight init, gradient clipping, Adam and the
//! checkpoint files all visit parameters in byte-wise sorted name order, never HashMap order.

use crate::mlp_infer::QMlp;

/// Key prefix of the online network.
pub(crate) const ONLINE_PREFIX: &str = "q_net.q_net";
/// Key prefix of the target network.
pub(crate) const TARGET_PREFIX: &str = "q_net_target.q_net";

/// One parameter tensor of an MLP.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ParamRef {
    /// Full key, e.g. `q_net.q_net.0.weight`.
    pub name: String,
    /// Layer index (0 = input layer).
    pub layer: usize,
    /// Bias (true) or weight (false).
    pub bias: bool,
    /// `[out, in]` for weights, `[out]` for biases.
    pub shape: Vec<usize>,
}

/// Key of layer `layer`'s weight or bias.
pub(crate) fn param_name(prefix: &str, layer: usize, bias: bool) -> String {
    format!(
        "{prefix}.{}.{}",
        2 * layer,
        if bias { "bias" } else { "weight" }
    )
}

/// The parameters of an MLP with layer sizes `dims` = [in, hidden.., out], sorted by name.
pub(crate) fn sorted_params(dims: &[usize], prefix: &str) -> Vec<ParamRef> {
    let mut v = Vec::new();
    for layer in 0..dims.len().saturating_sub(1) {
        let (i, o) = (dims[layer], dims[layer + 1]);
        for bias in [false, true] {
            v.push(ParamRef {
                name: param_name(prefix, layer, bias),
                layer,
                bias,
                shape: if bias { vec![o] } else { vec![o, i] },
            });
        }
    }
    v.sort_by(|a, b| a.name.cmp(&b.name));
    v
}

/// Layer sizes [in, hidden.., out] of a network.
pub(crate) fn dims_of(m: &QMlp) -> Vec<usize> {
    let mut d = vec![m.in_dim()];
    d.extend(m.layers().iter().map(|l| l.out_dim));
    d
}

/// The values of one parameter.
pub(crate) fn param_values<'a>(m: &'a QMlp, p: &ParamRef) -> &'a [f32] {
    let l = &m.layers()[p.layer];
    if p.bias { &l.bias } else { &l.weight }
}

/// Mutable values of one parameter.
pub(crate) fn param_values_mut<'a>(m: &'a mut QMlp, p: &ParamRef) -> &'a mut [f32] {
    let l = &mut m.layers_mut()[p.layer];
    if p.bias { &mut l.bias } else { &mut l.weight }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_mirror_sb3_and_are_sorted() {
        let p = sorted_params(&[62, 128, 128, 2], ONLINE_PREFIX);
        let names: Vec<_> = p.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "q_net.q_net.0.bias",
                "q_net.q_net.0.weight",
                "q_net.q_net.2.bias",
                "q_net.q_net.2.weight",
                "q_net.q_net.4.bias",
                "q_net.q_net.4.weight"
            ]
        );
        assert_eq!(p[1].shape, vec![128, 62]);
    }
}
