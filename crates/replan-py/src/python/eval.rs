//! `replan._core.evaluate` and the policy that calls a Python function.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use replan_pomdp::{Action, PolicyContext, ReplanPolicy};

use super::args::{env_args, maps_arg, opt_count_arg, seed_arg};
use super::to_py;
use crate::error::ArgError;
use crate::eval::{
    Candidate, MAX_SEEDS, check_maps, check_seeds, evaluate as run_evaluation, model_candidate,
    rule_candidates,
};

/// A Python callable `obs -> action` as a replanning policy. It is called from the evaluation's
/// worker threads, one call at a time (each call attaches to the interpreter). The first
/// exception it raises (or a return value other than 0/1) is kept, the policy keeps the path
/// from then on, and `evaluate` raises the exception when the episodes are done.
struct PyCallablePolicy {
    name: String,
    func: Arc<Py<PyAny>>,
    error: Arc<Mutex<Option<PyErr>>>,
}

impl PyCallablePolicy {
    fn decide(&self, ctx: &PolicyContext<'_>) -> PyResult<Action> {
        Python::attach(|py| {
            let obs = PyArray1::from_slice(py, ctx.obs);
            let out = self.func.bind(py).call1((obs,))?;
            match out.extract::<i64>() {
                Ok(0) => Ok(Action::Keep),
                Ok(1) => Ok(Action::Replan),
                _ => {
                    let shown = out.repr().map_or_else(|_| "?".into(), |r| r.to_string());
                    Err(to_py(ArgError::new(
                        "policy",
                        format!(
                            "{:?} returned {shown}; expected 0 (keep) or 1 (replan)",
                            self.name
                        ),
                    )))
                }
            }
        })
    }
}

impl ReplanPolicy for PyCallablePolicy {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        let Ok(mut slot) = self.error.lock() else {
            return Action::Keep;
        };
        if slot.is_some() {
            return Action::Keep;
        }
        // The lock is held across the call so the first error wins; other workers wait for
        // it detached from the interpreter, so this cannot deadlock.
        match self.decide(ctx) {
            Ok(a) => a,
            Err(e) => {
                *slot = Some(e);
                Action::Keep
            }
        }
    }
}

/// Policies given as one callable (labelled `policy_name`) or a dict {label: callable}.
fn callable_candidates(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    policy_name: &str,
    error: &Arc<Mutex<Option<PyErr>>>,
) -> PyResult<Vec<Candidate<'static>>> {
    let named: Vec<(String, Py<PyAny>)> = if let Ok(d) = policy.cast::<PyDict>() {
        d.iter()
            .map(|(k, v)| {
                let k = k.cast::<PyString>().map_err(|_| {
                    to_py(ArgError::new(
                        "policy",
                        "dict keys must be strategy labels (str)",
                    ))
                })?;
                Ok((k.to_string(), v.unbind()))
            })
            .collect::<PyResult<_>>()?
    } else {
        vec![(policy_name.to_owned(), policy.clone().unbind())]
    };
    named
        .into_iter()
        .map(|(name, f)| {
            if !f.bind(py).is_callable() {
                return Err(to_py(ArgError::new(
                    "policy",
                    format!("{name:?} is not callable; expected a function obs -> action"),
                )));
            }
            let func = Arc::new(f);
            let error = error.clone();
            let label = name.clone();
            Ok(Candidate {
                label,
                factory: Box::new(move || {
                    Box::new(PyCallablePolicy {
                        name: name.clone(),
                        func: func.clone(),
                        error: error.clone(),
                    }) as Box<dyn ReplanPolicy>
                }),
            })
        })
        .collect()
}

