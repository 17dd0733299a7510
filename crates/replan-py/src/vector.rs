//! N environments stepped together on a rayon pool, with Gymnasium 1.x's next-step autoreset:
//! an environment whose episode ended at step t is reset at step t + 1 (its action ignored,
//! reward 0, neither flag set) and plays the next episode of its seed sequence.

use rayon::prelude::*;
use replan_eval::EpisodeRecord;
use replan_pomdp::OBS_DIM;

use crate::env::GymEnv;
use crate::error::{ArgError, Result};
use crate::spec::ResolvedEnv;

/// What happened to one environment in a vector step, besides the transition itself.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The environment was reset and plays episode `seed`.
    Reset { env: usize, seed: u64 },
    /// The environment's episode ended.
    End {
        env: usize,
        record: EpisodeRecord,
        original_truncated: bool,
    },
}

/// The output buffers of one vector step, one entry (`OBS_DIM` floats for `obs`) per env.
pub struct StepBuffers<'a> {
    pub obs: &'a mut [f32],
    pub rewards: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
}

/// Most environments one [`VecCore`] holds: each keeps its own costmaps and planners (about
/// 2 MB after a reset on 16 pillars, measured), so a typo of `10**6` would allocate until the
/// OS kills the interpreter; 1024 (about 2 GB) is the DQN trainer's own cap
/// (`replan_dqn::MAX_ENVS`). docs/limits.md.
pub const MAX_ENVS: usize = 1024;

/// Most worker threads of a vector env or an evaluation: the CLI's cap (`replan_run::MAX_THREADS`,
/// the `threads` setting), which the bindings do not depend on. docs/limits.md.
pub const MAX_THREADS: usize = 1024;

/// Checks a `threads` argument against [`MAX_THREADS`] (0 is refused too).
///
/// # Errors
/// [`ArgError`] on `threads`.
pub fn check_threads(threads: Option<usize>) -> Result<(), ArgError> {
    match threads {
        Some(0) => Err(ArgError::new("threads", "expected at least 1")),
        Some(n) if n > MAX_THREADS => Err(ArgError::new(
            "threads",
            format!("{n}: expected at most {MAX_THREADS}"),
        )),
        _ => Ok(()),
    }
}

/// The vectorised environment's state.
pub struct VecCore {
    envs: Vec<GymEnv>,
    autoreset: Vec<bool>,
    pool: rayon::ThreadPool,
}

