//! The extension module `replan._core`: thin pyo3 classes over [`GymEnv`], [`VecCore`] and
//! [`crate::evaluate`]. Arguments are converted here, the work happens in the Rust half with
//! the interpreter detached, and every error becomes a Python exception (`ValueError` for a bad
//! argument, `RuntimeError` otherwise), never a crash.
//!
//! Locking rule: an environment's mutex is only taken while detached from the interpreter or
//! without re-attaching before it is released, so a thread holding it never waits for the GIL.

mod args;
mod env;
mod eval;
mod vector;

use pyo3::prelude::*;

use crate::error::Error;

/// Rust errors as Python exceptions, with the one-line messages of the CLI.
pub(crate) fn to_py(e: impl Into<Error>) -> PyErr {
    let e = e.into();
    let msg = e.to_string().replace('\n', " ");
    match e {
        Error::Arg(_) => pyo3::exceptions::PyValueError::new_err(msg),
        _ => pyo3::exceptions::PyRuntimeError::new_err(msg),
    }
}

/// A poisoned lock: an earlier call panicked while holding it.
pub(crate) fn poisoned<T>(_: T) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(
        "replan: this environment is unusable after an internal error; create a new one",
    )
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::PyEnv>()?;
    m.add_class::<vector::PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(eval::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(env::keep_only_loop, m)?)?;
    m.add("OBS_DIM", replan_pomdp::OBS_DIM)?;
    m.add("OBS_LAYOUT", replan_pomdp::observation::LAYOUT)?;
    m.add("STRATEGIES", replan_strategies::StrategySpec::names())?;
    m.add(
        "RULE_STRATEGIES",
        replan_strategies::RULE_STRATEGIES.to_vec(),
    )?;
    m.add("PILLAR_COUNTS", nav_world::PILLAR_COUNTS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
