//! A multi-obstacle tracker on the robot's own lidar returns (docs/metrics.md §6.2): the hits the
//! static map does not explain are clustered, each cluster is fitted by a circle of the known
//! obstacle radius, and clusters are associated with tracks by gated nearest neighbour. A
//! track's velocity is the least-squares slope of its positions over the last second, its turn
//! rate the change of heading between the two halves of that window. Nothing here reads the
//! simulator's obstacles: the inputs are the scan, the static map, the pose and the time.

use std::collections::VecDeque;

use nav_world::occ;
use nav_world::{Cell, OccupancyGrid, Vec2};

/// Tracker constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// The obstacles' radius the robot is told (the scenario's 1.5 m), metres.
    pub radius_m: f64,
    /// Hits closer than this belong to one cluster, metres.
    pub cluster_m: f64,
    /// Association gate: fixed part (metres) plus this speed bound times the time since the
    /// track was last seen (m/s).
    pub gate_m: f64,
    pub gate_speed: f64,
    /// Seconds a track survives without a detection.
    pub memory_s: f64,
    /// Seconds of positions the velocity is fitted on.
    pub window_s: f64,
    /// Below this speed (m/s) a track is taken as static.
    pub static_speed: f64,
    /// Stale twins: a track the scan did not see, closer than this (metres) to one it saw, is
    /// dropped as that obstacle's older track; 0 turns this off.
    pub merge_m: f64,
    /// Detections whose centres are closer than this (metres) are arcs of one obstacle and are
    /// fitted as one; 0 turns this off.
    pub join_m: f64,
    /// Twin tracks: two tracks closer than this (metres) after an update are one obstacle's;
    /// the one the scan saw stays, with the longer of the two velocity histories; 0 turns this
    /// off.
    pub fuse_m: f64,
    /// Standing obstacles: once a track's anchor (where it was when last found moving) is
    /// `still_s` old, a detection whose hits lie on the anchor's circle within this mean radial
    /// residual (metres) is the obstacle standing where it was: the track stays at the anchor
    /// with zero velocity. 0 turns this off.
    pub still_m: f64,
    pub still_s: f64,
    /// Estimate a turn rate (from the two halves of the velocity window); off, every track
    /// moves straight.
    pub turn_rate: bool,
    /// The robot's lidar: rays over the full turn (both ends at -pi and pi) and range, metres;
    /// a track whose predicted place the rays see through is dropped.
    pub lidar_rays: usize,
    pub lidar_range_m: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            radius_m: nav_world::OBSTACLE_RADIUS_M,
            cluster_m: 0.5,
            gate_m: 0.6,
            gate_speed: 2.0,
            memory_s: 2.0,
            window_s: 1.0,
            static_speed: 0.1,
            merge_m: 0.0,
            join_m: 0.0,
            fuse_m: 0.0,
            still_m: 0.0,
            still_s: 0.5,
            turn_rate: true,
            lidar_rays: 200,
            lidar_range_m: 10.0,
        }
    }
}

/// One tracked obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub id: u32,
    /// Position at `last_seen`, metres.
    pub pos: Vec2,
    /// World-frame velocity, m/s (zero until seen twice).
    pub vel: Vec2,
    /// Turn rate of the velocity, rad/s (zero until the window holds four positions).
    pub omega: f64,
    /// Standard error of each velocity component, m/s (a prior until seen three times).
    pub vel_sd: f64,
    /// Time of the last detection, seconds.
    pub last_seen: f64,
    /// The motion model its behaviour near the robot revealed: a reactive-stop obstacle freezes
    /// within reach of the robot, a social-force one keeps moving (and is pushed).
    pub kind: Option<nav_agents::MotionModel>,
    /// Velocity and turn rate when it last moved (a frozen reactive-stop obstacle resumes them).
    pub cruise: Option<(Vec2, f64)>,
    /// Where and when the track was last found moving (see `TrackerConfig::still_m`).
    anchor: (f64, Vec2),
    history: VecDeque<(f64, Vec2)>,
}

