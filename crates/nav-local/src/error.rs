//! Typed errors of the local planners.

/// A planner configuration that cannot run (named field and what was expected).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{planner} config: field `{field}`: {problem}")]
pub struct ConfigError {
    /// `dwa` or `mpc`.
    pub planner: &'static str,
    /// The offending field, as spelled in the config struct.
    pub field: &'static str,
    /// What was expected.
    pub problem: String,
}

/// A local planner name that is neither `dwa` nor `mpc`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown local planner `{0}`: expected `dwa` or `mpc`")]
pub struct UnknownLocalPlanner(pub String);

/// Validation helpers shared by the configs.
pub(crate) struct Check {
    pub(crate) planner: &'static str,
}

impl Check {
    pub(crate) fn err(&self, field: &'static str, problem: impl Into<String>) -> ConfigError {
        ConfigError {
            planner: self.planner,
            field,
            problem: problem.into(),
        }
    }

    /// A finite [min, max] pair with min <= max.
    pub(crate) fn limits(&self, field: &'static str, l: [f64; 2]) -> Result<(), ConfigError> {
        if !(l[0].is_finite() && l[1].is_finite() && l[0] <= l[1]) {
            return Err(self.err(
                field,
                format!("expected finite [min, max] with min <= max, got {l:?}"),
            ));
        }
        Ok(())
    }

    pub(crate) fn non_negative(&self, field: &'static str, v: f64) -> Result<(), ConfigError> {
        if !(v.is_finite() && v >= 0.0) {
            return Err(self.err(field, format!("expected a finite value >= 0, got {v}")));
        }
        Ok(())
    }

    pub(crate) fn positive(&self, field: &'static str, v: f64) -> Result<(), ConfigError> {
        if !(v.is_finite() && v > 0.0) {
            return Err(self.err(field, format!("expected a finite value > 0, got {v}")));
        }
        Ok(())
    }

    pub(crate) fn at_least(
        &self,
        field: &'static str,
        v: usize,
        min: usize,
    ) -> Result<(), ConfigError> {
        if v < min {
            return Err(self.err(field, format!("expected at least {min}, got {v}")));
        }
        Ok(())
    }
}
