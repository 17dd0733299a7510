//! A path screened against the robot's own tracks without simulating anything
//! (docs/metrics.md §6.3): the robot is moved along the path at a nominal speed, each track
//! along its constant-velocity prediction, and the first instant the two come within contact
//! distance is the path's predicted conflict.

use nav_world::Vec2;

use super::tracker::Track;

/// Prediction instants per second of the screen.
const RATE_HZ: f64 = 4.0;

/// How a path is screened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screen {
    /// Seconds ahead.
    pub horizon_s: f64,
    /// Robot speed along the path, m/s.
    pub speed: f64,
    /// Centre distance below which robot and track touch, metres (their radii plus a margin).
    pub contact_m: f64,
}

impl Screen {
    /// The first time (seconds from `t`) at which a robot at `robot`, driving to `path[start]`
    /// and then along the path, comes within contact of one of `tracks`; `None` if it does not
    /// within the horizon.
    pub fn first_conflict(
        &self,
        tracks: &[Track],
        t: f64,
        robot: Vec2,
        path: &[Vec2],
        start: usize,
    ) -> Option<f64> {
        if tracks.is_empty() {
            return None;
        }
        let mut walker = Walker::new(robot, path, start);
        let steps = (self.horizon_s * RATE_HZ).ceil() as usize;
        let c2 = self.contact_m * self.contact_m;
        for k in 0..=steps {
            let dt = k as f64 / RATE_HZ;
            let at = walker.at(dt * self.speed);
            if tracks
                .iter()
                .any(|tr| (tr.predict(t + dt) - at).length_squared() < c2)
            {
                return Some(dt);
            }
        }
        None
    }
}

/// The point at a growing arc length along robot -> path[start] -> ... -> path's end.
struct Walker<'a> {
    path: &'a [Vec2],
    /// Next vertex to reach.
    next: usize,
    from: Vec2,
    /// Arc length at `from`.
    done: f64,
}

impl<'a> Walker<'a> {
    fn new(robot: Vec2, path: &'a [Vec2], start: usize) -> Self {
        Self {
            path,
            next: start,
            from: robot,
            done: 0.0,
        }
    }

    /// The point at arc length `s` (non-decreasing between calls); the path's end beyond it.
    fn at(&mut self, s: f64) -> Vec2 {
        while let Some(&to) = self.path.get(self.next) {
            let seg = (to - self.from).length();
            if self.done + seg >= s {
                if seg <= 0.0 {
                    return to;
                }
                return self.from + (to - self.from) * ((s - self.done) / seg);
            }
            self.done += seg;
            self.from = to;
            self.next += 1;
        }
        self.from
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Screen = Screen {
        horizon_s: 4.0,
        speed: 1.0,
        contact_m: 1.0,
    };

    fn line() -> Vec<Vec2> {
        (0..=10).map(|k| Vec2::new(f64::from(k), 0.0)).collect()
    }

    #[test]
    fn the_walker_follows_the_path_at_its_arc_length() {
        let path = line();
        let mut w = Walker::new(Vec2::new(0.0, -1.0), &path, 0);
        assert_eq!(w.at(0.0), Vec2::new(0.0, -1.0));
        assert_eq!(w.at(1.0), Vec2::new(0.0, 0.0));
        assert_eq!(w.at(3.5), Vec2::new(2.5, 0.0));
        assert_eq!(w.at(100.0), Vec2::new(10.0, 0.0));
    }

    #[test]
    fn a_track_crossing_where_the_robot_will_be_is_a_conflict_and_one_gone_by_is_not() {
        let path = line();
        // crosses x = 3 at t = 3 s, when the robot is there
        let meets = Track::at(0, Vec2::new(3.0, -3.0), Vec2::new(0.0, 1.0));
        let dt = S
            .first_conflict(&[meets], 0.0, Vec2::ZERO, &path, 0)
            .unwrap();
        assert!((2.0..=3.0).contains(&dt), "{dt}");
        // crosses x = 3 at t = 0.5 s, long before the robot arrives
        let gone = Track::at(1, Vec2::new(3.0, -0.5), Vec2::new(0.0, 4.0));
        assert_eq!(S.first_conflict(&[gone], 0.0, Vec2::ZERO, &path, 0), None);
        // beyond the horizon
        let late = Track::at(2, Vec2::new(8.0, -8.0), Vec2::new(0.0, 1.0));
        assert_eq!(S.first_conflict(&[late], 0.0, Vec2::ZERO, &path, 0), None);
        assert_eq!(S.first_conflict(&[], 0.0, Vec2::ZERO, &path, 0), None);
    }
}