#[cfg(test)]
impl Track {
    /// A track seen once at time 0 (tests of other modules).
    pub(crate) fn at(id: u32, pos: Vec2, vel: Vec2) -> Track {
        Track {
            id,
            pos,
            vel,
            omega: 0.0,
            vel_sd: 0.1,
            last_seen: 0.0,
            kind: None,
            cruise: None,
            anchor: (0.0, pos),
            history: VecDeque::new(),
        }
    }
}

impl Track {
    /// The position extrapolated to time `t` with the constant velocity.
    pub fn predict(&self, t: f64) -> Vec2 {
        self.pos + self.vel * (t - self.last_seen)
    }

    /// Detections in the velocity window.
    pub fn detections(&self) -> usize {
        self.history.len()
    }

    /// Reads the model off its behaviour at `robot`'s distance (docs/original-behaviour.md §3.4:
    /// a reactive-stop obstacle stops while its 0.3 s prediction is within 2.5 m of the robot).
    fn identify(&mut self, robot: Vec2) {
        use nav_agents::MotionModel;
        let speed = self.vel.length();
        let d = (self.pos - robot).length();
        if self.history.len() >= 3 && speed >= 0.3 {
            self.cruise = Some((self.vel, self.omega));
        }
        if self.history.len() < 3 || self.cruise.is_none() {
            return;
        }
        if d < 2.7 && speed < 0.08 {
            self.kind = Some(MotionModel::ReactiveStop);
        } else if d < 2.4 && speed >= 0.3 {
            self.kind = Some(MotionModel::SocialForce);
        }
    }

    fn refit(&mut self, turn_rate: bool) {
        let n = self.history.len();
        if n < 2 {
            self.vel = Vec2::ZERO;
            self.omega = 0.0;
            self.vel_sd = 0.5;
            return;
        }
        let (vel, sd) = slope(self.history.iter().copied());
        self.vel = vel;
        self.vel_sd = if n >= 3 { sd.max(0.02) } else { 0.3 };
        self.omega = 0.0;
        if n >= 4 && turn_rate {
            let half = n / 2;
            let (v1, _) = slope(self.history.iter().take(half + 1).copied());
            let (v2, _) = slope(self.history.iter().skip(half).copied());
            let t1 = mid_time(self.history.iter().take(half + 1));
            let t2 = mid_time(self.history.iter().skip(half));
            if v1.length() > 0.2 && v2.length() > 0.2 && t2 > t1 {
                let turn =
                    nav_world::math::wrap_angle(libm::atan2(v2.y, v2.x) - libm::atan2(v1.y, v1.x));
                self.omega = (turn / (t2 - t1)).clamp(-1.0, 1.0);
                // The slope is the velocity at the window's mean time; a turning obstacle has
                // turned on since.
                let lag = self.last_seen - mid_time(self.history.iter());
                self.vel = nav_world::math::rotate(self.vel, self.omega * lag);
            }
        }
    }
}

fn mid_time<'a>(it: impl Iterator<Item = &'a (f64, Vec2)>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), (t, _)| (s + t, n + 1));
    s / n as f64
}

/// Least-squares slope of positions over time, and the standard error of the slope (the mean of
/// both components').
fn slope(points: impl Iterator<Item = (f64, Vec2)> + Clone) -> (Vec2, f64) {
    let n = points.clone().count() as f64;
    let (st, sp) = points
        .clone()
        .fold((0.0, Vec2::ZERO), |(st, sp), (t, p)| (st + t, sp + p));
    let (tm, pm) = (st / n, sp / n);
    let (mut stt, mut stp) = (0.0, Vec2::ZERO);
    for (t, p) in points.clone() {
        stt += (t - tm) * (t - tm);
        stp += (p - pm) * (t - tm);
    }
    if stt <= 0.0 {
        return (Vec2::ZERO, 0.5);
    }
    let v = stp / stt;
    if n <= 2.0 {
        return (v, 0.3);
    }
    let mut rss = 0.0;
    for (t, p) in points {
        let r = p - (pm + v * (t - tm));
        rss += r.length_squared();
    }
    let sigma2 = rss / (2.0 * (n - 2.0));
    (v, (sigma2 / stt).sqrt())
}

