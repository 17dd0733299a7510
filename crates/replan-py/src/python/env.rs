//! `replan._core.Env`: one environment (wrapped by `replan.ReplanEnv`, a `gymnasium.Env`).

use std::path::PathBuf;
use std::sync::Mutex;

use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use replan_eval::EpisodeRecord;
use replan_figures::FigureConfig;

use super::args::{action_arg, env_args, map_arg, opt_seed_arg};
use super::{poisoned, to_py};
use crate::env::GymEnv;
use crate::error::ArgError;

/// The info of a reset: the episode seed played.
pub(crate) fn reset_info(py: Python<'_>, seed: u64) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("episode_seed", seed)?;
    Ok(d)
}

/// The info of an episode's last step: the record of `replan eval`'s episodes.csv (outcome,
/// control steps, NR, SGT, SPL ...) and the original's truncation flag.
pub(crate) fn end_info<'py>(
    py: Python<'py>,
    r: &EpisodeRecord,
    original_truncated: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("episode_seed", r.seed)?;
    d.set_item("outcome", r.outcome.as_str())?;
    d.set_item("control_steps", r.control_steps)?;
    d.set_item("nr", r.nr)?;
    d.set_item("failed_plans", r.failed_plans)?;
    d.set_item("collided", r.collided)?;
    d.set_item("sgt", r.sgt)?;
    d.set_item("sgt_paper", r.sgt_paper)?;
    d.set_item("spl", r.spl)?;
    d.set_item("at_s", r.at_s)?;
    d.set_item("ot_s", r.ot_s)?;
    d.set_item("ol_m", r.ol_m)?;
    d.set_item("al_m", r.al_m)?;
    d.set_item("original_truncated", original_truncated)?;
    Ok(d)
}

/// One replanning POMDP (see `replan.ReplanEnv` for the Gymnasium view).
#[pyclass(module = "replan._core", name = "Env", frozen)]
pub struct PyEnv {
    inner: Mutex<GymEnv>,
    map_label: String,
    obs_bound: f32,
    render: bool,
}

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (map=None, global_planner=None, local_planner=None, preset=None, rng=None, scenario=None, render_mode=None))]
    fn new(
        map: Option<&Bound<'_, PyAny>>,
        global_planner: Option<&str>,
        local_planner: Option<&str>,
        preset: Option<&str>,
        rng: Option<&str>,
        scenario: Option<PathBuf>,
        render_mode: Option<&str>,
    ) -> PyResult<Self> {
        let render = match render_mode {
            None => false,
            Some("rgb_array") => true,
            Some(other) => {
                return Err(to_py(ArgError::new(
                    "render_mode",
                    format!("unknown render mode {other:?}; expected None or \"rgb_array\""),
                )));
            }
        };
        let map = map.map(map_arg).transpose().map_err(to_py)?;
        let args = env_args(map, global_planner, local_planner, preset, rng, scenario);
        let spec = args.resolve().map_err(to_py)?;
        let env = GymEnv::new(&spec, render).map_err(to_py)?;
        Ok(Self {
            obs_bound: env.obs_bound_m(),
            inner: Mutex::new(env),
            map_label: spec.map_label,
            render,
        })
    }

    /// Starts an episode: `seed` plays episode `seed`, `None` the next of the sequence.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let seed = opt_seed_arg("seed", seed).map_err(to_py)?;
        let (obs, s) = py.detach(|| {
            let mut env = self.inner.lock().map_err(poisoned)?;
            let obs = env.reset(seed).map_err(to_py)?;
            Ok::<_, PyErr>((obs, env.episode_seed()))
        })?;
        Ok((PyArray1::from_slice(py, &obs), reset_info(py, s)?))
    }

    /// One step: (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let action = action_arg("action", action).map_err(to_py)?;
        let (s, record) = py.detach(|| {
            let mut env = self.inner.lock().map_err(poisoned)?;
            let s = env.step(action).map_err(to_py)?;
            let record = if s.done() { env.record() } else { None };
            Ok::<_, PyErr>((s, record))
        })?;
        let info = match &record {
            Some(r) => end_info(py, r, s.original_truncated)?,
            None => PyDict::new(py),
        };
        Ok((
            PyArray1::from_slice(py, &s.obs),
            s.reward,
            s.terminated,
            s.truncated,
            info,
        ))
    }

    /// The episode so far as an (H, W, 3) uint8 image (`render_mode="rgb_array"`), else None.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        if !self.render {
            return Ok(None);
        }
        let fig = py.detach(|| {
            let env = self.inner.lock().map_err(poisoned)?;
            env.figure_rgb(&FigureConfig::default()).map_err(to_py)
        })?;
        let Some((buf, (w, h))) = fig else {
            return Ok(None);
        };
        Ok(Some(
            PyArray1::from_vec(py, buf).reshape([h as usize, w as usize, 3])?,
        ))
    }

    /// Whether a seed was ever given (the first reset needs one).
    #[getter]
    fn seeded(&self) -> PyResult<bool> {
        Ok(self.inner.lock().map_err(poisoned)?.is_seeded())
    }

    /// The bound of the observation box, metres.
    #[getter]
    fn obs_bound(&self) -> f32 {
        self.obs_bound
    }

    /// The map's label in tables (`16`, or the YAML's stem).
    #[getter]
    fn map_label(&self) -> &str {
        &self.map_label
    }

    /// The rule strategies' inputs before the next decision: control steps so far, stuck time
    /// (s), travelled length (m), distance to the goal (m).
    fn policy_context<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (steps, stuck, travelled, dist) = {
            let env = self.inner.lock().map_err(poisoned)?;
            let c = env.inner().policy_context();
            (c.step_count, c.stuck_time, c.travelled, c.dist_to_goal)
        };
        let d = PyDict::new(py);
        d.set_item("control_steps", steps)?;
        d.set_item("stuck_time_s", stuck)?;
        d.set_item("travelled_m", travelled)?;
        d.set_item("dist_to_goal_m", dist)?;
        Ok(d)
    }
}

/// Benchmark reference (`bench/step_bench.py`): keep-only episodes of `seeds` stepped by a Rust
/// loop, with the interpreter detached. Returns (control steps, seconds).
#[pyfunction]
#[pyo3(name = "_keep_only_loop", signature = (seeds, map=None))]
pub fn keep_only_loop(
    py: Python<'_>,
    seeds: Vec<u64>,
    map: Option<&Bound<'_, PyAny>>,
) -> PyResult<(u64, f64)> {
    let map = map.map(map_arg).transpose().map_err(to_py)?;
    let args = crate::spec::EnvArgs {
        map,
        ..crate::spec::EnvArgs::default()
    };
    let spec = args.resolve().map_err(to_py)?;
    py.detach(|| crate::env::keep_only_loop(&spec, &seeds))
        .map_err(to_py)
}
