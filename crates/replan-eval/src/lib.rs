//! Evaluation of replanning strategies: per-episode records, the paper's metrics (SR, CR, SGT,
//! SPL, NR) with 95 % intervals, paper-layout tables (Markdown, LaTeX, CSV), the results folder,
//! and the paper's published numbers for comparison.
//!
//! The central types are [`EpisodeRecord`] (one row of `episodes.csv`, built by
//! [`EpisodeRecord::from_outcome`] so every score formula lives in one place), [`Summary`]
//! (one (map, planners, strategy) group, from [`summarise`]) and [`Table`]. The modules take
//! plain records, not simulator types, so tables can be re-rendered from files alone.
//!
//! The job runners live here too: [`EvalJob::run`] (maps x strategies into one results folder)
//! and [`run_sweep`] (an experiment, sharded and resumable). What this crate must not know, DQN
//! models and training, comes in through the [`Plugins`] trait; [`RulesOnly`] runs rule
//! strategies without it. Settings precedence (default < file < flag) is [`Settings::pick`];
//! a training (`replan train`: new run, `--force`, `--resume`) is [`run_training`].
//!
//! ```
//! use replan_eval::{summarise, EpisodeRecord, RawEpisode, Table, TableFormat};
//! let raw = RawEpisode {
//!     seed: 0, map: "16".into(), global: "dijkstra".into(), local: "dwa".into(),
//!     strategy: "time-based".into(), reached_goal: true, collided: false,
//!     control_steps: 200, ot_s: 15.0, ol_m: 30.0, al_m: 40.0, nr: 3, failed_plans: 0,
//! };
//! let record = EpisodeRecord::from_outcome(raw);
//! assert_eq!(record.sgt, 0.75); // OT / clip(AT, OT, 4 OT) = 15 / 20
//! let summaries = summarise(&[record]);
//! let md = Table::new(&summaries).to_string_in(TableFormat::Markdown);
//! assert!(md.contains("| time-based | 100.0 [20.7, 100.0] |"));
//! ```

mod branch;
mod cf_job;
pub mod counterfactual;
mod dataset;
mod error;
mod eval_job;
pub mod experiment;
pub mod figures;
mod intervals;
mod job;
mod mcnemar;
mod metrics;
pub mod oracle;
mod paired;
mod paper;
mod record;
pub mod replan_metrics;
mod results_dir;
mod runner;
mod scenario_export;
mod seed_paired;
mod seed_table;
mod settings;
pub mod sweep;
mod sweep_run;
mod table;
pub mod train_cache;
mod train_run;
mod train_settings;
pub mod tune;
mod two_stage;

pub use crate::branch::{
    BranchEnd, BranchValue, ForkError, clone_policy, fork_branch, play_branch,
};
pub use crate::cf_job::{
    CF_SUMMARY_FILE, CounterfactualJob, CounterfactualReport, DatasetJob, DatasetReport,
};
pub use crate::dataset::{DatasetFormat, write_dataset};
pub use crate::error::{Error, Result};
pub use crate::eval_job::{
    CellRuns, EvalJob, EvalReport, MAX_EPISODES, OutDir, PreparedCell, StrategyRow,
    check_seed_range, run_cells, write_results,
};
pub use crate::intervals::{
    BootstrapConfig, Interval, PairedDifference, Z_95, bootstrap_mean, bootstrap_means, mean,
    paired_difference, wilson,
};
pub use crate::job::{
    BoxedFactory, ConfigFault, JobError, MODEL_FILE, Plugins, Reporter, RulesOnly, SavedCheckpoint,
    Silent, TrainJob, TrainReport, TrainRun, policy_factory, rule_factory,
};
pub use crate::mcnemar::{McNemar, SignTest, mcnemar, mcnemar_exact_p, paired_outcomes, sign_test};
pub use crate::metrics::{
    GroupKey, Metric, MetricDisplay, Summary, SummaryConfig, paired_metric_difference, sgt_code,
    sgt_paper, spl, summarise, summarise_with,
};
pub use crate::oracle::{Actor, ActorFactory, Oracle, OracleSpec, run_oracle_cell};
pub use crate::paired::{PairedRow, paired_rows, render_paired};
pub use crate::paper::{
    Comparison, MetricComparison, PAPER_ROWS, PaperRow, PaperTable, compare_with_paper, paper_row,
    render_comparison, variant_of,
};
pub use crate::record::{CONTROL_DT_S, EpisodeRecord, Outcome, RawEpisode, TimingRecord};
pub use crate::results_dir::{
    CONFIG_FILE, CSV_FLOAT_DECIMALS, EPISODES_FILE, ResultsDir, SUMMARY_FILE, TABLE_MD_FILE,
    TABLE_TEX_FILE, TIMINGS_FILE, read_episodes_csv, records_as_written, write_atomic,
};
pub use crate::runner::{Cell, EpisodeRun, PolicyFactory, episode_record, run_cell, run_episode};
pub use crate::scenario_export::draw_scenario_set;
pub use crate::seed_paired::{PairSide, SeedPairError, paired_seed_rows};
pub use crate::seed_table::{MetricSpread, SeedGroup, SeedRows, SeedSpread, aggregate_seeds};
pub use crate::settings::{Setting, Settings, Source};
pub use crate::sweep_run::{MAX_TRAIN_TIMESTEPS, SweepConfig, SweepReport, run_sweep};
pub use crate::table::{Table, TableFormat};
pub use crate::train_run::{
    TRAIN_CONFIG_FILE, TrainOutcome, TrainRequest, TrainStart, run_training, train_job,
};
pub use crate::train_settings::{
    Contradiction, DEFAULT_GLOBAL, DEFAULT_LOCAL, DEFAULT_MAP, DEFAULT_PRESET, Picked, TrainFlags,
    TrainSettings, TrainerFlag,
};
pub use crate::two_stage::{
    SeedAggregate, paired_seed_difference, paired_values, two_stage_bootstrap, two_stage_bootstraps,
};
