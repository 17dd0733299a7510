//! Running replan's jobs: evaluations ([`EvalJob::run`]: maps x strategies into one results
//! folder), sweeps of experiment files ([`run_sweep`]: sharded, resumable, jobs side by side),
//! trainings ([`run_training`]: new run, `force`, resume; through the training cache), tuning
//! grids (`tune`), counterfactual and dataset jobs, the settings record ([`Settings::pick`]:
//! default < file < given) and the training cache (`train_cache`).
//!
//! This crate uses the DQN directly (`dqn`: model files as policies, trainings); strategies come
//! from `replan-strategies`, statistics, tables and figures from `replan-eval`. The binary and
//! the Python package only translate their arguments into these jobs. Errors are [`JobError`]s;
//! those about a setting name it ([`replan_pomdp::SettingError`]) and each front end spells it.

mod cf_job;
pub mod dqn;
mod eval_job;
mod eval_request;
pub mod experiment;
mod headroom_table;
mod imitate_job;
mod job;
mod report_job;
mod rows;
mod scenario_export;
mod settings;
pub mod sweep;
mod sweep_run;
mod table_job;
mod threads;
pub mod train_cache;
mod train_run;
mod train_settings;
pub mod tune;
mod tune_job;
mod view_job;

pub use crate::cf_job::{
    CF_SUMMARY_FILE, CounterfactualJob, CounterfactualReport, DatasetJob, DatasetReport,
};
pub use crate::eval_job::{
    CellRuns, EvalJob, EvalReport, MAX_EPISODES, OutDir, PreparedCell, StrategyRow,
    check_seed_range, run_cells, seed_range, write_results,
};
pub use crate::eval_request::{
    DEFAULT_EPISODES, DEFAULT_STRATEGY, EvalRequest, default_out, single_env,
};
pub use crate::headroom_table::{HeadroomRow, headroom_rows, render_headroom};
pub use crate::imitate_job::{ImitateFlags, ImitateJob, Imitated, RunHow};
pub use crate::job::{
    BoxedFactory, ConfigFault, JobError, MODEL_FILE, Reporter, SavedCheckpoint, Silent, TrainJob,
    TrainReport, TrainRun, named_policy, policy_factory, rule_factory,
};
pub use crate::report_job::{ReportOutput, ReportRequest};
pub use crate::rows::{one_strategy_row, strategy_rows};
pub use crate::scenario_export::{check_set_range, draw_scenario_set, set_file_text};
pub use crate::settings::{Setting, Settings, Source};
pub use crate::sweep_run::{MAX_TRAIN_TIMESTEPS, SweepConfig, SweepReport, run_sweep};
pub use crate::table_job::{TableOutput, TableRequest, folder_episodes};
pub use crate::threads::{MAX_THREADS, env_pool};
pub use crate::train_run::{
    SWEEP_CHECKPOINT_EVERY, TRAIN_CONFIG_FILE, TrainOutcome, TrainRequest, TrainStart,
    run_training, train_job,
};
pub use crate::train_settings::{Contradiction, DqnFlags, TrainFlags, TrainSettings, TrainerFlag};
pub use crate::tune_job::{RECOMMENDED_XML, TUNE_FILE, TUNE_MD, TunePlan, TuneReport, TuneRequest};
pub use crate::view_job::{ViewEpisodeSummary, ViewOutput, ViewRequest};
