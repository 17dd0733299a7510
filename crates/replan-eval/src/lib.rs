//! Evaluation of replanning strategies: per-episode records, the paper's metrics (SR, CR, SGT,
//! SPL, NR) with 95 % intervals, paper-layout tables (Markdown, LaTeX, CSV), the results folder,
//! and the paper's published numbers for comparison.
//!
//! The central types are [`EpisodeRecord`] (one row of `episodes.csv`, built by
//! [`EpisodeRecord::from_outcome`] so every score formula lives in one place), [`Summary`]
//! (one (map, planners, strategy) group, from [`summarise`]) and [`Table`]. The modules take
//! plain records, not simulator types, so tables can be re-rendered from files alone.
//!
//! Also here: the episode runner ([`run_cell`]), counterfactual replay and the hindsight oracle
//! (`counterfactual`, `oracle`), the replanning metrics and figures. The jobs that use them
//! (eval, sweep, train, tune ...) are `replan-run`'s.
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
pub mod counterfactual;
mod dataset;
mod error;
pub mod figures;
mod intervals;
mod mcnemar;
mod metrics;
pub mod oracle;
mod paired;
mod paper;
mod record;
pub mod replan_metrics;
mod results_dir;
mod runner;
mod seed_paired;
mod seed_table;
mod table;
mod two_stage;

pub use crate::branch::{
    BranchEnd, BranchValue, ForkError, clone_policy, fork_branch, play_branch,
};
pub use crate::dataset::{DatasetFormat, write_dataset};
pub use crate::error::{Error, Result};
pub use crate::intervals::{
    BootstrapConfig, Interval, PairedDifference, Z_95, bootstrap_mean, bootstrap_means, mean,
    paired_difference, wilson,
};
pub use crate::mcnemar::{McNemar, SignTest, mcnemar, mcnemar_exact_p, paired_outcomes, sign_test};
pub use crate::metrics::{
    GroupKey, Metric, MetricDisplay, Summary, SummaryConfig, paired_metric_difference, sgt_code,
    sgt_paper, spl, summarise, summarise_with,
};
pub use crate::oracle::{Actor, ActorFactory, Oracle, run_oracle_cell};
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
pub use crate::seed_paired::{PairSide, SeedPairError, paired_seed_rows};
pub use crate::seed_table::{MetricSpread, SeedGroup, SeedRows, SeedSpread, aggregate_seeds};
pub use crate::table::{Table, TableFormat};
pub use crate::two_stage::{
    SeedAggregate, paired_seed_difference, paired_values, two_stage_bootstrap, two_stage_bootstraps,
};
