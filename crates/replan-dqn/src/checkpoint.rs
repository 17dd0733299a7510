//! Checkpoint files (all written atomically: temp file in the same directory + rename).
//!
//! A checkpoint directory holds
//! - `model.safetensors`: online (`q_net.q_net.*`) and target (`q_net_target.q_net.*`) weights,
//!   f32, SB3's key names;
//! - `checkpoint.json`: [`CheckpointMeta`] (config, counters, run description, resume state);
//! - for resumable checkpoints also a state folder `resume-N` (N = transitions collected) with
//!   its own `model.safetensors`, `optimizer.safetensors` (Adam moments `adam.m.NAME`,
//!   `adam.v.NAME`) and `replay.bin` (see `replay::codec`).
//!
//! `checkpoint.json` is written last and names its state folder; older state folders are
//! removed only after it. A kill at any point (SIGKILL included) therefore leaves either the
//! previous checkpoint or the new one complete, never a mix of the two. Checkpoints of the
//! first layout (state files beside checkpoint.json, no folder named) are still read.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::adam::Adam;
use crate::config::DqnConfig;
use crate::error::DqnError;
use crate::mlp_infer::{Dense, QMlp};
use crate::params::{
    ONLINE_PREFIX, TARGET_PREFIX, dims_of, param_name, param_values, sorted_params,
};
use crate::replay::PendingStep;

/// File names inside a checkpoint directory.
pub const MODEL_FILE: &str = "model.safetensors";
pub const META_FILE: &str = "checkpoint.json";
pub const OPTIMIZER_FILE: &str = "optimizer.safetensors";
pub const REPLAY_FILE: &str = "replay.bin";
/// Name prefix of a resumable checkpoint's state folder (`resume-N`).
pub const STATE_DIR_PREFIX: &str = "resume-";
/// Format tag of checkpoint.json.
pub(crate) const FORMAT: &str = "replan-dqn-checkpoint/1";

/// What the run was trained on (opaque to this crate; filled by the binary).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunMeta {
    /// Description of the observation layout, e.g. `goal2,scan40,traj10,path10`.
    pub obs_layout: String,
    pub global_planner: String,
    pub local_planner: String,
    pub map: String,
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// Env transitions collected.
    pub num_timesteps: u64,
    /// Vector steps taken.
    pub vector_steps: u64,
    /// Gradient steps taken.
    pub n_updates: u64,
    /// Finished episodes over all envs.
    pub episodes: u64,
}

/// One finished episode (Monitor statistics).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStat {
    pub reward: f64,
    pub length: u64,
    pub success: bool,
}

/// An environment's in-progress episode at a vector-step boundary. Environments cannot be
/// serialised, so resuming calls `reset(seed)` and replays `actions`; the resulting
/// observation must equal `obs` bit for bit (the `Env` must be deterministic given the seed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvResume {
    /// Episodes this env has finished.
    pub episode: u64,
    /// Seed of the current episode.
    pub seed: u64,
    /// Actions taken so far in the current episode.
    pub actions: Vec<u32>,
    pub ep_reward: f64,
    pub ep_len: u64,
    /// Current observation.
    pub obs: Vec<f32>,
}

/// Everything needed to continue a run exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResumeState {
    /// The state folder (`resume-N`) holding model, optimizer and replay; None in the first
    /// layout, whose files sit beside checkpoint.json.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dir: Option<String>,
    pub epsilon: f64,
    pub adam_t: u64,
    /// ChaCha8 word positions (decimal strings: JSON has no u128).
    pub exploration_word_pos: String,
    pub replay_word_pos: String,
    pub next_log_at: u64,
    pub last_loss: Option<f64>,
    pub ep_buffer: VecDeque<EpisodeStat>,
    pub envs: Vec<EnvResume>,
    /// n-step replay (`n_step > 1`): the vector steps whose windows are still open, oldest
    /// first (absent for 1-step runs and in older checkpoints).
    #[serde(default, skip_serializing_if = "VecDeque::is_empty")]
    pub n_step_pending: VecDeque<PendingStep>,
}

/// Contents of checkpoint.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointMeta {
    pub format: String,
    pub config: DqnConfig,
    pub meta: RunMeta,
    pub seed: u64,
    pub obs_dim: usize,
    pub num_actions: usize,
    pub counters: Counters,
    /// PER beta at the checkpoint (None for uniform replay).
    pub beta: Option<f64>,
    /// Whether the run finished (total_timesteps reached).
    pub finished: bool,
    /// Present when optimizer.safetensors and replay.bin were written too.
    pub resume: Option<ResumeState>,
}

