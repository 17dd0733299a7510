//! Which student a run returns. DAgger's guarantee is for the best policy of its sequence, not
//! the last one, and the last can be a bad draw: on 16 pillars one training seed's last student
//! replanned far too little (58 % SR) while the one before it scored 71 % (docs/findings.md,
//! "The distilled trigger"). So each iteration's student can be played alone on held-out
//! episodes and the best SR returned.

use std::path::Path;

use replan_dqn::DqnPolicy;
use replan_eval::{Cell, Outcome, run_cell};
use replan_pomdp::ReplanPolicy;

use crate::error::ImitateError;

/// The first episode seed of the selection episodes: far from the evaluation seeds 0.. that
/// `replan eval` uses by default, so a student is never chosen on the seeds it is scored on.
pub const SELECTION_SEED: u64 = 100_000;

/// SR (percent) of the student in `model` over `episodes` selection episodes.
pub(crate) fn selection_sr(
    cell: &Cell<'_>,
    model: &Path,
    episodes: u32,
    pool: &rayon::ThreadPool,
) -> Result<f64, ImitateError> {
    let policy = DqnPolicy::load(model)?;
    let seeds: Vec<u64> = (0..u64::from(episodes))
        .map(|k| SELECTION_SEED + k)
        .collect();
    let factory = move || Box::new(policy.clone()) as Box<dyn ReplanPolicy>;
    let runs = run_cell(cell, &factory, &seeds, pool, &|| {}).map_err(|e| ImitateError::Env {
        seed: SELECTION_SEED,
        detail: e.to_string(),
    })?;
    let wins = runs
        .iter()
        .filter(|r| r.record.outcome == Outcome::Success)
        .count();
    Ok(100.0 * wins as f64 / runs.len().max(1) as f64)
}

/// The index of the best score; ties go to the later iteration (more data behind it).
pub(crate) fn best_iteration(srs: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &v) in srs.iter().enumerate() {
        if best.is_none_or(|b| v >= srs[b]) {
            best = Some(i);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_best_wins_and_ties_go_to_the_later() {
        assert_eq!(best_iteration(&[]), None);
        assert_eq!(best_iteration(&[60.0, 71.0, 58.0]), Some(1));
        assert_eq!(best_iteration(&[70.0, 65.0, 70.0]), Some(2));
    }
}
