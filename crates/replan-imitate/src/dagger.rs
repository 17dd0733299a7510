//! DAgger (Ross, Gordon and Bagnell 2011) with a beta mixture, and its cost-sensitive variant
//! (AggreVaTe's reduction for two actions): iteration 0 plays the teacher's own episodes; each
//! later iteration plays the mixture of the teacher and the last student, the teacher labels
//! every visited decision, and the student is refitted (warm-started) on all data so far.
//!
//! The run folder (docs/imitation.md): `imitate.json` (the state; written last, so it is the
//! commit point of an iteration), `dataset.safetensors`, `iterations.csv` (the curves),
//! `iterations/NN/student.safetensors` (raw weights, for resuming) and `model.safetensors`
//! (the student as a DQN model; `iterations/NN/model.safetensors` for each iteration's). A
//! stopped or killed run resumes at the first iteration its state does not record, and ends
//! with the same bytes as an uninterrupted one: every draw comes from named streams of the seed.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nav_world::rng::{mix, rng_from_u64, uniform01};
use rayon::prelude::*;
use replan_dqn::{DqnPolicy, QMlp, load_qmlp, write_model};
use replan_eval::{Cell, Outcome, PolicyFactory};
use replan_pomdp::{OBS_DIM, ReplanEnv, ReplanPolicy};
use serde::{Deserialize, Serialize};

use crate::config::{ImitateConfig, Loss};
use crate::data::Rows;
use crate::error::ImitateError;
use crate::rollout::{Played, play};
use crate::select::{best_iteration, selection_sr};
use crate::student::{Batch, Standardise, Student};

/// Random streams of a run (beside [`crate::rollout::MIXTURE_STREAM`]).
pub mod streams {
    pub const EPISODE_SEED: u64 = 14;
    pub const SPLIT: u64 = 15;
    pub const SHUFFLE: u64 = 16;
    pub const WEIGHT_INIT: u64 = 17;
}

/// The state file's format tag.
pub const FORMAT: &str = "replan-imitate/1";
pub const STATE_FILE: &str = "imitate.json";
pub const DATASET_FILE: &str = "dataset.safetensors";
pub const CURVES_FILE: &str = "iterations.csv";

/// One iteration's numbers (a row of `iterations.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRow {
    pub iteration: u32,
    /// The teacher's share of the decisions driven.
    pub beta: f64,
    pub episodes: u32,
    /// Episode seeds with no feasible scenario (not played).
    pub skipped: u32,
    pub decisions: u64,
    /// Rows of the aggregated data after this iteration.
    pub rows: u64,
    /// The teacher's replan share on this iteration's decisions.
    pub teacher_replan_share: f64,
    /// SR and CR (%) of the episodes this iteration's mixture drove.
    pub drive_sr: f64,
    pub drive_cr: f64,
    /// The share of decisions where the driving student agreed with the teacher (none when
    /// the teacher drove alone).
    pub agreement: Option<f64>,
    /// The kept epoch's weighted loss and accuracy on the fitted rows (during that epoch).
    pub train_loss: f64,
    pub train_acc: f64,
    /// The epoch kept (0-based): the one of least held-out loss, else the last.
    pub best_epoch: u32,
    /// Accuracy (and regret-weighted accuracy) on the held-out episodes' rows (none without
    /// held-out rows, or without branch values).
    pub val_acc: Option<f64>,
    pub val_weighted_acc: Option<f64>,
    /// Wall time of the iteration, seconds (not part of the results' identity).
    pub wall_s: f64,
}

/// `imitate.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    pub format: String,
    pub config: ImitateConfig,
    /// The teacher's canonical name.
    pub teacher: String,
    /// What the episodes were played on (map, planners), as the caller names it.
    pub env: String,
    pub iterations_done: u32,
    pub finished: bool,
    /// The input standardisation fitted on iteration 0's rows.
    pub mean: Vec<f32>,
    pub inv_std: Vec<f32>,
    pub curve: Vec<IterationRow>,
    /// With `select_episodes`: the iteration whose student is `model.safetensors`, and every
    /// iteration's SR on the selection episodes (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<u32>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub selection_sr: Vec<f64>,
}

