//! `replan._core.VecEnv`: N environments stepped on Rust threads with the interpreter detached,
//! observations written straight into one NumPy array (wrapped by `replan.VectorEnv`).

use std::path::PathBuf;
use std::sync::Mutex;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use replan_pomdp::OBS_DIM;

use super::args::{action_arg, count_arg, env_args, map_arg, opt_count_arg, opt_seed_arg};
use super::env::{end_info, reset_info};
use super::{poisoned, to_py};
use crate::env::obs_bound_m;
use crate::error::ArgError;
use crate::vector::{Event, StepBuffers, VecCore};

/// The outputs of one vector step: obs (N, 62), rewards, terminated, truncated, and the
/// (env index, info) pairs of the envs that ended or were reset.
type VecStep<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Vec<(usize, Bound<'py, PyDict>)>,
);

#[pyclass(module = "replan._core", name = "VecEnv", frozen)]
pub struct PyVecEnv {
    inner: Mutex<VecCore>,
    num_envs: usize,
    threads: usize,
    obs_bound: f32,
    seeded: std::sync::atomic::AtomicBool,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (num_envs, map=None, global_planner=None, local_planner=None, preset=None, rng=None, scenario=None, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: &Bound<'_, PyAny>,
        map: Option<&Bound<'_, PyAny>>,
        global_planner: Option<&str>,
        local_planner: Option<&str>,
        preset: Option<&str>,
        rng: Option<&str>,
        scenario: Option<PathBuf>,
        threads: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let num_envs = count_arg("num_envs", num_envs).map_err(to_py)?;
        let threads = opt_count_arg("threads", threads).map_err(to_py)?;
        let map = map.map(map_arg).transpose().map_err(to_py)?;
        let spec = env_args(map, global_planner, local_planner, preset, rng, scenario)
            .resolve()
            .map_err(to_py)?;
        let core = VecCore::new(&spec, num_envs, threads).map_err(to_py)?;
        Ok(Self {
            num_envs,
            threads: core.threads(),
            obs_bound: obs_bound_m(&spec.layer),
            inner: Mutex::new(core),
            seeded: false.into(),
        })
    }

    /// Resets every env: `seeds[i]` (int or None) as `Env.reset`. Returns the observations and
    /// the episode seeds.
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seeds: Vec<Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Vec<u64>)> {
        let seeds = seeds
            .iter()
            .map(|s| opt_seed_arg("seed", Some(s)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(to_py)?;
        let obs = PyArray2::<f32>::zeros(py, [self.num_envs, OBS_DIM], false);
        let episode_seeds = {
            let mut rw = obs.readwrite();
            let o = rw
                .as_slice_mut()
                .map_err(|e| to_py(ArgError::new("obs", e)))?;
            py.detach(|| {
                let mut core = self.inner.lock().map_err(poisoned)?;
                core.reset(&seeds, o).map_err(to_py)
            })?
        };
        self.seeded
            .store(true, std::sync::atomic::Ordering::Relaxed);
        Ok((obs, episode_seeds))
    }

    /// One step of every env with `actions` (one 0/1 per env).
    fn step<'py>(&self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<VecStep<'py>> {
        let actions: Vec<i64> = match actions.extract::<PyReadonlyArray1<'py, i64>>() {
            Ok(a) => a
                .as_slice()
                .map(<[i64]>::to_vec)
                .unwrap_or_else(|_| a.as_array().to_vec()),
            Err(_) => actions
                .try_iter()
                .map_err(|_| {
                    to_py(ArgError::new(
                        "actions",
                        "expected a sequence of 0/1 values",
                    ))
                })?
                .map(|a| action_arg("actions", &a?).map_err(to_py))
                .collect::<PyResult<_>>()?,
        };
        let n = self.num_envs;
        let obs = PyArray2::<f32>::zeros(py, [n, OBS_DIM], false);
        let rewards = PyArray1::<f64>::zeros(py, n, false);
        let terminated = PyArray1::<bool>::zeros(py, n, false);
        let truncated = PyArray1::<bool>::zeros(py, n, false);
        let events = {
            let (mut o, mut r, mut te, mut tr) = (
                obs.readwrite(),
                rewards.readwrite(),
                terminated.readwrite(),
                truncated.readwrite(),
            );
            let contiguous = |e| to_py(ArgError::new("obs", e));
            let buf = StepBuffers {
                obs: o.as_slice_mut().map_err(contiguous)?,
                rewards: r.as_slice_mut().map_err(contiguous)?,
                terminated: te.as_slice_mut().map_err(contiguous)?,
                truncated: tr.as_slice_mut().map_err(contiguous)?,
            };
            py.detach(|| {
                let mut core = self.inner.lock().map_err(poisoned)?;
                core.step(&actions, buf).map_err(to_py)
            })?
        };
        let infos = events
            .iter()
            .map(|ev| match ev {
                Event::Reset { env, seed } => Ok((*env, reset_info(py, *seed)?)),
                Event::End {
                    env,
                    record,
                    original_truncated,
                } => Ok((*env, end_info(py, record, *original_truncated)?)),
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok((obs, rewards, terminated, truncated, infos))
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Worker threads stepping the envs.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    #[getter]
    fn obs_bound(&self) -> f32 {
        self.obs_bound
    }

    /// Whether `reset` was called (a first reset needs seeds).
    #[getter]
    fn seeded(&self) -> bool {
        self.seeded.load(std::sync::atomic::Ordering::Relaxed)
    }
}