/// The tracks of one episode.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    cfg: TrackerConfig,
    tracks: Vec<Track>,
    next_id: u32,
    last_time: Option<f64>,
}

impl Tracker {
    pub fn new(cfg: TrackerConfig) -> Self {
        Self {
            cfg,
            ..Self::default()
        }
    }

    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    pub fn reset(&mut self) {
        self.tracks.clear();
        self.next_id = 0;
        self.last_time = None;
    }

    /// The live tracks.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Takes in the scan of time `t` (seconds) seen from `robot`. A scan of the same time as the
    /// last one is ignored.
    pub fn update(&mut self, t: f64, robot: Vec2, hits: &[Cell], map: &OccupancyGrid) {
        if self.last_time.is_some_and(|last| t <= last) {
            return;
        }
        self.last_time = Some(t);
        let (detections, members) = detect_with_hits(hits, map, robot, &self.cfg);
        let mut taken = vec![false; detections.len()];
        // Greedy association, closest pairs first. A short arc says little about where the
        // centre is, only that the rim passes through it: such a detection is measured by how
        // far its hits are from the predicted rim.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (ti, tr) in self.tracks.iter().enumerate() {
            let pred = tr.predict(t);
            let gate = self.cfg.gate_m + self.cfg.gate_speed * (t - tr.last_seen);
            for (di, d) in detections.iter().enumerate() {
                let dist = d.distance_to(pred);
                if dist <= gate {
                    pairs.push((dist, ti, di));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut updated = vec![false; self.tracks.len()];
        for (_, ti, di) in pairs {
            if updated[ti] || taken[di] {
                continue;
            }
            updated[ti] = true;
            taken[di] = true;
            let tr = &mut self.tracks[ti];
            let det = &detections[di];
            tr.pos = det.centre_near(tr.predict(t));
            tr.last_seen = t;
            let mut still = false;
            if self.cfg.still_m > 0.0 {
                let (t0, anchor) = tr.anchor;
                if rim_residual(&members[di], anchor, det.radius) <= self.cfg.still_m {
                    still = t - t0 >= self.cfg.still_s - 1e-9;
                } else {
                    tr.anchor = (t, tr.pos);
                }
            }
            if still {
                // Standing where it was: every position of the window is the anchor's.
                tr.pos = tr.anchor.1;
                for h in tr.history.iter_mut() {
                    h.1 = tr.pos;
                }
            }
            tr.history.push_back((t, tr.pos));
            while tr
                .history
                .front()
                .is_some_and(|(t0, _)| t - t0 > self.cfg.window_s + 1e-9)
                && tr.history.len() > 2
            {
                tr.history.pop_front();
            }
            tr.refit(self.cfg.turn_rate);
            tr.identify(robot);
        }
        let memory = self.cfg.memory_s;
        let free = RayFree::new(hits, map, robot, &self.cfg);
        let r_fit = detections.first().map_or(self.cfg.radius_m, |d| d.radius);
        let mut k = 0;
        self.tracks.retain(|tr| {
            let keep = updated[k]
                || (t - tr.last_seen <= memory + 1e-9 && !free.sees_through(tr.predict(t), r_fit));
            k += 1;
            keep
        });
        for (di, d) in detections.iter().enumerate() {
            if !taken[di] {
                let mut tr = Track {
                    id: self.next_id,
                    pos: d.centre,
                    vel: Vec2::ZERO,
                    omega: 0.0,
                    vel_sd: 0.5,
                    last_seen: t,
                    kind: None,
                    cruise: None,
                    anchor: (t, d.centre),
                    history: VecDeque::from([(t, d.centre)]),
                };
                tr.refit(self.cfg.turn_rate);
                self.next_id += 1;
                self.tracks.push(tr);
            }
        }
        if self.cfg.merge_m > 0.0 {
            self.drop_duplicates(t);
        }
        if self.cfg.fuse_m > 0.0 {
            self.fuse_twins(t);
        }
    }

    /// Folds every pair of tracks closer than `fuse_m` into one: the survivor is the one seen
    /// now (of two seen, the one with the longer history), and it keeps the longer history,
    /// shifted onto its own position so the velocity carries over the jump.
    fn fuse_twins(&mut self, t: f64) {
        let fuse = self.cfg.fuse_m;
        loop {
            let n = self.tracks.len();
            let mut best: Option<(f64, usize, usize)> = None;
            for a in 0..n {
                for b in a + 1..n {
                    let d = (self.tracks[a].predict(t) - self.tracks[b].predict(t)).length();
                    if d < fuse && best.is_none_or(|(bd, _, _)| d < bd) {
                        best = Some((d, a, b));
                    }
                }
            }
            let Some((_, a, b)) = best else { break };
            let rank = |tr: &Track| {
                (
                    tr.last_seen == t,
                    tr.history.len(),
                    std::cmp::Reverse(tr.id),
                )
            };
            let (keep, gone) = if rank(&self.tracks[a]) >= rank(&self.tracks[b]) {
                (a, b)
            } else {
                (b, a)
            };
            let other = self.tracks.remove(gone);
            let keep = if keep > gone { keep - 1 } else { keep };
            let tr = &mut self.tracks[keep];
            if other.history.len() > tr.history.len() {
                let shift = tr.predict(t) - other.predict(t);
                let first = tr.history.front().map_or(f64::INFINITY, |(t0, _)| *t0);
                let mut merged: VecDeque<(f64, Vec2)> = other
                    .history
                    .iter()
                    .filter(|(t0, _)| *t0 < first - 1e-9)
                    .map(|(t0, p)| (*t0, *p + shift))
                    .collect();
                merged.extend(tr.history.iter().copied());
                tr.history = merged;
                if tr.kind.is_none() {
                    tr.kind = other.kind;
                }
                if tr.cruise.is_none() {
                    tr.cruise = other.cruise;
                }
                tr.refit(self.cfg.turn_rate);
            }
        }
    }

    /// A track this scan did not see whose predicted centre is within `merge_m` of one it saw
    /// is taken for a stale twin of that obstacle (left behind when its detections moved out
    /// of the gate) and dropped.
    fn drop_duplicates(&mut self, t: f64) {
        let seen: Vec<Vec2> = self
            .tracks
            .iter()
            .filter(|tr| tr.last_seen == t)
            .map(|tr| tr.pos)
            .collect();
        let merge = self.cfg.merge_m;
        self.tracks.retain(|tr| {
            tr.last_seen == t || {
                let p = tr.predict(t);
                seen.iter().all(|s| (*s - p).length() >= merge)
            }
        });
    }
}

/// The free range along each lidar ray of one scan (any hit, static or not, ends a ray).
struct RayFree {
    robot: Vec2,
    step: f64,
    range: f64,
    /// Distance to the nearest hit per ray direction (`range` when none).
    reach: Vec<f64>,
}

impl RayFree {
    fn new(hits: &[Cell], map: &OccupancyGrid, robot: Vec2, cfg: &TrackerConfig) -> Self {
        // linspace(-pi, pi, n) repeats its first direction at the end: n - 1 directions.
        let dirs = cfg.lidar_rays.saturating_sub(1).max(1);
        let step = std::f64::consts::TAU / dirs as f64;
        let mut reach = vec![cfg.lidar_range_m; dirs];
        for c in hits {
            let d = map.geom.cell_center(*c) - robot;
            let k = ray_index(libm::atan2(d.y, d.x), step, dirs);
            reach[k] = reach[k].min(d.length());
        }
        Self {
            robot,
            step,
            range: cfg.lidar_range_m,
            reach,
        }
    }

    /// True when the rays towards the middle of a disk of radius `r` at `c` pass its near rim
    /// (at least two of them, none stopped short of it): the obstacle is not there.
    fn sees_through(&self, c: Vec2, r: f64) -> bool {
        let d = c - self.robot;
        let dist = d.length();
        if dist <= r || dist - r >= self.range - 0.3 {
            return false;
        }
        let half = 0.7 * libm::asin((r / dist).min(1.0));
        let bearing = libm::atan2(d.y, d.x);
        let n = self.reach.len();
        let span = (half / self.step).floor() as i64;
        let centre = ray_index(bearing, self.step, n) as i64;
        let mut through = 0;
        for o in -span..=span {
            let k = (centre + o).rem_euclid(n as i64) as usize;
            let reach = self.reach[k];
            if reach < dist - r - 0.3 {
                return false; // something nearer hides it
            }
            if reach > dist - 0.5 * r {
                through += 1;
            }
        }
        through >= 2
    }
}

fn ray_index(angle: f64, step: f64, dirs: usize) -> usize {
    let k = ((angle + std::f64::consts::PI) / step).round() as i64;
    k.rem_euclid(dirs as i64) as usize
}

/// Fewer hits than this make a short arc: the circle fit is left out (see [`Detection`]).
const ARC_HITS: usize = 4;

/// One obstacle seen in a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// The fitted centre (or, for a short arc, the point one radius behind the hits' mean).
    pub centre: Vec2,
    /// The hits' mean.
    pub mean: Vec2,
    /// Fit radius, metres.
    pub radius: f64,
    /// Too few hits to fit a circle.
    pub short_arc: bool,
}

impl Detection {
    /// How far the detection is from a track predicted at `pred`.
    fn distance_to(&self, pred: Vec2) -> f64 {
        if self.short_arc {
            ((pred - self.mean).length() - self.radius).abs()
        } else {
            (self.centre - pred).length()
        }
    }