/// What a caller sees of the run's progress.
pub trait DaggerProgress: Sync {
    fn iteration_started(&self, _iteration: u32, _episodes: u32) {}
    fn episode_done(&self) {}
    fn iteration_done(&self, _row: &IterationRow) {}
}

/// No progress output.
pub struct Quiet;
impl DaggerProgress for Quiet {}

/// A run's inputs.
pub struct Dagger<'a> {
    pub cell: Cell<'a>,
    /// Builds the teacher (one per worker).
    pub teacher: &'a PolicyFactory<'a>,
    pub teacher_name: String,
    /// The environment's description for `imitate.json`.
    pub env_name: String,
    pub config: ImitateConfig,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DaggerStatus {
    Finished,
    /// The stop flag was set; the state of the last whole iteration is on disk.
    Stopped,
}

/// A run's result.
#[derive(Debug, Clone)]
pub struct DaggerReport {
    pub status: DaggerStatus,
    pub state: RunState,
    /// `model.safetensors` of the folder (absent before the first iteration ends).
    pub model: PathBuf,
    pub wall_s: f64,
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ImitateError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| ImitateError::io(dir, e))?;
    }
    nav_world::write_atomic(path, bytes).map_err(|e| ImitateError::io(path, e))
}

fn iteration_dir(out: &Path, i: u32) -> PathBuf {
    out.join("iterations").join(format!("{i:02}"))
}

/// Reads `imitate.json` of `out`.
///
/// # Errors
/// A missing or unreadable file, or one of another format.
pub fn read_state(out: &Path) -> Result<RunState, ImitateError> {
    let path = out.join(STATE_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| ImitateError::io(&path, e))?;
    let state: RunState = serde_json::from_str(&text)
        .map_err(|e| ImitateError::state(&path, format!("not an imitation state: {e}")))?;
    if state.format != FORMAT {
        return Err(ImitateError::state(
            &path,
            format!("format {:?}, expected {FORMAT:?}", state.format),
        ));
    }
    Ok(state)
}

/// The held-out episodes.
fn is_validation(cfg: &ImitateConfig, episode: u32) -> bool {
    cfg.validation > 0.0
        && uniform01(&mut rng_from_u64(mix(
            cfg.seed,
            &[streams::SPLIT, u64::from(episode)],
        ))) < cfg.validation
}

fn shuffled(n: usize, key: u64) -> Vec<usize> {
    let mut rng = rng_from_u64(key);
    let mut v: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (uniform01(&mut rng) * (i + 1) as f64) as usize;
        v.swap(i, j.min(i));
    }
    v
}

/// The stacked inputs of `rows[idx]`.
fn inputs_of(rows: &Rows, idx: &[usize], k: usize) -> Vec<f32> {
    let d = OBS_DIM * (k + 1);
    let mut x = vec![0f32; idx.len() * d];
    for (c, &r) in idx.iter().enumerate() {
        rows.input_into(r, k, &mut x[c * d..(c + 1) * d]);
    }
    x
}

