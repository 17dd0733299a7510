//! `DqnPolicy`: the greedy Q-network as a `ReplanPolicy` (name `dqn`).
//!
//! Loads our `model.safetensors` (or a checkpoint directory holding one; `checkpoint.json`
//! next to it is read when present) or a Stable-Baselines3 zip. The format is told by the
//! content (zip magic `PK`, or a safetensors header), never by the extension.

use std::path::{Path, PathBuf};

use replan_pomdp::{Action, OBS_DIM, PolicyContext, ReplanPolicy};

use crate::checkpoint::{
    self, CheckpointMeta, META_FILE, MODEL_FILE, SafetensorsSource, mlp_from_source,
};
use crate::error::DqnError;
use crate::mlp_infer::QMlp;
use crate::params::ONLINE_PREFIX;
use crate::sb3::load_sb3;

/// Model file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelFormat {
    Sb3Zip,
    Safetensors,
}

/// Tells the format from the first bytes.
pub(crate) fn sniff_format(bytes: &[u8]) -> Option<ModelFormat> {
    if bytes.starts_with(b"PK\x03\x04") || bytes.starts_with(b"PK\x05\x06") {
        return Some(ModelFormat::Sb3Zip);
    }
    if bytes.len() >= 9 {
        let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes"));
        if n >= 2 && n <= (bytes.len() - 8) as u64 && bytes[8] == b'{' {
            return Some(ModelFormat::Safetensors);
        }
    }
    None
}

/// Loads the online Q-network from a model file (either format) or checkpoint directory.
/// `expect_in`/`expect_out` check the observation and action counts.
pub fn load_qmlp(
    path: &Path,
    expect_in: Option<usize>,
    expect_out: Option<usize>,
) -> Result<(QMlp, ModelFormat), DqnError> {
    let file = model_file(path);
    let bytes = checkpoint::read_file(&file)?;
    match sniff_format(&bytes) {
        Some(ModelFormat::Sb3Zip) => Ok((
            load_sb3(&file, &bytes, expect_in, expect_out)?.online,
            ModelFormat::Sb3Zip,
        )),
        Some(ModelFormat::Safetensors) => {
            let src = SafetensorsSource::new(&file, &bytes)?;
            Ok((
                mlp_from_source(&src, &file, ONLINE_PREFIX, expect_in, expect_out)?,
                ModelFormat::Safetensors,
            ))
        }
        None => Err(DqnError::UnknownFormat { path: file }),
    }
}

fn model_file(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join(MODEL_FILE)
    } else {
        path.to_path_buf()
    }
}

/// Greedy DQN replanning policy.
#[derive(Debug, Clone)]
pub struct DqnPolicy {
    net: QMlp,
    format: Option<ModelFormat>,
    meta: Option<CheckpointMeta>,
}

impl DqnPolicy {
    /// Loads a policy; the network must map 62 observations to 2 actions.
    pub fn load(path: &Path) -> Result<Self, DqnError> {
        let (net, format) = load_qmlp(path, Some(OBS_DIM), Some(2))?;
        let file = model_file(path);
        let meta_path = file.parent().unwrap_or(Path::new(".")).join(META_FILE);
        let meta = if format == ModelFormat::Safetensors && meta_path.is_file() {
            Some(checkpoint::read_meta(&meta_path)?)
        } else {
            None
        };
        Ok(DqnPolicy {
            net,
            format: Some(format),
            meta,
        })
    }

    /// A policy from an in-memory network (62 inputs, 2 outputs).
    pub fn from_qmlp(net: QMlp) -> Result<Self, DqnError> {
        if net.in_dim() != OBS_DIM || net.out_dim() != 2 {
            return Err(DqnError::Config {
                field: "net",
                detail: format!(
                    "expected 62 inputs and 2 outputs, found {} and {}",
                    net.in_dim(),
                    net.out_dim()
                ),
            });
        }
        Ok(DqnPolicy {
            net,
            format: None,
            meta: None,
        })
    }

    /// The network.
    pub fn net(&self) -> &QMlp {
        &self.net
    }

    /// The loaded file's format (None when built in memory).
    pub fn format(&self) -> Option<ModelFormat> {
        self.format
    }

    /// checkpoint.json next to a safetensors model, if there was one.
    pub fn meta(&self) -> Option<&CheckpointMeta> {
        self.meta.as_ref()
    }

    /// Q(s, keep), Q(s, replan).
    pub fn q_values(&self, obs: &[f32; OBS_DIM]) -> [f32; 2] {
        let mut q = [0f32; 2];
        self.net.q_values_into(obs, &mut q);
        q
    }
}

impl ReplanPolicy for DqnPolicy {
    fn name(&self) -> String {
        "dqn".into()
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        Action::from_index(self.net.act(ctx.obs))
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(self.clone()))
    }
}
