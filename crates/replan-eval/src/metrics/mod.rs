//! The metrics and their aggregates: the registry of metrics and the [`Summary`] that holds
//! their estimates (`registry`), the group key (`group`), the per-group summary (`summary`) and
//! training seeds as a dimension (`seeds`). Rendering them is the `tables` folder's.

mod group;
mod registry;
pub(crate) mod seeds;
mod summary;

pub use self::group::GroupKey;
pub(crate) use self::registry::{DEFS, MetricColumn};
pub use self::registry::{Estimate, Metric, MetricDisplay, Summary};
pub use self::seeds::{MetricSpread, SeedGroup, SeedRows, SeedSpread, aggregate_seeds};
pub use self::summary::{SummaryConfig, paired_metric_difference, summarise, summarise_with};
