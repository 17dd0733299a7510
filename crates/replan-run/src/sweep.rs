//! The folder of a sweep, its done markers, shard selection and the merge of job results.
//!
//! Layout of `runs/NAME/`:
//!
//! ```text
//! experiment.toml          the resolved experiment (overrides applied, paths as written)
//! jobs/<job-id>/           one folder per finished job: episodes.csv ... or model.safetensors ...
//! jobs/<job-id>/done.json  the done marker: {id, fingerprint}, written atomically last
//! jobs/.partial-<id>-...   a job being run (or left by a killed run: ignored, safe to delete)
//! jobs/.resume-<id>/       an imitation job being run, or stopped: the next run resumes it
//! table.md, table.tex      written by a sweep once every evaluation job is done
//! ```
//!
//! A job runs in a hidden partial folder; when it has finished, its marker is written into it and
//! the folder is renamed to `jobs/<job-id>/`. A job folder therefore exists only complete, a
//! killed job leaves only a partial folder, and a rerun runs exactly the jobs without a marker
//! (a killed training restarts from scratch). Two processes running the same job (e.g. shards
//! on a shared file system) produce the same bytes; the first rename wins, the other discards
//! its copy. An imitation job is the exception: it runs in `jobs/.resume-<id>/`, a folder named
//! by the job alone, and a killed one is resumed there from its last whole iteration (to the
//! bytes of an uninterrupted run) by the next run of its shard; so one shard must not run in
//! two processes at once.
//!
//! Sharding (`K/N`, 1-based): the job at index `i` of [`Experiment::jobs`] belongs to shard
//! `i % N + 1`, except that an evaluation of a model trained in the sweep belongs to the shard of
//! its training job, so no shard waits for or repeats another's training. Seeds come from the
//! experiment only; K and N only decide who runs what.

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::experiment::{Experiment, ExperimentError, Job, JobKind};
use replan_eval::EpisodeRecord;
use replan_eval::Error;
use replan_eval::SeedGroup;
use replan_eval::{EPISODES_FILE, read_episodes_csv, write_atomic};

/// The resolved experiment inside a sweep folder.
pub const EXPERIMENT_COPY_FILE: &str = "experiment.toml";
/// The folder of the job folders.
pub const JOBS_DIR: &str = "jobs";
/// The done marker inside a job folder.
pub const DONE_FILE: &str = "done.json";

/// Errors of sweep folders. Every message names the file at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The experiment file is at fault.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// A results file could not be read or written.
    #[error(transparent)]
    Results(#[from] Error),
    /// The folder holds results of a different experiment, or is not a sweep folder.
    #[error("{}: {problem}", path.display())]
    Conflict {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong and what to do.
        problem: String,
    },
}

/// `Result` with [`SweepError`].
pub type SweepResult<T> = std::result::Result<T, SweepError>;

/// Shard `k` of `n` (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1..=n.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Shard::ALL
    }
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with 1 <= K <= N.
    ///
    /// # Errors
    /// A message saying what was expected.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("expected K/N with 1 <= K <= N (e.g. 2/3), got {s:?}");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// The shard of a Slurm array task: `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT`,
    /// counted from `SLURM_ARRAY_TASK_MIN` when given (so `--array=0-9` and `--array=1-10` both
    /// work). `None` when the id or the count is absent.
    ///
    /// # Errors
    /// A message naming the variable when a value is not a number or out of range.
    pub fn from_slurm(
        id: Option<&str>,
        count: Option<&str>,
        min: Option<&str>,
    ) -> Result<Option<Shard>, String> {
        let (Some(id), Some(count)) = (id, count) else {
            return Ok(None);
        };
        let num = |name: &str, v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| format!("{name}={v:?}: expected a non-negative integer"))
        };
        let id = num("SLURM_ARRAY_TASK_ID", id)?;
        let n = num("SLURM_ARRAY_TASK_COUNT", count)?;
        let min = match min {
            Some(m) => num("SLURM_ARRAY_TASK_MIN", m)?,
            None => 1,
        };
        let k = (id + 1)
            .checked_sub(min)
            .filter(|k| (1..=n).contains(k))
            .ok_or_else(|| {
                format!("SLURM_ARRAY_TASK_ID={id}: outside the array (min {min}, count {n})")
            })?;
        Ok(Some(Shard { k, n }))
    }

    /// Whether this shard owns the job at `index`, given the index of its training job.
    fn owns(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// What a shard will do.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// Indices (into the job list) of the jobs to run, in order: trainings before evaluations.
    pub run: Vec<usize>,
    /// Jobs of this shard already done (skipped).
    pub skipped: usize,
}

