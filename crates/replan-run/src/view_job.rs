//! `replan view` as a job: play one seed with each named strategy (the oracle too) with the
//! trace on, and lay the episodes out as one self-contained HTML page (replan_figures'
//! `view_html`; docs/viewer.md).

use std::path::PathBuf;

use replan_eval::{Actor, Oracle};
use replan_figures::{ViewData, ViewEpisode, trace_view_episode, view_html};
use replan_pomdp::{EnvSpec, SettingError};
use serde::Serialize;

use crate::eval_job::row_factory;
use crate::job::{JobError, Reporter};
use crate::rows::strategy_rows;

/// The page as the user asks for it.
#[derive(Debug, Clone)]
pub struct ViewRequest {
    /// Map, scenario, planners.
    pub env: EnvSpec,
    /// The episode seed.
    pub seed: u64,
    /// A strategy list (`time-based,oracle`), drawn side by side in that order.
    pub strategies: String,
    /// A model for `dqn`.
    pub model: Option<PathBuf>,
}

/// The page and what it shows.
#[derive(Debug, Clone)]
pub struct ViewOutput {
    pub html: String,
    pub data: ViewData,
    pub episodes: Vec<ViewEpisode>,
}

/// One episode of a page, as `replan view --json` reports it.
#[derive(Debug, Clone, Serialize)]
pub struct ViewEpisodeSummary {
    pub strategy: String,
    pub outcome: String,
    pub control_steps: u64,
    pub nr: u64,
    pub decisions_with_values: usize,
    /// `[x, y]` of the trace at each asked step (the last state when the episode ended before).
    pub robot_at: Vec<[f64; 2]>,
}

impl ViewOutput {
    /// Each episode's summary, with the robot's position at `at_steps`.
    pub fn summaries(&self, at_steps: &[usize]) -> Vec<ViewEpisodeSummary> {
        self.episodes
            .iter()
            .map(|e| ViewEpisodeSummary {
                strategy: e.strategy.clone(),
                outcome: e.record.outcome.as_str().to_owned(),
                control_steps: e.record.control_steps,
                nr: e.record.nr,
                decisions_with_values: e.decisions.len(),
                robot_at: at_steps
                    .iter()
                    .filter_map(|&k| {
                        let r = &e.trace.robot;
                        r.get(k.min(r.len().saturating_sub(1))).map(|p| [p.x, p.y])
                    })
                    .collect(),
            })
            .collect()
    }
}

impl ViewRequest {
    /// Plays the episodes and renders the page (nothing is written).
    ///
    /// # Errors
    /// An unknown strategy or map, a seed with no feasible scenario ([`JobError::Env`]).
    pub fn run(&self, reporter: &dyn Reporter) -> Result<ViewOutput, JobError> {
        let rows = strategy_rows(&self.strategies, self.model.as_deref())
            .map_err(|e| e.for_setting("strategy"))?;
        if rows.is_empty() || rows.len() > 4 {
            return Err(SettingError::new(
                "strategy",
                &self.strategies,
                "expected one to four strategies, separated by commas",
            )
            .into());
        }
        let resolved = self.env.resolve_named()?;
        let mut episodes = Vec::with_capacity(rows.len());
        for row in &rows {
            let factory = row_factory(row, reporter)?;
            let mut actor = match &row.oracle {
                Some(spec) => Actor::Oracle(Oracle::new(spec, factory())?),
                None => Actor::Policy(factory()),
            };
            let mut env = resolved.build()?;
            episodes.push(trace_view_episode(
                &mut env,
                &mut actor,
                self.seed,
                &resolved.label,
                &row.label,
            )?);
        }
        let data = ViewData::new(&resolved.layer, &resolved.label, self.seed, &episodes);
        Ok(ViewOutput {
            html: view_html(&data),
            data,
            episodes,
        })
    }
}
