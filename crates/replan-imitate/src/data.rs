//! DAgger's aggregated data: every decision of every episode played so far, the observation,
//! the teacher's action and branch values, in episode then step order; the student's input is
//! stacked from it ([`Rows::input_into`]) so a history of any length reads the same rows.
//! Stored as `dataset.safetensors` in the run folder (tensors named after the fields).

use std::collections::HashMap;
use std::path::Path;

use replan_pomdp::OBS_DIM;
use safetensors::tensor::{Dtype, SafeTensors, TensorView};

use crate::error::ImitateError;

/// The aggregated decisions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    /// `[n, 62]` observations.
    pub obs: Vec<f32>,
    /// The teacher's action (1 = replan).
    pub label: Vec<u8>,
    /// The teacher's scores of (keep, replan); NaN when it did not score the decision.
    pub values: Vec<[f64; 2]>,
    /// The row index of the episode's first decision.
    pub start: Vec<u32>,
    /// The DAgger iteration that visited the decision.
    pub iteration: Vec<u32>,
    /// The episode's number in the run (iteration x episodes per iteration + index).
    pub episode: Vec<u32>,
    /// The action taken (the teacher's or the student's).
    pub taken: Vec<u8>,
}

/// One decision of an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub obs: [f32; OBS_DIM],
    pub label: u8,
    pub values: Option<[f64; 2]>,
    pub taken: u8,
}

impl Rows {
    pub fn len(&self) -> usize {
        self.label.len()
    }

    pub fn is_empty(&self) -> bool {
        self.label.is_empty()
    }

    /// Appends one episode's decisions.
    pub fn push_episode(&mut self, iteration: u32, episode: u32, decisions: &[Decision]) {
        let start = self.len() as u32;
        for d in decisions {
            self.obs.extend_from_slice(&d.obs);
            self.label.push(d.label);
            self.values.push(d.values.unwrap_or([f64::NAN; 2]));
            self.start.push(start);
            self.iteration.push(iteration);
            self.episode.push(episode);
            self.taken.push(d.taken);
        }
    }

    /// The student's input of row `r` with history `k`: `[o_r, o_{r-1}, .., o_{r-k}]` within
    /// its episode, padded with the episode's first observation.
    pub fn input_into(&self, r: usize, k: usize, out: &mut [f32]) {
        let s = self.start[r] as usize;
        for j in 0..=k {
            let src = r.saturating_sub(j).max(s);
            out[j * OBS_DIM..(j + 1) * OBS_DIM]
                .copy_from_slice(&self.obs[src * OBS_DIM..(src + 1) * OBS_DIM]);
        }
    }

    /// The regret weight of row `r`: `|value(keep) - value(replan)|`, 0 when unscored.
    pub fn regret(&self, r: usize) -> f64 {
        let [a, b] = self.values[r];
        let w = (a - b).abs();
        if w.is_finite() { w } else { 0.0 }
    }

    /// Keeps the rows of iterations below `n` (a resumed run drops a half-written iteration).
    pub fn truncate_iterations(&mut self, n: u32) {
        let keep = self.iteration.iter().take_while(|&&i| i < n).count();
        self.obs.truncate(keep * OBS_DIM);
        self.label.truncate(keep);
        self.values.truncate(keep);
        self.start.truncate(keep);
        self.iteration.truncate(keep);
        self.episode.truncate(keep);
        self.taken.truncate(keep);
    }

    /// The safetensors bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, safetensors::SafeTensorError> {
        let n = self.len();
        let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let u32s = |v: &[u32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let values: Vec<u8> = self
            .values
            .iter()
            .flat_map(|v| v.iter().flat_map(|x| x.to_le_bytes()))
            .collect();
        let tensors: Vec<(&str, Dtype, Vec<usize>, Vec<u8>)> = vec![
            ("obs", Dtype::F32, vec![n, OBS_DIM], f32s(&self.obs)),
            ("label", Dtype::U8, vec![n], self.label.clone()),
            ("values", Dtype::F64, vec![n, 2], values),
            ("start", Dtype::U32, vec![n], u32s(&self.start)),
            ("iteration", Dtype::U32, vec![n], u32s(&self.iteration)),
            ("episode", Dtype::U32, vec![n], u32s(&self.episode)),
            ("taken", Dtype::U8, vec![n], self.taken.clone()),
        ];
        let views = tensors
            .iter()
            .map(|(name, dt, shape, data)| {
                TensorView::new(*dt, shape.clone(), data).map(|v| (name.to_string(), v))
            })
            .collect::<Result<Vec<_>, _>>()?;
        safetensors::tensor::serialize(views, None::<HashMap<String, String>>)
    }

