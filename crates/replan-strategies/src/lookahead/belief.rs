//! The predicted worlds of the ladder's rungs (docs/metrics.md §6): which obstacles the lidar
//! sees (rung 2, from the true state), and the obstacles a tracker's estimates become under a
//! stated motion model (rung 3), optionally sampled from the estimates' uncertainty.

use nav_agents::{MotionModel, Obstacle};
use nav_world::rng::{SimRng, normal, uniform01};
use nav_world::{Cell, GridGeometry, OccupancyGrid, Vec2, occ};

use super::spec::{Given, TrackModel};
use super::tracker::Track;

/// Which of `obstacles` the scan `hits` touches: a hit on a statically free cell inside the
/// obstacle's painted disk (radius `radius_px`, strictly, around its clipped centre cell).
pub fn seen_by_scan(
    obstacles: &[Obstacle],
    hits: &[Cell],
    map: &OccupancyGrid,
    radius_px: usize,
) -> Vec<bool> {
    let g: GridGeometry = map.geom;
    let r2 = (radius_px * radius_px) as i64;
    let free: Vec<Cell> = hits
        .iter()
        .copied()
        .filter(|c| map.get(*c) == occ::FREE)
        .collect();
    obstacles
        .iter()
        .map(|o| {
            let c = g.world_to_cell(o.pos);
            free.iter().any(|h| {
                let (di, dj) = (h.i as i64 - c.i as i64, h.j as i64 - c.j as i64);
                di * di + dj * dj < r2
            })
        })
        .collect()
}

/// The time each true obstacle was last seen (rung 2's memory).
#[derive(Debug, Clone, Default)]
pub struct Sightings {
    last_seen: Vec<Option<f64>>,
}

impl Sightings {
    pub fn reset(&mut self) {
        self.last_seen.clear();
    }

    /// Marks the obstacles `seen` at time `t`.
    pub fn update(&mut self, t: f64, seen: &[bool]) {
        self.last_seen.resize(seen.len(), None);
        for (last, s) in self.last_seen.iter_mut().zip(seen) {
            if *s {
                *last = Some(t);
            }
        }
    }

    /// The obstacles seen within `memory_s` of `t`, with their (true) current state.
    pub fn remembered(&self, t: f64, memory_s: f64, obstacles: &[Obstacle]) -> Vec<Obstacle> {
        obstacles
            .iter()
            .zip(&self.last_seen)
            .filter(|(_, last)| last.is_some_and(|l| t - l <= memory_s + 1e-9))
            .map(|(o, _)| *o)
            .collect()
    }
}

/// A track's estimate as an obstacle at time `t` moving by `model`; `vel` and `omega` may be a
/// sample of the estimate.
fn obstacle_of(
    pos: Vec2,
    vel: Vec2,
    omega: f64,
    model: TrackModel,
    radius: f64,
    static_speed: f64,
) -> Obstacle {
    let speed = vel.length();
    if speed < static_speed {
        return Obstacle::new(pos, 0.0, Vec2::ZERO, 0.0, radius, MotionModel::PointMass);
    }
    let heading = libm::atan2(vel.y, vel.x);
    let forward = Vec2::new(speed, 0.0);
    match model {
        TrackModel::Cv => Obstacle::new(pos, heading, forward, 0.0, radius, MotionModel::PointMass),
        TrackModel::Ctrv => {
            Obstacle::new(pos, heading, forward, omega, radius, MotionModel::PointMass)
        }
        TrackModel::ReactiveStop => Obstacle::new(
            pos,
            heading,
            forward,
            omega,
            radius,
            MotionModel::ReactiveStop,
        ),
        // Resolved per sampled world (`sampled_world`); unresolved it is the likelier reading of
        // a moving obstacle that does not react, a constant turn.
        TrackModel::Mixed => {
            Obstacle::new(pos, heading, forward, omega, radius, MotionModel::PointMass)
        }
        // Auto is resolved per track (`track_obstacle`); unidentified it is social-force.
        TrackModel::SocialForce | TrackModel::Auto => Obstacle {
            pos,
            yaw: heading,
            target_vel: forward,
            vel,
            omega,
            radius,
            model: MotionModel::SocialForce,
        },
    }
}

/// A true obstacle moved by `model` from its true current state (position, world velocity,
/// turn rate): the visible rung with a stated model in place of the true one.
pub fn restated(o: &Obstacle, model: TrackModel, static_speed: f64) -> Obstacle {
    let vel = match o.model {
        MotionModel::SocialForce => o.vel,
        MotionModel::PointMass | MotionModel::ReactiveStop => {
            nav_world::math::rotate(o.target_vel, o.yaw)
        }
    };
    obstacle_of(o.pos, vel, o.omega, model, o.radius, static_speed)
}

