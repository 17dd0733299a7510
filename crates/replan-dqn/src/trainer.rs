//! The DQN trainer (docs/original-behaviour.md §10.1): n_envs environments stepped in parallel on a
//! given rayon pool,
//! epsilon-greedy acting with the host `QMlp`, replay, training on the schedule, hard target
//! copies, progress.csv, checkpoints, stop-and-resume.
//!
//! Determinism: every random draw happens on the calling thread in env order (exploration,
//! replay sampling), each env owns its state and RNG and is reset with
//! `mix(run_seed, [TRAIN_EPISODE, env_index, episode_count])`, and per-env results are
//! collected in env order, so the weights are identical for any pool size.
//! candle runs its kernels on the global rayon pool; the binary sets `RAYON_NUM_THREADS=1`
//! before any thread starts (candle is faster single-threaded for these small matrices), and
//! passes a separately sized pool for the environments.
//!
//! Resume point: a vector-step boundary (after that step's training), written when the stop
//! flag is seen and, with `RunControl::checkpoint_every`, periodically. Environments cannot be
//! serialised, so the checkpoint stores each env's episode seed and the actions of its
//! in-progress episode; resuming resets each env with that seed and replays the actions, then
//! checks that the observation equals the saved one bit for bit. A resumed run is therefore
//! bit-identical to an uninterrupted one if (and only if) each `Env` is a deterministic
//! function of `reset(seed)` and the actions since; otherwise resuming fails with
//! `NonDeterministicEnv` instead of silently diverging.
//!
//! The RL controls: the observation history (`history`) lives in each slot's `HistoryEnv`, so
//! replaying the episode's actions rebuilds it; the open n-step windows (`n_step`: the last
//! n - 1 vector steps, which may reach into an episode that has ended) cannot be replayed and
//! are saved in the checkpoint as they are (`ResumeState::n_step_pending`).

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nav_world::rng::{SimRng, below, mix, stream, stream_rng, uniform01};
use rayon::prelude::*;
use replan_pomdp::Env;

use crate::adam::Adam;
use crate::checkpoint::{
    self, CheckpointMeta, Counters, EnvResume, EpisodeStat, FORMAT, META_FILE, MODEL_FILE,
    OPTIMIZER_FILE, REPLAY_FILE, ResumeState, RunMeta,
};
use crate::config::{DqnConfig, ReplayKind};
use crate::error::DqnError;
use crate::history::HistoryEnv;
use crate::init::pytorch_default_init;
use crate::learner::{Learner, LossConfig, PriorityError};
use crate::mlp_infer::QMlp;
use crate::progress::{ProgressInfo, ProgressWriter};
use crate::replay::{
    NStepWindow, PerConfig, PerReplay, Replay, UniformReplay, VecTransition, codec,
};
use crate::schedule::Schedule;

/// Seed of episode `episode` (0-based count) of env `env_index`.
pub fn episode_seed(run_seed: u64, env_index: usize, episode: u64) -> u64 {
    mix(
        run_seed,
        &[stream::TRAIN_EPISODE, env_index as u64, episode],
    )
}

/// How `run` ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunStatus {
    /// total_timesteps reached (final checkpoint written if an output dir is set).
    Finished,
    /// The stop flag was set; a resumable checkpoint was written if an output dir is set.
    Stopped,
}

/// Run-time controls of `run`.
#[derive(Default)]
pub struct RunControl<'a> {
    /// Set (e.g. by Ctrl-C) to stop at the next vector-step boundary.
    pub stop: Option<Arc<AtomicBool>>,
    /// Called after every vector step (for a progress bar).
    pub on_step: Option<&'a mut dyn FnMut(&ProgressInfo)>,
    /// With an output dir: also write a resumable checkpoint at the first vector-step boundary
    /// at or past every multiple of this many transitions (None or 0: only on stop).
    pub checkpoint_every: Option<u64>,
}

struct Slot<E> {
    /// The env with the configured observation history (`DqnConfig::history`; k = 0 passes
    /// observations through unchanged).
    env: HistoryEnv<E>,
    index: usize,
    episode: u64,
    seed: u64,
    actions: Vec<u32>,
    ep_reward: f64,
    ep_len: u64,
    obs: Vec<f32>,
}

struct StepOut {
    next_obs: Vec<f32>,
    reward: f32,
    done: bool,
    timeout: bool,
    finished: Option<EpisodeStat>,
}

