//! A fixed-size summary of the robot's own obstacle tracks (rung 3's estimates, nothing hidden)
//! for learned triggers: what the tracked lookahead knows, as numbers a classifier can take
//! beside the 62-value observation (docs/learnability.md, "Track features").
//!
//! Per decision the tracker takes in the scan, then the `SLOTS` tracks that come closest to the
//! current path ahead within the horizon under constant velocity fill one slot each (closest first,
//! then nearer the robot, then older id); empty slots are zeros. A slot holds, in the robot
//! frame: `present` (1), the position (m), the world velocity rotated into the robot frame
//! (m/s), the closest predicted distance to the path (m, capped at `FAR_M`) and when it comes
//! (as a share of the horizon), and the revealed model (+1 reactive-stop, -1 social-force, 0 not
//! known).

use nav_agents::MotionModel;
use nav_world::Vec2;
use nav_world::math::rotate;
use replan_pomdp::PolicyContext;

use super::tracker::{Track, Tracker, TrackerConfig};

/// Tracks summarised per decision.
pub const SLOTS: usize = 4;
/// Values per slot (see the module docs).
pub const PER_SLOT: usize = 8;
/// Length of the feature vector.
pub const TRACK_FEATURES: usize = SLOTS * PER_SLOT;
/// Horizon of the path-approach prediction, seconds (the lookahead's default).
pub const HORIZON_S: f64 = 8.0;
/// Prediction instants over the horizon.
const INSTANTS: usize = 17;
/// Cap of the distance values, metres.
pub const FAR_M: f64 = 10.0;

/// A tracker and its per-decision summary.
#[derive(Debug, Clone, Default)]
pub struct TrackFeatures {
    tracker: Tracker,
}

impl TrackFeatures {
    /// With the tracker's default settings (the lookahead's).
    pub fn new() -> Self {
        Self {
            tracker: Tracker::new(TrackerConfig::default()),
        }
    }

    pub fn reset(&mut self) {
        self.tracker.reset();
    }

    /// Takes in the decision's scan and returns the summary.
    pub fn observe(&mut self, ctx: &PolicyContext<'_>) -> [f32; TRACK_FEATURES] {
        self.tracker.update(
            ctx.time_s,
            ctx.pose.pos(),
            ctx.costmap.hits,
            &ctx.costmap.layer.grid,
        );
        summarise(
            self.tracker.tracks(),
            ctx.time_s,
            ctx.pose.pos(),
            ctx.pose.yaw,
            ctx.path,
        )
    }
}

/// The summary of `tracks` at time `t` for a robot at `robot` heading `yaw` on `path` (of
/// which only the part from the vertex nearest the robot on counts: what lies ahead).
pub fn summarise(
    tracks: &[Track],
    t: f64,
    robot: Vec2,
    yaw: f64,
    path: &[Vec2],
) -> [f32; TRACK_FEATURES] {
    let nearest = path
        .iter()
        .enumerate()
        .map(|(k, p)| ((*p - robot).length_squared(), k))
        .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
        .1;
    let path = &path[nearest.min(path.len())..];
    let mut scored: Vec<(f64, f64, f64, &Track)> = tracks
        .iter()
        .map(|tr| {
            let (d, at) = path_approach(tr, t, path);
            (d, at, (tr.predict(t) - robot).length(), tr)
        })
        .collect();
    scored.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(a.2.total_cmp(&b.2))
            .then(a.3.id.cmp(&b.3.id))
    });
    let mut out = [0f32; TRACK_FEATURES];
    for (slot, (d, at, _, tr)) in scored.iter().take(SLOTS).enumerate() {
        let rel = rotate(tr.predict(t) - robot, -yaw);
        let vel = rotate(tr.vel, -yaw);
        let kind = match tr.kind {
            Some(MotionModel::ReactiveStop) => 1.0,
            Some(MotionModel::SocialForce) => -1.0,
            _ => 0.0,
        };
        let v = [
            1.0,
            rel.x,
            rel.y,
            vel.x,
            vel.y,
            d.min(FAR_M),
            at / HORIZON_S,
            kind,
        ];
        for (o, x) in out[slot * PER_SLOT..(slot + 1) * PER_SLOT]
            .iter_mut()
            .zip(v)
        {
            *o = x as f32;
        }
    }
    out
}

/// The smallest distance between the track's constant-velocity prediction and the path
/// polyline over the horizon, and the time from `t` it is reached (`FAR_M` and the horizon for
/// an empty path).
fn path_approach(tr: &Track, t: f64, path: &[Vec2]) -> (f64, f64) {
    if path.is_empty() {
        return (FAR_M, HORIZON_S);
    }
    let mut best = (f64::INFINITY, HORIZON_S);
    for k in 0..INSTANTS {
        let dt = HORIZON_S * k as f64 / (INSTANTS - 1) as f64;
        let p = tr.predict(t + dt);
        let d = distance_to_polyline(p, path);
        if d < best.0 {
            best = (d, dt);
        }
    }
    best
}

fn distance_to_polyline(p: Vec2, path: &[Vec2]) -> f64 {
    if path.len() == 1 {
        return (p - path[0]).length();
    }
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = b - a;
            let l2 = ab.length_squared();
            let s = if l2 > 0.0 {
                ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (a + ab * s)).length()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(id: u32, pos: Vec2, vel: Vec2) -> Track {
        Track::at(id, pos, vel)
    }

    #[test]
    fn slots_take_the_tracks_closest_to_the_path_in_the_robot_frame() {
        let path = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)];
        // one crossing the path ahead in 2 s, one parked beside it, one far away
        let tracks = [
            track(0, Vec2::new(20.0, 20.0), Vec2::ZERO),
            track(1, Vec2::new(5.0, 2.0), Vec2::ZERO),
            track(2, Vec2::new(8.0, -2.0), Vec2::new(0.0, 1.0)),
        ];
        let yaw = std::f64::consts::FRAC_PI_2; // robot faces +y
        let f = summarise(&tracks, 0.0, Vec2::ZERO, yaw, &path);
        // slot 0: track 2 reaches the path (distance 0) at t = 2 s
        assert_eq!(f[0], 1.0);
        assert!(
            (f[1] - -2.0).abs() < 1e-6 && (f[2] - -8.0).abs() < 1e-6,
            "{f:?}"
        );
        assert!((f[3] - 1.0).abs() < 1e-6 && f[4].abs() < 1e-6, "{f:?}");
        assert!(f[5].abs() < 1e-6 && (f[6] - 0.25).abs() < 1e-6, "{f:?}");
        // slot 1: track 1, 2 m from the path all along (first instant)
        assert!((f[PER_SLOT + 5] - 2.0).abs() < 1e-6 && f[PER_SLOT + 6] == 0.0);
        // slot 2: the far one, capped; slot 3 empty
        assert_eq!(f[2 * PER_SLOT + 5], FAR_M as f32);
        assert!(f[3 * PER_SLOT..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn no_tracks_give_zeros() {
        let f = summarise(&[], 3.0, Vec2::ZERO, 0.0, &[Vec2::ZERO]);
        assert!(f.iter().all(|&x| x == 0.0));
    }
}