/// The jobs shard `shard` runs: those it owns (see the module docs) without a done marker.
///
/// # Errors
/// The first error of `is_done`.
pub fn plan_shard(
    jobs: &[Job],
    shard: Shard,
    is_done: &dyn Fn(&Job) -> SweepResult<bool>,
) -> SweepResult<Plan> {
    let owner_index = |i: usize| -> usize {
        jobs[i]
            .needs()
            .and_then(|t| jobs.iter().position(|j| j.id == t))
            .unwrap_or(i)
    };
    let mut plan = Plan {
        run: Vec::new(),
        skipped: 0,
    };
    for i in 0..jobs.len() {
        if !shard.owns(owner_index(i)) {
            continue;
        }
        if is_done(&jobs[i])? {
            plan.skipped += 1;
        } else {
            plan.run.push(i);
        }
    }
    Ok(plan)
}

/// The done marker of a job.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoneMarker {
    /// The job id.
    pub id: String,
    /// [`Job::fingerprint`] of the job that made the folder.
    pub fingerprint: String,
}

/// A sweep's output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepDir {
    root: PathBuf,
}

impl SweepDir {
    /// The sweep folder at `root`, without touching the file system.
    pub fn at(root: &Path) -> SweepDir {
        SweepDir {
            root: root.to_path_buf(),
        }
    }

