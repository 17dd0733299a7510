//! The exported bytes decode, with the same prost types, to the graph the crate documents:
//! initializers equal to the network's weights, `obs (N, in) -> q (N, 2)`, the metadata; the
//! export is deterministic; bad models and outputs are one-line errors and write nothing.

use std::path::Path;

use replan_dqn::{QMlp, pytorch_default_init, write_model};
use replan_onnx::onnx::{ModelProto, TensorProto, tensor_shape_proto::dimension, type_proto};
use replan_onnx::{INPUT, IR_VERSION, OPSET, OUTPUT, OnnxError, decode, export};

fn model_file(dir: &Path, dims: &[usize], seed: u64) -> (std::path::PathBuf, QMlp) {
    let net = pytorch_default_init(dims, seed);
    let path = dir.join("model.safetensors");
    write_model(&path, &net, &net).unwrap();
    (path, net)
}

fn floats(t: &TensorProto) -> &[f32] {
    assert_eq!(t.data_type, 1, "FLOAT");
    &t.float_data
}

fn meta<'a>(m: &'a ModelProto, key: &str) -> &'a str {
    let e = m.metadata_props.iter().find(|e| e.key == key);
    &e.unwrap_or_else(|| panic!("metadata {key}")).value
}

fn shape(v: &replan_onnx::onnx::ValueInfoProto) -> Vec<String> {
    let Some(type_proto::Value::TensorType(t)) = v.r#type.as_ref().unwrap().value.as_ref() else {
        panic!("tensor type");
    };
    assert_eq!(t.elem_type, 1, "float32");
    let dims = &t.shape.as_ref().unwrap().dim;
    dims.iter()
        .map(|d| match d.value.as_ref().unwrap() {
            dimension::Value::DimValue(v) => v.to_string(),
            dimension::Value::DimParam(p) => p.clone(),
        })
        .collect()
}

#[test]
fn exported_graph_decodes_to_the_networks_weights() {
    let dir = tempfile::tempdir().unwrap();
    let (model, net) = model_file(dir.path(), &[248, 16, 8, 2], 7);
    let out = dir.path().join("p.onnx");
    let e = export(&model, &out, false).unwrap();
    assert_eq!((e.history, e.in_dim, e.layers), (3, 248, 3));
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(e.bytes, bytes.len());
    let m = decode(&bytes).unwrap();
    assert_eq!(m.ir_version, IR_VERSION);
    assert_eq!(m.opset_import.len(), 1);
    assert_eq!(
        (m.opset_import[0].domain.as_str(), m.opset_import[0].version),
        ("", OPSET)
    );
    assert_eq!(m.producer_name, "replan");
    let g = m.graph.as_ref().unwrap();
    assert_eq!(g.input.len(), 1);
    assert_eq!(g.input[0].name, INPUT);
    assert_eq!(shape(&g.input[0]), ["N", "248"]);
    assert_eq!(g.output.len(), 1);
    assert_eq!(g.output[0].name, OUTPUT);
    assert_eq!(shape(&g.output[0]), ["N", "2"]);
    // Initializers: each layer's weight [out, in] and bias, in order, equal to the network's.
    assert_eq!(g.initializer.len(), 2 * net.layers().len());
    for (l, layer) in net.layers().iter().enumerate() {
        let (w, b) = (&g.initializer[2 * l], &g.initializer[2 * l + 1]);
        assert_eq!(w.name, format!("fc{l}.weight"));
        assert_eq!(w.dims, [layer.out_dim as i64, layer.in_dim as i64]);
        assert_eq!(floats(w), layer.weight.as_slice());
        assert_eq!(b.name, format!("fc{l}.bias"));
        assert_eq!(b.dims, [layer.out_dim as i64]);
        assert_eq!(floats(b), layer.bias.as_slice());
    }
    // Gemm (transB = 1) then Relu per hidden layer; the last Gemm writes q.
    let ops: Vec<&str> = g.node.iter().map(|n| n.op_type.as_str()).collect();
    assert_eq!(ops, ["Gemm", "Relu", "Gemm", "Relu", "Gemm"]);
    assert_eq!(g.node[0].input, [INPUT, "fc0.weight", "fc0.bias"]);
    assert_eq!(g.node[4].output, [OUTPUT]);
    for gemm in g.node.iter().filter(|n| n.op_type == "Gemm") {
        assert_eq!(gemm.attribute.len(), 1);
        assert_eq!(
            (gemm.attribute[0].name.as_str(), gemm.attribute[0].i),
            ("transB", 1)
        );
    }
    // Metadata.
    assert_eq!(meta(&m, "history"), "3");
    assert_eq!(meta(&m, "obs_dim"), "62");
    assert!(meta(&m, "actions").contains("q[1] > q[0]"));
    assert!(meta(&m, "producer").starts_with("replan "));
    assert_eq!(meta(&m, "source_file"), "model.safetensors");
    assert_eq!(meta(&m, "source_format"), "safetensors");
    let sha = meta(&m, "source_sha256");
    assert_eq!(sha.len(), 64);
    assert_eq!(sha, e.source.sha256);
}