impl Dagger<'_> {
    /// Runs (or, with `resume`, continues) the run in `out`; `stop` ends it at the next episode
    /// or epoch boundary, keeping the last whole iteration.
    ///
    /// # Errors
    /// A bad config, an existing folder without `resume` (the caller checks `force`), a state
    /// that does not match this run, I/O and environment errors.
    pub fn run(
        &self,
        out: &Path,
        resume: bool,
        pool: &rayon::ThreadPool,
        stop: Option<Arc<AtomicBool>>,
        progress: &dyn DaggerProgress,
    ) -> Result<DaggerReport, ImitateError> {
        self.config.validate()?;
        let t0 = Instant::now();
        let cfg = &self.config;
        let mut state = if resume && out.join(STATE_FILE).is_file() {
            let s = read_state(out)?;
            self.check_same_run(out, &s)?;
            s
        } else {
            RunState {
                format: FORMAT.into(),
                config: cfg.clone(),
                teacher: self.teacher_name.clone(),
                env: self.env_name.clone(),
                iterations_done: 0,
                finished: false,
                mean: Vec::new(),
                inv_std: Vec::new(),
                curve: Vec::new(),
                selected: None,
                selection_sr: Vec::new(),
            }
        };
        let mut rows = if state.iterations_done > 0 {
            let mut r = Rows::read(&out.join(DATASET_FILE))?;
            r.truncate_iterations(state.iterations_done);
            r
        } else {
            Rows::default()
        };
        let mut student = if state.iterations_done > 0 {
            let p = iteration_dir(out, state.iterations_done - 1).join("student.safetensors");
            let (net, _) = load_qmlp(&p, Some(replan_dqn::pomdp_input_dim(cfg.history)), Some(2))?;
            Some(Student::from_layers(
                net.layers().to_vec(),
                Standardise {
                    mean: state.mean.clone(),
                    inv_std: state.inv_std.clone(),
                },
                cfg.learning_rate,
            ))
        } else {
            None
        };
        let stopped =
            |s: &Option<Arc<AtomicBool>>| s.as_ref().is_some_and(|f| f.load(Ordering::SeqCst));
        for i in state.iterations_done..cfg.iterations {
            let ti = Instant::now();
            let beta = cfg.beta_at(i);
            let driver = match &student {
                Some(s) if beta < 1.0 => Some(DqnPolicy::from_qmlp(s.folded())?),
                _ => None,
            };
            progress.iteration_started(i, cfg.episodes_per_iteration);
            let Some(played) =
                self.play_iteration(i, beta, driver.as_ref(), pool, &stop, progress)?
            else {
                return Ok(self.report(DaggerStatus::Stopped, state, out, t0));
            };
            let first_row = rows.len();
            let mut skipped = 0;
            let (mut succ, mut coll, mut agreed, mut asked) = (0u32, 0u32, 0u64, 0u64);
            let mut episodes = 0;
            for (j, p) in played.into_iter().enumerate() {
                let Some(p) = p else {
                    skipped += 1;
                    continue;
                };
                episodes += 1;
                let ep = i * cfg.episodes_per_iteration + j as u32;
                rows.push_episode(i, ep, &p.decisions);
                match p.record.outcome {
                    Outcome::Success => succ += 1,
                    Outcome::Collision => coll += 1,
                    _ => {}
                }
                agreed += u64::from(p.agreed);
                asked += u64::from(p.asked);
            }
            if i == 0 {
                let fit_idx: Vec<usize> = (0..rows.len())
                    .filter(|&r| !is_validation(cfg, rows.episode[r]))
                    .collect();
                let st = Standardise::fit(
                    &inputs_of(&rows, &fit_idx, cfg.history),
                    OBS_DIM * (cfg.history + 1),
                );
                state.mean = st.mean;
                state.inv_std = st.inv_std;
            }
            let st = Standardise {
                mean: state.mean.clone(),
                inv_std: state.inv_std.clone(),
            };
            let mut s = match student.take() {
                Some(s) => s,
                None => Student::new(
                    &cfg.dims(),
                    st,
                    cfg.learning_rate,
                    mix(cfg.seed, &[streams::WEIGHT_INIT]),
                ),
            };
            s.reset_optimizer();
            let Some((train_loss, train_acc, best_epoch)) = self.fit(&mut s, &rows, i, &stop)
            else {
                return Ok(self.report(DaggerStatus::Stopped, state, out, t0));
            };
            let (val_acc, val_weighted_acc) = self.validate_on(&s, &rows);
            let new = &rows.label[first_row..];
            let n_new = new.len().max(1) as f64;
            let row = IterationRow {
                iteration: i,
                beta,
                episodes,
                skipped,
                decisions: new.len() as u64,
                rows: rows.len() as u64,
                teacher_replan_share: new.iter().filter(|&&l| l == 1).count() as f64 / n_new,
                drive_sr: 100.0 * f64::from(succ) / f64::from(episodes.max(1)),
                drive_cr: 100.0 * f64::from(coll) / f64::from(episodes.max(1)),
                agreement: (asked > 0).then(|| agreed as f64 / asked as f64),
                train_loss,
                train_acc,
                best_epoch,
                val_acc,
                val_weighted_acc,
                wall_s: ti.elapsed().as_secs_f64(),
            };
            self.commit(out, i, &rows, &s, &mut state, row.clone())?;
            progress.iteration_done(&row);
            student = Some(s);
            if stopped(&stop) && i + 1 < cfg.iterations {
                return Ok(self.report(DaggerStatus::Stopped, state, out, t0));
            }
        }
        if cfg.select_episodes > 0 && state.selected.is_none() {
            let mut srs = Vec::with_capacity(cfg.iterations as usize);
            for i in 0..cfg.iterations {
                if stopped(&stop) {
                    return Ok(self.report(DaggerStatus::Stopped, state, out, t0));
                }
                let model = iteration_dir(out, i).join(replan_dqn::MODEL_FILE);
                srs.push(selection_sr(&self.cell, &model, cfg.select_episodes, pool)?);
            }
            let best = best_iteration(&srs).unwrap_or(0) as u32;
            let from = iteration_dir(out, best).join(replan_dqn::MODEL_FILE);
            let bytes = std::fs::read(&from).map_err(|e| ImitateError::io(&from, e))?;
            write_atomic(&out.join(replan_dqn::MODEL_FILE), &bytes)?;
            state.selected = Some(best);
            state.selection_sr = srs;
            self.write_state(out, &state)?;
        }
        if !state.finished {
            state.finished = true;
            self.write_state(out, &state)?;
        }
        Ok(self.report(DaggerStatus::Finished, state, out, t0))
    }

    fn report(
        &self,
        status: DaggerStatus,
        state: RunState,
        out: &Path,
        t0: Instant,
    ) -> DaggerReport {
        DaggerReport {
            status,
            state,
            model: out.join(replan_dqn::MODEL_FILE),
            wall_s: t0.elapsed().as_secs_f64(),
        }
    }

    fn check_same_run(&self, out: &Path, s: &RunState) -> Result<(), ImitateError> {
        let path = out.join(STATE_FILE);
        let mismatch = |what: &str, theirs: String, ours: String| {
            Err(ImitateError::state(
                &path,
                format!(
                    "was made with {what} {theirs}, this run has {ours}; resume with the same settings or start a new --out"
                ),
            ))
        };
        if s.teacher != self.teacher_name {
            return mismatch("teacher", s.teacher.clone(), self.teacher_name.clone());
        }
        if s.env != self.env_name {
            return mismatch("environment", s.env.clone(), self.env_name.clone());
        }
        if s.config != self.config {
            let theirs = serde_json::to_string(&s.config).unwrap_or_default();
            let ours = serde_json::to_string(&self.config).unwrap_or_default();
            return mismatch("config", theirs, ours);
        }
        Ok(())
    }

    /// Plays iteration `i`'s episodes in seed order; `None` when stopped.
    #[allow(clippy::type_complexity)]
    fn play_iteration(
        &self,
        i: u32,
        beta: f64,
        driver: Option<&DqnPolicy>,
        pool: &rayon::ThreadPool,
        stop: &Option<Arc<AtomicBool>>,
        progress: &dyn DaggerProgress,
    ) -> Result<Option<Vec<Option<Played>>>, ImitateError> {
        let cfg = &self.config;
        let cell = &self.cell;
        let make_env = || ReplanEnv::new(cell.env.clone(), cell.scenario, cell.layer.clone());
        drop(make_env().map_err(|e| ImitateError::Env {
            seed: 0,
            detail: e.to_string(),
        })?);
        let results: Vec<Result<Option<Option<Played>>, ImitateError>> = pool.install(|| {
            (0..cfg.episodes_per_iteration)
                .into_par_iter()
                .map_init(
                    || {
                        (
                            make_env().map_err(|e| e.to_string()),
                            (self.teacher)(),
                            driver.cloned(),
                        )
                    },
                    |(env, teacher, student), j| {
                        if stop.as_ref().is_some_and(|f| f.load(Ordering::SeqCst)) {
                            return Ok(None);
                        }
                        let env = env.as_mut().map_err(|m| ImitateError::Env {
                            seed: 0,
                            detail: m.clone(),
                        })?;
                        let key = mix(cfg.seed, &[u64::from(i), u64::from(j)]);
                        let seed = mix(
                            cfg.seed,
                            &[streams::EPISODE_SEED, u64::from(i), u64::from(j)],
                        );
                        let student = student.as_mut().map(|s| s as &mut dyn ReplanPolicy);
                        let r = play(
                            env,
                            teacher.as_mut(),
                            student,
                            beta,
                            seed,
                            key,
                            &cell.map_label,
                        );
                        progress.episode_done();
                        match r {
                            Ok(p) => Ok(Some(Some(p))),
                            Err(ImitateError::Env { .. }) => Ok(Some(None)),
                            Err(e) => Err(e),
                        }
                    },
                )
                .collect()
        });
        let mut out = Vec::with_capacity(results.len());
        for r in results {
            match r? {
                Some(p) => out.push(p),
                None => return Ok(None),
            }
        }
        Ok(Some(out))
    }

    /// The rows of the fitted (or, with `held_out`, the held-out) episodes and their loss
    /// weights, normalised to a mean of 1 over those rows.
    fn weighted_rows(&self, rows: &Rows, held_out: bool) -> (Vec<usize>, Vec<f32>) {
        let cfg = &self.config;
        let idx: Vec<usize> = (0..rows.len())
            .filter(|&r| is_validation(cfg, rows.episode[r]) == held_out)
            .collect();
        let raw: Vec<f64> = match cfg.loss {
            Loss::Ce => vec![1.0; idx.len()],
            Loss::Regret => idx.iter().map(|&r| rows.regret(r)).collect(),
        };
        let mean = raw.iter().sum::<f64>() / raw.len().max(1) as f64;
        let w = raw
            .iter()
            .map(|&w| if mean > 0.0 { (w / mean) as f32 } else { 0.0 })
            .collect();
        (idx, w)
    }

    /// Up to `epochs` passes over the fitted rows, keeping the epoch of least held-out loss
    /// (early stopping; the last epoch without held-out rows); `None` when stopped.
    fn fit(
        &self,
        s: &mut Student,
        rows: &Rows,
        i: u32,
        stop: &Option<Arc<AtomicBool>>,
    ) -> Option<(f64, f64, u32)> {
        let cfg = &self.config;
        let (idx, w) = self.weighted_rows(rows, false);
        let (vidx, vw) = self.weighted_rows(rows, true);
        let val_inputs = inputs_of(rows, &vidx, cfg.history);
        let val_labels: Vec<u8> = vidx.iter().map(|&r| rows.label[r]).collect();
        // (held-out loss, the layers, what the epoch reports)
        type Kept = (f64, Vec<replan_dqn::Dense>, (f64, f64, u32));
        let mut best: Option<Kept> = None;
        let mut last = (0.0, 0.0, 0);
        for epoch in 0..cfg.epochs {
            if stop.as_ref().is_some_and(|f| f.load(Ordering::SeqCst)) {
                return None;
            }
            let order = shuffled(
                idx.len(),
                mix(
                    cfg.seed,
                    &[streams::SHUFFLE, u64::from(i), u64::from(epoch)],
                ),
            );
            let (mut loss, mut correct) = (0f64, 0usize);
            for chunk in order.chunks(cfg.batch_size) {
                let ridx: Vec<usize> = chunk.iter().map(|&c| idx[c]).collect();
                let inputs = inputs_of(rows, &ridx, cfg.history);
                let labels: Vec<u8> = ridx.iter().map(|&r| rows.label[r]).collect();
                let weights: Vec<f32> = chunk.iter().map(|&c| w[c]).collect();
                let (l, c) = s.step(&Batch {
                    inputs: &inputs,
                    labels: &labels,
                    weights: &weights,
                });
                loss += l * chunk.len() as f64;
                correct += c;
            }
            let n = idx.len().max(1) as f64;
            last = (loss / n, correct as f64 / n, epoch);
            if vidx.is_empty() {
                continue;
            }
            let (vl, _) = s.loss(&Batch {
                inputs: &val_inputs,
                labels: &val_labels,
                weights: &vw,
            });
            if best.as_ref().is_none_or(|(b, _, _)| vl < *b) {
                best = Some((vl, s.layers().to_vec(), last));
            }
        }
        match best {
            Some((_, layers, kept)) => {
                s.restore(layers);
                Some(kept)
            }
            None => Some(last),
        }
    }

    /// Accuracy and regret-weighted accuracy on the held-out rows.
    fn validate_on(&self, s: &Student, rows: &Rows) -> (Option<f64>, Option<f64>) {
        let cfg = &self.config;
        let idx: Vec<usize> = (0..rows.len())
            .filter(|&r| is_validation(cfg, rows.episode[r]))
            .collect();
        if idx.is_empty() {
            return (None, None);
        }
        let pred = s.predict(&inputs_of(rows, &idx, cfg.history));
        let (mut hit, mut wsum, mut whit) = (0usize, 0f64, 0f64);
        for (p, &r) in pred.iter().zip(&idx) {
            let ok = *p == rows.label[r];
            hit += usize::from(ok);
            let w = rows.regret(r);
            wsum += w;
            if ok {
                whit += w;
            }
        }
        (
            Some(hit as f64 / idx.len() as f64),
            (wsum > 0.0).then(|| whit / wsum),
        )
    }

    fn write_state(&self, out: &Path, state: &RunState) -> Result<(), ImitateError> {
        let text = serde_json::to_string_pretty(state).expect("the state serialises");
        write_atomic(&out.join(STATE_FILE), text.as_bytes())
    }

    /// Writes iteration `i`'s files, the state last.
    fn commit(
        &self,
        out: &Path,
        i: u32,
        rows: &Rows,
        s: &Student,
        state: &mut RunState,
        row: IterationRow,
    ) -> Result<(), ImitateError> {
        let data_path = out.join(DATASET_FILE);
        let bytes = rows
            .to_bytes()
            .map_err(|e| ImitateError::state(&data_path, e.to_string()))?;
        write_atomic(&data_path, &bytes)?;
        let dir = iteration_dir(out, i);
        std::fs::create_dir_all(&dir).map_err(|e| ImitateError::io(&dir, e))?;
        let raw = QMlp::new(s.layers().to_vec()).expect("the layers chain");
        write_model(&dir.join("student.safetensors"), &raw, &raw)?;
        let folded = s.folded();
        write_model(&dir.join(replan_dqn::MODEL_FILE), &folded, &folded)?;
        write_model(&out.join(replan_dqn::MODEL_FILE), &folded, &folded)?;
        state.curve.truncate(i as usize);
        state.curve.push(row);
        write_atomic(&out.join(CURVES_FILE), curves_csv(&state.curve).as_bytes())?;
        state.iterations_done = i + 1;
        self.write_state(out, state)
    }
}

/// `iterations.csv`.
pub fn curves_csv(curve: &[IterationRow]) -> String {
    let mut s = String::from(
        "iteration,beta,episodes,skipped,decisions,rows,teacher_replan_share,drive_sr,drive_cr,agreement,train_loss,train_acc,best_epoch,val_acc,val_weighted_acc,wall_s\n",
    );
    let opt = |v: Option<f64>| v.map(|v| format!("{v:.6}")).unwrap_or_default();
    for r in curve {
        s.push_str(&format!(
            "{},{:.6},{},{},{},{},{:.6},{:.3},{:.3},{},{:.6},{:.6},{},{},{},{:.3}\n",
            r.iteration,
            r.beta,
            r.episodes,
            r.skipped,
            r.decisions,
            r.rows,
            r.teacher_replan_share,
            r.drive_sr,
            r.drive_cr,
            opt(r.agreement),
            r.train_loss,
            r.train_acc,
            r.best_epoch,
            opt(r.val_acc),
            opt(r.val_weighted_acc),
            r.wall_s
        ));
    }
    s
}
