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
//! (`counterfactual`, `oracle`) and the replanning metrics; figures are `replan-figures`'. The jobs that use them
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

mod episode;
mod error;
mod metrics;
mod results_dir;
mod stats;
mod tables;

pub mod counterfactual;

pub use crate::counterfactual::oracle::{Actor, ActorFactory, Oracle, run_oracle_cell};
pub use crate::counterfactual::{
    BranchEnd, BranchValue, DatasetFormat, ForkError, clone_policy, fork_branch, oracle,
    play_branch, replan_metrics, write_dataset,
};
pub use crate::episode::{
    CONTROL_DT_S, Cell, DEFAULT_EPISODES, EpisodeRecord, EpisodeRun, Outcome, PolicyFactory,
    RawEpisode, TimingRecord, episode_record, run_cell, run_episode, sgt_code, sgt_episode,
    sgt_paper, spl,
};
pub use crate::error::{Error, Result};
pub use crate::metrics::{
    Estimate, GroupKey, Metric, MetricDisplay, MetricSpread, SeedGroup, SeedRows, SeedSpread,
    Summary, SummaryConfig, aggregate_seeds, paired_metric_difference, summarise, summarise_with,
};
pub use crate::results_dir::{
    CONFIG_FILE, CSV_FLOAT_DECIMALS, EPISODES_FILE, ResultsDir, SUMMARY_FILE, TABLE_MD_FILE,
    TABLE_TEX_FILE, TIMINGS_FILE, read_episodes_csv, records_as_written, write_atomic,
};
pub use crate::stats::{
    BootstrapConfig, HeadroomShare, Interval, McNemar, PairedDifference, SeedAggregate, SignTest,
    Z_95, bootstrap_mean, bootstrap_means, headroom_share, mcnemar, mcnemar_exact_p, mean,
    paired_difference, paired_outcomes, paired_seed_difference, paired_values, sign_test,
    two_stage_bootstrap, two_stage_bootstraps, wilson,
};
pub use crate::tables::{
    Comparison, MetricComparison, PAPER_ROWS, PairSide, PairedRow, PaperRow, PaperTable,
    SeedPairError, Table, TableFormat, compare_with_paper, paired_rows, paired_seed_rows,
    paper_row, render_comparison, render_paired, variant_of,
};
