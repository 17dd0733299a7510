//! A content-addressed cache of trained models: a training whose resolved configuration equals
//! one already trained is not run again (docs/design.md §7, "Training cache").
//!
//! Key: SHA-256 of a canonical JSON serialisation of the [`TrainingKey`] (object keys sorted at
//! every level, never a hash map's order) together with [`BEHAVIOUR_VERSION`]. Entries are folders
//! `ROOT/train/KEY/`; an entry is written in a private temporary folder next to it and renamed into
//! place in one step, so a reader sees either no entry or a complete one, and of two concurrent
//! writers of one key the first rename wins while the second discards its copy (both wrote the same
//! training, so either copy is the answer). Every entry carries a manifest ([`MANIFEST_FILE`]: the
//! SHA-256 of each of its files), written last before the rename and checked on every hit
//! ([`TrainCache::find`]): a flipped byte, a truncated or empty file, a missing file, a key file
//! of another key, or no manifest at all (an entry from before manifests) makes the entry
//! [`Found::Broken`]: the caller warns, the entry is discarded and the training runs again. Root: `REPLAN_CACHE` if set (`off`: no cache), else
//! `$XDG_CACHE_HOME/replan`, else `$HOME/.cache/replan`.
//!
//! Imitation runs (`replan imitate`, a sweep's `imitate` entries) share the cache in their own
//! folder, `ROOT/imitate/KEY/`: their key is a [`TrainingKey`] whose `trainer` is
//! `{format, teacher, imitate}` ([`imitation_key`]: the run folder's format version, the
//! teacher's canonical name, the whole `ImitateConfig`), so it never equals a DQN's. An entry
//! keeps [`IMITATE_FILES`]: the student (`model.safetensors`), the curves (`iterations.csv`) and
//! the state (`imitate.json`, marked finished). It leaves out `dataset.safetensors` (it grows
//! with every decision of every iteration, tens of MB for a long run, and only a run that goes
//! on needs it) and the per-iteration checkpoints `iterations/NN/`: a copied folder is a
//! finished run, which `--resume` leaves as it is.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

use nav_agents::MapRef;
use replan_pomdp::ResolvedEnv;

use crate::job::TrainReport;
use replan_eval::{Error, Result};

/// Version of the simulator and learner behaviour. Bump it whenever a change can alter a trained
/// model for an unchanged configuration (simulation, scenario sampling, learner arithmetic), so
/// that older entries are no longer found.
pub const BEHAVIOUR_VERSION: u32 = 1;

/// File inside each entry holding the canonical key text (for people and for checks).
pub const KEY_FILE: &str = "cache-key.json";
/// File inside each entry holding the SHA-256 of every other file of the entry.
pub const MANIFEST_FILE: &str = "manifest.json";
/// Format tag of [`MANIFEST_FILE`].
const MANIFEST_FORMAT: &str = "replan-cache-manifest/1";
/// File inside each entry holding the run's [`TrainReport`].
pub const REPORT_FILE: &str = "train-report.json";
/// Folder (under the root) of the DQN trainings' entries.
pub const TRAIN_DIR: &str = "train";
/// Folder (under the root) of the imitation runs' entries.
pub const IMITATE_DIR: &str = "imitate";
/// The files of an imitation run folder kept in its entry (see the module docs).
pub const IMITATE_FILES: [&str; 3] = [
    replan_dqn::MODEL_FILE,
    replan_imitate::CURVES_FILE,
    replan_imitate::STATE_FILE,
];

