//! A model file to an `.onnx` file: checks, load, graph, encode, atomic write.

use std::path::{Path, PathBuf};

use prost::Message;
use replan_dqn::{DqnPolicy, MODEL_FILE, ModelFormat};
use sha2::{Digest, Sha256};

use crate::error::OnnxError;
use crate::graph::policy_model;
use crate::onnx::ModelProto;

/// Where an exported network came from (written to the model's `metadata_props`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    /// The model file's name (no folder: the export must not depend on where the file lies).
    pub file_name: String,
    /// SHA-256 of the model file's bytes, lowercase hex.
    pub sha256: String,
    /// `safetensors` or `sb3-zip`.
    pub format: String,
}

/// What [`export`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exported {
    /// The model file read (a checkpoint folder's `model.safetensors`).
    pub model_file: PathBuf,
    /// The number of previous observations the network reads.
    pub history: usize,
    /// The input width, `62 (k + 1)`.
    pub in_dim: usize,
    /// Linear layers.
    pub layers: usize,
    /// Bytes written.
    pub bytes: usize,
    /// The source's name, digest and format.
    pub source: Source,
}

impl std::fmt::Display for Exported {
    /// One line: the model, its shape and digest, and what was written.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (history k = {}, input {}, {} layers, sha256 {}) as ONNX opset {}, IR {} ({} bytes)",
            self.model_file.display(),
            self.history,
            self.in_dim,
            self.layers,
            &self.source.sha256[..12.min(self.source.sha256.len())],
            crate::graph::OPSET,
            crate::graph::IR_VERSION,
            self.bytes
        )
    }
}

/// The [`Source`] of a model file's bytes.
pub fn source_of(file: &Path, bytes: &[u8], format: ModelFormat) -> Source {
    Source {
        file_name: file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        sha256: Sha256::digest(bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect(),
        format: match format {
            ModelFormat::Safetensors => "safetensors",
            ModelFormat::Sb3Zip => "sb3-zip",
        }
        .into(),
    }
}

/// The protobuf bytes of a model (prost writes fields in field-number order: deterministic).
pub fn encode(model: &ModelProto) -> Vec<u8> {
    model.encode_to_vec()
}

/// A model back from its bytes.
///
/// # Errors
/// [`OnnxError::Decode`] when the bytes are not a `ModelProto`.
pub fn decode(bytes: &[u8]) -> Result<ModelProto, OnnxError> {
    Ok(ModelProto::decode(bytes)?)
}

/// Exports the policy `model` (our `model.safetensors`, a checkpoint folder holding one, or a
/// Stable-Baselines3 zip; what `--strategy dqn --model` loads) to the ONNX file `out`, written
/// atomically; an existing `out` is replaced only with `force`.
///
/// # Errors
/// Every error is bad input and comes before anything is written: `out` a folder, existing
/// without `force`, or not writable (its folder missing or read-only); the model missing,
/// unreadable or not a DQN of `62 (k + 1)` inputs and 2 actions.
pub fn export(model: &Path, out: &Path, force: bool) -> Result<Exported, OnnxError> {
    if out.is_dir() {
        return Err(OnnxError::OutIsDir { path: out.into() });
    }
    if out.exists() && !force {
        return Err(OnnxError::OutExists { path: out.into() });
    }
    if !model.exists() {
        return Err(OnnxError::MissingModel { path: model.into() });
    }
    let file = if model.is_dir() {
        model.join(MODEL_FILE)
    } else {
        model.to_path_buf()
    };
    if same_file(&file, out) {
        return Err(OnnxError::OutIsModel { path: out.into() });
    }
    let policy = DqnPolicy::load(model)?;
    // Read again for the digest: the loader takes a path. A file replaced in between is a
    // race the caller made; the digest is then of the newer bytes.
    let bytes = std::fs::read(&file).map_err(|source| {
        OnnxError::Model(replan_dqn::DqnError::Io {
            path: file.clone(),
            source,
        })
    })?;
    let format = policy.format().unwrap_or(ModelFormat::Safetensors);
    let source = source_of(&file, &bytes, format);
    let onnx = encode(&policy_model(policy.net(), &source)?);
    nav_world::write_atomic(out, &onnx).map_err(|source| OnnxError::Write {
        path: out.into(),
        source,
    })?;
    Ok(Exported {
        model_file: file,
        history: policy.history(),
        in_dim: policy.net().in_dim(),
        layers: policy.net().layers().len(),
        bytes: onnx.len(),
        source,
    })
}

/// Whether two paths name one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
