//! The original's stuck detector (docs/original-behaviour.md §8), fed the pre-step position every
//! control step.

use nav_world::Vec2;

/// Check interval and radius of the original (`stuck_check_interval` 1.0 s, `stuck_radius` 0.5 m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StuckConfig {
    pub check_interval_s: f64,
    pub radius_m: f64,
}

impl Default for StuckConfig {
    fn default() -> Self {
        Self {
            check_interval_s: 1.0,
            radius_m: 0.5,
        }
    }
}

/// Accumulates stuck time: +1 s per check that moved less than the radius, reset to 0 otherwise.
///
/// The timer sums the control interval in floating point; ten 0.1 s increments give 0.9999999999999999, so the
/// check fires every 11 control steps (1.1 s), as in the original.
#[derive(Debug, Clone, PartialEq)]
pub struct StuckDetector {
    params: StuckConfig,
    checked: Option<Vec2>,
    timer: f64,
    stuck_time: f64,
    checks: u32,
}

impl StuckDetector {
    pub fn new(params: StuckConfig) -> Self {
        Self {
            params,
            checked: None,
            timer: 0.0,
            stuck_time: 0.0,
            checks: 0,
        }
    }

    /// Feeds one control step; returns true when a check fired at this step.
    pub fn update(&mut self, pos: Vec2) -> bool {
        let checked = *self.checked.get_or_insert(pos);
        self.timer += crate::config::CONTROL_DT_S;
        if self.timer < self.params.check_interval_s {
            return false;
        }
        if nav_world::math::norm(pos - checked) < self.params.radius_m {
            self.stuck_time += self.params.check_interval_s;
        } else {
            self.stuck_time = 0.0;
        }
        self.checked = Some(pos);
        self.timer = 0.0;
        self.checks += 1;
        true
    }

    /// Accumulated stuck time in seconds; never reset by a replan.
    pub fn stuck_time(&self) -> f64 {
        self.stuck_time
    }

    pub fn checks(&self) -> u32 {
        self.checks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fires_every_eleven_control_steps() {
        let mut d = StuckDetector::new(StuckConfig::default());
        let steps: Vec<u32> = (1..=40u32).filter(|_| d.update(Vec2::ZERO)).collect();
        assert_eq!(steps, vec![11, 22, 33]);
        assert_eq!(d.stuck_time(), 3.0);
    }

    #[test]
    fn moving_resets_stuck_time() {
        let mut d = StuckDetector::new(StuckConfig::default());
        for _ in 0..22 {
            d.update(Vec2::ZERO);
        }
        assert_eq!(d.stuck_time(), 2.0);
        for k in 0..11 {
            d.update(Vec2::new(0.1 * k as f64, 0.0));
        }
        assert_eq!(d.stuck_time(), 0.0);
    }
}