/// Writes `bytes` to `path` atomically ([`nav_world::write_atomic`]), creating the folder first.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), DqnError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| DqnError::io(dir, e))?;
    nav_world::write_atomic(path, bytes).map_err(|e| DqnError::io(path, e))
}

fn le_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn serialize_tensors(
    path: &Path,
    named: Vec<(String, Vec<usize>, Vec<u8>)>,
) -> Result<Vec<u8>, DqnError> {
    let views: Vec<(String, TensorView<'_>)> = named
        .iter()
        .map(|(n, s, b)| TensorView::new(Dtype::F32, s.clone(), b).map(|v| (n.clone(), v)))
        .collect::<Result<_, _>>()
        .map_err(|e| DqnError::Safetensors {
            path: path.to_path_buf(),
            detail: e.to_string(),
        })?;
    safetensors::tensor::serialize(views, None).map_err(|e| DqnError::Safetensors {
        path: path.to_path_buf(),
        detail: e.to_string(),
    })
}

fn net_tensors(m: &QMlp, prefix: &str) -> Vec<(String, Vec<usize>, Vec<u8>)> {
    sorted_params(&dims_of(m), prefix)
        .into_iter()
        .map(|p| {
            let b = le_bytes(param_values(m, &p));
            (p.name, p.shape, b)
        })
        .collect()
}

/// The bytes of model.safetensors for an online and a target network.
pub(crate) fn model_bytes(online: &QMlp, target: &QMlp) -> Result<Vec<u8>, DqnError> {
    let mut t = net_tensors(online, ONLINE_PREFIX);
    t.extend(net_tensors(target, TARGET_PREFIX));
    serialize_tensors(Path::new(MODEL_FILE), t)
}

/// Writes model.safetensors.
pub fn write_model(path: &Path, online: &QMlp, target: &QMlp) -> Result<(), DqnError> {
    write_atomic(path, &model_bytes(online, target)?)
}

/// Writes optimizer.safetensors (Adam moments, sorted-name order of the online net).
pub(crate) fn write_optimizer(path: &Path, online: &QMlp, adam: &Adam) -> Result<(), DqnError> {
    let params = sorted_params(&dims_of(online), ONLINE_PREFIX);
    let mut t = Vec::new();
    for (k, p) in params.iter().enumerate() {
        t.push((
            format!("adam.m.{}", p.name),
            p.shape.clone(),
            le_bytes(&adam.m[k]),
        ));
        t.push((
            format!("adam.v.{}", p.name),
            p.shape.clone(),
            le_bytes(&adam.v[k]),
        ));
    }
    write_atomic(path, &serialize_tensors(path, t)?)
}

/// Reads a file fully.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, DqnError> {
    std::fs::read(path).map_err(|e| DqnError::io(path, e))
}

fn st_err(path: &Path, e: impl ToString) -> DqnError {
    DqnError::Safetensors {
        path: path.to_path_buf(),
        detail: e.to_string(),
    }
}

/// A tensor's shape and values.
pub(crate) type ShapedValues = (Vec<usize>, Vec<f32>);

/// A named f32 tensor source (safetensors file or a torch state dict).
pub(crate) trait TensorSource {
    /// The tensor's shape and values, or None if absent. Err for a present tensor of another dtype.
    fn get(&self, name: &str) -> Result<Option<ShapedValues>, DqnError>;
}

/// A parsed safetensors file.
pub(crate) struct SafetensorsSource<'a> {
    path: PathBuf,
    st: SafeTensors<'a>,
}

impl<'a> SafetensorsSource<'a> {
    /// Parses `bytes` read from `path`.
    pub(crate) fn new(path: &Path, bytes: &'a [u8]) -> Result<Self, DqnError> {
        Ok(SafetensorsSource {
            path: path.to_path_buf(),
            st: SafeTensors::deserialize(bytes).map_err(|e| st_err(path, e))?,
        })
    }
}

impl TensorSource for SafetensorsSource<'_> {
    fn get(&self, name: &str) -> Result<Option<ShapedValues>, DqnError> {
        let Ok(v) = self.st.tensor(name) else {
            return Ok(None);
        };
        if v.dtype() != Dtype::F32 {
            return Err(DqnError::WrongShape {
                path: self.path.clone(),
                name: name.to_string(),
                expected: format!("dtype F32, found {:?}", v.dtype()),
                found: v.shape().to_vec(),
            });
        }
        let vals = v
            .data()
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        Ok(Some((v.shape().to_vec(), vals)))
    }
}

