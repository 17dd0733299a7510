//! `replan imitate`: a learned trigger distilled from a teacher by DAgger (docs/imitation.md).
//! Flags replace the `--config` file's keys, which replace the defaults. SIGINT or SIGTERM stop
//! after the current episode or epoch, keeping the last whole iteration (exit 130 / 143);
//! `--resume` with the same flags continues it to the same bytes. The run itself is
//! `replan_run::ImitateJob`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_imitate::DaggerStatus;
use replan_run::{ImitateFlags, ImitateJob, Imitated, RunHow};

use super::Common;
use super::env_args::EnvArgs;
use super::threads::env_pool;
use crate::failure::{Stopped, job_error};
use crate::output::{Bars, print_text};
use crate::signals::StopSignals;

#[derive(Debug, Args)]
pub struct ImitateArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// The teacher of every visited decision: `lookahead:belief=tracked:continue=time-based`
    /// (deployable; docs/imitation.md), `oracle[:continue=P]`, any lookahead, rule or trigger.
    #[arg(long)]
    pub teacher: String,
    /// DAgger iterations; iteration 0 is the teacher's own episodes [default: 6].
    #[arg(long)]
    pub iterations: Option<u32>,
    /// Episodes per iteration [default: 40].
    #[arg(long)]
    pub episodes_per_iteration: Option<u32>,
    /// The teacher drives a decision of iteration i with probability beta^i [default: 0.5].
    #[arg(long)]
    pub beta: Option<f64>,
    /// ce (the teacher's action) or regret (cost-sensitive: weighted by |value(keep) -
    /// value(replan)|) [default: ce].
    #[arg(long)]
    pub loss: Option<String>,
    /// Previous observations in the student's input [default: 3].
    #[arg(long)]
    pub history: Option<usize>,
    /// Passes over the aggregated data per iteration [default: 8].
    #[arg(long)]
    pub epochs: Option<u32>,
    /// Run seed (episode seeds, mixture, split, weights, shuffles) [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Score every iteration's student alone on N held-out episodes (seeds 100000..) and
    /// return the best instead of the last [default: 0, the last].
    #[arg(long, value_name = "N")]
    pub select_episodes: Option<u32>,
    /// An ImitateConfig TOML (keys as in docs/imitation.md); flags replace its keys.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder: model.safetensors (loads as `--strategy dqn --model DIR`),
    /// iterations.csv, dataset.safetensors, imitate.json, iterations/NN/.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing imitation folder.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue the stopped or killed run in --out (the same flags as it was started with).
    #[arg(long)]
    pub resume: bool,
    /// Run even if the same imitation is in the training cache (`REPLAN_CACHE`, else
    /// `~/.cache/replan`), and do not store this one.
    #[arg(long)]
    pub no_cache: bool,
    /// Use only the training cache: a training (or imitation) without a verified cache entry is
    /// refused with exit 2 naming the entry, instead of run.
    #[arg(long, conflicts_with = "no_cache")]
    pub cache_only: bool,
}

impl ImitateArgs {
    fn flags(&self) -> ImitateFlags {
        ImitateFlags {
            iterations: self.iterations,
            episodes_per_iteration: self.episodes_per_iteration,
            beta: self.beta,
            loss: self.loss.clone(),
            history: self.history,
            epochs: self.epochs,
            seed: self.seed,
            select_episodes: self.select_episodes,
            config: self.config.clone(),
        }
    }
}

pub fn run(a: ImitateArgs, common: &Common) -> Result<()> {
    let signals = StopSignals::install()?;
    let config = a.flags().resolve().map_err(job_error)?;
    let mut settings = replan_run::Settings::default();
    let env = replan_run::single_env(&a.env.layer()?, &mut settings).map_err(job_error)?;
    let job = ImitateJob {
        env,
        teacher: a.teacher.clone(),
        config,
    };
    let pool = env_pool(common.threads)?;
    let reporter = Bars::new(common.quiet);
    let cache = super::train::train_cache(a.no_cache, a.cache_only)?;
    let how = RunHow {
        force: a.force,
        resume: a.resume,
        cache: cache.as_ref(),
    };
    let done = job
        .run_cached(&a.out, how, &pool, Some(signals.flag()), &reporter)
        .map_err(job_error)?;
    let report = match done {
        Imitated::Ran(r) => r,
        Imitated::Reused { report, entry } => {
            let s = &report.state;
            return print_text(&format!(
                "the same imitation of {} is in the cache ({}): {} iterations; model copied to {} (--no-cache to run again)",
                s.teacher,
                entry.display(),
                s.iterations_done,
                report.model.display()
            ));
        }
    };
    let s = &report.state;
    let rows = s.curve.last().map_or(0, |r| r.rows);
    let chosen = s.selected.map_or_else(String::new, |i| {
        let sr = s.selection_sr.get(i as usize).copied().unwrap_or(f64::NAN);
        format!(" (iteration {i}'s student, best on the selection episodes: SR {sr:.1} %)")
    });
    match report.status {
        DaggerStatus::Finished => print_text(&format!(
            "imitation of {} finished: {} iterations, {rows} decisions in {:.1} s; model{chosen} in {} (use --strategy dqn --model {})",
            s.teacher,
            s.iterations_done,
            report.wall_s,
            report.model.display(),
            a.out.display()
        )),
        DaggerStatus::Stopped => {
            let (name, code) = signals.seen();
            Err(anyhow::Error::new(Stopped {
                code,
                message: format!(
                    "imitation stopped by {name} after {} of {} iterations; continue with the same command and --resume",
                    s.iterations_done, s.config.iterations
                ),
            }))
        }
    }
}
