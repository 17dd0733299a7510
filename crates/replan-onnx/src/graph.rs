//! The ONNX graph of a [`QMlp`]: `Gemm` (+ `Relu`) per layer, weights as initializers.

use replan_dqn::{QMlp, history_of_input};
use replan_pomdp::OBS_DIM;

use crate::error::OnnxError;
use crate::export::Source;
use crate::onnx::{
    AttributeProto, GraphProto, ModelProto, NodeProto, OperatorSetIdProto, StringStringEntryProto,
    TensorProto, TensorShapeProto, TypeProto, ValueInfoProto, attribute_proto::AttributeType,
    tensor_proto::DataType, tensor_shape_proto::Dimension, tensor_shape_proto::dimension,
    type_proto,
};

/// The opset of the default (`ai.onnx`) domain the graph uses: `Gemm`-13 and `Relu`-13 (at
/// this opset both take float32 and `Gemm`'s bias is optional and broadcast).
pub const OPSET: i64 = 13;
/// The ONNX IR version written (7, `IR_VERSION_2020_5_8`: ONNX 1.8's, the first with opset 13).
pub const IR_VERSION: i64 = 7;
/// The input's name: `(N, 62 (k + 1))` float32.
pub const INPUT: &str = "obs";
/// The output's name: `(N, 2)` float32, Q(keep) and Q(replan).
pub const OUTPUT: &str = "q";
/// The symbolic batch dimension of the input and the output.
const BATCH: &str = "N";

/// The ONNX model of a replanning Q-network: input [`INPUT`], output [`OUTPUT`], layer `l`'s
/// weight and bias as the initializers `fc{l}.weight` (`[out, in]`) and `fc{l}.bias`.
///
/// # Errors
/// [`OnnxError::NotAPolicy`] when the network does not map `62 (k + 1)` inputs to 2 actions.
pub fn policy_model(net: &QMlp, source: &Source) -> Result<ModelProto, OnnxError> {
    let k = history_of_input(net.in_dim(), OBS_DIM)
        .filter(|_| net.out_dim() == 2)
        .ok_or_else(|| OnnxError::NotAPolicy {
            detail: format!(
                "{}: a network of {} inputs and {} outputs (expected 62 (k + 1) inputs and 2 outputs)",
                source.file_name,
                net.in_dim(),
                net.out_dim()
            ),
        })?;
    let n = net.layers().len();
    let mut nodes = Vec::with_capacity(2 * n);
    let mut initializers = Vec::with_capacity(2 * n);
    let mut x = INPUT.to_string();
    for (l, layer) in net.layers().iter().enumerate() {
        let (w, b) = (format!("fc{l}.weight"), format!("fc{l}.bias"));
        initializers.push(tensor(&w, &[layer.out_dim, layer.in_dim], &layer.weight));
        initializers.push(tensor(&b, &[layer.out_dim], &layer.bias));
        let last = l + 1 == n;
        let y = if last {
            OUTPUT.to_string()
        } else {
            format!("fc{l}")
        };
        nodes.push(NodeProto {
            input: vec![x, w, b],
            output: vec![y.clone()],
            name: format!("gemm_{l}"),
            op_type: "Gemm".into(),
            attribute: vec![AttributeProto {
                name: "transB".into(),
                r#type: AttributeType::Int.into(),
                i: 1,
                ..Default::default()
            }],
            ..Default::default()
        });
        x = y;
        if !last {
            let r = format!("relu{l}");
            nodes.push(NodeProto {
                input: vec![x],
                output: vec![r.clone()],
                name: format!("relu_{l}"),
                op_type: "Relu".into(),
                ..Default::default()
            });
            x = r;
        }
    }
    let graph = GraphProto {
        node: nodes,
        name: "replan_policy".into(),
        initializer: initializers,
        doc_string: format!(
            "Q-network of a replanning policy: obs (N, {in_dim}) -> q (N, 2) = Q(keep), Q(replan)",
            in_dim = net.in_dim()
        ),
        input: vec![value_info(INPUT, net.in_dim())],
        output: vec![value_info(OUTPUT, 2)],
        ..Default::default()
    };
    Ok(ModelProto {
        ir_version: IR_VERSION,
        opset_import: vec![OperatorSetIdProto {
            domain: String::new(),
            version: OPSET,
        }],
        producer_name: "replan".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        doc_string: "When to replan? A DQN replanning policy; action = argmax q, keep on a tie \
                     (docs/onnx.md)"
            .into(),
        graph: Some(graph),
        metadata_props: metadata(k, source),
        ..Default::default()
    })
}

/// The model's `metadata_props`, in a fixed order.
fn metadata(k: usize, source: &Source) -> Vec<StringStringEntryProto> {
    let entries = [
        ("history", k.to_string()),
        ("obs_dim", OBS_DIM.to_string()),
        (
            "input_layout",
            format!(
                "obs row = [o_t, o_(t-1), .., o_(t-k)] with k = {k}: the current and the k \
                 previous observations of the episode ({OBS_DIM} values each), newest first, \
                 padded at the episode's start with its first observation"
            ),
        ),
        (
            "actions",
            "q[:, 0] = Q(keep), q[:, 1] = Q(replan); action 1 (replan) when q[1] > q[0], \
             else 0 (keep; a tie keeps)"
                .to_string(),
        ),
        ("producer", format!("replan {}", env!("CARGO_PKG_VERSION"))),
        ("source_file", source.file_name.clone()),
        ("source_sha256", source.sha256.clone()),
        ("source_format", source.format.clone()),
    ];
    entries
        .into_iter()
        .map(|(key, value)| StringStringEntryProto {
            key: key.into(),
            value,
        })
        .collect()
}

/// A float32 initializer.
fn tensor(name: &str, dims: &[usize], values: &[f32]) -> TensorProto {
    TensorProto {
        dims: dims.iter().map(|&d| d as i64).collect(),
        data_type: DataType::Float.into(),
        float_data: values.to_vec(),
        name: name.into(),
        ..Default::default()
    }
}

/// A float32 tensor of shape `(N, width)`.
fn value_info(name: &str, width: usize) -> ValueInfoProto {
    let dim = |value| Dimension {
        value: Some(value),
        ..Default::default()
    };
    ValueInfoProto {
        name: name.into(),
        r#type: Some(TypeProto {
            value: Some(type_proto::Value::TensorType(type_proto::Tensor {
                elem_type: DataType::Float.into(),
                shape: Some(TensorShapeProto {
                    dim: vec![
                        dim(dimension::Value::DimParam(BATCH.into())),
                        dim(dimension::Value::DimValue(width as i64)),
                    ],
                }),
            })),
            ..Default::default()
        }),
        ..Default::default()
    }
}