impl VecCore {
    /// `num_envs` environments of one spec (sharing its static map) on `threads` workers
    /// (default: one per env, at most the available cores).
    ///
    /// # Errors
    /// [`ArgError`] for `num_envs` of 0 or above [`MAX_ENVS`], `threads` of 0 or above
    /// [`MAX_THREADS`].
    pub fn new(spec: &ResolvedEnv, num_envs: usize, threads: Option<usize>) -> Result<Self> {
        if num_envs == 0 {
            return Err(ArgError::new("num_envs", "expected at least 1").into());
        }
        if num_envs > MAX_ENVS {
            return Err(ArgError::new(
                "num_envs",
                format!("{num_envs}: expected at most {MAX_ENVS}"),
            )
            .into());
        }
        check_threads(threads)?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = threads.unwrap_or_else(|| num_envs.min(cores));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|k| format!("replan-env-{k}"))
            .build()
            .map_err(|e| ArgError::new("threads", e))?;
        let envs = (0..num_envs)
            .map(|_| GymEnv::new(spec, false))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            autoreset: vec![false; num_envs],
            envs,
            pool,
        })
    }

    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Resets every environment; `seeds[i]` as in [`GymEnv::reset`]. Returns the episode seeds.
    ///
    /// # Errors
    /// [`ArgError`] for a wrong number of seeds; the first environment error.
    pub fn reset(&mut self, seeds: &[Option<u64>], obs: &mut [f32]) -> Result<Vec<u64>> {
        self.check_len("seed", seeds.len())?;
        if obs.len() != seeds.len() * OBS_DIM {
            return Err(ArgError::new("obs", "expected 62 floats per env").into());
        }
        let envs = &mut self.envs;
        let out: Vec<Result<u64>> = self.pool.install(|| {
            envs.par_iter_mut()
                .zip(obs.par_chunks_mut(OBS_DIM))
                .zip(seeds.par_iter())
                .map(|((env, o), seed)| {
                    o.copy_from_slice(&env.reset(*seed)?);
                    Ok(env.episode_seed())
                })
                .collect()
        });
        self.autoreset.fill(false);
        out.into_iter().collect()
    }

    /// One step of every environment (autoresetting those that ended at the last step).
    ///
    /// # Errors
    /// [`ArgError`] for a wrong number of actions or an action other than 0 or 1 (nothing is
    /// stepped then); [`crate::Error::Usage`] before the first reset; the first environment
    /// error of an autoreset.
    pub fn step(&mut self, actions: &[i64], buf: StepBuffers<'_>) -> Result<Vec<Event>> {
        self.check_len("actions", actions.len())?;
        if let Some(a) = actions.iter().find(|a| !matches!(a, 0 | 1)) {
            return Err(ArgError::new(
                "actions",
                format!("expected 0 (keep) or 1 (replan), got {a}"),
            )
            .into());
        }
        let n = self.envs.len();
        if buf.obs.len() != n * OBS_DIM
            || buf.rewards.len() != n
            || buf.terminated.len() != n
            || buf.truncated.len() != n
        {
            return Err(
                ArgError::new("buffers", "expected one entry per env (62 floats of obs)").into(),
            );
        }
        let envs = &mut self.envs;
        let autoreset = &mut self.autoreset;
        let out: Vec<Result<Option<Event>>> = self.pool.install(|| {
            envs.par_iter_mut()
                .zip(autoreset.par_iter_mut())
                .zip(buf.obs.par_chunks_mut(OBS_DIM))
                .zip(buf.rewards.par_iter_mut())
                .zip(buf.terminated.par_iter_mut())
                .zip(buf.truncated.par_iter_mut())
                .zip(actions.par_iter())
                .enumerate()
                .map(|(k, ((((((env, reset), o), r), term), trunc), &a))| {
                    if *reset {
                        *reset = false;
                        o.copy_from_slice(&env.reset(None)?);
                        (*r, *term, *trunc) = (0.0, false, false);
                        return Ok(Some(Event::Reset {
                            env: k,
                            seed: env.episode_seed(),
                        }));
                    }
                    let s = env.step(a)?;
                    o.copy_from_slice(&s.obs);
                    (*r, *term, *trunc) = (s.reward, s.terminated, s.truncated);
                    if !s.done() {
                        return Ok(None);
                    }
                    *reset = true;
                    Ok(env.record().map(|record| Event::End {
                        env: k,
                        record,
                        original_truncated: s.original_truncated,
                    }))
                })
                .collect()
        });
        out.into_iter().filter_map(Result::transpose).collect()
    }

    fn check_len(&self, arg: &'static str, n: usize) -> Result<()> {
        if n != self.envs.len() {
            return Err(ArgError::new(
                arg,
                format!("expected {} values (one per env), got {n}", self.envs.len()),
            )
            .into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::EnvArgs;

    struct Bufs {
        obs: Vec<f32>,
        rewards: Vec<f64>,
        terminated: Vec<bool>,
        truncated: Vec<bool>,
    }

    impl Bufs {
        fn new(n: usize) -> Self {
            Self {
                obs: vec![0.0; n * OBS_DIM],
                rewards: vec![0.0; n],
                terminated: vec![false; n],
                truncated: vec![false; n],
            }
        }
        fn view(&mut self) -> StepBuffers<'_> {
            StepBuffers {
                obs: &mut self.obs,
                rewards: &mut self.rewards,
                terminated: &mut self.terminated,
                truncated: &mut self.truncated,
            }
        }
    }

    /// Three envs on two threads equal three single envs stepped alike, autoresets included.
    #[test]
    fn vector_equals_single_envs_through_an_autoreset() {
        let spec = EnvArgs::default().resolve().unwrap();
        let n = 3;
        let mut v = VecCore::new(&spec, n, Some(2)).unwrap();
        let mut singles: Vec<GymEnv> = (0..n).map(|_| GymEnv::new(&spec, false).unwrap()).collect();
        let mut b = Bufs::new(n);
        let seeds: Vec<Option<u64>> = (0..n as u64).map(|i| Some(10 + i)).collect();
        v.reset(&seeds, &mut b.obs).unwrap();
        let mut pending = vec![false; n];
        for (i, e) in singles.iter_mut().enumerate() {
            assert_eq!(
                &b.obs[i * OBS_DIM..(i + 1) * OBS_DIM],
                &e.reset(seeds[i]).unwrap()
            );
        }
        let (mut ends, mut resets) = (0, 0);
        for t in 0..700 {
            // replan everywhere every 7th step so episodes end at different times
            let actions: Vec<i64> = (0..n).map(|i| ((t + i) % 7 == 0) as i64).collect();
            let events = v.step(&actions, b.view()).unwrap();
            for (i, e) in singles.iter_mut().enumerate() {
                let o = &b.obs[i * OBS_DIM..(i + 1) * OBS_DIM];
                if pending[i] {
                    pending[i] = false;
                    assert_eq!(o, &e.reset(None).unwrap());
                    assert!(events.contains(&Event::Reset {
                        env: i,
                        seed: e.episode_seed()
                    }));
                    resets += 1;
                    continue;
                }
                let s = e.step(actions[i]).unwrap();
                assert_eq!(o, &s.obs);
                assert_eq!(
                    (b.rewards[i], b.terminated[i], b.truncated[i]),
                    (s.reward, s.terminated, s.truncated)
                );
                if s.done() {
                    pending[i] = true;
                    ends += 1;
                    let rec = e.record().unwrap();
                    assert!(events.iter().any(
                        |ev| matches!(ev, Event::End { env, record, .. } if *env == i && *record == rec)
                    ));
                }
            }
        }
        assert!(ends >= 3 && resets >= 2, "{ends} ends, {resets} resets");
    }

    #[test]
    fn bad_vector_arguments_are_named() {
        let spec = EnvArgs::default().resolve().unwrap();
        assert!(
            matches!(VecCore::new(&spec, 0, None), Err(crate::Error::Arg(a)) if a.arg == "num_envs")
        );
        // Refused before anything is allocated or spawned.
        let e = VecCore::new(&spec, MAX_ENVS + 1, None).err().unwrap();
        assert!(
            e.to_string()
                .starts_with("num_envs: 1025: expected at most 1024"),
            "{e}"
        );
        let e = VecCore::new(&spec, 2, Some(MAX_THREADS + 1)).err().unwrap();
        assert!(
            e.to_string()
                .starts_with("threads: 1025: expected at most 1024"),
            "{e}"
        );
        assert!(
            matches!(VecCore::new(&spec, 2, Some(0)), Err(crate::Error::Arg(a)) if a.arg == "threads")
        );
        let mut v = VecCore::new(&spec, 2, None).unwrap();
        let mut b = Bufs::new(2);
        assert!(
            matches!(v.reset(&[Some(1)], &mut b.obs), Err(crate::Error::Arg(a)) if a.arg == "seed")
        );
        v.reset(&[Some(1), Some(2)], &mut b.obs).unwrap();
        assert!(
            matches!(v.step(&[0, 3], b.view()), Err(crate::Error::Arg(a)) if a.arg == "actions")
        );
        assert!(matches!(v.step(&[0], b.view()), Err(crate::Error::Arg(a)) if a.arg == "actions"));
    }
}