/// A track as an obstacle; `model = auto` takes the model the track revealed (a frozen
/// reactive-stop obstacle keeps its cruise velocity, to resume when the robot leaves).
fn track_obstacle(
    tr: &Track,
    pos: Vec2,
    vel: Vec2,
    omega: f64,
    model: TrackModel,
    radius: f64,
    static_speed: f64,
) -> Obstacle {
    if model != TrackModel::Auto {
        return obstacle_of(pos, vel, omega, model, radius, static_speed);
    }
    match (tr.kind, tr.cruise) {
        (Some(MotionModel::ReactiveStop), Some((v, w))) => {
            let heading = libm::atan2(v.y, v.x);
            Obstacle::new(
                pos,
                heading,
                Vec2::new(v.length(), 0.0),
                w,
                radius,
                MotionModel::ReactiveStop,
            )
        }
        _ => obstacle_of(
            pos,
            vel,
            omega,
            TrackModel::SocialForce,
            radius,
            static_speed,
        ),
    }
}

/// The believed obstacles at time `t`: each track extrapolated from its last sighting.
pub fn tracked_world(
    tracks: &[Track],
    t: f64,
    model: TrackModel,
    radius: f64,
    static_speed: f64,
) -> Vec<Obstacle> {
    tracks
        .iter()
        .map(|tr| {
            track_obstacle(
                tr,
                tr.predict(t),
                tr.vel,
                tr.omega,
                model,
                radius,
                static_speed,
            )
        })
        .collect()
}

/// Spread of a sampled position, metres (a painted disk is centred on a 0.1 m cell).
const POS_SD_M: f64 = 0.05;
/// Spread of a sampled turn rate, rad/s (the scenarios' rates are uniform in [-1, 1]).
const OMEGA_SD: f64 = 0.3;

/// One sampled world: with `perturb`, every track's position, velocity and turn rate drawn
/// around its estimate; with `model = mixed`, each track's model drawn from the two moving ones.
pub fn sampled_world(
    tracks: &[Track],
    t: f64,
    model: TrackModel,
    radius: f64,
    static_speed: f64,
    perturb: bool,
    rng: &mut SimRng,
) -> Vec<Obstacle> {
    tracks
        .iter()
        .map(|tr| {
            let p = tr.predict(t);
            let (pos, vel, omega) = if perturb {
                (
                    Vec2::new(normal(rng, p.x, POS_SD_M), normal(rng, p.y, POS_SD_M)),
                    Vec2::new(
                        normal(rng, tr.vel.x, tr.vel_sd),
                        normal(rng, tr.vel.y, tr.vel_sd),
                    ),
                    normal(rng, tr.omega, OMEGA_SD).clamp(-1.0, 1.0),
                )
            } else {
                (p, tr.vel, tr.omega)
            };
            let m = match model {
                TrackModel::Mixed if uniform01(rng) < 0.5 => TrackModel::SocialForce,
                TrackModel::Mixed => TrackModel::ReactiveStop,
                m => m,
            };
            track_obstacle(tr, pos, vel, omega, m, radius, static_speed)
        })
        .collect()
}

/// How far a track's predicted centre may be from the painted centre of the true obstacle it is
/// taken for (one obstacle radius).
const MATCH_M: f64 = 1.5;