    /// Checks that the folder holds no other experiment than `experiment` (nothing is written).
    ///
    /// # Errors
    /// [`SweepError::Conflict`] when its `experiment.toml` differs; I/O errors.
    pub fn check(&self, experiment: &Experiment) -> SweepResult<()> {
        let copy = self.root.join(EXPERIMENT_COPY_FILE);
        match fs::read_to_string(&copy) {
            Ok(existing) if existing == experiment.to_toml() => Ok(()),
            Ok(_) => Err(SweepError::Conflict {
                path: copy,
                problem: format!(
                    "this folder holds results of a different experiment (or other ⟨episodes⟩ / ⟨train_timesteps⟩) than {}; use another ⟨out⟩",
                    experiment.path.display()
                ),
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(source) => Err(Error::Io {
                action: "read",
                path: copy,
                source,
            }
            .into()),
        }
    }

    /// Checks the folder ([`SweepDir::check`]), then creates it with its `jobs/` folder and its
    /// `experiment.toml`.
    ///
    /// # Errors
    /// [`SweepError::Conflict`] when the folder holds another experiment; I/O errors.
    pub fn create(root: &Path, experiment: &Experiment) -> SweepResult<SweepDir> {
        let dir = SweepDir::at(root);
        dir.check(experiment)?;
        let jobs = dir.root.join(JOBS_DIR);
        fs::create_dir_all(&jobs).map_err(|source| Error::Io {
            action: "create folder",
            path: jobs.clone(),
            source,
        })?;
        let copy = dir.root.join(EXPERIMENT_COPY_FILE);
        if !copy.is_file() {
            write_atomic(&copy, experiment.to_toml().as_bytes())?;
        }
        Ok(dir)
    }

    /// Opens an existing sweep folder and its experiment (for `replan table`).
    ///
    /// # Errors
    /// [`SweepError::Conflict`] when `root` has no `experiment.toml`; parse errors of it.
    pub fn open(root: &Path) -> SweepResult<(SweepDir, Experiment)> {
        let copy = root.join(EXPERIMENT_COPY_FILE);
        let text = fs::read_to_string(&copy).map_err(|e| SweepError::Conflict {
            path: root.to_path_buf(),
            problem: format!(
                "not a sweep folder (cannot read {EXPERIMENT_COPY_FILE}: {e}); expected the ⟨out⟩ of `replan sweep`"
            ),
        })?;
        let exp = Experiment::parse(&text, &copy, root)?;
        Ok((
            SweepDir {
                root: root.to_path_buf(),
            },
            exp,
        ))
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// The folder of a finished job.
    pub fn job_dir(&self, id: &str) -> PathBuf {
        self.root.join(JOBS_DIR).join(id)
    }

    /// Whether `job` is done (its folder has a marker).
    ///
    /// # Errors
    /// [`SweepError::Conflict`] when the marker is unreadable or belongs to a different job.
    pub fn is_done(&self, job: &Job) -> SweepResult<bool> {
        let marker = self.job_dir(&job.id).join(DONE_FILE);
        let text = match fs::read_to_string(&marker) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
            Err(source) => {
                return Err(Error::Io {
                    action: "read",
                    path: marker,
                    source,
                }
                .into());
            }
        };
        let m: DoneMarker = serde_json::from_str(&text).map_err(|e| SweepError::Conflict {
            path: marker.clone(),
            problem: format!("not a done marker ({e}); delete the job folder to rerun it"),
        })?;
        if m.id != job.id || m.fingerprint != job.fingerprint() {
            return Err(SweepError::Conflict {
                path: marker,
                problem: "made by a different job specification; delete the job folder or use another ⟨out⟩".into(),
            });
        }
        Ok(true)
    }

    /// Starts `job`: a fresh partial folder to write its results into.
    ///
    /// # Errors
    /// I/O errors naming the folder.
    pub fn begin(&self, job: &Job) -> SweepResult<PartialJob> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let name = format!(".partial-{}-{}-{nanos}", job.id, std::process::id());
        let dir = self.root.join(JOBS_DIR).join(name);
        if dir.exists() {
            let _ = fs::remove_dir_all(&dir);
        }
        fs::create_dir_all(&dir).map_err(|source| Error::Io {
            action: "create folder",
            path: dir.clone(),
            source,
        })?;
        Ok(PartialJob {
            dir,
            target: self.job_dir(&job.id),
            marker: DoneMarker {
                id: job.id.clone(),
                fingerprint: job.fingerprint(),
            },
        })
    }
}

impl SweepDir {
    /// Starts or continues `job` in its resumable folder `jobs/.resume-<id>/` (an imitation
    /// job: what a killed run left there is kept, for the job to resume).
    ///
    /// # Errors
    /// I/O errors naming the folder.
    pub fn begin_resumable(&self, job: &Job) -> SweepResult<PartialJob> {
        let dir = self.root.join(JOBS_DIR).join(format!(".resume-{}", job.id));
        fs::create_dir_all(&dir).map_err(|source| Error::Io {
            action: "create folder",
            path: dir.clone(),
            source,
        })?;
        // A marker left by a commit killed before its rename: the job is rerun or resumed.
        let _ = fs::remove_file(dir.join(DONE_FILE));
        Ok(PartialJob {
            dir,
            target: self.job_dir(&job.id),
            marker: DoneMarker {
                id: job.id.clone(),
                fingerprint: job.fingerprint(),
            },
        })
    }
}

/// A job being run; [`PartialJob::commit`] makes it done.
#[derive(Debug)]
pub struct PartialJob {
    dir: PathBuf,
    target: PathBuf,
    marker: DoneMarker,
}

/// How a commit ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Commit {
    /// This process's results are the job's.
    Done,
    /// Another process finished the job first; this copy was discarded.
    AlreadyDone,
}

impl PartialJob {
    /// Where the job writes its files.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Writes the done marker (atomically, last) and moves the folder into place.
    ///
    /// # Errors
    /// I/O errors naming the folder.
    pub fn commit(self) -> SweepResult<Commit> {
        let marker = serde_json::to_string(&self.marker).unwrap_or_default();
        write_atomic(&self.dir.join(DONE_FILE), marker.as_bytes())?;
        if self.target.join(DONE_FILE).is_file() {
            let _ = fs::remove_dir_all(&self.dir);
            return Ok(Commit::AlreadyDone);
        }
        // A folder without a marker (e.g. a half-copied shard) is replaced.
        if self.target.exists() {
            let _ = fs::remove_dir_all(&self.target);
        }
        match fs::rename(&self.dir, &self.target) {
            Ok(()) => Ok(Commit::Done),
            Err(_) if self.target.join(DONE_FILE).is_file() => {
                let _ = fs::remove_dir_all(&self.dir);
                Ok(Commit::AlreadyDone)
            }
            Err(source) => Err(Error::Io {
                action: "move job folder to",
                path: self.target.clone(),
                source,
            }
            .into()),
        }
    }
}

