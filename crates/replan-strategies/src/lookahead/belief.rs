//! The predicted worlds of the ladder's rungs (docs/metrics.md §6): which obstacles the lidar
//! sees (rung 2, from the true state), and the obstacles a tracker's estimates become under a
//! stated motion model (rung 3), optionally sampled from the estimates' uncertainty.

use nav_agents::{MotionModel, Obstacle};
use nav_world::rng::{SimRng, normal, uniform01};
use nav_world::{Cell, GridGeometry, OccupancyGrid, Vec2, occ};

use super::spec::TrackModel;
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
