//! One environment with Gymnasium 1.x semantics on top of [`ReplanEnv`]: explicit seeds,
//! `terminated` vs `truncated`, a refusal to step a finished episode, the end-of-episode record
//! and the episode figure.

use std::sync::Arc;

use nav_world::StaticLayer;
use replan_eval::EpisodeRecord;
use replan_figures::{EpisodeFigure, FigureConfig, episode_rgb};
use replan_pomdp::{Action, OBS_DIM, ReplanEnv};

use crate::error::{ArgError, Error, Result};
use crate::seeds::EpisodeSeeds;
use crate::spec::ResolvedEnv;

/// An RGB8 image, rows from the top, and its (width, height).
pub type RgbImage = (Vec<u8>, (u32, u32));

/// One transition as Gymnasium 1.x reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GymStep {
    pub obs: [f32; OBS_DIM],
    pub reward: f64,
    /// The goal or a collision ended the episode.
    pub terminated: bool,
    /// The control-step limit ended it (and nothing else did): Gymnasium's meaning.
    pub truncated: bool,
    /// The original's `TimeLimit.truncated`: the limit was reached, even on a goal or collision
    /// step (docs/python.md, "Truncation").
    pub original_truncated: bool,
}

impl GymStep {
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A [`ReplanEnv`] with its episode-seed sequence and the labels of its records.
pub struct GymEnv {
    env: ReplanEnv,
    seeds: EpisodeSeeds,
    layer: Arc<StaticLayer>,
    map_label: String,
    rng: replan_pomdp::RngSource,
    started: bool,
}

impl GymEnv {
    /// Builds the environment; `trace` records every control step for [`GymEnv::figure_rgb`].
    ///
    /// # Errors
    /// When the scenario does not fit the map.
    pub fn new(spec: &ResolvedEnv, trace: bool) -> Result<Self> {
        let mut env = ReplanEnv::new(spec.config.clone(), &spec.scenario, spec.layer.clone())
            .map_err(|e| ArgError::new("scenario", e))?;
        env.enable_trace(trace);
        Ok(Self {
            env,
            seeds: EpisodeSeeds::for_source(spec.config.rng),
            rng: spec.config.rng,
            layer: spec.layer.clone(),
            map_label: spec.map_label.clone(),
            started: false,
        })
    }

    /// Starts an episode: `seed` plays that episode, `None` the next one of the sequence.
    ///
    /// # Errors
    /// [`ArgError`] for `None` before any seed was given or a seed outside the random
    /// source's range; the environment's error when the seed has no feasible scenario.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<[f32; OBS_DIM]> {
        if let Some(s) = seed {
            crate::spec::check_seed(self.rng, "seed", s)?;
        }
        let s = self.seeds.next(seed).ok_or_else(|| {
            ArgError::new(
                "seed",
                "the first reset needs a seed (a non-negative integer)",
            )
        })?;
        let obs = self.env.try_reset(s)?;
        self.started = true;
        Ok(obs)
    }

    /// One POMDP step: action 0 keeps the path, 1 replans.
    ///
    /// # Errors
    /// [`ArgError`] for another action; [`Error::Usage`] when no episode is running.
    pub fn step(&mut self, action: i64) -> Result<GymStep> {
        let action = match action {
            0 => Action::Keep,
            1 => Action::Replan,
            a => {
                return Err(ArgError::new(
                    "action",
                    format!("expected 0 (keep) or 1 (replan), got {a}"),
                )
                .into());
            }
        };
        if !self.started || self.env.is_done() {
            return Err(Error::Usage(
                "step() needs a running episode: call reset() first (the last episode ended)",
            ));
        }
        let o = self.env.step_action(action);
        Ok(GymStep {
            obs: o.obs,
            reward: o.reward,
            terminated: o.terminated,
            truncated: o.truncated && !o.terminated,
            original_truncated: o.truncated,
        })
    }

    /// Whether a seed was ever given (a first reset needs one).
    pub fn is_seeded(&self) -> bool {
        self.seeds.is_seeded()
    }

    /// A bound on every observation value, metres: each one is a difference of two points on
    /// the map (goal, scan hits, past positions, path points minus the robot's position), so
    /// twice the map's diagonal leaves room for a robot that strays over the border.
    pub fn obs_bound_m(&self) -> f32 {
        obs_bound_m(&self.layer)
    }