impl<E: Env> Slot<E> {
    fn step(&mut self, action: u32, run_seed: u64, obs_dim: usize) -> Result<StepOut, DqnError> {
        let st = self.env.step(action as usize);
        if st.obs.len() != obs_dim {
            return Err(DqnError::ObsDim {
                env: self.index,
                found: st.obs.len(),
                expected: obs_dim,
            });
        }
        self.actions.push(action);
        self.ep_reward += st.reward;
        self.ep_len += 1;
        let done = st.done();
        let mut finished = None;
        if done {
            finished = Some(EpisodeStat {
                reward: self.ep_reward,
                length: self.ep_len,
                success: self.env.last_success(),
            });
            self.episode += 1;
            self.seed = episode_seed(run_seed, self.index, self.episode);
            self.obs = self.env.reset(self.seed);
            if self.obs.len() != obs_dim {
                return Err(DqnError::ObsDim {
                    env: self.index,
                    found: self.obs.len(),
                    expected: obs_dim,
                });
            }
            self.actions.clear();
            self.ep_reward = 0.0;
            self.ep_len = 0;
        } else {
            self.obs.clone_from(&st.obs);
        }
        Ok(StepOut {
            next_obs: st.obs,
            reward: st.reward as f32,
            done,
            timeout: st.truncated,
            finished,
        })
    }
}

/// A DQN training run.
pub struct Trainer<E: Env> {
    cfg: DqnConfig,
    schedule: Schedule,
    meta: RunMeta,
    slots: Vec<Slot<E>>,
    obs_dim: usize,
    num_actions: usize,
    learner: Learner,
    replay: Replay,
    /// The open n-step windows (`DqnConfig::n_step > 1`).
    n_step: Option<NStepWindow>,
    explore_rng: SimRng,
    replay_rng: SimRng,
    counters: Counters,
    epsilon: f64,
    last_loss: Option<f64>,
    ep_buffer: VecDeque<EpisodeStat>,
    next_log_at: u64,
    out_dir: Option<PathBuf>,
    progress: Option<ProgressWriter>,
    session_start: (Instant, u64),
    /// num_timesteps of the resumable checkpoint on disk, if any (its state is this one's).
    saved_at: Option<u64>,
}

impl<E: Env> Trainer<E> {
    /// A fresh run: builds `cfg.n_envs` envs with `factory(index)` and resets them (in parallel
    /// on `pool`). With `out_dir`, progress.csv and checkpoints are written there.
    pub fn new<F>(
        cfg: DqnConfig,
        factory: F,
        pool: &rayon::ThreadPool,
        meta: RunMeta,
        out_dir: Option<&Path>,
    ) -> Result<Self, DqnError>
    where
        F: Fn(usize) -> E + Sync,
    {
        cfg.validate()?;
        let seed = cfg.seed;
        let mut slots: Vec<Slot<E>> = (0..cfg.n_envs)
            .map(|i| Slot {
                env: HistoryEnv::new(factory(i), cfg.history),
                index: i,
                episode: 0,
                seed: episode_seed(seed, i, 0),
                actions: Vec::new(),
                ep_reward: 0.0,
                ep_len: 0,
                obs: Vec::new(),
            })
            .collect();
        pool.install(|| {
            slots
                .par_iter_mut()
                .for_each(|s| s.obs = s.env.reset(s.seed))
        });
        let (obs_dim, num_actions) = (slots[0].env.obs_dim(), slots[0].env.num_actions());
        for s in &slots {
            if s.obs.len() != obs_dim {
                return Err(DqnError::ObsDim {
                    env: s.index,
                    found: s.obs.len(),
                    expected: obs_dim,
                });
            }
        }
        if cfg.replay == ReplayKind::PerQ && num_actions != 2 {
            return Err(DqnError::Config {
                field: "replay",
                detail: format!("per-q needs exactly 2 actions, the env has {num_actions}"),
            });
        }
        let mut dims = vec![obs_dim];
        dims.extend(&cfg.net_arch);
        dims.push(num_actions);
        let online = pytorch_default_init(&dims, seed);
        let adam = Adam::new(
            cfg.learning_rate,
            cfg.adam_beta1,
            cfg.adam_beta2,
            cfg.adam_eps,
            &Learner::param_sizes(&online),
        );
        let learner = Learner::with_kind(online.clone(), online, adam, cfg.learner)?;
        let mut replay = new_replay(&cfg, obs_dim);
        let n_step = (cfg.n_step > 1).then(|| {
            replay.enable_discounts(cfg.gamma.powi(cfg.n_step as i32) as f32);
            NStepWindow::new(cfg.n_step, cfg.gamma, cfg.n_envs, obs_dim)
        });
        let schedule = Schedule::new(&cfg);
        let epsilon = schedule.epsilon(0);
        let progress = match out_dir {
            Some(d) => {
                std::fs::create_dir_all(d).map_err(|e| DqnError::io(d, e))?;
                Some(ProgressWriter::create(&d.join("progress.csv"))?)
            }
            None => None,
        };
        Ok(Trainer {
            next_log_at: cfg.log_interval,
            schedule,
            meta,
            slots,
            obs_dim,
            num_actions,
            learner,
            replay,
            n_step,
            explore_rng: stream_rng(seed, stream::EXPLORATION),
            replay_rng: stream_rng(seed, stream::REPLAY),
            counters: Counters::default(),
            epsilon,
            last_loss: None,
            ep_buffer: VecDeque::new(),
            out_dir: out_dir.map(Path::to_path_buf),
            progress,
            session_start: (Instant::now(), 0),
            saved_at: None,
            cfg,
        })
    }

