//! One episode: the runner that plays it (`runner`), its record (`record`: a row of
//! `episodes.csv` and of `timings.csv`) and the per-episode score formulas the record is derived
//! with (`scores`). Everything above (metrics, tables, counterfactuals, figures) starts here.

pub(crate) mod record;
mod runner;
mod scores;

pub use self::record::{CONTROL_DT_S, EpisodeRecord, Outcome, RawEpisode, TimingRecord};
pub use self::runner::{
    Cell, DEFAULT_EPISODES, EpisodeRun, PolicyFactory, episode_record, run_cell, run_episode,
};
pub use self::scores::{sgt_code, sgt_episode, sgt_paper, spl};