#[test]
fn export_is_deterministic_and_a_checkpoint_folder_is_its_model() {
    let dir = tempfile::tempdir().unwrap();
    let (model, _) = model_file(dir.path(), &[62, 32, 32, 2], 1);
    let (a, b, c) = (
        dir.path().join("a.onnx"),
        dir.path().join("b.onnx"),
        dir.path().join("c.onnx"),
    );
    export(&model, &a, false).unwrap();
    export(&model, &b, false).unwrap();
    export(dir.path(), &c, false).unwrap();
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap());
    assert_eq!(bytes, std::fs::read(&c).unwrap());
    assert_eq!(meta(&decode(&bytes).unwrap(), "history"), "0");
    // An existing file is replaced only with force.
    assert!(matches!(
        export(&model, &a, false),
        Err(OnnxError::OutExists { .. })
    ));
    export(&model, &a, true).unwrap();
    assert_eq!(bytes, std::fs::read(&a).unwrap());
}

#[test]
fn bad_models_and_outputs_are_errors_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.onnx");
    let err = |model: &Path, out: &Path| {
        let e = export(model, out, false).unwrap_err().to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        e
    };
    let e = err(&dir.path().join("missing.safetensors"), &out);
    assert!(
        e.starts_with("⟨model⟩ ") && e.contains("no such file"),
        "{e}"
    );
    let junk = dir.path().join("junk.bin");
    std::fs::write(&junk, b"not a model at all").unwrap();
    assert!(err(&junk, &out).contains("unknown model format"));
    let wrong = dir.path().join("wrong");
    std::fs::create_dir(&wrong).unwrap();
    let (wrong_model, _) = model_file(&wrong, &[100, 8, 2], 3);
    let e = err(&wrong_model, &out);
    assert!(e.contains("62 (k + 1)"), "{e}");
    let (model, _) = model_file(dir.path(), &[62, 8, 2], 3);
    let e = err(&model, dir.path());
    assert!(e.starts_with("⟨out⟩ ") && e.contains("is a folder"), "{e}");
    let e = export(&model, &model, true).unwrap_err().to_string();
    assert!(e.contains("is the model file"), "{e}");
    let e = err(&model, &dir.path().join("no/such/folder/p.onnx"));
    assert!(e.contains("cannot write"), "{e}");
    assert!(!out.exists());
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("onnx"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_network_that_is_not_a_policy_is_refused() {
    let src = replan_onnx::Source {
        file_name: "m".into(),
        sha256: String::new(),
        format: "safetensors".into(),
    };
    let three_actions = pytorch_default_init(&[62, 4, 3], 0);
    assert!(matches!(
        replan_onnx::policy_model(&three_actions, &src),
        Err(OnnxError::NotAPolicy { .. })
    ));
}