    /// The episode seed being played.
    pub fn episode_seed(&self) -> u64 {
        self.env.info().seed
    }

    pub fn control_steps(&self) -> u32 {
        self.env.info().control_steps
    }

    pub fn is_done(&self) -> bool {
        !self.started || self.env.is_done()
    }

    /// The finished episode's record (outcome, SGT, SPL, NR ...), scored like `replan eval`;
    /// `None` while it runs.
    pub fn record(&self) -> Option<EpisodeRecord> {
        if !self.started {
            return None;
        }
        episode_record(&self.env, &self.map_label, "")
    }

    /// The episode so far drawn like `replan render` (PNG pixels): RGB8 rows from the top and
    /// (width, height). `None` without tracing or before the first reset.
    ///
    /// # Errors
    /// When drawing fails.
    pub fn figure_rgb(&self, opts: &FigureConfig) -> Result<Option<RgbImage>> {
        let Some(trace) = self.env.trace().filter(|_| self.started) else {
            return Ok(None);
        };
        let fig = EpisodeFigure {
            trace,
            layer: &self.layer,
            caption: "",
        };
        Ok(Some(episode_rgb(&fig, opts)?))
    }

    pub fn inner(&self) -> &ReplanEnv {
        &self.env
    }
}

/// Keep-only episodes of `seeds` stepped by a Rust loop over [`GymEnv`]: the reference of
/// `bench/step_bench.py` (the same episodes a Python loop steps through the module). Returns
/// the control steps and the wall time, seconds.
///
/// # Errors
/// As [`GymEnv::reset`].
pub fn keep_only_loop(spec: &ResolvedEnv, seeds: &[u64]) -> Result<(u64, f64)> {
    let mut env = GymEnv::new(spec, false)?;
    let t0 = std::time::Instant::now();
    let mut steps = 0;
    for &s in seeds {
        env.reset(Some(s))?;
        while !env.step(0)?.done() {}
        steps += u64::from(env.control_steps());
    }
    Ok((steps, t0.elapsed().as_secs_f64()))
}

/// See [`GymEnv::obs_bound_m`].
pub fn obs_bound_m(layer: &StaticLayer) -> f32 {
    let e = layer.grid.geom.extent_m();
    (2.0 * e.x.hypot(e.y)).ceil() as f32
}

/// The record of a finished episode, as the evaluation runner builds it.
pub fn episode_record(env: &ReplanEnv, map_label: &str, strategy: &str) -> Option<EpisodeRecord> {
    env.info().end?;
    Some(replan_eval::episode_record(env, map_label, strategy))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::EnvArgs;

    fn env() -> GymEnv {
        GymEnv::new(&EnvArgs::default().resolve().unwrap(), false).unwrap()
    }

    #[test]
    fn keep_only_episode_ends_once_with_a_record() {
        let mut e = env();
        assert!(matches!(e.step(0), Err(Error::Usage(_))));
        assert!(e.reset(None).is_err());
        e.reset(Some(3)).unwrap();
        assert!(e.record().is_none());
        let mut last = None;
        while !e.is_done() {
            last = Some(e.step(0).unwrap());
        }
        let last = last.unwrap();
        assert!(last.done());
        assert!(!(last.terminated && last.truncated));
        let rec = e.record().unwrap();
        assert_eq!(rec.seed, 3);
        assert_eq!(rec.nr, 0);
        assert_eq!(last.truncated, rec.outcome == replan_eval::Outcome::Timeout);
        assert!(matches!(e.step(0), Err(Error::Usage(_))));
        assert!(matches!(e.step(2), Err(Error::Arg(a)) if a.arg == "action"));
    }

    #[test]
    fn same_seed_same_episode() {
        let (mut a, mut b) = (env(), env());
        assert_eq!(a.reset(Some(5)).unwrap(), b.reset(Some(5)).unwrap());
        for k in 0..30 {
            let act = (k % 3 == 0) as i64;
            assert_eq!(a.step(act).unwrap(), b.step(act).unwrap());
        }
        // the sequence after a seed is reproducible too
        a.reset(None).unwrap();
        b.reset(None).unwrap();
        assert_eq!(a.episode_seed(), b.episode_seed());
        assert_ne!(a.episode_seed(), 5);
    }
}
