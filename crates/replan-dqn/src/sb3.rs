//! Stable-Baselines3 DQN zips (docs/original-behaviour.md §11.4): `policy.pth` inside the zip is
//! itself a torch zip
//! whose `<archive>/data.pkl` maps state-dict keys to raw little-endian float32 storages
//! `<archive>/data/<key>`. We parse the pickle (no code runs) to map keys to storages, then
//! check dtype, contiguity and sizes before reading `q_net.q_net.{0,2,4}.{weight,bias}`.

use std::collections::BTreeMap;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};

use crate::checkpoint::{ShapedValues, TensorSource};
use crate::error::DqnError;
use crate::mlp_infer::QMlp;
use crate::pickle::{TensorRef, parse_state_dict};

/// The networks of an SB3 DQN zip.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Sb3Model {
    pub online: QMlp,
    /// `q_net_target`, if present.
    pub target: Option<QMlp>,
}

fn bad_zip(path: &Path, detail: impl ToString) -> DqnError {
    DqnError::BadZip {
        path: path.to_path_buf(),
        detail: detail.to_string(),
    }
}

fn read_entry<R: Read + std::io::Seek>(
    z: &mut zip::ZipArchive<R>,
    path: &Path,
    name: &str,
) -> Result<Vec<u8>, DqnError> {
    let mut f = match z.by_name(name) {
        Ok(f) => f,
        Err(zip::result::ZipError::FileNotFound) => {
            return Err(DqnError::MissingEntry {
                path: path.to_path_buf(),
                entry: name.to_string(),
            });
        }
        Err(e) => return Err(bad_zip(path, format!("{name}: {e}"))),
    };
    let mut v = Vec::new();
    f.read_to_end(&mut v)
        .map_err(|e| bad_zip(path, format!("{name}: {e}")))?;
    Ok(v)
}

struct PthSource {
    path: PathBuf,
    tensors: BTreeMap<String, TensorRef>,
    storages: BTreeMap<String, Vec<u8>>,
}

impl TensorSource for PthSource {
    fn get(&self, name: &str) -> Result<Option<ShapedValues>, DqnError> {
        let Some(t) = self.tensors.get(name) else {
            return Ok(None);
        };
        let wrong = |expected: String| DqnError::WrongShape {
            path: self.path.clone(),
            name: name.to_string(),
            expected,
            found: t.shape.clone(),
        };
        if t.storage_type != "FloatStorage" {
            return Err(wrong(format!(
                "a FloatStorage tensor (found {})",
                t.storage_type
            )));
        }
        let mut stride = vec![1usize; t.shape.len()];
        for k in (0..t.shape.len().saturating_sub(1)).rev() {
            stride[k] = stride[k + 1] * t.shape[k + 1];
        }
        if t.stride != stride {
            return Err(wrong(format!(
                "a contiguous tensor (stride {:?}, found {:?})",
                stride, t.stride
            )));
        }
        let numel: usize = t.shape.iter().product();
        let bytes = &self.storages[&t.storage_key];
        let (a, b) = (t.offset * 4, (t.offset + numel) * 4);
        if b > bytes.len() {
            return Err(wrong(format!(
                "storage data/{} of at least {b} bytes (found {})",
                t.storage_key,
                bytes.len()
            )));
        }
        let vals = bytes[a..b]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        Ok(Some((t.shape.clone(), vals)))
    }
}

/// Loads an SB3 DQN zip (`bytes` read from `path`). `expect_in`/`expect_out` check the
/// observation and action counts of the online network.
pub(crate) fn load_sb3(
    path: &Path,
    bytes: &[u8],
    expect_in: crate::checkpoint::InputWidth,
    expect_out: Option<usize>,
) -> Result<Sb3Model, DqnError> {
    let mut outer = zip::ZipArchive::new(Cursor::new(bytes)).map_err(|e| bad_zip(path, e))?;
    let pth = read_entry(&mut outer, path, "policy.pth")?;
    let mut inner = zip::ZipArchive::new(Cursor::new(pth))
        .map_err(|e| bad_zip(path, format!("policy.pth: {e}")))?;
    let names: Vec<String> = inner
        .file_names()
        .filter_map(|n| n.ok().map(|s| s.into_owned()))
        .collect();
    let pkl_name = names
        .iter()
        .filter(|n| n.ends_with("data.pkl"))
        .min()
        .cloned()
        .ok_or_else(|| DqnError::MissingEntry {
            path: path.to_path_buf(),
            entry: "policy.pth/<archive>/data.pkl".into(),
        })?;
    let prefix = pkl_name.trim_end_matches("data.pkl").to_string();
    let pkl = read_entry(&mut inner, path, &pkl_name)?;
    let dict = parse_state_dict(&pkl).map_err(|detail| DqnError::Pickle {
        path: path.to_path_buf(),
        detail,
    })?;
    let tensors: BTreeMap<String, TensorRef> = dict.into_iter().collect();
    let mut storages = BTreeMap::new();
    for t in tensors.values() {
        if !storages.contains_key(&t.storage_key) {
            let entry = format!("{prefix}data/{}", t.storage_key);
            storages.insert(t.storage_key.clone(), read_entry(&mut inner, path, &entry)?);
        }
    }
    let src = PthSource {
        path: path.to_path_buf(),
        tensors,
        storages,
    };
    let (online, target) = crate::checkpoint::online_and_target(&src, path, expect_in, expect_out)?;
    Ok(Sb3Model { online, target })
}
