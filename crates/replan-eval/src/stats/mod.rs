//! Statistics on plain samples, with no knowledge of episodes or metrics: Wilson and bootstrap
//! intervals and paired differences (`intervals`), the exact McNemar and sign tests (`mcnemar`),
//! the two-stage bootstrap over training seeds (`two_stage`), and the headroom share of the gap
//! between a rule and the oracle (`headroom`).

mod headroom;
mod intervals;
mod mcnemar;
mod two_stage;

pub use self::headroom::{HeadroomShare, headroom_share};
pub use self::intervals::{
    BootstrapConfig, Interval, PairedDifference, Z_95, bootstrap_mean, bootstrap_means, mean,
    paired_difference, wilson,
};
pub use self::mcnemar::{McNemar, SignTest, mcnemar, mcnemar_exact_p, paired_outcomes, sign_test};
pub use self::two_stage::{
    SeedAggregate, paired_seed_difference, paired_values, two_stage_bootstrap, two_stage_bootstraps,
};