    /// The centre, using the prediction `pred` to place a short arc's circle.
    fn centre_near(&self, pred: Vec2) -> Vec2 {
        let away = pred - self.mean;
        if self.short_arc && away.length() > 1e-9 {
            self.mean + away * (self.radius / away.length())
        } else {
            self.centre
        }
    }
}

/// Obstacles detected in one scan: clusters of hits on statically free cells, each fitted by a
/// circle of the known radius.
pub fn detect(
    hits: &[Cell],
    map: &OccupancyGrid,
    robot: Vec2,
    cfg: &TrackerConfig,
) -> Vec<Detection> {
    detect_with_hits(hits, map, robot, cfg).0
}

/// The mean distance of `pts` from the circle of radius `r` around `c`, metres.
fn rim_residual(pts: &[Vec2], c: Vec2, r: f64) -> f64 {
    pts.iter()
        .map(|p| ((*p - c).length() - r).abs())
        .sum::<f64>()
        / pts.len().max(1) as f64
}

/// [`detect`], with each detection's hit points.
fn detect_with_hits(
    hits: &[Cell],
    map: &OccupancyGrid,
    robot: Vec2,
    cfg: &TrackerConfig,
) -> (Vec<Detection>, Vec<Vec<Vec2>>) {
    let g = map.geom;
    let pts: Vec<Vec2> = hits
        .iter()
        .filter(|c| map.get(**c) == occ::FREE)
        .map(|c| g.cell_center(*c))
        .collect();
    let labels = clusters(&pts, cfg.cluster_m);
    let n = labels.iter().copied().max().map_or(0, |m| m + 1);
    // Hit cells lie inside the painted disk (radius r px, strictly), so their centres sit about
    // half a cell inside the true rim.
    let r_px = g.metres_to_pixels(cfg.radius_m) as f64;
    let r_fit = (r_px - 0.5).max(0.5) * g.res();
    let mut groups: Vec<Vec<Vec2>> = (0..n)
        .map(|k| {
            pts.iter()
                .zip(&labels)
                .filter(|(_, l)| **l == k)
                .map(|(p, _)| *p)
                .collect()
        })
        .collect();
    let fit = |members: &[Vec2]| {
        let mean = members.iter().fold(Vec2::ZERO, |a, p| a + *p) / members.len() as f64;
        Detection {
            centre: fit_circle(members, robot, r_fit),
            mean,
            radius: r_fit,
            short_arc: members.len() < ARC_HITS,
        }
    };
    let mut out: Vec<Detection> = groups.iter().map(|m| fit(m)).collect();
    if cfg.join_m > 0.0 {
        // Arcs of one obstacle split by an occluder or a grazing gap: joined closest first.
        loop {
            let mut best: Option<(f64, usize, usize)> = None;
            for a in 0..out.len() {
                for b in a + 1..out.len() {
                    let d = (out[a].centre - out[b].centre).length();
                    if d < cfg.join_m && best.is_none_or(|(bd, _, _)| d < bd) {
                        best = Some((d, a, b));
                    }
                }
            }
            let Some((_, a, b)) = best else { break };
            let moved = groups.remove(b);
            out.remove(b);
            groups[a].extend(moved);
            out[a] = fit(&groups[a]);
        }
    }
    (out, groups)
}

/// Single-linkage clusters (labels in order of first member), by union-find.
fn clusters(pts: &[Vec2], link_m: f64) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..pts.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let l2 = link_m * link_m;
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            if (pts[i] - pts[j]).length_squared() <= l2 {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    let mut label = vec![usize::MAX; pts.len()];
    let mut next = 0;
    let mut out = vec![0; pts.len()];
    for i in 0..pts.len() {
        let r = root(&mut parent, i);
        if label[r] == usize::MAX {
            label[r] = next;
            next += 1;
        }
        out[i] = label[r];
    }
    out
}

/// The centre of a circle of radius `r` through `pts` (seen from `robot`, so the centre is
/// beyond them): Gauss-Newton on the radial residuals from the point behind their mean.
fn fit_circle(pts: &[Vec2], robot: Vec2, r: f64) -> Vec2 {
    let n = pts.len() as f64;
    let mean = pts.iter().fold(Vec2::ZERO, |a, p| a + *p) / n;
    let away = mean - robot;
    let dir = if away.length() > 1e-9 {
        away / away.length()
    } else {
        Vec2::new(1.0, 0.0)
    };
    let mut c = mean + dir * r;
    if pts.len() < 3 {
        return c;
    }
    for _ in 0..8 {
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in pts {
            let d = c - *p;
            let len = d.length().max(1e-9);
            let j = d / len;
            let res = len - r;
            a11 += j.x * j.x;
            a12 += j.x * j.y;
            a22 += j.y * j.y;
            b1 += j.x * res;
            b2 += j.y * res;
        }
        let det = a11 * a22 - a12 * a12;
        if det.abs() < 1e-9 {
            break;
        }
        let step = Vec2::new((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
        // A short arc leaves the fit weakly constrained; keep it near the first guess.
        c -= step;
        if step.length() < 1e-6 {
            break;
        }
    }
    // The centre must stay behind the hits as seen from the robot.
    if (c - robot).length() < (mean - robot).length() {
        return mean + dir * r;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::GridGeometry;

    fn free_map() -> OccupancyGrid {
        OccupancyGrid::new_free(GridGeometry {
            width: 250,
            height: 250,
            resolution: 0.1,
            origin: Vec2::ZERO,
        })
    }

    /// The cells of a painted disk of radius 14 px around the cell of `c` that face `robot`
    /// (a crude scan: the disk's cells nearer the robot than the centre, on the rim).
    fn rim_hits(map: &OccupancyGrid, c: Vec2, robot: Vec2) -> Vec<Cell> {
        let g = map.geom;
        let cc = g.world_to_cell(c);
        let mut out = Vec::new();
        for di in -14i64..=14 {
            for dj in -14i64..=14 {
                let d2 = di * di + dj * dj;
                if (169..196).contains(&d2) {
                    let cell = Cell::new((cc.i as i64 + di) as usize, (cc.j as i64 + dj) as usize);
                    let p = g.cell_center(cell);
                    if (p - robot).length() < (c - robot).length() - 0.5 {
                        out.push(cell);
                    }
                }
            }
        }
        out
    }

    /// A tracker with `cfg` fed `n` scans 0.1 s apart of one painted obstacle, scan k taken
    /// from robot `at(k).0` with the obstacle at `at(k).1`.
    fn follow(cfg: TrackerConfig, n: usize, at: impl Fn(usize) -> (Vec2, Vec2)) -> Tracker {
        let map = free_map();
        let mut tracker = Tracker::new(cfg);
        for k in 0..n {
            let (robot, c) = at(k);
            tracker.update(k as f64 * 0.1, robot, &rim_hits(&map, c, robot), &map);
        }
        tracker
    }

    #[test]
    fn a_circle_is_found_within_a_cell_and_a_moving_one_gets_its_velocity() {
        let map = free_map();
        let robot = Vec2::new(5.0, 5.0);
        let cfg = TrackerConfig::default();
        let mut tracker = Tracker::new(cfg);
        let v = Vec2::new(0.5, -0.3);
        for k in 0..10 {
            let t = k as f64 * 0.1;
            let c = Vec2::new(12.03, 9.07) + v * t;
            let hits = rim_hits(&map, c, robot);
            let d = detect(&hits, &map, robot, &cfg);
            assert_eq!(d.len(), 1);
            assert!((d[0].centre - c).length() < 0.12, "{} vs {c}", d[0].centre);
            tracker.update(t, robot, &hits, &map);
        }
        assert_eq!(tracker.tracks().len(), 1);
        let tr = &tracker.tracks()[0];
        assert!((tr.vel - v).length() < 0.15, "{}", tr.vel);
    }

    #[test]
    fn tracks_are_forgotten_after_their_memory() {
        let map = free_map();
        let robot = Vec2::new(5.0, 5.0);
        let mut tracker = Tracker::new(TrackerConfig {
            memory_s: 0.5,
            ..TrackerConfig::default()
        });
        // Its near rim at the lidar's range: an empty scan neither confirms nor denies it.
        let hits = rim_hits(&map, Vec2::new(16.4, 5.0), robot);
        tracker.update(0.0, robot, &hits, &map);
        tracker.update(0.4, robot, &[], &map);
        assert_eq!(tracker.tracks().len(), 1);
        tracker.update(0.7, robot, &[], &map);
        assert!(tracker.tracks().is_empty());
    }

    #[test]
    fn a_track_the_rays_see_through_is_dropped_at_once() {
        let mut map = free_map();
        let robot = Vec2::new(5.0, 5.0);
        let mut tracker = Tracker::new(TrackerConfig {
            memory_s: 5.0,
            ..TrackerConfig::default()
        });
        let c = Vec2::new(12.0, 5.0);
        tracker.update(0.0, robot, &rim_hits(&map, c, robot), &map);
        // A wall of the static map 2 m in front of it hides it: kept.
        let wall: Vec<Cell> = (40..=60).map(|j| Cell::new(70, j)).collect();
        for c in &wall {
            map.set(*c, occ::OCCUPIED);
        }
        tracker.update(0.1, robot, &wall, &map);
        assert_eq!(tracker.tracks().len(), 1);
        // Nothing in the way and nothing hit: the rays pass where it should be.
        tracker.update(0.2, robot, &[], &map);
        assert!(tracker.tracks().is_empty());
    }

    #[test]
    fn two_obstacles_make_two_tracks() {
        let map = free_map();
        let robot = Vec2::new(5.0, 5.0);
        let mut hits = rim_hits(&map, Vec2::new(12.0, 5.0), robot);
        hits.extend(rim_hits(&map, Vec2::new(5.0, 12.0), robot));
        let d = detect(&hits, &map, robot, &TrackerConfig::default());
        assert_eq!(d.len(), 2);
    }

    #[test]
    fn join_fits_two_arcs_of_one_obstacle_as_one() {
        let map = free_map();
        let robot = Vec2::new(5.0, 5.0);
        let c = Vec2::new(12.0, 5.0);
        // An occluder hides the middle of the rim: two arcs 0.8 m apart.
        let hits: Vec<Cell> = rim_hits(&map, c, robot)
            .into_iter()
            .filter(|h| (map.geom.cell_center(*h).y - c.y).abs() > 0.4)
            .collect();
        let apart = detect(&hits, &map, robot, &TrackerConfig::default());
        assert_eq!(apart.len(), 2);
        let cfg = TrackerConfig {
            join_m: 1.5,
            ..TrackerConfig::default()
        };
        let joined = detect(&hits, &map, robot, &cfg);
        assert_eq!(joined.len(), 1);
        assert!(
            (joined[0].centre - c).length() < 0.15,
            "{}",
            joined[0].centre
        );
    }

    #[test]
    fn fuse_keeps_one_track_and_its_velocity_through_a_jump() {
        let v = Vec2::new(0.0, 0.5);
        let run = |fuse_m: f64| {
            let cfg = TrackerConfig {
                fuse_m,
                ..TrackerConfig::default()
            };
            // From 1 s on the detections sit 1 m nearer (out of the 0.8 m gate), as when a
            // short arc's guessed centre gives way to a full circle's; the nearer rim hides the
            // old place, so the old track is kept.
            let tracker = follow(cfg, 14, |k| {
                let jump = if k >= 10 { -1.0 } else { 0.0 };
                let c = Vec2::new(12.0 + jump, 4.0) + v * (k as f64 * 0.1);
                (Vec2::new(5.0, 5.0), c)
            });
            tracker.tracks().to_vec()
        };
        assert_eq!(
            run(0.0).len(),
            2,
            "the stale track stays beside the new one"
        );
        let fused = run(1.5);
        assert_eq!(fused.len(), 1);
        assert!((fused[0].vel - v).length() < 0.15, "{}", fused[0].vel);
        assert!((fused[0].pos - (Vec2::new(11.0, 4.0) + v * 1.3)).length() < 0.15);
    }

    #[test]
    fn still_holds_a_standing_obstacle_seen_from_a_moving_robot() {
        let c = Vec2::new(12.03, 9.07);
        let track_of = |still_m: f64, v: Vec2| {
            let cfg = TrackerConfig {
                still_m,
                ..TrackerConfig::default()
            };
            // The robot drives past, so the seen arc and its fit change.
            let tracker = follow(cfg, 12, |k| {
                let robot = Vec2::new(4.0 + 0.4 * k as f64, 5.0);
                (robot, c + v * (k as f64 * 0.1))
            });
            assert_eq!(tracker.tracks().len(), 1);
            tracker.tracks()[0].clone()
        };
        let standing = track_of(0.05, Vec2::ZERO);
        assert!(standing.vel.length() < 1e-9, "{}", standing.vel);
        assert!((standing.pos - c).length() < 0.12, "{}", standing.pos);
        // A moving one is not held: its hits leave the anchor's circle.
        let v = Vec2::new(0.5, -0.3);
        let moving = track_of(0.05, v);
        assert!((moving.vel - v).length() < 0.15, "{}", moving.vel);
    }

    #[test]
    fn turn_off_moves_a_turning_obstacle_straight() {
        let omega_of = |turn_rate: bool| {
            let cfg = TrackerConfig {
                turn_rate,
                ..TrackerConfig::default()
            };
            // 0.8 m/s on a circle of radius 1.6 m: 0.5 rad/s.
            let tracker = follow(cfg, 10, |k| {
                let a = 0.05 * k as f64;
                let c = Vec2::new(12.0, 9.0) + Vec2::new(libm::sin(a), 1.0 - libm::cos(a)) * 1.6;
                (Vec2::new(5.0, 5.0), c)
            });
            tracker.tracks()[0].omega
        };
        assert!(omega_of(true) > 0.1, "{}", omega_of(true));
        assert_eq!(omega_of(false), 0.0);
    }
}