/// The merged results of a sweep folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// Every episode of every finished evaluation job, in job-list order (so any sharding gives
    /// the same records in the same order).
    pub records: Vec<EpisodeRecord>,
    /// Ids of evaluation jobs without a done marker.
    pub missing: Vec<String>,
    /// The experiment's row order.
    pub strategy_order: Vec<String>,
    /// The experiment's train entries with several seeds ([`Experiment::seed_groups`]).
    pub seed_groups: Vec<SeedGroup>,
}

/// Reads every finished evaluation job of `experiment` in `dir`, from any number of shards
/// copied into the same folder.
///
/// # Errors
/// Marker conflicts and unreadable `episodes.csv` files.
pub fn merge(dir: &SweepDir, experiment: &Experiment) -> SweepResult<Merged> {
    let mut merged = Merged {
        records: Vec::new(),
        missing: Vec::new(),
        strategy_order: experiment.labels(),
        seed_groups: experiment.seed_groups(),
    };
    for job in experiment.jobs() {
        if !matches!(job.kind, JobKind::Eval(_)) {
            continue;
        }
        if dir.is_done(&job)? {
            merged.records.extend(read_job_episodes(dir, &job)?);
        } else {
            merged.missing.push(job.id);
        }
    }
    Ok(merged)
}