/// Returns (summaries JSON, episode records JSON, Markdown table); `replan.evaluate` decodes
/// the JSON into lists of dicts.
#[pyfunction]
#[pyo3(signature = (strategy=None, *, policy=None, model=None, map=None, global_planner=None, local_planner=None, preset=None, rng=None, scenario=None, seeds=None, threads=None, policy_name="python", progress=None, allow_unfinished=false))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    strategy: Option<&Bound<'_, PyAny>>,
    policy: Option<&Bound<'_, PyAny>>,
    model: Option<PathBuf>,
    map: Option<&Bound<'_, PyAny>>,
    global_planner: Option<&str>,
    local_planner: Option<&str>,
    preset: Option<&str>,
    rng: Option<&str>,
    scenario: Option<PathBuf>,
    seeds: Option<&Bound<'_, PyAny>>,
    threads: Option<&Bound<'_, PyAny>>,
    policy_name: &str,
    progress: Option<bool>,
    allow_unfinished: bool,
) -> PyResult<(String, String, String)> {
    // By default the counter shows where a person watches: stderr on a terminal.
    let progress = progress.unwrap_or_else(|| std::io::IsTerminal::is_terminal(&std::io::stderr()));
    let policy = policy.filter(|p| !p.is_none());
    let threads = opt_count_arg("threads", threads).map_err(to_py)?;
    let maps = match map {
        Some(m) if !m.is_none() => {
            let maps = maps_arg(m).map_err(to_py)?;
            check_maps(&maps).map_err(to_py)?;
            maps.into_iter().map(Some).collect()
        }
        _ => vec![None],
    };
    let envs = maps
        .into_iter()
        .map(|m| {
            env_args(
                m,
                global_planner,
                local_planner,
                preset,
                rng,
                scenario.clone(),
            )
            .resolve()
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(to_py)?;
    let names: Vec<String> = match strategy.filter(|s| !s.is_none()) {
        Some(s) => match s.cast::<PyString>() {
            Ok(one) => vec![one.to_string()],
            Err(_) => s.extract::<Vec<String>>().map_err(|_| {
                to_py(ArgError::new(
                    "strategy",
                    "expected a strategy name or a list of names",
                ))
            })?,
        },
        None if policy.is_none() && model.is_none() => vec!["all".into()],
        None => Vec::new(),
    };
    let mut candidates = rule_candidates(&names).map_err(to_py)?;
    if let Some(path) = &model {
        candidates.push(model_candidate(path, allow_unfinished).map_err(to_py)?);
    }
    let error = Arc::new(Mutex::new(None));
    if let Some(p) = policy {
        candidates.extend(callable_candidates(py, p, policy_name, &error)?);
    }
    let mut labels = std::collections::BTreeSet::new();
    if let Some(c) = candidates.iter().find(|c| !labels.insert(c.label.clone())) {
        return Err(to_py(ArgError::new(
            "policy",
            format!("strategy label {:?} given twice", c.label),
        )));
    }
    let seeds: Vec<u64> = match seeds.filter(|s| !s.is_none()) {
        None => (0..replan_eval::DEFAULT_EPISODES).collect(),
        // At most one past the cap is read, so an endless iterable (itertools.count()) is
        // refused instead of filling memory.
        Some(s) => s
            .try_iter()
            .map_err(|_| to_py(ArgError::new("seeds", "expected an iterable of integers")))?
            .take(MAX_SEEDS + 1)
            .map(|x| seed_arg("seeds", &x?).map_err(to_py))
            .collect::<PyResult<_>>()?,
    };
    check_seeds(&seeds).map_err(|e| {
        to_py(if seeds.len() > MAX_SEEDS {
            ArgError::new(
                "seeds",
                format!("more than {MAX_SEEDS} seeds: expected at most {MAX_SEEDS}"),
            )
        } else {
            e
        })
    })?;
    let out = py.detach(|| run_evaluation(&envs, &candidates, &seeds, threads, progress));
    if let Some(e) = error.lock().ok().and_then(|mut e| e.take()) {
        return Err(e);
    }
    let out = out.map_err(to_py)?;
    let json = |r: serde_json::Result<String>| {
        r.map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    };
    Ok((
        json(serde_json::to_string(&out.summaries))?,
        json(serde_json::to_string(&out.records))?,
        out.table_markdown,
    ))
}
