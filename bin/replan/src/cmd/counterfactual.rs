//! `replan counterfactual`: the regret of every decision of a strategy, by forking the episode
//! at each decision and playing both actions with a continuation policy. Arguments become a
//! `replan_run::CounterfactualJob`; the library runs and writes it.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::{Table, TableFormat};
use replan_pomdp::map_label;
use replan_run::{CounterfactualJob, OutDir, Settings, Source};
use serde::Serialize;

use super::Common;
use super::env_args::EnvArgs;
use super::threads::env_pool;
use crate::failure::{bad_input, job_error, setting_error};
use crate::output::{Bars, print_json, print_text};
use replan_run::default_out;

#[derive(Debug, Args)]
pub struct CounterfactualArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// The strategy S whose decisions are replayed: a rule (with parameters), a Nav2 trigger,
    /// dqn (needs --model) or an oracle name.
    #[arg(long)]
    pub strategy: String,
    /// Episodes, 1 to 1000000; seeds run from --seed to --seed + episodes - 1 [default: 100].
    #[arg(long)]
    pub episodes: Option<u64>,
    /// First episode seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// POMDP steps per branch, the forced first step included [default: to the episode's end].
    #[arg(long)]
    pub horizon: Option<u32>,
    /// The policy P that plays each branch after its first action (not an oracle)
    /// [default: S itself, or an oracle's own continuation].
    #[arg(long = "continue-with")]
    pub continue_with: Option<String>,
    /// A DQN model for `dqn` (as S, as P or as an oracle's continuation).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Play the taken branch again even when it is the played episode (a self-check; slower).
    #[arg(long)]
    pub no_reuse: bool,
    /// Results folder [default: runs/cf-MAP-STRATEGY-sSEED-nEPISODES].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing results folder.
    #[arg(long)]
    pub force: bool,
    /// Print the regret summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct CfJson<'a> {
    out: String,
    regret: &'a replan_eval::counterfactual::RegretSummary,
    played: &'a replan_eval::Summary,
}

fn job_from_args(a: &CounterfactualArgs, settings: &mut Settings) -> Result<CounterfactualJob> {
    let model = a.model.as_deref();
    let env = replan_run::single_env(&a.env.layer()?, settings).map_err(job_error)?;
    let strategy =
        replan_run::one_strategy_row(&a.strategy, "strategy", model).map_err(setting_error)?;
    settings.record("strategy", &strategy.label, Source::Flag);
    let continue_with = match &a.continue_with {
        Some(p) => {
            replan_run::one_strategy_row(p, "continue_with", model).map_err(setting_error)?
        }
        None => match &strategy.oracle {
            Some(o) => replan_run::one_strategy_row(&o.continuation, "continue_with", model)
                .map_err(setting_error)?,
            None => strategy.clone(),
        },
    };
    let from = if a.continue_with.is_some() {
        Source::Flag
    } else {
        Source::Default
    };
    settings.record("continue_with", &continue_with.label, from);
    let episodes = settings.pick("episodes", a.episodes, None, replan_run::DEFAULT_EPISODES);
    let seed = settings.pick("seed", a.seed, None, 0);
    if let Some(h) = a.horizon {
        settings.record("horizon", &h, Source::Flag);
    }
    settings.record("reuse_played", &!a.no_reuse, Source::Flag);
    Ok(CounterfactualJob {
        env,
        seed,
        episodes,
        strategy,
        continue_with,
        horizon: a.horizon,
        reuse_played: !a.no_reuse,
    })
}

pub fn run(a: CounterfactualArgs, common: &Common) -> Result<()> {
    let mut settings = Settings::default();
    let job = job_from_args(&a, &mut settings)?;
    job.validate().map_err(job_error)?;
    let out = match &a.out {
        Some(o) => o.clone(),
        None => {
            let map = job
                .env
                .map_ref()
                .map_err(|e| bad_input(format!("--scenario: {e}")))?;
            default_out(&format!(
                "cf-{}-{}-s{}-n{}",
                map_label(&map),
                job.strategy.label.replace([':', '='], "_"),
                job.seed,
                job.episodes
            ))
        }
    };
    let pool = env_pool(common.threads)?;
    let report = job
        .run(
            &OutDir {
                path: out.clone(),
                force: a.force,
            },
            &settings,
            &pool,
            &Bars::new(common.quiet),
        )
        .map_err(job_error)?;
    if a.json {
        return print_json(&CfJson {
            out: out.display().to_string(),
            regret: &report.regret,
            played: &report.summary,
        });
    }
    let s = &report.regret;
    print_text(
        &Table::new(std::slice::from_ref(&report.summary)).to_string_in(TableFormat::Markdown),
    )?;
    print_text(&format!(
        "\n{} continued by {}, horizon {}: {} decisions, the other action better at {} ({:.1} %: keep {} / replan {}), regret {:.4} per decision, {:.4} per episode\n{} episodes in {:.1} s ({:.1} ms of CPU per played control step over {} steps); results in {}",
        job.strategy.label,
        job.continue_with.label,
        job.horizon
            .map_or("to the end".to_owned(), |h| h.to_string()),
        s.decisions,
        s.other_better,
        100.0 * s.other_better_share,
        s.keep_better,
        s.replan_better,
        s.regret_per_decision,
        s.regret_per_episode,
        job.episodes,
        report.wall_s,
        report.wall_s * 1e3 / report.control_steps.max(1) as f64
            * pool.current_num_threads() as f64,
        report.control_steps,
        out.display()
    ))
}
