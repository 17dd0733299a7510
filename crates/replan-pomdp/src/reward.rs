//! Goal-time scores and the reward (docs/original-behaviour.md §9.4, 11.3).

/// The code's SGT (docs/original-behaviour.md §9.5, §11.3, §13.1-2; the paper's alpha = 1,
/// beta = 4):
///
/// `sgt = 0` if the collision flag is set, else `OT / clip(AT, OT, 4 OT)`,
///
/// for successes **and time-outs** (a time-out therefore scores >= 0.25). AT and OT in seconds.
/// A non-positive or non-finite OT (degenerate episode) scores 0 instead of dividing by zero;
/// a NaN AT scores 0 too. The one SGT of the workspace: the reward and the metrics use it.
pub fn sgt_code(collision: bool, at_s: f64, ot_s: f64) -> f64 {
    // `clamp` panics on a NaN bound, so OT is checked before it is used as one.
    if collision || !(ot_s.is_finite() && ot_s > 0.0) || at_s.is_nan() {
        return 0.0;
    }
    ot_s / at_s.clamp(ot_s, 4.0 * ot_s)
}

/// The reward: the code's SGT at a goal-reaching terminal step, 0 everywhere else (weights
/// sgt 1.0, everything else 0 in the original's config).
pub fn reward(done: bool, reached_goal: bool, collision: bool, at_s: f64, ot_s: f64) -> f64 {
    if done && reached_goal {
        sgt_code(collision, at_s, ot_s)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sgt_range_and_reward_gate() {
        assert_eq!(sgt_code(false, 10.0, 20.0), 1.0);
        assert_eq!(sgt_code(false, 40.0, 20.0), 0.5);
        assert_eq!(sgt_code(false, 500.0, 20.0), 0.25);
        assert_eq!(sgt_code(true, 40.0, 20.0), 0.0);
        assert_eq!(reward(true, false, false, 50.0, 17.0), 0.0);
        assert_eq!(reward(true, true, false, 34.0, 17.0), 0.5);
        assert_eq!(reward(false, true, false, 34.0, 17.0), 0.0);
        assert_eq!(reward(true, true, true, 34.0, 17.0), 0.0);
    }

    #[test]
    fn sgt_of_a_degenerate_optimal_time_is_zero_not_a_panic() {
        for ot in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1.0] {
            assert_eq!(sgt_code(false, 20.0, ot), 0.0, "OT {ot}");
            assert_eq!(reward(true, true, false, 20.0, ot), 0.0, "OT {ot}");
        }
        assert_eq!(sgt_code(false, f64::NAN, 10.0), 0.0);
        assert_eq!(sgt_code(false, f64::INFINITY, 10.0), 0.25);
    }
}
