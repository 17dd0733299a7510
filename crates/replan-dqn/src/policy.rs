//! `DqnPolicy`: the greedy Q-network as a `ReplanPolicy` (name `dqn`).
//!
//! Loads our `model.safetensors` (or a checkpoint directory holding one; `checkpoint.json`
//! next to it is read when present) or a Stable-Baselines3 zip. The format is told by the
//! content (zip magic `PK`, or a safetensors header), never by the extension.

use std::path::{Path, PathBuf};

use replan_pomdp::{Action, OBS_DIM, PolicyContext, ReplanPolicy};

use crate::checkpoint::{
    self, CheckpointMeta, InputWidth, META_FILE, MODEL_FILE, SafetensorsSource, mlp_from_source,
};
use crate::error::DqnError;
use crate::history::{MAX_HISTORY, ObsHistory, history_of_input};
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
    load_qmlp_width(path, expect_in.into(), expect_out)
}

/// [`load_qmlp`] with any accepted input width (a history model's `62 (k + 1)`).
pub fn load_qmlp_width(
    path: &Path,
    expect_in: InputWidth,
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

/// Greedy DQN replanning policy. A network of `62 (k + 1)` inputs reads the current and the
/// `k` previous observations of the episode ([`ObsHistory`](crate::ObsHistory)).
#[derive(Debug, Clone)]
pub struct DqnPolicy {
    net: QMlp,
    format: Option<ModelFormat>,
    meta: Option<CheckpointMeta>,
    history: ObsHistory,
}

/// The history of a network's input width, or the error naming what is expected.
fn history_of(net: &QMlp, path: &Path) -> Result<usize, DqnError> {
    history_of_input(net.in_dim(), OBS_DIM).ok_or_else(|| DqnError::WrongShape {
        path: path.to_path_buf(),
        name: "the first layer's weight".into(),
        expected: format!(
            "[_, 62 (k + 1)] for an observation of 62 values and a history of k <= {MAX_HISTORY}"
        ),
        found: vec![net.layers()[0].out_dim, net.in_dim()],
    })
}

impl DqnPolicy {
    /// Loads a policy; the network must map `62 (k + 1)` inputs (k >= 0 observations of
    /// history) to 2 actions.
    pub fn load(path: &Path) -> Result<Self, DqnError> {
        let (net, format) = load_qmlp_width(path, InputWidth::Stacked(OBS_DIM), Some(2))?;
        let file = model_file(path);
        let k = history_of(&net, &file)?;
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
            history: ObsHistory::new(OBS_DIM, k),
        })
    }

    /// A policy from an in-memory network (`62 (k + 1)` inputs, 2 outputs).
    pub fn from_qmlp(net: QMlp) -> Result<Self, DqnError> {
        let k = history_of_input(net.in_dim(), OBS_DIM);
        let Some(k) = k.filter(|_| net.out_dim() == 2) else {
            return Err(DqnError::Config {
                field: "net",
                detail: format!(
                    "expected 62 (k + 1) inputs (k <= {MAX_HISTORY}) and 2 outputs, found {} and {}",
                    net.in_dim(),
                    net.out_dim()
                ),
            });
        };
        Ok(DqnPolicy {
            net,
            format: None,
            meta: None,
            history: ObsHistory::new(OBS_DIM, k),
        })
    }

    /// The number of previous observations the network reads (0: the paper's network).
    pub fn history(&self) -> usize {
        self.history.k()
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

    /// Q(s, keep), Q(s, replan) of a network input (`62 (k + 1)` values: see
    /// [`DqnPolicy::history`]).
    ///
    /// # Panics
    /// When `input` is not the network's input width.
    pub fn q_values(&self, input: &[f32]) -> [f32; 2] {
        assert_eq!(input.len(), self.net.in_dim(), "network input width");
        let mut q = [0f32; 2];
        self.net.q_values_into(input, &mut q);
        q
    }

    /// Takes in the episode's next observation and returns Q(s, keep), Q(s, replan) of the
    /// stacked input (what [`ReplanPolicy::act`] decides on).
    pub fn observe(&mut self, obs: &[f32; OBS_DIM]) -> [f32; 2] {
        let input = self.history.push(obs);
        let mut q = [0f32; 2];
        self.net.q_values_into(input, &mut q);
        q
    }
}

impl ReplanPolicy for DqnPolicy {
    fn name(&self) -> String {
        "dqn".into()
    }

    fn reset(&mut self, _seed: u64) {
        self.history.reset();
    }

    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        if self.history.k() == 0 {
            return Action::from_index(self.net.act(ctx.obs));
        }
        let input = self.history.push(ctx.obs);
        Action::from_index(self.net.act(input))
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(self.clone()))
    }
}
