//! The results folder of a run (docs/design.md §6): `config.resolved.toml`, `episodes.csv`,
//! `summary.csv`, `table.md`, `table.tex`, `timings.csv`, plus any figure through
//! [`ResultsDir::write_bytes`].
//!
//! Every write is atomic: a temporary file in the same folder, flushed, then renamed over the
//! target, so a crash never leaves a half-written file. Output is byte-identical for identical
//! inputs: no timestamps, and every floating-point CSV value is written with exactly six decimals
//! (`{:.6}`, e.g. `0.750000`); integers and booleans are written as themselves. JSON output is not
//! affected by that rule (serde_json keeps full precision).

use std::fs;
use std::path::{Path, PathBuf};

use serde::ser::{self, Serialize, Serializer};

use crate::episode::{EpisodeRecord, TimingRecord};
use crate::error::{Error, Result};
use crate::metrics::{Summary, SummaryConfig, summarise_with};
use crate::tables::{Table, TableFormat};

/// Resolved configuration of the run.
pub const CONFIG_FILE: &str = "config.resolved.toml";
/// One row per episode.
pub const EPISODES_FILE: &str = "episodes.csv";
/// One row per (map, global, local, strategy).
pub const SUMMARY_FILE: &str = "summary.csv";
/// The paper-layout table in Markdown.
pub const TABLE_MD_FILE: &str = "table.md";
/// The paper-layout table in LaTeX.
pub const TABLE_TEX_FILE: &str = "table.tex";
/// Wall-clock timings (the only non-reproducible file).
pub const TIMINGS_FILE: &str = "timings.csv";

/// Decimals of every float in the CSV files.
pub const CSV_FLOAT_DECIMALS: usize = 6;

/// A results folder. Created with [`ResultsDir::create`] for writing, or [`ResultsDir::open`]
/// to read an existing one (e.g. `replan table` re-rendering from `episodes.csv`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResultsDir {
    root: PathBuf,
}

impl ResultsDir {
    /// Creates the folder (and its parents). An existing empty folder is used as is; an existing
    /// non-empty folder is refused unless `force`, in which case files are overwritten one by one
    /// and other files in it are left alone.
    ///
    /// # Errors
    /// [`Error::NotEmpty`], [`Error::NotADirectory`], or [`Error::Io`] naming the path.
    pub fn create(path: impl AsRef<Path>, force: bool) -> Result<ResultsDir> {
        let root = path.as_ref().to_path_buf();
        if root.exists() {
            if !root.is_dir() {
                return Err(Error::NotADirectory { path: root });
            }
            let mut entries = fs::read_dir(&root).map_err(|source| Error::Io {
                action: "read folder",
                path: root.clone(),
                source,
            })?;
            if entries.next().is_some() && !force {
                return Err(Error::NotEmpty { path: root });
            }
        } else {
            fs::create_dir_all(&root).map_err(|source| Error::Io {
                action: "create folder",
                path: root.clone(),
                source,
            })?;
        }
        Ok(ResultsDir { root })
    }

    /// Opens an existing folder for reading.
    ///
    /// # Errors
    /// [`Error::NotADirectory`] when the path is missing or not a folder.
    pub fn open(path: impl AsRef<Path>) -> Result<ResultsDir> {
        let root = path.as_ref().to_path_buf();
        if !root.is_dir() {
            return Err(Error::NotADirectory { path: root });
        }
        Ok(ResultsDir { root })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// The path of `name` inside the folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// Writes `bytes` to `name` atomically (for figures and other extra files).
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn write_bytes(&self, name: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.file(name), bytes)
    }

    /// Writes any rows to `name` as CSV (header from serde, floats at six decimals).
    ///
    /// # Errors
    /// [`Error::Csv`] or [`Error::Io`].
    pub fn write_csv<T: Serialize>(&self, name: &str, rows: &[T]) -> Result<()> {
        let path = self.file(name);
        write_atomic(&path, &to_csv(&path, rows)?)
    }