/// The input widths a loader accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputWidth {
    Any,
    Exactly(usize),
    /// `d (k + 1)`: observations of `d` values with a history of `k <= MAX_HISTORY`.
    Stacked(usize),
}

impl InputWidth {
    fn accepts(self, w: usize) -> bool {
        match self {
            InputWidth::Any => true,
            InputWidth::Exactly(i) => w == i,
            InputWidth::Stacked(d) => crate::history::history_of_input(w, d).is_some(),
        }
    }

    fn describe(self) -> String {
        match self {
            InputWidth::Any => "[out, in]".into(),
            InputWidth::Exactly(i) => format!("[_, {i}]"),
            InputWidth::Stacked(d) => format!(
                "[_, {d} (k + 1)] (k <= {} previous observations)",
                crate::history::MAX_HISTORY
            ),
        }
    }
}

impl From<Option<usize>> for InputWidth {
    fn from(v: Option<usize>) -> Self {
        v.map_or(InputWidth::Any, InputWidth::Exactly)
    }
}

/// Builds an MLP from `prefix.{0,2,4..}.{weight,bias}`: layers are read while a weight exists;
/// a missing bias, a broken chain, or (when given) the wrong input/output size is an error.
pub(crate) fn mlp_from_source(
    src: &dyn TensorSource,
    path: &Path,
    prefix: &str,
    expect_in: impl Into<InputWidth>,
    expect_out: Option<usize>,
) -> Result<QMlp, DqnError> {
    let expect_in = expect_in.into();
    let mut layers: Vec<Dense> = Vec::new();
    loop {
        let k = layers.len();
        let wname = param_name(prefix, k, false);
        let Some((ws, w)) = src.get(&wname)? else {
            if k == 0 {
                return Err(DqnError::MissingTensor {
                    path: path.to_path_buf(),
                    name: wname,
                });
            }
            break;
        };
        let want_in = if k == 0 {
            expect_in
        } else {
            InputWidth::Exactly(layers[k - 1].out_dim)
        };
        let ok = ws.len() == 2 && want_in.accepts(ws[1]);
        if !ok {
            return Err(DqnError::WrongShape {
                path: path.to_path_buf(),
                name: wname,
                expected: want_in.describe(),
                found: ws,
            });
        }
        let bname = param_name(prefix, k, true);
        let Some((bs, b)) = src.get(&bname)? else {
            return Err(DqnError::MissingTensor {
                path: path.to_path_buf(),
                name: bname,
            });
        };
        if bs != [ws[0]] {
            return Err(DqnError::WrongShape {
                path: path.to_path_buf(),
                name: bname,
                expected: format!("[{}]", ws[0]),
                found: bs,
            });
        }
        layers.push(Dense {
            out_dim: ws[0],
            in_dim: ws[1],
            weight: w,
            bias: b,
        });
    }
    if let Some(o) = expect_out {
        let last = layers.len() - 1;
        if layers[last].out_dim != o {
            return Err(DqnError::WrongShape {
                path: path.to_path_buf(),
                name: param_name(prefix, last, false),
                expected: format!("[{o}, _]"),
                found: vec![layers[last].out_dim, layers[last].in_dim],
            });
        }
    }
    QMlp::new(layers).map_err(|detail| DqnError::Checkpoint {
        path: path.to_path_buf(),
        detail,
    })
}

/// The online network and, when its tensors are present, the target network of a source
/// (safetensors or an SB3 state dict); the target must match the online shape.
pub(crate) fn online_and_target(
    src: &dyn TensorSource,
    path: &Path,
    expect_in: InputWidth,
    expect_out: Option<usize>,
) -> Result<(QMlp, Option<QMlp>), DqnError> {
    let online = mlp_from_source(src, path, ONLINE_PREFIX, expect_in, expect_out)?;
    let target = match src.get(&param_name(TARGET_PREFIX, 0, false))? {
        Some(_) => Some(mlp_from_source(
            src,
            path,
            TARGET_PREFIX,
            Some(online.in_dim()),
            Some(online.out_dim()),
        )?),
        None => None,
    };
    Ok((online, target))
}

