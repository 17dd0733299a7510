//! `replan table`: merge the job results of a sweep folder (from any number of shards), or read
//! one results folder of `replan eval`, and print the paper's table, optionally with the paired
//! difference of two strategies and the replanning metrics. The job is `replan_run::TableRequest`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_run::TableRequest;

use crate::failure::job_error;
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct TableArgs {
    /// The sweep folder (`--out` of `replan sweep`, with the job folders of every shard in it),
    /// or a results folder of `replan eval` (its episodes.csv).
    pub dir: PathBuf,
    /// Output format: md (default), tex, csv, or json (one object per row with every summary
    /// field and the seed spread; not with --paired or --replan-metrics).
    #[arg(long, default_value = "md")]
    pub format: String,
    /// Add the paired difference A - B of two strategies over their common seeds, per block.
    /// A DQN trained with several seeds is named by its label without `-t<seed>`: the episodes
    /// are paired within each training seed, and SR and CR add a sign test over seeds.
    #[arg(long, value_name = "A,B")]
    pub paired: Option<String>,
    /// One row per training seed (`dqn-t0`, `dqn-t1`, ...) instead of one row over the seeds of
    /// a DQN trained with `train = { seeds = [...] }`; `--paired` then takes those labels.
    #[arg(long)]
    pub per_seed: bool,
    /// Also print the replanning metrics of an eval folder run with --replan-metrics
    /// (replanning.csv; docs/metrics.md).
    #[arg(long)]
    pub replan_metrics: bool,
    /// Add the headroom share of every other row: (SR_X - SR_RULE) / (SR_ORACLE - SR_RULE),
    /// the share of the gap between a rule and the oracle that X closes, paired on common
    /// seeds, with a two-stage interval for a DQN trained with several seeds (docs/metrics.md).
    #[arg(long, value_name = "RULE,ORACLE")]
    pub headroom: Option<String>,
}

#[allow(clippy::print_stderr)] // a warning beside the table on stdout
pub fn run(a: TableArgs) -> Result<()> {
    let out = TableRequest {
        dir: a.dir,
        format: a.format,
        paired: a.paired,
        per_seed: a.per_seed,
        replan_metrics: a.replan_metrics,
        headroom: a.headroom,
    }
    .run()
    .map_err(job_error)?;
    if let Some(w) = &out.warning {
        eprintln!("replan: warning: {w}");
    }
    print_text(&out.text)
}