    /// Continues the run saved in `dir` (a resumable checkpoint); progress.csv is appended to.
    pub fn resume<F>(dir: &Path, factory: F, pool: &rayon::ThreadPool) -> Result<Self, DqnError>
    where
        F: Fn(usize) -> E + Sync,
    {
        let meta_path = dir.join(META_FILE);
        let meta = checkpoint::read_meta(&meta_path)?;
        let bad = |detail: &str| DqnError::Checkpoint {
            path: meta_path.clone(),
            detail: detail.to_string(),
        };
        let rs = meta
            .resume
            .clone()
            .ok_or_else(|| bad("not resumable (no optimizer/replay state was saved)"))?;
        let cfg = meta.config.clone();
        cfg.validate()?;
        if rs.envs.len() != cfg.n_envs {
            return Err(bad("env count does not match the config"));
        }
        let state = checkpoint::state_dir(dir, &rs)?;
        let (online, target) = checkpoint::read_model(&state.join(MODEL_FILE))?;
        let target = target.ok_or_else(|| bad("model.safetensors has no target network"))?;
        let mut adam = Adam::new(
            cfg.learning_rate,
            cfg.adam_beta1,
            cfg.adam_beta2,
            cfg.adam_eps,
            &Learner::param_sizes(&online),
        );
        adam = checkpoint::read_optimizer(&state.join(OPTIMIZER_FILE), &online, adam)?;
        adam.t = rs.adam_t;
        let replay_path = state.join(REPLAY_FILE);
        let replay = codec::decode(&checkpoint::read_file(&replay_path)?).map_err(|detail| {
            DqnError::Checkpoint {
                path: replay_path.clone(),
                detail,
            }
        })?;
        let seed = cfg.seed;
        let mut slots: Vec<Slot<E>> = rs
            .envs
            .iter()
            .enumerate()
            .map(|(i, r)| Slot {
                env: HistoryEnv::new(factory(i), cfg.history),
                index: i,
                episode: r.episode,
                seed: r.seed,
                actions: r.actions.clone(),
                ep_reward: r.ep_reward,
                ep_len: r.ep_len,
                obs: Vec::new(),
            })
            .collect();
        // restart every in-progress episode from its seed and replay its actions
        pool.install(|| {
            slots.par_iter_mut().for_each(|s| {
                s.obs = s.env.reset(s.seed);
                for &a in &s.actions {
                    s.obs = s.env.step(a as usize).obs;
                }
            })
        });
        for (s, r) in slots.iter().zip(&rs.envs) {
            let same = s.obs.len() == r.obs.len()
                && s.obs
                    .iter()
                    .zip(&r.obs)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            if !same {
                return Err(DqnError::NonDeterministicEnv { env: s.index });
            }
        }
        let n_step = if cfg.n_step > 1 {
            let w = NStepWindow::with_pending(
                cfg.n_step,
                cfg.gamma,
                cfg.n_envs,
                meta.obs_dim,
                rs.n_step_pending.clone(),
            )
            .map_err(|d| bad(&d))?;
            Some(w)
        } else if rs.n_step_pending.is_empty() {
            None
        } else {
            return Err(bad("pending n-step transitions in a 1-step run"));
        };
        let parse = |s: &str| s.parse::<u128>().map_err(|_| bad("bad RNG word position"));
        let mut explore_rng = stream_rng(seed, stream::EXPLORATION);
        explore_rng.set_word_pos(parse(&rs.exploration_word_pos)?);
        let mut replay_rng = stream_rng(seed, stream::REPLAY);
        replay_rng.set_word_pos(parse(&rs.replay_word_pos)?);
        let progress = Some(ProgressWriter::resume(
            &dir.join("progress.csv"),
            meta.counters.num_timesteps,
        )?);
        Ok(Trainer {
            schedule: Schedule::new(&cfg),
            meta: meta.meta,
            slots,
            obs_dim: meta.obs_dim,
            num_actions: meta.num_actions,
            learner: Learner::with_kind(online, target, adam, cfg.learner)?,
            replay,
            n_step,
            explore_rng,
            replay_rng,
            counters: meta.counters,
            epsilon: rs.epsilon,
            last_loss: rs.last_loss,
            ep_buffer: rs.ep_buffer,
            next_log_at: rs.next_log_at,
            out_dir: Some(dir.to_path_buf()),
            progress,
            session_start: (Instant::now(), meta.counters.num_timesteps),
            saved_at: Some(meta.counters.num_timesteps),
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DqnConfig {
        &self.cfg
    }

    /// Counters so far.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Current exploration rate.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The online network (host copy; what a policy would use).
    pub fn online(&self) -> &QMlp {
        &self.learner.online_host
    }

    /// The target network (host copy).
    pub fn target(&self) -> &QMlp {
        &self.learner.target_host
    }

    /// The replay buffer.
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The bytes model.safetensors would have now (for determinism checks).
    pub fn model_bytes(&self) -> Result<Vec<u8>, DqnError> {
        checkpoint::model_bytes(&self.learner.online_host, &self.learner.target_host)
    }

    fn progress_info(&self) -> ProgressInfo {
        let n = self.ep_buffer.len();
        let mean = |f: &dyn Fn(&EpisodeStat) -> f64| {
            (n > 0).then(|| self.ep_buffer.iter().map(f).sum::<f64>() / n as f64)
        };
        let secs = self.session_start.0.elapsed().as_secs_f64();
        ProgressInfo {
            total_timesteps: self.counters.num_timesteps,
            target_timesteps: self.cfg.total_timesteps,
            episodes: self.counters.episodes,
            fps: if secs > 0.0 {
                (self.counters.num_timesteps - self.session_start.1) as f64 / secs
            } else {
                0.0
            },
            ep_rew_mean: mean(&|e| e.reward),
            ep_len_mean: mean(&|e| e.length as f64),
            success_rate: mean(&|e| f64::from(u8::from(e.success))),
            exploration_rate: self.epsilon,
            loss: self.last_loss,
            n_updates: self.counters.n_updates,
        }
    }

    fn choose_actions(&mut self) -> Vec<u32> {
        let n = self.slots.len();
        let a = self.num_actions as u64;
        let random = self.schedule.warmup(self.counters.num_timesteps)
            || uniform01(&mut self.explore_rng) < self.epsilon;
        if random {
            (0..n)
                .map(|_| below(&mut self.explore_rng, a) as u32)
                .collect()
        } else {
            let m = &self.learner.online_host;
            self.slots.iter().map(|s| m.act(&s.obs) as u32).collect()
        }
    }

    /// One vector step, its target copy and its training. Returns true when the run is finished.
    fn vector_step(&mut self, pool: &rayon::ThreadPool) -> Result<bool, DqnError> {
        let actions = self.choose_actions();
        let obs: Vec<f32> = self
            .slots
            .iter()
            .flat_map(|s| s.obs.iter().copied())
            .collect();
        let (seed, d) = (self.cfg.seed, self.obs_dim);
        let outs: Vec<Result<StepOut, DqnError>> = pool.install(|| {
            self.slots
                .par_iter_mut()
                .zip(actions.par_iter())
                .map(|(s, &a)| s.step(a, seed, d))
                .collect()
        });
        let outs: Vec<StepOut> = outs.into_iter().collect::<Result<_, _>>()?;
        let next_obs: Vec<f32> = outs
            .iter()
            .flat_map(|o| o.next_obs.iter().copied())
            .collect();
        let rewards: Vec<f32> = outs.iter().map(|o| o.reward).collect();
        let dones: Vec<bool> = outs.iter().map(|o| o.done).collect();
        let timeouts: Vec<bool> = outs.iter().map(|o| o.timeout).collect();
        let step = VecTransition {
            obs: &obs,
            next_obs: &next_obs,
            actions: &actions,
            rewards: &rewards,
            dones: &dones,
            timeouts: &timeouts,
            discounts: None,
        };
        match &mut self.n_step {
            None => self.replay.add(&step),
            Some(w) => {
                if let Some(closed) = w.push(&step) {
                    self.replay.add(&closed.as_transition());
                }
            }
        }
        for o in &outs {
            if let Some(e) = o.finished {
                self.counters.episodes += 1;
                self.ep_buffer.push_back(e);
                while self.ep_buffer.len() > self.cfg.stats_window.max(1) {
                    self.ep_buffer.pop_front();
                }
            }
        }
        self.counters.num_timesteps += self.slots.len() as u64;
        self.counters.vector_steps += 1;
        self.epsilon = self.schedule.epsilon(self.counters.num_timesteps);
        let ev = self
            .schedule
            .after_vector_step(self.counters.vector_steps, self.counters.num_timesteps);
        if ev.target_copy {
            self.learner.copy_target()?;
        }
        if ev.gradient_steps > 0 {
            self.train(ev.gradient_steps)?;
        }
        Ok(self
            .schedule
            .finished(self.counters.vector_steps, self.counters.num_timesteps))
    }

    fn train(&mut self, steps: u64) -> Result<(), DqnError> {
        let loss = LossConfig {
            gamma: self.cfg.gamma,
            max_grad_norm: self.cfg.max_grad_norm,
            is_weights: self.cfg.is_weights,
            double_q: self.cfg.double_q,
        };
        let prio = match self.cfg.replay {
            ReplayKind::PerQ => Some(PriorityError::QDiff),
            ReplayKind::PerTd => Some(PriorityError::Td),
            ReplayKind::Uniform => None,
        };
        let mut sum = 0.0;
        for _ in 0..steps {
            let Some(batch) = self
                .replay
                .sample(self.cfg.batch_size, &mut self.replay_rng)
            else {
                return Ok(());
            };
            let r = self.learner.step(&batch, loss, prio)?;
            if let Replay::Per(p) = &mut self.replay {
                // the priorities come from the pre-step online Q values (the original updates
                // them before the gradient step; nothing in between reads the tree)
                p.update_priorities(&batch.tree_idx, &r.priority_errors);
            }
            sum += f64::from(r.loss);
            self.counters.n_updates += 1;
        }
        self.last_loss = Some(sum / steps as f64);
        Ok(())
    }

    /// Runs until total_timesteps or until the stop flag is seen.
    pub fn run(
        &mut self,
        pool: &rayon::ThreadPool,
        mut ctl: RunControl<'_>,
    ) -> Result<RunStatus, DqnError> {
        self.session_start = (Instant::now(), self.counters.num_timesteps);
        let every = ctl.checkpoint_every.filter(|&n| n > 0);
        let next_after = |t: u64, n: u64| (t / n).saturating_add(1).saturating_mul(n);
        let mut next_checkpoint = every.map(|n| next_after(self.counters.num_timesteps, n));
        if self
            .schedule
            .finished(self.counters.vector_steps, self.counters.num_timesteps)
        {
            return Ok(RunStatus::Finished);
        }
        loop {
            let finished = self.vector_step(pool)?;
            let info = self.progress_info();
            if self.counters.num_timesteps >= self.next_log_at {
                if let Some(p) = &mut self.progress {
                    p.write(&info)?;
                }
                // one row even if a vector step crosses several multiples of log_interval
                while self.next_log_at <= self.counters.num_timesteps {
                    self.next_log_at += self.cfg.log_interval;
                }
            }
            if let Some(cb) = ctl.on_step.as_mut() {
                cb(&info);
            }
            if finished {
                if let Some(dir) = self.out_dir.clone() {
                    self.save_checkpoint(&dir, false)?;
                }
                return Ok(RunStatus::Finished);
            }
            if ctl.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst)) {
                if let Some(dir) = self.out_dir.clone() {
                    self.save_checkpoint(&dir, true)?;
                }
                return Ok(RunStatus::Stopped);
            }
            if let (Some(n), Some(at)) = (every, next_checkpoint)
                && self.counters.num_timesteps >= at
            {
                if let Some(dir) = self.out_dir.clone() {
                    self.save_checkpoint(&dir, true)?;
                }
                next_checkpoint = Some(next_after(self.counters.num_timesteps, n));
            }
        }
    }

    /// Writes a checkpoint into `dir`: model + metadata, and with `resumable` also a state
    /// folder with the weights, Adam moments and replay contents, and the resume state (see
    /// `checkpoint` for why a kill cannot leave a mixed checkpoint). A non-resumable
    /// (final) checkpoint removes the state folders.
    pub fn save_checkpoint(&mut self, dir: &Path, resumable: bool) -> Result<(), DqnError> {
        let ts = self.counters.num_timesteps;
        if resumable && self.saved_at == Some(ts) && self.out_dir.as_deref() == Some(dir) {
            return Ok(()); // this very state is on disk already
        }
        let state_name = resumable.then(|| format!("{}{ts}", checkpoint::STATE_DIR_PREFIX));
        if let Some(name) = &state_name {
            let state = dir.join(name);
            checkpoint::write_model(
                &state.join(MODEL_FILE),
                &self.learner.online_host,
                &self.learner.target_host,
            )?;
            checkpoint::write_optimizer(
                &state.join(OPTIMIZER_FILE),
                &self.learner.online_host,
                &self.learner.adam,
            )?;
            checkpoint::write_atomic(&state.join(REPLAY_FILE), &codec::encode(&self.replay))?;
        }
        checkpoint::write_model(
            &dir.join(MODEL_FILE),
            &self.learner.online_host,
            &self.learner.target_host,
        )?;
        let resume = state_name.as_ref().map(|name| ResumeState {
            dir: Some(name.clone()),
            epsilon: self.epsilon,
            adam_t: self.learner.adam.t,
            exploration_word_pos: self.explore_rng.get_word_pos().to_string(),
            replay_word_pos: self.replay_rng.get_word_pos().to_string(),
            next_log_at: self.next_log_at,
            last_loss: self.last_loss,
            ep_buffer: self.ep_buffer.clone(),
            envs: self
                .slots
                .iter()
                .map(|s| EnvResume {
                    episode: s.episode,
                    seed: s.seed,
                    actions: s.actions.clone(),
                    ep_reward: s.ep_reward,
                    ep_len: s.ep_len,
                    obs: s.obs.clone(),
                })
                .collect(),
            n_step_pending: self
                .n_step
                .as_ref()
                .map(|w| w.pending().clone())
                .unwrap_or_default(),
        });
        let meta = CheckpointMeta {
            format: FORMAT.to_string(),
            config: self.cfg.clone(),
            meta: self.meta.clone(),
            seed: self.cfg.seed,
            obs_dim: self.obs_dim,
            num_actions: self.num_actions,
            counters: self.counters,
            beta: self.replay.beta(),
            finished: self
                .schedule
                .finished(self.counters.vector_steps, self.counters.num_timesteps),
            resume,
        };
        checkpoint::write_meta(&dir.join(META_FILE), &meta)?;
        checkpoint::remove_stale_states(dir, state_name.as_deref())?;
        if self.out_dir.as_deref() == Some(dir) {
            self.saved_at = resumable.then_some(ts);
        }
        Ok(())
    }
}

fn new_replay(cfg: &DqnConfig, obs_dim: usize) -> Replay {
    let slots = cfg.replay_slots();
    match cfg.replay {
        ReplayKind::Uniform => Replay::Uniform(UniformReplay::new(slots, cfg.n_envs, obs_dim)),
        ReplayKind::PerQ | ReplayKind::PerTd => Replay::Per(PerReplay::new(
            slots,
            cfg.n_envs,
            obs_dim,
            PerConfig {
                alpha: cfg.per_alpha,
                beta0: cfg.per_beta0,
                beta_increment: cfg.per_beta_increment,
                eps: cfg.per_eps,
                off_by_one: cfg.per_off_by_one,
            },
        )),
    }
}

/// Builds the env pool from `cfg.threads` (0 = available parallelism).
pub fn build_pool(threads: usize) -> Result<rayon::ThreadPool, DqnError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if threads > 0 {
        b = b.num_threads(threads);
    }
    b.build().map_err(|e| DqnError::Config {
        field: "threads",
        detail: e.to_string(),
    })
}