/// Reads model.safetensors: (online, target). The target is None if absent.
pub(crate) fn read_model(path: &Path) -> Result<(QMlp, Option<QMlp>), DqnError> {
    let bytes = read_file(path)?;
    let src = SafetensorsSource::new(path, &bytes)?;
    online_and_target(&src, path, InputWidth::Any, None)
}

/// Reads optimizer.safetensors into an Adam for `online`'s parameters.
pub(crate) fn read_optimizer(path: &Path, online: &QMlp, mut adam: Adam) -> Result<Adam, DqnError> {
    let bytes = read_file(path)?;
    let src = SafetensorsSource::new(path, &bytes)?;
    for (k, p) in sorted_params(&dims_of(online), ONLINE_PREFIX)
        .iter()
        .enumerate()
    {
        for (which, dst) in [("m", &mut adam.m[k]), ("v", &mut adam.v[k])] {
            let name = format!("adam.{which}.{}", p.name);
            let Some((shape, vals)) = src.get(&name)? else {
                return Err(DqnError::MissingTensor {
                    path: path.to_path_buf(),
                    name,
                });
            };
            if shape != p.shape {
                return Err(DqnError::WrongShape {
                    path: path.to_path_buf(),
                    name,
                    expected: format!("{:?}", p.shape),
                    found: shape,
                });
            }
            *dst = vals;
        }
    }
    Ok(adam)
}

/// Reads checkpoint.json.
pub fn read_meta(path: &Path) -> Result<CheckpointMeta, DqnError> {
    let bytes = read_file(path)?;
    let meta: CheckpointMeta =
        serde_json::from_slice(&bytes).map_err(|e| DqnError::Checkpoint {
            path: path.to_path_buf(),
            detail: e.to_string(),
        })?;
    if meta.format != FORMAT {
        return Err(DqnError::Checkpoint {
            path: path.to_path_buf(),
            detail: format!("format `{}`, expected `{FORMAT}`", meta.format),
        });
    }
    Ok(meta)
}

/// The folder holding a resumable checkpoint's model, optimizer and replay files.
pub(crate) fn state_dir(dir: &Path, rs: &ResumeState) -> Result<PathBuf, DqnError> {
    match &rs.dir {
        None => Ok(dir.to_path_buf()),
        Some(d) if d.starts_with(STATE_DIR_PREFIX) && !d.contains(['/', '\\']) => Ok(dir.join(d)),
        Some(d) => Err(DqnError::Checkpoint {
            path: dir.join(META_FILE),
            detail: format!("resume.dir `{d}` is not a {STATE_DIR_PREFIX}N folder name"),
        }),
    }
}

/// Removes state folders other than `keep` and the first layout's state files, which the
/// checkpoint.json just written no longer refers to.
pub fn remove_stale_states(dir: &Path, keep: Option<&str>) -> Result<(), DqnError> {
    let entries = std::fs::read_dir(dir).map_err(|e| DqnError::io(dir, e))?;
    for e in entries {
        let e = e.map_err(|e| DqnError::io(dir, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let path = e.path();
        if name.starts_with(STATE_DIR_PREFIX) && Some(name.as_str()) != keep && path.is_dir() {
            std::fs::remove_dir_all(&path).map_err(|e| DqnError::io(&path, e))?;
        } else if name == OPTIMIZER_FILE || name == REPLAY_FILE {
            std::fs::remove_file(&path).map_err(|e| DqnError::io(&path, e))?;
        }
    }
    Ok(())
}

/// Writes checkpoint.json.
pub(crate) fn write_meta(path: &Path, meta: &CheckpointMeta) -> Result<(), DqnError> {
    let s = serde_json::to_vec_pretty(meta).map_err(|e| DqnError::Checkpoint {
        path: path.to_path_buf(),
        detail: e.to_string(),
    })?;
    write_atomic(path, &s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::init::pytorch_default_init;

    #[test]
    fn model_round_trip_and_atomic_write() {
        let dir = tempfile::tempdir().unwrap();
        let a = pytorch_default_init(&[62, 16, 2], 1);
        let b = pytorch_default_init(&[62, 16, 2], 2);
        let p = dir.path().join(MODEL_FILE);
        write_model(&p, &a, &b).unwrap();
        let (a2, b2) = read_model(&p).unwrap();
        assert_eq!(a2, a);
        assert_eq!(b2.unwrap(), b);
        // no temp file left behind
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1);
        // deterministic bytes
        assert_eq!(model_bytes(&a, &b).unwrap(), model_bytes(&a, &b).unwrap());
    }
}
