//! The per-episode score formulas (docs/original-behaviour.md §9.4, 9.5, 11.3): the code's SGT
//! (replan-pomdp's, the reward's), the paper's SGT and SPL. [`EpisodeRecord::from_outcome`] is
//! their one caller, so a record's scores and the POMDP's agree.
//!
//! [`EpisodeRecord::from_outcome`]: crate::EpisodeRecord::from_outcome

pub use replan_pomdp::reward::sgt_code;

/// The code's SGT of a finished episode, as the metrics report it: [`sgt_code`], except that a
/// time-out that ended before its optimal time (AT <= OT: the time limit is shorter than the
/// optimal path takes, e.g. 50 s on a 90 m map) scores the time-out floor 0.25, not the
/// 1 the clip to [OT, 4 OT] would give. The original's 25 m maps never meet the case (their
/// OT is below 25 s), so their numbers are the original's (docs/fidelity.md).
pub fn sgt_episode(reached_goal: bool, collided: bool, at_s: f64, ot_s: f64) -> f64 {
    let timed_out = !reached_goal && !collided;
    if timed_out && at_s <= ot_s && ot_s.is_finite() && ot_s > 0.0 {
        return 0.25;
    }
    sgt_code(collided, at_s, ot_s)
}

/// The paper's SGT, equation (1) of the paper with its stated alpha = 4, beta = 8:
///
/// `sgt_paper = 1_suc * OT / clip(AT, alpha OT, beta OT) = 1_suc * OT / clip(AT, 4 OT, 8 OT)`,
///
/// where `1_suc` is "reaches the goal without collision" (goal flag and no collision flag).
/// Its range is {0} U [0.125, 0.25]; reported beside the code's SGT, never instead of it.
/// A non-positive or non-finite OT scores 0.
pub fn sgt_paper(reached_goal: bool, collided: bool, at_s: f64, ot_s: f64) -> f64 {
    const ALPHA: f64 = 4.0;
    const BETA: f64 = 8.0;
    if !reached_goal || collided || !positive(ot_s) {
        return 0.0;
    }
    ot_s / at_s.clamp(ALPHA * ot_s, BETA * ot_s)
}

/// SPL as the code computes it (docs/original-behaviour.md §9.5; the paper's AL/max(AL, OL) is a
/// typo, 13.3):
///
/// `spl = OL / max(OL, AL)` if the goal flag is set, else 0. Lengths in metres.
/// A non-positive or non-finite OL scores 0.
pub fn spl(reached_goal: bool, ol_m: f64, al_m: f64) -> f64 {
    if !reached_goal || !positive(ol_m) {
        return 0.0;
    }
    ol_m / ol_m.max(al_m)
}

/// A usable denominator: finite and strictly positive.
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sgt_code_clips_to_ot_and_4ot() {
        // Faster than optimal is clipped to OT -> 1.
        assert_eq!(sgt_code(false, 5.0, 10.0), 1.0);
        assert_eq!(sgt_code(false, 20.0, 10.0), 0.5);
        // Slower than 4 OT is clipped -> 0.25 (also for time-outs).
        assert_eq!(sgt_code(false, 50.9, 10.0), 0.25);
        assert_eq!(sgt_code(true, 20.0, 10.0), 0.0);
        assert_eq!(sgt_code(false, 20.0, 0.0), 0.0);
        assert_eq!(sgt_code(false, 20.0, f64::NAN), 0.0);
    }

    #[test]
    fn a_time_out_before_the_optimal_time_is_not_a_perfect_score() {
        // 50 s limit, OT 60 s (a 90 m map): a time-out, never SGT 1
        assert_eq!(sgt_episode(false, false, 50.0, 60.0), 0.25);
        assert_eq!(sgt_episode(false, false, 60.0, 60.0), 0.25);
        // the original's time-outs (AT > OT) and successes are unchanged
        assert_eq!(sgt_episode(false, false, 50.0, 20.0), 0.4);
        assert_eq!(sgt_episode(false, false, 50.0, 10.0), 0.25);
        assert_eq!(sgt_episode(true, false, 5.0, 10.0), 1.0);
        assert_eq!(sgt_episode(true, false, 20.0, 10.0), 0.5);
        assert_eq!(sgt_episode(false, true, 20.0, 60.0), 0.0);
        assert_eq!(sgt_episode(false, false, 20.0, f64::NAN), 0.0);
        assert_eq!(sgt_episode(false, false, 20.0, 0.0), 0.0);
    }

    #[test]
    fn sgt_paper_clips_to_4ot_and_8ot_and_needs_success() {
        assert_eq!(sgt_paper(true, false, 20.0, 10.0), 0.25);
        assert_eq!(sgt_paper(true, false, 60.0, 10.0), 10.0 / 60.0);
        assert_eq!(sgt_paper(true, false, 100.0, 10.0), 0.125);
        assert_eq!(sgt_paper(false, false, 20.0, 10.0), 0.0);
        assert_eq!(sgt_paper(true, true, 20.0, 10.0), 0.0);
    }

    #[test]
    fn spl_is_ol_over_max() {
        assert_eq!(spl(true, 30.0, 40.0), 0.75);
        // Shorter than "optimal" (smoothing) is capped at 1.
        assert_eq!(spl(true, 30.0, 29.0), 1.0);
        assert_eq!(spl(false, 30.0, 30.0), 0.0);
        assert_eq!(spl(true, 0.0, 3.0), 0.0);
    }
}