    /// Reads `dataset.safetensors`.
    ///
    /// # Errors
    /// [`ImitateError::State`] naming the file for a missing tensor or a wrong shape.
    pub fn read(path: &Path) -> Result<Rows, ImitateError> {
        let bytes = std::fs::read(path).map_err(|e| ImitateError::io(path, e))?;
        let st = SafeTensors::deserialize(&bytes)
            .map_err(|e| ImitateError::state(path, format!("invalid safetensors file: {e}")))?;
        let get = |name: &str, dt: Dtype, width: usize| -> Result<Vec<u8>, ImitateError> {
            let t = st
                .tensor(name)
                .map_err(|_| ImitateError::state(path, format!("missing tensor `{name}`")))?;
            let shape_ok =
                !t.shape().is_empty() && t.shape().iter().skip(1).product::<usize>() == width;
            if t.dtype() != dt || !shape_ok {
                return Err(ImitateError::state(
                    path,
                    format!("tensor `{name}` has the wrong dtype or shape"),
                ));
            }
            Ok(t.data().to_vec())
        };
        let f32s = |b: Vec<u8>| -> Vec<f32> {
            b.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
                .collect()
        };
        let u32s = |b: Vec<u8>| -> Vec<u32> {
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
                .collect()
        };
        let values: Vec<[f64; 2]> = get("values", Dtype::F64, 2)?
            .chunks_exact(16)
            .map(|c| {
                [
                    f64::from_le_bytes(c[..8].try_into().expect("8 bytes")),
                    f64::from_le_bytes(c[8..].try_into().expect("8 bytes")),
                ]
            })
            .collect();
        let rows = Rows {
            obs: f32s(get("obs", Dtype::F32, OBS_DIM)?),
            label: get("label", Dtype::U8, 1)?,
            values,
            start: u32s(get("start", Dtype::U32, 1)?),
            iteration: u32s(get("iteration", Dtype::U32, 1)?),
            episode: u32s(get("episode", Dtype::U32, 1)?),
            taken: get("taken", Dtype::U8, 1)?,
        };
        let n = rows.label.len();
        let consistent = rows.obs.len() == n * OBS_DIM
            && [
                rows.values.len(),
                rows.start.len(),
                rows.iteration.len(),
                rows.episode.len(),
                rows.taken.len(),
            ]
            .iter()
            .all(|&m| m == n)
            && rows.start.iter().enumerate().all(|(r, &s)| s as usize <= r);
        if !consistent {
            return Err(ImitateError::state(path, "tensors of different lengths"));
        }
        Ok(rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decision(x: f32, label: u8) -> Decision {
        Decision {
            obs: [x; OBS_DIM],
            label,
            values: Some([x as f64, 0.0]),
            taken: label,
        }
    }

    #[test]
    fn history_stacks_within_episodes_and_bytes_round_trip() {
        let mut rows = Rows::default();
        rows.push_episode(0, 0, &[decision(1.0, 0), decision(2.0, 1)]);
        rows.push_episode(
            1,
            1,
            &[decision(5.0, 1), decision(6.0, 0), decision(7.0, 0)],
        );
        let mut x = vec![0f32; 3 * OBS_DIM];
        rows.input_into(1, 2, &mut x);
        assert_eq!((x[0], x[OBS_DIM], x[2 * OBS_DIM]), (2.0, 1.0, 1.0));
        rows.input_into(2, 2, &mut x);
        assert_eq!((x[0], x[OBS_DIM], x[2 * OBS_DIM]), (5.0, 5.0, 5.0));
        rows.input_into(4, 2, &mut x);
        assert_eq!((x[0], x[OBS_DIM], x[2 * OBS_DIM]), (7.0, 6.0, 5.0));
        assert_eq!(rows.regret(3), 6.0);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.safetensors");
        std::fs::write(&p, rows.to_bytes().unwrap()).unwrap();
        assert_eq!(Rows::read(&p).unwrap(), rows);
        let mut cut = rows.clone();
        cut.truncate_iterations(1);
        assert_eq!(cut.len(), 2);
        std::fs::write(&p, b"junk").unwrap();
        let e = Rows::read(&p).unwrap_err().to_string();
        assert!(e.contains("d.safetensors") && e.contains("invalid"), "{e}");
    }
}