/// Which true obstacle each track is (`None`: a ghost, or one the tracker misplaced by more than
/// an obstacle radius): pairs taken greedily, the closest first, each obstacle at most once.
/// Distances run to the obstacle's painted centre (its clipped cell), as the tracker sees it.
pub fn match_truth(
    tracks: &[Track],
    t: f64,
    truth: &[Obstacle],
    geom: GridGeometry,
) -> Vec<Option<usize>> {
    let centres: Vec<Vec2> = truth
        .iter()
        .map(|o| geom.cell_center(geom.world_to_cell(o.pos)))
        .collect();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, tr) in tracks.iter().enumerate() {
        let p = tr.predict(t);
        for (j, c) in centres.iter().enumerate() {
            let d = (p - *c).length();
            if d <= MATCH_M {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut of_track = vec![None; tracks.len()];
    let mut taken = vec![false; truth.len()];
    for (_, i, j) in pairs {
        if of_track[i].is_none() && !taken[j] {
            of_track[i] = Some(j);
            taken[j] = true;
        }
    }
    of_track
}

/// The diagnostic `given=` rung: `world` (one obstacle per track, from the estimates) with each
/// matched track's obstacle lent what `given` names of its true obstacle. Reads the hidden
/// state: a measuring device for the ladder, not a rung a robot could run.
pub fn lend_truth(
    world: &mut Vec<Obstacle>,
    tracks: &[Track],
    t: f64,
    truth: &[Obstacle],
    geom: GridGeometry,
    given: Given,
    static_speed: f64,
) {
    let matches = match_truth(tracks, t, truth, geom);
    if given == Given::Real {
        // The matched tracks with their own estimates: a perfect ghost filter.
        let mut m = matches.iter();
        world.retain(|_| m.next().is_some_and(Option::is_some));
        return;
    }
    if given == Given::Exact {
        // The matched tracks' true obstacles only: no ghost, no misplaced track.
        *world = matches.iter().flatten().map(|&j| truth[j]).collect();
        return;
    }
    for ((o, tr), m) in world.iter_mut().zip(tracks).zip(matches) {
        let Some(j) = m else { continue };
        let true_o = truth[j];
        *o = match given {
            Given::State | Given::Exact | Given::Real => true_o,
            Given::Motion => Obstacle {
                pos: o.pos,
                ..true_o
            },
            Given::Kind | Given::Velocity => {
                let kind = match true_o.model {
                    MotionModel::SocialForce => TrackModel::SocialForce,
                    MotionModel::ReactiveStop => TrackModel::ReactiveStop,
                    // The scenarios' point-mass obstacles stand still.
                    MotionModel::PointMass => {
                        *o = Obstacle::new(
                            o.pos,
                            0.0,
                            Vec2::ZERO,
                            0.0,
                            o.radius,
                            MotionModel::PointMass,
                        );
                        continue;
                    }
                };
                let standing = tr.vel.length() < static_speed;
                // What a perfect velocity estimate would measure now: a social-force obstacle's
                // current (perhaps pushed) velocity, a moving reactive-stop one's cruise.
                let (vel, omega) = match (given, true_o.model) {
                    (Given::Velocity, MotionModel::SocialForce) => (true_o.vel, true_o.omega),
                    (Given::Velocity, _) if !standing => (
                        nav_world::math::rotate(true_o.target_vel, true_o.yaw),
                        true_o.omega,
                    ),
                    _ => (tr.vel, tr.omega),
                };
                match (kind, tr.cruise) {
                    // A frozen reactive-stop obstacle resumes its last moving velocity.
                    (TrackModel::ReactiveStop, Some((v, w))) if standing => Obstacle::new(
                        o.pos,
                        libm::atan2(v.y, v.x),
                        Vec2::new(v.length(), 0.0),
                        w,
                        o.radius,
                        MotionModel::ReactiveStop,
                    ),
                    _ => obstacle_of(o.pos, vel, omega, kind, o.radius, static_speed),
                }
            }
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom() -> GridGeometry {
        nav_world::pillar_map(16).unwrap().geom
    }

    #[test]
    fn tracks_borrow_what_given_names_from_the_obstacle_they_match() {
        let truth = [
            Obstacle {
                pos: Vec2::new(5.3, 5.0),
                yaw: 1.0,
                target_vel: Vec2::new(0.7, 0.0),
                vel: Vec2::new(0.2, 0.6),
                omega: -0.4,
                radius: 1.5,
                model: MotionModel::SocialForce,
            },
            Obstacle::new(
                Vec2::new(12.0, 3.0),
                0.5,
                Vec2::new(0.5, 0.0),
                0.2,
                1.5,
                MotionModel::ReactiveStop,
            ),
        ];
        // The first track is the social-force obstacle; the second a ghost far from both.
        let tracks = [
            Track::at(0, Vec2::new(5.0, 5.0), Vec2::new(0.5, 0.0)),
            Track::at(1, Vec2::new(20.0, 20.0), Vec2::new(0.0, 0.5)),
        ];
        assert_eq!(
            match_truth(&tracks, 0.0, &truth, geom()),
            vec![Some(0), None]
        );
        let own = tracked_world(&tracks, 0.0, TrackModel::Ctrv, 1.5, 0.1);
        let lent = |given| {
            let mut w = own.clone();
            lend_truth(&mut w, &tracks, 0.0, &truth, geom(), given, 0.1);
            w
        };
        let state = lent(Given::State);
        assert_eq!(state[0], truth[0]);
        assert_eq!(state[1], own[1], "a ghost keeps its estimate");
        assert_eq!(lent(Given::Exact), vec![truth[0]], "exact drops the ghost");
        assert_eq!(
            lent(Given::Real),
            vec![own[0]],
            "real drops the ghost, keeps the estimate"
        );
        let motion = lent(Given::Motion);
        assert_eq!(
            motion[0],
            Obstacle {
                pos: own[0].pos,
                ..truth[0]
            }
        );
        let kind = lent(Given::Kind);
        assert_eq!(kind[0].model, MotionModel::SocialForce);
        assert_eq!((kind[0].pos, kind[0].vel), (own[0].pos, tracks[0].vel));
        assert_eq!(kind[1], own[1]);
        // Velocity: the true current velocity and turn rate, the target along that velocity.
        let velocity = lent(Given::Velocity);
        assert_eq!(velocity[0].model, MotionModel::SocialForce);
        assert_eq!(velocity[0].pos, own[0].pos);
        assert_eq!(
            (velocity[0].vel, velocity[0].omega),
            (truth[0].vel, truth[0].omega)
        );
        assert!((velocity[0].target_vel.x - truth[0].vel.length()).abs() < 1e-12);
    }

    #[test]
    fn one_obstacle_is_matched_to_one_track_the_closest() {
        let truth = [Obstacle::new(
            Vec2::new(8.0, 8.0),
            0.0,
            Vec2::ZERO,
            0.0,
            1.5,
            MotionModel::PointMass,
        )];
        let tracks = [
            Track::at(0, Vec2::new(8.9, 8.0), Vec2::ZERO),
            Track::at(1, Vec2::new(8.2, 8.1), Vec2::ZERO),
        ];
        assert_eq!(
            match_truth(&tracks, 0.0, &truth, geom()),
            vec![None, Some(0)]
        );
    }
}