    /// Writes `config.resolved.toml` from any serialisable configuration.
    ///
    /// # Errors
    /// [`Error::Toml`] or [`Error::Io`].
    pub fn write_config<T: Serialize>(&self, config: &T) -> Result<()> {
        let path = self.file(CONFIG_FILE);
        let text = toml::to_string(config).map_err(|source| Error::Toml {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, text.as_bytes())
    }

    /// Writes `episodes.csv`, one row per record, in the given order.
    ///
    /// # Errors
    /// [`Error::Csv`] or [`Error::Io`].
    pub fn write_episodes(&self, records: &[EpisodeRecord]) -> Result<()> {
        let path = self.file(EPISODES_FILE);
        write_atomic(&path, &to_csv(&path, records)?)
    }

    /// Writes `summary.csv`.
    ///
    /// # Errors
    /// [`Error::Csv`] or [`Error::Io`].
    pub fn write_summary(&self, summaries: &[Summary]) -> Result<()> {
        let path = self.file(SUMMARY_FILE);
        write_atomic(&path, &to_csv(&path, summaries)?)
    }

    /// Writes `table.md` and `table.tex`.
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn write_tables(&self, table: &Table) -> Result<()> {
        let md = table.to_string_in(TableFormat::Markdown);
        write_atomic(&self.file(TABLE_MD_FILE), md.as_bytes())?;
        let tex = table.to_string_in(TableFormat::Latex);
        write_atomic(&self.file(TABLE_TEX_FILE), tex.as_bytes())
    }

    /// Writes `timings.csv`.
    ///
    /// # Errors
    /// [`Error::Csv`] or [`Error::Io`].
    pub fn write_timings(&self, timings: &[TimingRecord]) -> Result<()> {
        let path = self.file(TIMINGS_FILE);
        write_atomic(&path, &to_csv(&path, timings)?)
    }

    /// Writes `episodes.csv`, then summarises the records *as written* (floats at six decimals)
    /// and writes `summary.csv`, `table.md` and `table.tex`. Re-rendering later from
    /// `episodes.csv` therefore gives the same bytes. Returns the summaries.
    ///
    /// # Errors
    /// [`Error::Csv`] or [`Error::Io`].
    pub fn write_run(
        &self,
        records: &[EpisodeRecord],
        options: &SummaryConfig,
    ) -> Result<Vec<Summary>> {
        let path = self.file(EPISODES_FILE);
        let bytes = to_csv(&path, records)?;
        write_atomic(&path, &bytes)?;
        let as_written = parse_episodes(&path, &bytes)?;
        let summaries = summarise_with(&as_written, options);
        self.write_summary(&summaries)?;
        self.write_tables(&Table::new(&summaries))?;
        Ok(summaries)
    }

    /// Reads `episodes.csv` of this folder.
    ///
    /// # Errors
    /// See [`read_episodes_csv`].
    pub fn read_episodes(&self) -> Result<Vec<EpisodeRecord>> {
        read_episodes_csv(&self.file(EPISODES_FILE))
    }
}

/// Reads an `episodes.csv` (any file with its header; columns by name).
///
/// # Errors
/// [`Error::Io`] when unreadable, [`Error::Malformed`] for an empty file, [`Error::Csv`] with the
/// line and field for a bad row or a missing or unknown column.
pub fn read_episodes_csv(path: &Path) -> Result<Vec<EpisodeRecord>> {
    let bytes = fs::read(path).map_err(|source| Error::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    parse_episodes(path, &bytes)
}

fn parse_episodes(path: &Path, bytes: &[u8]) -> Result<Vec<EpisodeRecord>> {
    let csv_err = |source| Error::Csv {
        path: path.to_path_buf(),
        source,
    };
    let mut reader = csv::Reader::from_reader(bytes);
    if reader.headers().map_err(csv_err)?.is_empty() {
        return Err(Error::Malformed {
            path: path.to_path_buf(),
            problem: "empty file, expected the episodes.csv header (seed,map,...)".into(),
        });
    }
    reader
        .deserialize()
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(csv_err)
}

/// The records as `episodes.csv` stores them (floats at [`CSV_FLOAT_DECIMALS`]), so that
/// summaries of them equal those of [`ResultsDir::write_run`] without writing a folder.
///
/// # Errors
/// [`Error::Csv`] (does not happen for records the runner made).
pub fn records_as_written(records: &[EpisodeRecord]) -> Result<Vec<EpisodeRecord>> {
    let path = Path::new(EPISODES_FILE);
    parse_episodes(path, &to_csv(path, records)?)
}

/// The CSV bytes of `rows` with a header from serde and floats at [`CSV_FLOAT_DECIMALS`].
fn to_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<Vec<u8>> {
    let csv_err = |source| Error::Csv {
        path: path.to_path_buf(),
        source,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(FixedFloats(r)).map_err(csv_err)?;
    }
    w.into_inner().map_err(|e| Error::Io {
        action: "write",
        path: path.to_path_buf(),
        source: e.into_error(),
    })
}

/// Writes `bytes` to `path` atomically ([`nav_world::write_atomic`]: temporary file in the same
/// folder, flushed, renamed).
///
/// # Errors
/// [`Error::Io`] naming `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    nav_world::write_atomic(path, bytes).map_err(|source| Error::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    })
}

/// Serialises the wrapped value with every `f32`/`f64` as a string with six decimals.
struct FixedFloats<'a, T: ?Sized>(&'a T);

impl<T: Serialize + ?Sized> Serialize for FixedFloats<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize(FixedSer(s))
    }
}

struct FixedSer<S>(S);

struct FixedStruct<S>(S);