/// The episodes of a done evaluation job, checked against its specification: one row per seed
/// of the job, in seed order, with the job's strategy label. A file that was truncated, edited
/// or replaced is an error naming it, never a silently smaller table.
fn read_job_episodes(dir: &SweepDir, job: &Job) -> SweepResult<Vec<EpisodeRecord>> {
    let file = dir.job_dir(&job.id).join(EPISODES_FILE);
    let corrupt = |problem: String| SweepError::Conflict {
        path: file.clone(),
        problem: format!("{problem}; delete the job folder to rerun it"),
    };
    let records = read_episodes_csv(&file).map_err(|e| corrupt(format!("unreadable ({e})")))?;
    if let JobKind::Eval(spec) = &job.kind {
        let seeds = spec.seeds();
        if records.len() != seeds.len() {
            return Err(corrupt(format!(
                "{} episodes, expected {} (job {})",
                records.len(),
                seeds.len(),
                job.id
            )));
        }
        if let Some((r, seed)) = records
            .iter()
            .zip(&seeds)
            .find(|(r, seed)| r.seed != **seed || r.strategy != spec.strategy)
        {
            return Err(corrupt(format!(
                "row of seed {} strategy {:?} where seed {seed} of {:?} was expected",
                r.seed, r.strategy, spec.strategy
            )));
        }
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use replan_eval::RawEpisode;
    use replan_eval::ResultsDir;
    use std::cell::RefCell;
    use std::collections::BTreeSet;

    /// A raw episode on map 16 with Dijkstra + DWA; tests override the fields they need.
    fn raw(strategy: &str, seed: u64) -> RawEpisode {
        RawEpisode {
            seed,
            map: "16".into(),
            global: "dijkstra".into(),
            local: "dwa".into(),
            strategy: strategy.into(),
            reached_goal: true,
            collided: false,
            control_steps: 200,
            ot_s: 15.0,
            ol_m: 30.0,
            al_m: 40.0,
            nr: 3,
            failed_plans: 0,
        }
    }

    fn experiment(text: &str) -> Experiment {
        Experiment::parse(text, Path::new("e.toml"), Path::new(".")).unwrap()
    }

    const WITH_TRAINING: &str = r#"
name = "x"
maps = [9, 16]
planners = [["dijkstra", "dwa"], ["prm", "dwa"]]
strategies = ["no-replan", "time-based", { train = { seeds = [0, 1] } }, { model = "m.zip", label = "sb3" },
              { imitate = { teacher = "distance-based", seeds = [3, 4] } }]
episodes = 4
"#;

    #[test]
    fn shard_parsing() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { k: 2, n: 3 }));
        assert_eq!(Shard::parse(" 1 / 1 "), Ok(Shard::ALL));
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "1/2/3", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(Shard::from_slurm(None, Some("3"), None), Ok(None));
        assert_eq!(
            Shard::from_slurm(Some("3"), Some("3"), None),
            Ok(Some(Shard { k: 3, n: 3 }))
        );
        // --array=0-2: ids 0..2 are shards 1..3.
        assert_eq!(
            Shard::from_slurm(Some("0"), Some("3"), Some("0")),
            Ok(Some(Shard { k: 1, n: 3 }))
        );
        assert!(Shard::from_slurm(Some("4"), Some("3"), None).is_err());
        assert!(
            Shard::from_slurm(Some("x"), Some("3"), None)
                .unwrap_err()
                .contains("SLURM_ARRAY_TASK_ID")
        );
    }

    #[test]
    fn shards_partition_the_jobs_and_keep_evals_with_their_training() {
        let e = experiment(WITH_TRAINING);
        let jobs = e.jobs();
        for n in 1..=7 {
            let mut seen = BTreeSet::new();
            for k in 1..=n {
                let plan = plan_shard(&jobs, Shard { k, n }, &|_| Ok(false)).unwrap();
                for &i in &plan.run {
                    assert!(seen.insert(i), "job {i} in two shards (n = {n})");
                    if let Some(t) = jobs[i].needs() {
                        let ti = jobs.iter().position(|j| j.id == t).unwrap();
                        assert!(
                            plan.run.contains(&ti),
                            "training of {} elsewhere",
                            jobs[i].id
                        );
                        assert!(
                            plan.run.iter().position(|&x| x == ti)
                                < plan.run.iter().position(|&x| x == i)
                        );
                    }
                }
            }
            assert_eq!(seen.len(), jobs.len(), "n = {n}");
        }
        // Imitation jobs are model-making jobs like trainings: their students' evaluations
        // follow them (checked above); here they are.
        assert!(
            jobs.iter()
                .filter(|j| matches!(j.kind, JobKind::Imitate(_)))
                .count()
                == 8
        );
        // Plain modulo for jobs without a training dependency.
        let plan = plan_shard(&jobs, Shard { k: 2, n: 3 }, &|_| Ok(false)).unwrap();
        assert!(
            plan.run
                .iter()
                .all(|&i| jobs[i].needs().is_some() || i % 3 == 1)
        );
    }

    #[test]
    fn done_jobs_are_skipped() {
        let e = experiment(WITH_TRAINING);
        let jobs = e.jobs();
        let done: BTreeSet<String> = jobs.iter().step_by(2).map(|j| j.id.clone()).collect();
        let plan = plan_shard(&jobs, Shard::ALL, &|j| Ok(done.contains(&j.id))).unwrap();
        assert_eq!(plan.skipped, done.len());
        assert!(plan.run.iter().all(|&i| !done.contains(&jobs[i].id)));
        assert_eq!(plan.run.len() + plan.skipped, jobs.len());
    }

    fn write_eval(dir: &SweepDir, job: &Job, strategy: &str) {
        let partial = dir.begin(job).unwrap();
        let rd = ResultsDir::create(partial.path(), true).unwrap();
        let recs: Vec<EpisodeRecord> = (0..4)
            .map(|s| EpisodeRecord::from_outcome(RawEpisode { ..raw(strategy, s) }))
            .collect();
        rd.write_episodes(&recs).unwrap();
        assert_eq!(partial.commit().unwrap(), Commit::Done);
    }

    #[test]
    fn markers_commit_atomically_and_merge_follows_job_order() {
        let tmp = tempfile::tempdir().unwrap();
        let e = experiment(
            "name = \"x\"\nmaps = [16]\nstrategies = [\"no-replan\", \"time-based\"]\nepisodes = 4\n",
        );
        let dir = SweepDir::create(tmp.path(), &e).unwrap();
        let jobs = e.jobs();
        assert!(!dir.is_done(&jobs[0]).unwrap());
        // A partial job (as left by kill -9) is not done and does not show up in the merge.
        let stale = dir.begin(&jobs[0]).unwrap();
        fs::write(stale.path().join(EPISODES_FILE), "garbage").unwrap();
        drop(stale);
        assert!(!dir.is_done(&jobs[0]).unwrap());
        // Finish the second job first: merge order is still the job order.
        write_eval(&dir, &jobs[1], "time-based");
        let m = merge(&dir, &e).unwrap();
        assert_eq!(m.missing, vec![jobs[0].id.clone()]);
        assert_eq!(m.records.len(), 4);
        write_eval(&dir, &jobs[0], "no-replan");
        let m = merge(&dir, &e).unwrap();
        assert!(m.missing.is_empty());
        let order: Vec<&str> = m.records.iter().map(|r| r.strategy.as_str()).collect();
        assert_eq!(
            &order[..5],
            [
                "no-replan",
                "no-replan",
                "no-replan",
                "no-replan",
                "time-based"
            ]
        );
        assert_eq!(m.strategy_order, ["no-replan", "time-based"]);
        assert!(m.seed_groups.is_empty());
        // A second process finishing the same job later discards its copy.
        let late = dir.begin(&jobs[0]).unwrap();
        let late_path = late.path().to_path_buf();
        assert_eq!(late.commit().unwrap(), Commit::AlreadyDone);
        assert!(!late_path.exists());
        assert!(dir.is_done(&jobs[0]).unwrap());
    }

    #[test]
    fn a_corrupt_job_file_is_an_error_never_a_smaller_table() {
        let tmp = tempfile::tempdir().unwrap();
        let e =
            experiment("name = \"x\"\nmaps = [16]\nstrategies = [\"no-replan\"]\nepisodes = 4\n");
        let dir = SweepDir::create(tmp.path(), &e).unwrap();
        let job = e.jobs().remove(0);
        write_eval(&dir, &job, "no-replan");
        let file = dir.job_dir(&job.id).join(EPISODES_FILE);
        let text = fs::read_to_string(&file).unwrap();
        let expect_error = |contents: &str, needle: &str| {
            fs::write(&file, contents).unwrap();
            let msg = merge(&dir, &e).unwrap_err().to_string();
            assert!(
                msg.contains("episodes.csv") && msg.contains(needle) && msg.contains("rerun"),
                "{msg}"
            );
        };
        // One row cut off at a line end: still valid CSV, one episode short.
        let cut: String = text.lines().take(4).map(|l| format!("{l}\n")).collect();
        expect_error(&cut, "3 episodes, expected 4");
        expect_error(&text[..text.len() / 2], "unreadable");
        expect_error(&text.replace("no-replan", "time-based"), "strategy");
        fs::remove_file(&file).unwrap();
        assert!(
            merge(&dir, &e)
                .unwrap_err()
                .to_string()
                .contains("unreadable")
        );
        fs::write(&file, &text).unwrap();
        assert_eq!(merge(&dir, &e).unwrap().records.len(), 4);
    }

    #[test]
    fn conflicts_are_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let mut e =
            experiment("name = \"x\"\nmaps = [16]\nstrategies = [\"no-replan\"]\nepisodes = 4\n");
        let dir = SweepDir::create(tmp.path(), &e).unwrap();
        // Same experiment again: fine. Other episodes: refused, naming experiment.toml.
        SweepDir::create(tmp.path(), &e).unwrap();
        let mut other = e.clone();
        other.set_episodes(5);
        let msg = SweepDir::create(tmp.path(), &other)
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("experiment.toml") && msg.contains("different experiment"),
            "{msg}"
        );
        // A marker from another job specification is a conflict, not "done".
        let job = e.jobs().remove(0);
        write_eval(&dir, &job, "no-replan");
        e.set_episodes(5);
        let changed = e.jobs().remove(0);
        assert_eq!(changed.id, job.id);
        let msg = dir.is_done(&changed).unwrap_err().to_string();
        assert!(
            msg.contains("done.json") && msg.contains("different job"),
            "{msg}"
        );
        // Open reads the stored experiment back.
        let (_, back) = SweepDir::open(tmp.path()).unwrap();
        assert_eq!(back.labels(), ["no-replan"]);
        let msg = SweepDir::open(&tmp.path().join("jobs"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("not a sweep folder"), "{msg}");
        let calls = RefCell::new(0);
        let plan = plan_shard(&[job], Shard::ALL, &|j| {
            *calls.borrow_mut() += 1;
            dir.is_done(j)
        })
        .unwrap();
        assert_eq!((plan.skipped, *calls.borrow()), (1, 1));
    }
}