/// The key of an imitation run (and its canonical text): the environment as for a training,
/// and as `trainer` the run folder's format, the teacher's canonical name and the config; for a
/// teacher that reads behaviour-tree files (`bt:FILE`, or a lookahead continuing with one), also
/// the SHA-256 of each file's bytes, so an edited tree does not find the old entry.
///
/// # Errors
/// A configuration that does not serialise; a teacher's tree file that does not read.
pub fn imitation_key(
    env: &ResolvedEnv,
    teacher: &str,
    config: &replan_imitate::ImitateConfig,
) -> std::result::Result<(CacheKey, String), serde_json::Error> {
    let mut trainer = serde_json::json!({
        "format": replan_imitate::FORMAT,
        "teacher": teacher,
        "imitate": serde_json::to_value(config)?,
    });
    // A lookahead teacher's continuation is named in the key: the tracked rung's default
    // changed from time-based to no-replan, and a name that leaves it out must not reuse a
    // student the other continuation taught.
    if let Some(Ok(spec)) = replan_strategies::lookahead::LookaheadSpec::parse(teacher) {
        trainer["teacher_continue"] = Value::String(spec.continuation.clone());
    }
    let files = teacher_files(teacher);
    if !files.is_empty() {
        let digests = files
            .iter()
            .map(|f| {
                fs::read(f)
                    .map(|b| Value::String(hex(&Sha256::digest(&b))))
                    .map_err(|e| {
                        serde_json::Error::io(std::io::Error::new(
                            e.kind(),
                            format!("{}: {e}", f.display()),
                        ))
                    })
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        trainer["teacher_files_sha256"] = Value::Array(digests);
    }
    let text = canonical_text(&TrainingKey::of(env, trainer)?)?;
    Ok((key_of_text(&text), text))
}

/// The tree files a teacher reads (the oracle's continuation included).
fn teacher_files(teacher: &str) -> Vec<PathBuf> {
    if let Ok(spec) = teacher.parse::<replan_strategies::StrategySpec>() {
        return spec.files();
    }
    replan_strategies::OracleSpec::parse(teacher)
        .and_then(|o| o.ok())
        .and_then(|o| {
            o.continuation
                .parse::<replan_strategies::StrategySpec>()
                .ok()
        })
        .map(|c| c.files())
        .unwrap_or_default()
}

/// Everything that decides a trained model. The typed configurations of the crates that own them
/// are passed as their serde serialisation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrainingKey {
    /// Map: its label and the SHA-256 of its occupancy grid (geometry and cells), never its path,
    /// so a copied map file finds the entry and an edited one does not.
    pub map: String,
    /// The environment configuration: planners, the preset's fidelity options, the constants.
    pub env: Value,
    /// The scenario, its `map` field replaced by [`TrainingKey::map`].
    pub scenario: Value,
    /// The trainer's configuration (training seed included) as [`crate::dqn::cache_config`]
    /// shows it: fields that cannot change the model (thread counts) left out.
    pub trainer: Value,
}

impl TrainingKey {
    /// The key of training with `trainer` on `env`.
    ///
    /// # Errors
    /// A configuration that does not serialise.
    pub fn of(env: &ResolvedEnv, trainer: Value) -> std::result::Result<Self, serde_json::Error> {
        let grid = &env.map.grid;
        let mut h = Sha256::new();
        h.update(format!("{:?}", grid.geom).as_bytes());
        h.update(&grid.cells);
        let digest: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
        let map = match &env.map.source {
            MapRef::Pillars(n) => format!("pillars:{n}:{digest}"),
            MapRef::Path(_) => format!("{}:{digest}", env.map.label),
        };
        let mut scenario = serde_json::to_value(&env.scenario)?;
        if let Value::Object(fields) = &mut scenario {
            fields.insert("map".to_owned(), Value::String(map.clone()));
        }
        Ok(TrainingKey {
            env: serde_json::to_value(&env.config)?,
            map,
            scenario,
            trainer,
        })
    }
}

/// A cache key: 64 lowercase hex digits.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CacheKey(String);

impl CacheKey {
    /// The hex digest.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for CacheKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The canonical text that is hashed: `{"behaviour_version": V, "training": KEY}` with sorted keys.
pub fn canonical_text(key: &impl Serialize) -> std::result::Result<String, serde_json::Error> {
    let v = serde_json::json!({
        "behaviour_version": BEHAVIOUR_VERSION,
        "training": serde_json::to_value(key)?,
    });
    // serde_json writes an object in its map's iteration order (insertion order with the
    // preserve_order feature): write it with sorted keys by hand
    let mut out = String::new();
    write_sorted(&v, &mut out);
    Ok(out)
}

fn write_sorted(v: &Value, out: &mut String) {
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (n, k) in keys.iter().enumerate() {
                if n > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String((*k).clone()).to_string());
                out.push(':');
                write_sorted(&map[*k], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (n, x) in items.iter().enumerate() {
                if n > 0 {
                    out.push(',');
                }
                write_sorted(x, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

/// The key of a training configuration.
pub fn cache_key(key: &impl Serialize) -> std::result::Result<CacheKey, serde_json::Error> {
    Ok(key_of_text(&canonical_text(key)?))
}

/// The key of an already canonical text ([`canonical_text`]).
pub fn key_of_text(text: &str) -> CacheKey {
    let digest = Sha256::digest(text.as_bytes());
    CacheKey(digest.iter().map(|b| format!("{b:02x}")).collect())
}

/// [`TrainCache::default_root`] with the environment read through `var`.
fn root_from(var: impl Fn(&str) -> Option<std::ffi::OsString>) -> Option<PathBuf> {
    let var = |name: &str| var(name).filter(|v| !v.is_empty());
    if let Some(dir) = var("REPLAN_CACHE") {
        return (dir != "off").then(|| PathBuf::from(dir));
    }
    if let Some(dir) = var("XDG_CACHE_HOME") {
        return Some(PathBuf::from(dir).join("replan"));
    }
    var("HOME").map(|h| PathBuf::from(h).join(".cache").join("replan"))
}

/// The cache folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrainCache {
    root: PathBuf,
    /// `--cache-only`: a missing or broken entry is an error instead of a training.
    only: bool,
}

fn io(action: &'static str, path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        action,
        path: path.to_path_buf(),
        source,
    }
}

impl TrainCache {
    /// A cache rooted at `root` (created on the first store).
    pub fn at(root: impl Into<PathBuf>) -> Self {
        TrainCache {
            root: root.into(),
            only: false,
        }
    }

    /// The same cache, where a training or imitation without a verified entry is refused
    /// (`--cache-only`) instead of run.
    #[must_use]
    pub fn cache_only(self, only: bool) -> Self {
        TrainCache { only, ..self }
    }

    /// True under `--cache-only`.
    pub fn is_cache_only(&self) -> bool {
        self.only
    }

    /// The error of `--cache-only` when `found` is not a hit (`None` for a hit or when the
    /// cache may train). It names the entry that was wanted.
    pub fn refusal(&self, key: &CacheKey, found: &Found, kind: &str) -> Option<String> {
        if !self.only {
            return None;
        }
        match found {
            Found::Hit(_) => None,
            Found::Miss => Some(format!(
                "⟨cache_only⟩: no {kind} cache entry {} (it would have to be trained; drop \
                 ⟨cache_only⟩ to train it)",
                self.root.join(kind).join(key.as_str()).display()
            )),
            Found::Broken { entry, problem } => Some(format!(
                "⟨cache_only⟩: the {kind} cache entry {} is broken ({problem}); drop \
                 ⟨cache_only⟩ to train it again",
                entry.display()
            )),
        }
    }

    /// The default root from the environment: `REPLAN_CACHE`, `XDG_CACHE_HOME/replan`, or
    /// `HOME/.cache/replan` (empty variables count as unset); `None` when none is set or
    /// `REPLAN_CACHE` is `off`.
    pub fn default_root() -> Option<PathBuf> {
        root_from(|name| std::env::var_os(name))
    }

    /// The root folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the entry of `key` lives (whether or not it exists).
    pub fn entry_dir(&self, key: &CacheKey) -> PathBuf {
        self.root.join(TRAIN_DIR).join(key.as_str())
    }

    /// The folder of a complete entry, if there is one (not verified: see [`TrainCache::find`]).
    pub fn lookup(&self, key: &CacheKey) -> Option<PathBuf> {
        lookup_in(&self.root.join(TRAIN_DIR), key)
    }

    /// The folder of a complete imitation entry, if there is one (not verified).
    pub fn lookup_imitation(&self, key: &CacheKey) -> Option<PathBuf> {
        lookup_in(&self.root.join(IMITATE_DIR), key)
    }

    /// The entry of `key` checked against its manifest: `key_text` must be its key file's text
    /// and every file of `required` (besides the key file and, for a training, the report) must
    /// be listed and match its hash.
    pub fn find(&self, key: &CacheKey, key_text: &str, required: &[&str]) -> Found {
        let mut all = required.to_vec();
        all.push(REPORT_FILE);
        find_in(&self.root.join(TRAIN_DIR), key, key_text, &all)
    }

    /// [`TrainCache::find`] for an imitation entry (its [`IMITATE_FILES`]).
    pub fn find_imitation(&self, key: &CacheKey, key_text: &str) -> Found {
        find_in(&self.root.join(IMITATE_DIR), key, key_text, &IMITATE_FILES)
    }

    /// Removes a broken entry: it is renamed aside first (one step, so a reader never sees half
    /// of it), then deleted. An entry already gone (another process discarded it) is no error.
    pub fn discard(&self, entry: &Path) {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let Some(parent) = entry.parent() else {
            return;
        };
        let name = entry.file_name().unwrap_or_default().to_string_lossy();
        let aside = parent.join(format!(
            ".bad-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        if fs::rename(entry, &aside).is_ok() {
            let _ = fs::remove_dir_all(&aside);
        }
    }

    /// Stores the finished imitation run in `run_dir` (its [`IMITATE_FILES`]).
    ///
    /// # Errors
    /// A file that cannot be copied or written.
    pub fn store_imitation(
        &self,
        key: &CacheKey,
        key_text: &str,
        run_dir: &Path,
    ) -> Result<PathBuf> {
        self.store_in(IMITATE_DIR, key, key_text, |tmp| {
            for f in IMITATE_FILES {
                copy(&run_dir.join(f), &tmp.join(f))?;
            }
            Ok(())
        })
    }

    /// Copies the [`IMITATE_FILES`] of the imitation entry `entry` into `run_dir`.
    ///
    /// # Errors
    /// An entry missing a file (it names the file).
    pub fn restore_imitation(&self, entry: &Path, run_dir: &Path) -> Result<()> {
        for f in IMITATE_FILES {
            copy(&entry.join(f), &run_dir.join(f))?;
        }
        Ok(())
    }

    /// Stores an entry: `fill` writes the model files into an empty temporary folder, then the
    /// folder (with [`KEY_FILE`] holding `key_text`) is renamed into place. If the entry exists
    /// already (another writer was first), the new copy is discarded. Returns the entry folder.
    pub fn store(
        &self,
        key: &CacheKey,
        key_text: &str,
        fill: impl FnOnce(&Path) -> Result<()>,
    ) -> Result<PathBuf> {
        self.store_in(TRAIN_DIR, key, key_text, fill)
    }

    /// [`TrainCache::store`] into the folder `kind` of the root.
    fn store_in(
        &self,
        kind: &str,
        key: &CacheKey,
        key_text: &str,
        fill: impl FnOnce(&Path) -> Result<()>,
    ) -> Result<PathBuf> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let parent = self.root.join(kind);
        let dest = parent.join(key.as_str());
        if let Some(d) = lookup_in(&parent, key) {
            return Ok(d);
        }
        fs::create_dir_all(&parent).map_err(|e| io("create folder", &parent, e))?;
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let tmp = parent.join(format!(
            ".tmp-{}-{}-{n}-{nanos}",
            key.as_str(),
            std::process::id()
        ));
        fs::create_dir(&tmp).map_err(|e| io("create folder", &tmp, e))?;
        let written = fill(&tmp).and_then(|()| {
            let kf = tmp.join(KEY_FILE);
            fs::write(&kf, key_text).map_err(|e| io("write", &kf, e))?;
            write_manifest(&tmp)
        });
        if let Err(e) = written {
            let _ = fs::remove_dir_all(&tmp);
            return Err(e);
        }
        match fs::rename(&tmp, &dest) {
            Ok(()) => Ok(dest),
            Err(e) => {
                let _ = fs::remove_dir_all(&tmp);
                // a non-empty destination: another writer's complete entry
                if lookup_in(&parent, key).is_some() {
                    Ok(dest)
                } else {
                    Err(io("rename into", &dest, e))
                }
            }
        }
    }
}

impl TrainCache {
    /// Stores the finished run in `run_dir`: its `files` and `report`.
    ///
    /// # Errors
    /// A file that cannot be copied or written.
    pub fn store_run(
        &self,
        key: &CacheKey,
        key_text: &str,
        run_dir: &Path,
        files: &[&str],
        report: &TrainReport,
    ) -> Result<PathBuf> {
        self.store(key, key_text, |tmp| {
            for f in files {
                copy(&run_dir.join(f), &tmp.join(f))?;
            }
            let text = serde_json::to_string_pretty(report).map_err(|e| Error::Io {
                action: "serialise",
                path: tmp.join(REPORT_FILE),
                source: std::io::Error::other(e),
            })?;
            let rf = tmp.join(REPORT_FILE);
            fs::write(&rf, text).map_err(|e| io("write", &rf, e))
        })
    }

    /// Copies the `files` of the entry `entry` into `run_dir` and returns its report.
    ///
    /// # Errors
    /// An entry missing a file or with an unreadable report (it names the entry to delete).
    pub fn restore(&self, entry: &Path, run_dir: &Path, files: &[&str]) -> Result<TrainReport> {
        let rf = entry.join(REPORT_FILE);
        let text = fs::read_to_string(&rf).map_err(|e| io("read cached", &rf, e))?;
        let report: TrainReport = serde_json::from_str(&text).map_err(|e| Error::Io {
            action: "parse cached",
            path: rf.clone(),
            source: std::io::Error::other(e),
        })?;
        for f in files {
            copy(&entry.join(f), &run_dir.join(f))?;
        }
        Ok(report)
    }
}

/// What [`TrainCache::find`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Found {
    /// No entry.
    Miss,
    /// An entry whose every file matches its manifest.
    Hit(PathBuf),
    /// An entry that must not be used; `problem` says why (for the warning line).
    Broken {
        /// The entry folder.
        entry: PathBuf,
        /// What is wrong, e.g. "model.safetensors does not match its manifest".
        problem: String,
    },
}

impl Found {
    /// The warning line of a broken entry (`None` for a hit or a miss).
    pub fn warning(&self) -> Option<String> {
        match self {
            Found::Broken { entry, problem } => Some(format!(
                "replan: warning: training cache entry {} is not used ({problem}); it is discarded \
                 and the run trains again",
                entry.display()
            )),
            _ => None,
        }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes [`MANIFEST_FILE`] into `dir`: the SHA-256 of every file in it, names sorted.
fn write_manifest(dir: &Path) -> Result<()> {
    let mut names = Vec::new();
    for e in fs::read_dir(dir).map_err(|e| io("list", dir, e))? {
        let e = e.map_err(|e| io("list", dir, e))?;
        if e.file_type().is_ok_and(|t| t.is_file()) {
            names.push(e.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    let mut files = serde_json::Map::new();
    for n in names {
        let p = dir.join(&n);
        let bytes = fs::read(&p).map_err(|e| io("read", &p, e))?;
        files.insert(n, Value::String(hex(&Sha256::digest(&bytes))));
    }
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "format": MANIFEST_FORMAT,
        "sha256": Value::Object(files),
    }))
    .map_err(|e| io("serialise", dir, std::io::Error::other(e)))?;
    let mf = dir.join(MANIFEST_FILE);
    fs::write(&mf, text).map_err(|e| io("write", &mf, e))
}

/// Checks the entry `dir` against its manifest; the error says what is wrong.
fn verify(dir: &Path, key_text: &str, required: &[&str]) -> std::result::Result<(), String> {
    let mf = dir.join(MANIFEST_FILE);
    let text = fs::read_to_string(&mf).map_err(|_| {
        format!("no {MANIFEST_FILE}: written before entries were verified, or damaged")
    })?;
    let manifest: Value = serde_json::from_str(&text)
        .map_err(|e| format!("{MANIFEST_FILE} is not valid JSON: {e}"))?;
    let sums = match (manifest.get("format"), manifest.get("sha256")) {
        (Some(Value::String(f)), Some(Value::Object(sums))) if f == MANIFEST_FORMAT => sums,
        _ => {
            return Err(format!(
                "{MANIFEST_FILE} is not a {MANIFEST_FORMAT} manifest"
            ));
        }
    };
    for f in required.iter().copied().chain([KEY_FILE]) {
        if !sums.contains_key(f) {
            return Err(format!("{f} is not in {MANIFEST_FILE}"));
        }
    }
    for (name, sum) in sums {
        let p = dir.join(name);
        let bytes = fs::read(&p).map_err(|_| format!("{name} is missing"))?;
        if bytes.is_empty() {
            return Err(format!("{name} is empty"));
        }
        if sum.as_str() != Some(hex(&Sha256::digest(&bytes)).as_str()) {
            return Err(format!(
                "{name} does not match its SHA-256 in {MANIFEST_FILE}"
            ));
        }
    }
    // Checked after the hashes: a key file that matches its manifest but names another key is
    // an entry filed under the wrong folder.
    if fs::read(dir.join(KEY_FILE)).ok().as_deref() != Some(key_text.as_bytes()) {
        return Err(format!("{KEY_FILE} holds another key"));
    }
    Ok(())
}

/// [`TrainCache::find`] in the folder `parent`.
fn find_in(parent: &Path, key: &CacheKey, key_text: &str, required: &[&str]) -> Found {
    let entry = parent.join(key.as_str());
    if !entry.exists() {
        return Found::Miss;
    }
    match verify(&entry, key_text, required) {
        Ok(()) => Found::Hit(entry),
        Err(problem) => Found::Broken { entry, problem },
    }
}

/// The complete entry of `key` in the folder `parent`, if there is one.
fn lookup_in(parent: &Path, key: &CacheKey) -> Option<PathBuf> {
    let dir = parent.join(key.as_str());
    dir.join(KEY_FILE).is_file().then_some(dir)
}

fn copy(from: &Path, to: &Path) -> Result<()> {
    fs::copy(from, to)
        .map(drop)
        .map_err(|e| io("copy", from, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn base() -> TrainingKey {
        TrainingKey {
            map: "pillars:16:00".into(),
            env: json!({"global": "dijkstra", "local": "dwa", "fidelity": {"sticky_flags": true}}),
            scenario: json!({"obstacles": 10, "kinds": ["static", "social-force"]}),
            trainer: json!({"learning_rate": 1e-4, "total_timesteps": 100000, "net_arch": [128, 128], "seed": 0}),
        }
    }

    #[test]
    fn any_field_change_changes_the_key() {
        let k0 = cache_key(&base()).unwrap();
        assert_eq!(k0.as_str().len(), 64);
        assert_eq!(k0, cache_key(&base()).unwrap());
        let variants: Vec<TrainingKey> = vec![
            TrainingKey {
                map: "pillars:9:00".into(),
                ..base()
            },
            TrainingKey {
                env: json!({"global": "dijkstra", "local": "dwa", "fidelity": {"sticky_flags": false}}),
                ..base()
            },
            TrainingKey {
                env: json!({"global": "dijkstra", "local": "mpc", "fidelity": {"sticky_flags": true}}),
                ..base()
            },
            TrainingKey {
                scenario: json!({"obstacles": 11, "kinds": ["static", "social-force"]}),
                ..base()
            },
            TrainingKey {
                scenario: json!({"obstacles": 10, "kinds": ["social-force", "static"]}),
                ..base()
            },
            TrainingKey {
                trainer: json!({"learning_rate": 2e-4, "total_timesteps": 100000, "net_arch": [128, 128], "seed": 0}),
                ..base()
            },
            TrainingKey {
                trainer: json!({"learning_rate": 1e-4, "total_timesteps": 100000, "net_arch": [128, 64], "seed": 0}),
                ..base()
            },
            TrainingKey {
                trainer: json!({"learning_rate": 1e-4, "total_timesteps": 100000, "net_arch": [128, 128], "seed": 1}),
                ..base()
            },
        ];
        let mut keys = vec![k0];
        for v in &variants {
            keys.push(cache_key(v).unwrap());
        }
        let mut unique = keys.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), keys.len(), "a field change kept the key");
        // object key order does not matter, values do
        let reordered = TrainingKey {
            trainer: json!({"seed": 0, "net_arch": [128, 128], "total_timesteps": 100000, "learning_rate": 1e-4}),
            ..base()
        };
        assert_eq!(cache_key(&reordered).unwrap(), keys[0]);
        let text = canonical_text(&base()).unwrap();
        assert!(
            text.starts_with(&format!("{{\"behaviour_version\":{BEHAVIOUR_VERSION},")),
            "{text}"
        );
    }

    fn resolved_key(spec: replan_pomdp::EnvSpec, seed: u64) -> CacheKey {
        let env = spec.resolve().unwrap();
        cache_key(&TrainingKey::of(&env, json!({ "seed": seed })).unwrap()).unwrap()
    }

    #[test]
    fn every_resolved_setting_enters_the_key() {
        use nav_global::GlobalPlannerKind;
        use nav_local::LocalPlannerKind;
        use replan_pomdp::{EnvSpec, Preset};
        let spec = |pillars: u32| EnvSpec {
            map: Some(MapRef::Pillars(pillars)),
            ..EnvSpec::default()
        };
        let k0 = resolved_key(spec(16), 0);
        assert_eq!(k0, resolved_key(spec(16), 0), "one configuration, one key");
        let others = [
            resolved_key(spec(9), 0),
            resolved_key(spec(16), 1),
            resolved_key(
                EnvSpec {
                    global: GlobalPlannerKind::Prm,
                    ..spec(16)
                },
                0,
            ),
            resolved_key(
                EnvSpec {
                    local: LocalPlannerKind::Mpc,
                    ..spec(16)
                },
                0,
            ),
            resolved_key(
                EnvSpec {
                    preset: Preset::Fixed,
                    ..spec(16)
                },
                0,
            ),
        ];
        let mut all: Vec<&CacheKey> = others.iter().chain([&k0]).collect();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), others.len() + 1, "a setting change kept the key");
    }

    #[test]
    fn the_golden_table_is_pinned_beside_the_behaviour_version() {
        // experiments/golden/table.md changes exactly when the simulator's behaviour does: then
        // cached models are stale too. Bump BEHAVIOUR_VERSION and update both lines here (a
        // change of the table's wording alone, as in the note under it, updates the hash only).
        let golden = include_bytes!("../../../experiments/golden/table.md");
        let hex: String = Sha256::digest(golden)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(
            (BEHAVIOUR_VERSION, hex.as_str()),
            (
                1,
                "2435c0aa68c5f03f91fba538e336b8d4b2f8434315207c491d326adeef6445c1"
            )
        );
    }

    #[test]
    fn pinned_key_of_a_fixed_configuration() {
        // A change of this digest means every cached model is invalidated: do it on purpose only
        // (and then bump BEHAVIOUR_VERSION if behaviour changed).
        let text = canonical_text(&base()).unwrap();
        assert_eq!(
            text,
            "{\"behaviour_version\":1,\"training\":{\"env\":{\"fidelity\":{\"sticky_flags\":true},\
             \"global\":\"dijkstra\",\"local\":\"dwa\"},\"map\":\"pillars:16:00\",\"scenario\":{\"kinds\":\
             [\"static\",\"social-force\"],\"obstacles\":10},\"trainer\":{\"learning_rate\":0.0001,\
             \"net_arch\":[128,128],\"seed\":0,\"total_timesteps\":100000}}}"
        );
        let digest = Sha256::digest(text.as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(cache_key(&base()).unwrap().as_str(), hex);
        // SHA-256 itself, pinned against the FIPS 180-2 test vector
        let abc: String = Sha256::digest(b"abc")
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(
            abc,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    /// The trainer part of the key of a default configuration: the RL controls (`double_q`,
    /// `n_step`, `history`), like `learner`, are serialised only when set, so the key of every
    /// training cached before they existed is unchanged; set, each one changes the key.
    #[test]
    fn the_default_trainer_key_is_pinned_and_the_rl_controls_enter_it_when_set() {
        let default = crate::dqn::cache_config(&replan_dqn::DqnConfig::default()).unwrap();
        let key = |trainer: Value| cache_key(&TrainingKey { trainer, ..base() }).unwrap();
        let mut text = String::new();
        write_sorted(&default, &mut text);
        assert_eq!(text, PINNED_DEFAULT_TRAINER);
        assert_eq!(key(default.clone()).as_str(), PINNED_DEFAULT_KEY);
        for c in [
            replan_dqn::DqnConfig {
                double_q: true,
                ..Default::default()
            },
            replan_dqn::DqnConfig {
                n_step: 3,
                ..Default::default()
            },
            replan_dqn::DqnConfig {
                history: 2,
                ..Default::default()
            },
        ] {
            let v = crate::dqn::cache_config(&c).unwrap();
            assert_ne!(key(v), key(default.clone()), "{c:?}");
        }
    }

    /// The fields of `DqnConfig` before the RL controls, at their defaults (`threads` and
    /// `learner` left out by `cache_config`).
    const PINNED_DEFAULT_TRAINER: &str = "{\"adam_beta1\":0.9,\"adam_beta2\":0.999,\"adam_eps\":1e-8,\"batch_size\":128,\
     \"buffer_size\":100000,\"exploration_final_eps\":0.05,\
     \"exploration_fraction\":0.1,\"exploration_initial_eps\":1.0,\"gamma\":0.99,\
     \"gradient_steps\":-1,\"is_weights\":\"scalar\",\"learning_rate\":0.0001,\
     \"learning_starts\":4000,\"log_interval\":1000,\"max_grad_norm\":10.0,\
     \"n_envs\":20,\"net_arch\":[128,128],\"per_alpha\":0.6,\"per_beta0\":0.4,\
     \"per_beta_increment\":0.00001,\"per_eps\":1e-6,\"per_off_by_one\":true,\
     \"replay\":\"per-q\",\"seed\":0,\"stats_window\":100,\
     \"target_update_interval\":3000,\"total_timesteps\":100000,\"train_freq\":2}";
    const PINNED_DEFAULT_KEY: &str =
        "a95575a24961cc2e8e24fb56859585d8c6bf506092da1973578fa9215b51076a";

    #[test]
    fn an_imitation_key_covers_the_bytes_of_a_teachers_tree_file() {
        let env = replan_pomdp::EnvSpec {
            map: Some(MapRef::Pillars(9)),
            ..replan_pomdp::EnvSpec::default()
        }
        .resolve()
        .unwrap();
        let c = replan_imitate::ImitateConfig::default();
        let tmp = tempfile::tempdir().unwrap();
        let tree = tmp.path().join("tree.xml");
        for teacher in [
            format!("bt:{}", tree.display()),
            format!("oracle:continue=bt:{}", tree.display()),
        ] {
            fs::write(&tree, "<root>one</root>").unwrap();
            let (k1, text) = imitation_key(&env, &teacher, &c).unwrap();
            assert!(text.contains("teacher_files_sha256"), "{teacher}: {text}");
            fs::write(&tree, "<root>two</root>").unwrap();
            let (k2, _) = imitation_key(&env, &teacher, &c).unwrap();
            assert_ne!(
                k1, k2,
                "{teacher}: an edited tree must not find the old entry"
            );
            fs::write(&tree, "<root>one</root>").unwrap();
            assert_eq!(
                imitation_key(&env, &teacher, &c).unwrap().0,
                k1,
                "{teacher}"
            );
        }
        // a teacher without files keeps the key it had before the digests were added
        let (_, text) = imitation_key(&env, "lookahead:belief=tracked", &c).unwrap();
        assert!(!text.contains("teacher_files_sha256"), "{text}");
        fs::remove_file(&tree).unwrap();
        let e = imitation_key(&env, &format!("bt:{}", tree.display()), &c).unwrap_err();
        assert!(e.to_string().contains("tree.xml"), "{e}");
    }

    #[test]
    fn imitation_keys_cover_teacher_and_config_and_live_apart() {
        use replan_imitate::ImitateConfig;
        let env = replan_pomdp::EnvSpec {
            map: Some(MapRef::Pillars(9)),
            ..replan_pomdp::EnvSpec::default()
        }
        .resolve()
        .unwrap();
        let c = ImitateConfig::default();
        let (k0, text) = imitation_key(&env, "lookahead:belief=tracked", &c).unwrap();
        assert!(text.contains("\"format\":\"replan-imitate/1\""), "{text}");
        assert_eq!(
            k0,
            imitation_key(&env, "lookahead:belief=tracked", &c)
                .unwrap()
                .0
        );
        let others = [
            imitation_key(&env, "oracle", &c).unwrap().0,
            imitation_key(
                &env,
                "lookahead:belief=tracked",
                &ImitateConfig {
                    seed: 1,
                    ..c.clone()
                },
            )
            .unwrap()
            .0,
            imitation_key(
                &env,
                "lookahead:belief=tracked",
                &ImitateConfig {
                    history: 0,
                    ..c.clone()
                },
            )
            .unwrap()
            .0,
        ];
        assert!(others.iter().all(|k| *k != k0));
        // The tracked rung's default continuation is spelled into the key: leaving it out and
        // naming it are the same teacher, another continuation is not.
        assert!(
            text.contains("\"teacher_continue\":\"no-replan\""),
            "{text}"
        );
        let named = imitation_key(&env, "lookahead:belief=tracked:continue=time-based", &c);
        assert!(
            named
                .unwrap()
                .1
                .contains("\"teacher_continue\":\"time-based\"")
        );
        // An imitation entry is not a training entry of the same key, and back.
        let tmp = tempfile::tempdir().unwrap();
        let cache = TrainCache::at(tmp.path());
        let run = tmp.path().join("run");
        fs::create_dir(&run).unwrap();
        for f in IMITATE_FILES {
            fs::write(run.join(f), f).unwrap();
        }
        let entry = cache.store_imitation(&k0, &text, &run).unwrap();
        assert_eq!(entry, tmp.path().join(IMITATE_DIR).join(k0.as_str()));
        assert_eq!(cache.lookup(&k0), None);
        assert_eq!(cache.lookup_imitation(&k0), Some(entry.clone()));
        let back = tmp.path().join("back");
        fs::create_dir(&back).unwrap();
        cache.restore_imitation(&entry, &back).unwrap();
        assert_eq!(
            fs::read_to_string(back.join("imitate.json")).unwrap(),
            "imitate.json"
        );
    }

    #[test]
    fn store_lookup_and_failed_fill() {
        let tmp = tempfile::tempdir().unwrap();
        let cache = TrainCache::at(tmp.path());
        let key = cache_key(&base()).unwrap();
        assert_eq!(cache.lookup(&key), None);
        let err = cache.store(&key, "k", |_| {
            Err(Error::Malformed {
                path: "x".into(),
                problem: "fill failed".into(),
            })
        });
        assert!(err.is_err());
        assert_eq!(cache.lookup(&key), None);
        let dir = cache
            .store(&key, "k", |d| {
                fs::write(d.join("model.safetensors"), b"weights").map_err(|e| io("write", d, e))
            })
            .unwrap();
        assert_eq!(cache.lookup(&key), Some(dir.clone()));
        assert_eq!(fs::read(dir.join("model.safetensors")).unwrap(), b"weights");
        // a second store of the same key keeps the first entry and never calls fill
        let again = cache
            .store(&key, "k", |_| panic!("fill called for a cached key"))
            .unwrap();
        assert_eq!(again, dir);
        let leftovers = fs::read_dir(tmp.path().join("train")).unwrap().count();
        assert_eq!(leftovers, 1, "temporary folders left behind");
    }

    /// The run files of a training entry, as `crate::dqn::run_files` names them.
    const RUN: [&str; 3] = ["model.safetensors", "checkpoint.json", "progress.csv"];

    /// A verified training entry of `base()` with distinct contents in every file.
    fn stored(cache: &TrainCache) -> (CacheKey, String, PathBuf) {
        let text = canonical_text(&base()).unwrap();
        let key = key_of_text(&text);
        let dir = cache
            .store(&key, &text, |d| {
                for f in RUN.iter().chain([&REPORT_FILE]) {
                    fs::write(d.join(f), format!("contents of {f}").repeat(50))
                        .map_err(|e| io("write", d, e))?;
                }
                Ok(())
            })
            .unwrap();
        (key, text, dir)
    }

    /// Breaks one entry with `damage` and returns what `find` says (after checking that the
    /// intact entry is a hit).
    fn found_after(damage: impl FnOnce(&Path)) -> (Found, TrainCache, PathBuf, tempfile::TempDir) {
        let tmp = tempfile::tempdir().unwrap();
        let cache = TrainCache::at(tmp.path());
        let (key, text, dir) = stored(&cache);
        assert_eq!(cache.find(&key, &text, &RUN), Found::Hit(dir.clone()));
        damage(&dir);
        let found = cache.find(&key, &text, &RUN);
        (found, cache, dir, tmp)
    }

    fn problem(found: &Found) -> &str {
        match found {
            Found::Broken { problem, .. } => problem,
            other => panic!("expected a broken entry, got {other:?}"),
        }
    }

    #[test]
    fn every_hit_is_checked_against_the_manifest() {
        let model = |d: &Path| d.join("model.safetensors");
        // a flipped byte
        let (f, ..) = found_after(|d| {
            let mut b = fs::read(model(d)).unwrap();
            b[7] ^= 0x01;
            fs::write(model(d), b).unwrap();
        });
        assert!(
            problem(&f).contains("model.safetensors does not match"),
            "{f:?}"
        );
        // a truncated file
        let (f, ..) = found_after(|d| {
            let b = fs::read(model(d)).unwrap();
            fs::write(model(d), &b[..b.len() / 2]).unwrap();
        });
        assert!(
            problem(&f).contains("model.safetensors does not match"),
            "{f:?}"
        );
        // a zero-size file
        let (f, ..) = found_after(|d| fs::write(d.join("progress.csv"), b"").unwrap());
        assert!(problem(&f).contains("progress.csv is empty"), "{f:?}");
        // a missing checkpoint.json
        let (f, ..) = found_after(|d| fs::remove_file(d.join("checkpoint.json")).unwrap());
        assert!(problem(&f).contains("checkpoint.json is missing"), "{f:?}");
        // the key file of another key, manifest rewritten to match it: filed under a wrong key
        let (f, ..) = found_after(|d| {
            fs::write(
                d.join(KEY_FILE),
                "{\"behaviour_version\":1,\"training\":{}}",
            )
            .unwrap();
            fs::remove_file(d.join(MANIFEST_FILE)).unwrap();
            write_manifest(d).unwrap();
        });
        assert!(
            problem(&f).contains("cache-key.json holds another key"),
            "{f:?}"
        );
        // the key file changed without the manifest
        let (f, ..) = found_after(|d| fs::write(d.join(KEY_FILE), "{}").unwrap());
        assert!(
            problem(&f).contains("cache-key.json does not match"),
            "{f:?}"
        );
        // an entry from before manifests: unverified
        let (f, ..) = found_after(|d| fs::remove_file(d.join(MANIFEST_FILE)).unwrap());
        assert!(problem(&f).contains("no manifest.json"), "{f:?}");
        // a manifest that leaves out a file the entry must have
        let (f, ..) = found_after(|d| {
            fs::remove_file(d.join(MANIFEST_FILE)).unwrap();
            fs::remove_file(d.join("progress.csv")).unwrap();
            write_manifest(d).unwrap();
        });
        assert!(
            problem(&f).contains("progress.csv is not in manifest.json"),
            "{f:?}"
        );
        // the warning names the entry and the problem; discarding leaves nothing
        let (f, cache, dir, _tmp) = found_after(|d| fs::write(model(d), b"x").unwrap());
        let w = f.warning().unwrap();
        assert!(
            w.contains(&dir.display().to_string()) && w.contains("trains again"),
            "{w}"
        );
        cache.discard(&dir);
        assert!(!dir.exists());
        let left: Vec<_> = fs::read_dir(dir.parent().unwrap()).unwrap().collect();
        assert!(left.is_empty(), "{left:?}");
    }

    #[test]
    fn cache_only_refuses_a_miss_or_a_broken_entry_and_names_it() {
        let tmp = tempfile::tempdir().unwrap();
        let cache = TrainCache::at(tmp.path()).cache_only(true);
        assert!(cache.is_cache_only());
        let text = canonical_text(&base()).unwrap();
        let key = key_of_text(&text);
        let miss = cache.find(&key, &text, &RUN);
        assert_eq!(miss, Found::Miss);
        let r = cache.refusal(&key, &miss, TRAIN_DIR).unwrap();
        assert!(
            r.contains(key.as_str()) && r.contains("⟨cache_only⟩"),
            "{r}"
        );
        let (key, text, dir) = stored(&cache);
        let hit = cache.find(&key, &text, &RUN);
        assert_eq!(cache.refusal(&key, &hit, TRAIN_DIR), None);
        fs::write(dir.join("checkpoint.json"), b"{}").unwrap();
        let broken = cache.find(&key, &text, &RUN);
        let r = cache.refusal(&key, &broken, TRAIN_DIR).unwrap();
        assert!(
            r.contains("is broken") && r.contains("checkpoint.json"),
            "{r}"
        );
        // without --cache-only nothing is refused
        let free = TrainCache::at(tmp.path());
        assert_eq!(free.refusal(&key, &broken, TRAIN_DIR), None);
    }

    #[test]
    fn concurrent_writers_of_one_key_leave_one_complete_entry() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().to_path_buf();
        let key = cache_key(&base()).unwrap();
        for round in 0..5 {
            let _ = fs::remove_dir_all(root.join("train"));
            let barrier = std::sync::Barrier::new(8);
            std::thread::scope(|s| {
                for w in 0..8u32 {
                    let (root, key, barrier) = (&root, &key, &barrier);
                    s.spawn(move || {
                        let cache = TrainCache::at(root);
                        barrier.wait();
                        cache
                            .store(key, "k", |d| {
                                // two files that must come from the same writer
                                let tag = format!("writer {w} round {round}");
                                for f in ["a", "b"] {
                                    fs::write(d.join(f), tag.repeat(2000))
                                        .map_err(|e| io("write", d, e))?;
                                }
                                Ok(())
                            })
                            .unwrap();
                    });
                }
            });
            let dir = TrainCache::at(&root).lookup(&key).unwrap();
            let a = fs::read_to_string(dir.join("a")).unwrap();
            let b = fs::read_to_string(dir.join("b")).unwrap();
            assert_eq!(a, b, "files of two writers mixed");
            assert_eq!(
                verify(&dir, "k", &["a", "b"]),
                Ok(()),
                "manifest of another writer"
            );
            assert!(a.starts_with("writer ") && a.len() > 10_000);
            let entries: Vec<_> = fs::read_dir(root.join("train")).unwrap().collect();
            assert_eq!(entries.len(), 1, "temporary folders left behind");
        }
    }

    #[test]
    fn default_root_order() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| std::ffi::OsString::from(v))
            }
        };
        let all: &'static [(&str, &str)] = &[
            ("REPLAN_CACHE", "/c"),
            ("XDG_CACHE_HOME", "/x"),
            ("HOME", "/h"),
        ];
        assert_eq!(root_from(env(all)), Some(PathBuf::from("/c")));
        let no_override: &'static [(&str, &str)] = &[
            ("REPLAN_CACHE", ""),
            ("XDG_CACHE_HOME", "/x"),
            ("HOME", "/h"),
        ];
        assert_eq!(
            root_from(env(no_override)),
            Some(PathBuf::from("/x/replan"))
        );
        let home: &'static [(&str, &str)] = &[("HOME", "/h")];
        assert_eq!(
            root_from(env(home)),
            Some(PathBuf::from("/h/.cache/replan"))
        );
        assert_eq!(root_from(env(&[])), None);
        let off: &'static [(&str, &str)] = &[("REPLAN_CACHE", "off"), ("HOME", "/h")];
        assert_eq!(root_from(env(off)), None);
    }
}