impl<S: ser::SerializeStruct> ser::SerializeStruct for FixedStruct<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> std::result::Result<(), S::Error> {
        self.0.serialize_field(key, &FixedFloats(value))
    }
    fn end(self) -> std::result::Result<S::Ok, S::Error> {
        self.0.end()
    }
}

macro_rules! forward {
    ($($name:ident($t:ty)),* $(,)?) => {
        $(fn $name(self, v: $t) -> std::result::Result<S::Ok, S::Error> { self.0.$name(v) })*
    };
}

impl<S: Serializer> Serializer for FixedSer<S> {
    type Ok = S::Ok;
    type Error = S::Error;
    type SerializeSeq = S::SerializeSeq;
    type SerializeTuple = S::SerializeTuple;
    type SerializeTupleStruct = S::SerializeTupleStruct;
    type SerializeTupleVariant = S::SerializeTupleVariant;
    type SerializeMap = S::SerializeMap;
    type SerializeStruct = FixedStruct<S::SerializeStruct>;
    type SerializeStructVariant = S::SerializeStructVariant;

    forward!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_i128(i128),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_u128(u128),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_unit_struct(&'static str),
    );

    fn serialize_f32(self, v: f32) -> std::result::Result<S::Ok, S::Error> {
        self.serialize_f64(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize_str(&format!("{v:.CSV_FLOAT_DECIMALS$}"))
    }
    fn serialize_none(self) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize_none()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize_some(&FixedFloats(v))
    }
    fn serialize_unit(self) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize_unit()
    }
    fn serialize_unit_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
    ) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize_unit_variant(name, index, variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        name: &'static str,
        v: &T,
    ) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize_newtype_struct(name, &FixedFloats(v))
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        v: &T,
    ) -> std::result::Result<S::Ok, S::Error> {
        self.0
            .serialize_newtype_variant(name, index, variant, &FixedFloats(v))
    }
    fn serialize_seq(self, len: Option<usize>) -> std::result::Result<S::SerializeSeq, S::Error> {
        self.0.serialize_seq(len)
    }
    fn serialize_tuple(self, len: usize) -> std::result::Result<S::SerializeTuple, S::Error> {
        self.0.serialize_tuple(len)
    }
    fn serialize_tuple_struct(
        self,
        name: &'static str,
        len: usize,
    ) -> std::result::Result<S::SerializeTupleStruct, S::Error> {
        self.0.serialize_tuple_struct(name, len)
    }
    fn serialize_tuple_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        len: usize,
    ) -> std::result::Result<S::SerializeTupleVariant, S::Error> {
        self.0.serialize_tuple_variant(name, index, variant, len)
    }
    fn serialize_map(self, len: Option<usize>) -> std::result::Result<S::SerializeMap, S::Error> {
        self.0.serialize_map(len)
    }
    fn serialize_struct(
        self,
        name: &'static str,
        len: usize,
    ) -> std::result::Result<Self::SerializeStruct, S::Error> {
        Ok(FixedStruct(self.0.serialize_struct(name, len)?))
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        len: usize,
    ) -> std::result::Result<S::SerializeStructVariant, S::Error> {
        self.0.serialize_struct_variant(name, index, variant, len)
    }
    fn is_human_readable(&self) -> bool {
        self.0.is_human_readable()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::RawEpisode;
    use crate::episode::record::tests::raw;

    fn records() -> Vec<EpisodeRecord> {
        let mut v = Vec::new();
        for (i, s) in ["no-replan", "time-based"].iter().enumerate() {
            for seed in 0..5u64 {
                v.push(EpisodeRecord::from_outcome(RawEpisode {
                    reached_goal: seed % 3 != 0,
                    collided: seed == 3,
                    control_steps: 150 + 37 * seed + i as u64,
                    al_m: 31.0 + seed as f64 / 3.0,
                    nr: seed * i as u64,
                    ..raw(s, seed)
                }));
            }
        }
        v
    }

    #[test]
    fn round_trip_and_byte_identical() {
        let dir = tempfile::tempdir().unwrap();
        let a = ResultsDir::create(dir.path().join("a"), false).unwrap();
        let b = ResultsDir::create(dir.path().join("b"), false).unwrap();
        let recs = records();
        let sa = a.write_run(&recs, &SummaryConfig::default()).unwrap();
        let sb = b.write_run(&recs, &SummaryConfig::default()).unwrap();
        assert_eq!(sa, sb);
        for name in [EPISODES_FILE, SUMMARY_FILE, TABLE_MD_FILE, TABLE_TEX_FILE] {
            let fa = fs::read(a.file(name)).unwrap();
            assert_eq!(fa, fs::read(b.file(name)).unwrap(), "{name}");
            assert!(!fa.is_empty());
        }
        // Re-render from the file: same summaries, same table bytes.
        let back = ResultsDir::open(a.path()).unwrap().read_episodes().unwrap();
        assert_eq!(back.len(), recs.len());
        assert_eq!(back[3].outcome, recs[3].outcome);
        assert_eq!(back[3].seed, recs[3].seed);
        assert!((back[4].spl - recs[4].spl).abs() < 1e-6);
        let again = summarise_with(&back, &SummaryConfig::default());
        assert_eq!(again, sa);
        let md = Table::new(&again).to_string_in(TableFormat::Markdown);
        assert_eq!(md.as_bytes(), fs::read(a.file(TABLE_MD_FILE)).unwrap());
        // No temporary files are left behind.
        let names: Vec<String> = fs::read_dir(a.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    }

    #[test]
    fn summary_csv_has_integer_counts_and_fixed_floats() {
        let dir = tempfile::tempdir().unwrap();
        let rd = ResultsDir::create(dir.path(), false).unwrap();
        rd.write_run(&records(), &SummaryConfig::default()).unwrap();
        let text = fs::read_to_string(rd.file(SUMMARY_FILE)).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert!(header.starts_with(
            "map,global,local,strategy,episodes,successes,collisions,timeouts,sr,sr_lo,sr_hi,cr"
        ));
        let first = lines.next().unwrap();
        assert!(
            first.starts_with("16,dijkstra,dwa,no-replan,5,3,1,1,60.000000,"),
            "{first}"
        );
    }

    #[test]
    fn timings_and_config() {
        #[derive(serde::Serialize)]
        struct Cfg {
            episodes: u32,
            map: String,
        }
        let dir = tempfile::tempdir().unwrap();
        let rd = ResultsDir::create(dir.path(), false).unwrap();
        rd.write_timings(&[TimingRecord {
            seed: 4,
            strategy: "dqn".into(),
            wall_ms: 12.5,
            plan_ms: 0.25,
            control_steps: 300,
            decisions: 120,
            decide_ms: 1.5,
        }])
        .unwrap();
        assert_eq!(
            fs::read_to_string(rd.file(TIMINGS_FILE)).unwrap(),
            "seed,strategy,wall_ms,plan_ms,control_steps,decisions,decide_ms\n4,dqn,12.500000,0.250000,300,120,1.500000\n"
        );
        rd.write_config(&Cfg {
            episodes: 100,
            map: "16".into(),
        })
        .unwrap();
        assert_eq!(
            fs::read_to_string(rd.file(CONFIG_FILE)).unwrap(),
            "episodes = 100\nmap = \"16\"\n"
        );
        rd.write_bytes("fig.svg", b"<svg/>").unwrap();
        assert_eq!(fs::read(rd.file("fig.svg")).unwrap(), b"<svg/>");
    }

    #[test]
    fn create_refuses_non_empty_unless_forced() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run");
        let rd = ResultsDir::create(&path, false).unwrap();
        // Empty existing folder is fine.
        ResultsDir::create(&path, false).unwrap();
        rd.write_bytes("x.txt", b"1").unwrap();
        let err = ResultsDir::create(&path, false).unwrap_err();
        assert!(matches!(&err, Error::NotEmpty { path: p } if *p == path));
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
        // the setting is named, not a front end's flag
        assert!(
            err.to_string().contains("(pass ⟨force⟩ to write into it)")
                && !err.to_string().contains("--force"),
            "{err}"
        );
        ResultsDir::create(&path, true).unwrap();
        let file = path.join("x.txt");
        assert!(matches!(
            ResultsDir::create(&file, true),
            Err(Error::NotADirectory { .. })
        ));
        assert!(matches!(
            ResultsDir::open(path.join("nope")),
            Err(Error::NotADirectory { .. })
        ));
    }

    #[test]
    fn reader_errors_name_the_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let rd = ResultsDir::create(dir.path(), false).unwrap();
        rd.write_episodes(&records()).unwrap();
        let path = rd.file(EPISODES_FILE);
        let text = fs::read_to_string(&path)
            .unwrap()
            .replacen("success", "sucess", 1);
        fs::write(&path, text).unwrap();
        let err = rd.read_episodes().unwrap_err().to_string();
        assert!(
            err.contains("episodes.csv") && err.contains("line: 3") && err.contains("sucess"),
            "{err}"
        );
        fs::write(&path, "").unwrap();
        assert!(matches!(rd.read_episodes(), Err(Error::Malformed { .. })));
        fs::write(&path, "seed,map\n1,16\n").unwrap();
        let err = rd.read_episodes().unwrap_err().to_string();
        assert!(err.contains("missing field"), "{err}");
        let missing = read_episodes_csv(&dir.path().join("none.csv")).unwrap_err();
        assert!(matches!(missing, Error::Io { action: "read", .. }));
    }
}
