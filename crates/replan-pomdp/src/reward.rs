//! Goal-time scores and the reward (docs/original-behaviour.md §9.4, 11.3).

/// The code's SGT: 0 on collision, else OT / clip(AT, OT, 4 OT). Time-outs score >= 0.25.
pub fn sgt_code(collision: bool, at_s: f64, ot_s: f64) -> f64 {
    if collision || ot_s <= 0.0 {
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
}
