//! `replan report` as a job: read one or several results folders (eval folders, sweep folders)
//! and lay them out as one HTML page (replan_figures' `report_html`): per (map, planner pair)
//! the table, the paired differences of SR and CR against a baseline (the project's paired
//! bootstrap; the two-stage bootstrap over training seeds where a strategy has several), the
//! Pareto view and the worst episodes with the `replan view` command for each, optionally
//! written as view pages beside the report. docs/viewer.md describes the page.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use replan_eval::{
    BootstrapConfig, EpisodeRecord, Metric, Outcome, SummaryConfig, mean, paired_difference,
    paired_seed_difference, paired_values, summarise_with,
};
use replan_figures::{
    Est, ForestPanel, ForestRow, ReportBlock, ReportData, ReportRow, WorstEpisode,
};
use replan_pomdp::{EnvLayer, EnvText, SettingError};

use crate::job::{JobError, Reporter};
use crate::table_job::records_of;
use crate::view_job::ViewRequest;

/// The report as the user asks for it.
#[derive(Debug, Clone)]
pub struct ReportRequest {
    /// Results or sweep folders.
    pub dirs: Vec<PathBuf>,
    /// The strategy the others are compared with [default: time-based where a block has it,
    /// else the block's first strategy].
    pub baseline: Option<String>,
    /// View pages to write beside the report for the worst episodes (0: commands only).
    pub views: usize,
}

/// One record with the row it belongs to and its training seed label, if any.
struct Tagged {
    rec: EpisodeRecord,
    row: String,
    member: Option<String>,
    /// The DQN model the folder names, resolved to a file that exists.
    model: Option<PathBuf>,
}

/// The rendered page and the view pages to write beside it (relative path, HTML).
#[derive(Debug, Clone)]
pub struct ReportOutput {
    pub html: String,
    /// The forest plot alone.
    pub forest_svg: String,
    pub views: Vec<(String, String)>,
    pub blocks: usize,
}

fn bad(e: impl std::fmt::Display) -> JobError {
    JobError::Input(e.to_string())
}

/// The model a folder's `config.resolved.toml` names (`model = "..."`), when that file or its
/// `model.safetensors` exists relative to the folder's parent or the working directory.
fn folder_model(dir: &Path) -> Option<PathBuf> {
    let text = std::fs::read_to_string(dir.join(replan_eval::CONFIG_FILE)).ok()?;
    let value: toml::Value = toml::from_str(&text).ok()?;
    fn find(v: &toml::Value) -> Option<String> {
        match v {
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| match v {
                toml::Value::String(s) if k == "model" => Some(s.clone()),
                other => find(other),
            }),
            toml::Value::Array(a) => a.iter().find_map(find),
            _ => None,
        }
    }
    let name = find(&value)?;
    let bases = [
        dir.parent().map(Path::to_path_buf).unwrap_or_default(),
        PathBuf::new(),
    ];
    bases.iter().find_map(|b| {
        let p = b.join(&name);
        let file = if p.is_dir() {
            p.join("model.safetensors")
        } else {
            p
        };
        file.is_file().then_some(file)
    })
}

fn dir_name(d: &Path) -> String {
    d.file_name().map_or_else(
        || d.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

impl ReportRequest {
    /// Reads the folders and renders the page (nothing is written).
    ///
    /// # Errors
    /// A folder that is not a results or sweep folder, a baseline no block has.
    pub fn run(&self, reporter: &dyn Reporter) -> Result<ReportOutput, JobError> {
        if self.dirs.is_empty() {
            return Err(bad("⟨dir⟩: expected at least one results folder"));
        }
        let mut tagged: Vec<Tagged> = Vec::new();
        let mut notes = Vec::new();
        let mut per_dir_keys: Vec<Vec<(String, String, String, String)>> = Vec::new();
        for dir in &self.dirs {
            let (rows, warning) = records_of(dir).map_err(|e| {
                bad(format!(
                    "⟨dir⟩ {}: not a results folder of replan eval or sweep ({e})",
                    dir.display()
                ))
            })?;
            if let Some(w) = warning {
                notes.push(format!("{}: {w}", dir.display()));
            }
            let model = folder_model(dir);
            let mut keys = Vec::new();
            for rec in rows.records {
                let group = rows
                    .groups
                    .iter()
                    .find(|g| g.members.iter().any(|(_, l)| *l == rec.strategy));
                let (row, member) = match group {
                    Some(g) => (g.base.clone(), Some(rec.strategy.clone())),
                    None => (rec.strategy.clone(), None),
                };
                let key = (
                    rec.map.clone(),
                    rec.global.clone(),
                    rec.local.clone(),
                    row.clone(),
                );
                if !keys.contains(&key) {
                    keys.push(key);
                }
                tagged.push(Tagged {
                    rec,
                    row,
                    member,
                    model: model.clone(),
                });
            }
            per_dir_keys.push(keys);
        }
        // The same row in several eval folders: one training seed per folder.
        let mut count: BTreeMap<&(String, String, String, String), usize> = BTreeMap::new();
        for keys in &per_dir_keys {
            for k in keys {
                *count.entry(k).or_default() += 1;
            }
        }
        let repeated: Vec<(String, String, String, String)> = count
            .into_iter()
            .filter(|(_, n)| *n > 1)
            .map(|(k, _)| k.clone())
            .collect();
        self.tag_repeated(&mut tagged, &repeated)?;
        let cfg = BootstrapConfig::default();
        let mut blocks_keys: Vec<(String, String, String)> = Vec::new();
        for t in &tagged {
            let k = (t.rec.map.clone(), t.rec.global.clone(), t.rec.local.clone());
            if !blocks_keys.contains(&k) {
                blocks_keys.push(k);
            }
        }
        if let Some(b) = &self.baseline
            && !tagged.iter().any(|t| t.row == *b)
        {
            return Err(SettingError::new("baseline", b, "no folder has this strategy").into());
        }
        let mut blocks = Vec::new();
        let mut sr_rows = Vec::new();
        let mut cr_rows = Vec::new();
        let mut views = Vec::new();
        for (map, global, local) in &blocks_keys {
            let members: Vec<&Tagged> = tagged
                .iter()
                .filter(|t| t.rec.map == *map && t.rec.global == *global && t.rec.local == *local)
                .collect();
            let mut row_names: Vec<String> = Vec::new();
            for t in &members {
                if !row_names.contains(&t.row) {
                    row_names.push(t.row.clone());
                }
            }
            let baseline = match &self.baseline {
                Some(b) if row_names.contains(b) => b.clone(),
                _ if row_names.iter().any(|r| r == "time-based") => "time-based".to_owned(),
                _ => row_names[0].clone(),
            };
            let of_row = |name: &str| -> Vec<&Tagged> {
                members.iter().copied().filter(|t| t.row == name).collect()
            };
            let base = of_row(&baseline);
            let mut rows = Vec::new();
            for name in &row_names {
                let ts = of_row(name);
                rows.push(report_row(name, &ts, &cfg));
                if *name == baseline {
                    continue;
                }
                let block_label = format!("{map} {global}+{local}");
                for (metric, out) in [
                    (Metric::Success, &mut sr_rows),
                    (Metric::Collision, &mut cr_rows),
                ] {
                    if let Some(r) =
                        forest_row(&block_label, name, &baseline, &ts, &base, metric, &cfg)
                    {
                        out.push(r);
                    }
                }
            }
            let worst = worst_episodes(map, global, local, &baseline, &row_names, &members);
            blocks.push(ReportBlock {
                map: map.clone(),
                global: global.clone(),
                local: local.clone(),
                baseline,
                rows,
                worst,
            });
        }
        // View pages for the first worst episodes (the rules' and models that resolve).
        let mut written = 0;
        for b in &mut blocks {
            for w in &mut b.worst {
                if written >= self.views {
                    break;
                }
                let model = tagged
                    .iter()
                    .find(|t| t.row == w.strategy && t.rec.seed == w.seed)
                    .and_then(|t| t.model.clone());
                if w.strategy == "dqn" && model.is_none() {
                    continue;
                }
                let env = EnvLayer::parse(EnvText {
                    map: Some(&b.map),
                    global: Some(&b.global),
                    local: Some(&b.local),
                    ..EnvText::default()
                });
                let Ok(env) = env else { continue };
                let req = ViewRequest {
                    env: env.finish(),
                    seed: w.seed,
                    strategies: format!("{},{}", w.strategy, b.baseline),
                    model,
                };
                match req.run(reporter) {
                    Ok(out) => {
                        let name = format!(
                            "views/map{}-{}-{}-seed{}-{}.html",
                            b.map, b.global, b.local, w.seed, w.strategy
                        )
                        .replace([':', '=', '/', ' '], "_")
                        .replacen("views_", "views/", 1);
                        w.link = Some(name.clone());
                        views.push((name, out.html));
                        written += 1;
                    }
                    Err(e) => reporter.note(&format!("view of seed {}: {e}", w.seed)),
                }
            }
        }
        let forest = vec![
            ForestPanel {
                title: "SR difference [pp]".into(),
                higher_is_better: true,
                rows: sr_rows,
            },
            ForestPanel {
                title: "CR difference [pp]".into(),
                higher_is_better: false,
                rows: cr_rows,
            },
        ];
        let data = ReportData {
            sources: self.dirs.iter().map(|d| d.display().to_string()).collect(),
            blocks,
            forest,
            notes,
        };
        Ok(ReportOutput {
            html: replan_figures::report_html(&data),
            forest_svg: replan_figures::forest_svg(&data.forest),
            views,
            blocks: data.blocks.len(),
        })
    }

    /// Gives every record of a row found in several eval folders its folder as training seed.
    fn tag_repeated(
        &self,
        tagged: &mut [Tagged],
        repeated: &[(String, String, String, String)],
    ) -> Result<(), JobError> {
        if repeated.is_empty() {
            return Ok(());
        }
        // Records were pushed folder by folder; re-read the order from the folders' sizes.
        let mut start = 0;
        for dir in &self.dirs {
            let (rows, _) = records_of(dir).map_err(bad)?;
            let n = rows.records.len();
            for t in &mut tagged[start..start + n] {
                let key = (
                    t.rec.map.clone(),
                    t.rec.global.clone(),
                    t.rec.local.clone(),
                    t.row.clone(),
                );
                if t.member.is_none() && repeated.contains(&key) {
                    t.member = Some(dir_name(dir));
                }
            }
            start += n;
        }
        Ok(())
    }
}

fn est(e: replan_eval::Estimate) -> Est {
    Est {
        point: e.point,
        lo: e.lo,
        hi: e.hi,
    }
}

fn member_names(ts: &[&Tagged]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for t in ts {
        if let Some(m) = &t.member
            && !names.contains(m)
        {
            names.push(m.clone());
        }
    }
    names
}

fn report_row(name: &str, ts: &[&Tagged], _cfg: &BootstrapConfig) -> ReportRow {
    let pooled: Vec<EpisodeRecord> = ts
        .iter()
        .map(|t| EpisodeRecord {
            strategy: name.to_owned(),
            ..t.rec.clone()
        })
        .collect();
    let summaries = summarise_with(&pooled, &SummaryConfig::default());
    let s = &summaries[0];
    let names = member_names(ts);
    let seeds = names
        .iter()
        .map(|m| {
            let recs: Vec<&EpisodeRecord> = ts
                .iter()
                .filter(|t| t.member.as_ref() == Some(m))
                .map(|t| &t.rec)
                .collect();
            let avg = |metric: Metric, k: f64| {
                let v: Vec<f64> = recs.iter().map(|r| metric.value(r) * k).collect();
                mean(&v).unwrap_or(f64::NAN)
            };
            (
                m.clone(),
                avg(Metric::Success, 100.0),
                avg(Metric::Collision, 100.0),
                avg(Metric::Sgt, 1.0),
                avg(Metric::Nr, 1.0),
            )
        })
        .collect();
    ReportRow {
        strategy: name.to_owned(),
        episodes: s.episodes,
        training_seeds: names.len(),
        sr: est(s.estimate(Metric::Success)),
        cr: est(s.estimate(Metric::Collision)),
        sgt: est(s.estimate(Metric::Sgt)),
        spl: est(s.estimate(Metric::Spl)),
        nr: est(s.estimate(Metric::Nr)),
        seeds,
    }
}

fn sample(ts: &[&Tagged], metric: Metric) -> Vec<(u64, f64)> {
    ts.iter()
        .map(|t| (t.rec.seed, metric.value(&t.rec) * 100.0))
        .collect()
}

/// `name - baseline` of a rate in percentage points: the paired bootstrap over common seeds, or
/// for a strategy with training seeds the two-stage bootstrap with one dot per seed.
fn forest_row(
    block: &str,
    name: &str,
    baseline: &str,
    ts: &[&Tagged],
    base: &[&Tagged],
    metric: Metric,
    cfg: &BootstrapConfig,
) -> Option<ForestRow> {
    let b = sample(base, metric);
    let names = member_names(ts);
    let label = format!("{name} − {baseline}");
    if names.len() > 1 {
        let per: Vec<Vec<(u64, f64)>> = names
            .iter()
            .map(|m| {
                let of: Vec<&Tagged> = ts
                    .iter()
                    .copied()
                    .filter(|t| t.member.as_ref() == Some(m))
                    .collect();
                sample(&of, metric)
            })
            .collect();
        let a: Vec<&[(u64, f64)]> = names.iter().map(|_| b.as_slice()).collect();
        let bs: Vec<&[(u64, f64)]> = per.iter().map(Vec::as_slice).collect();
        let agg = paired_seed_difference(&a, &bs, cfg)?;
        let seeds = per
            .iter()
            .filter_map(|x| mean(&paired_values(&b, x)))
            .collect();
        return Some(ForestRow {
            block: block.to_owned(),
            label: format!("{label} ({} seeds)", names.len()),
            mean: agg.mean,
            lo: agg.interval.lo,
            hi: agg.interval.hi,
            pairs: agg.episodes,
            seeds,
        });
    }
    let d = paired_difference(&sample(ts, metric), &b, cfg)?;
    Some(ForestRow {
        block: block.to_owned(),
        label,
        mean: d.mean,
        lo: d.lo,
        hi: d.hi,
        pairs: d.pairs,
        seeds: Vec::new(),
    })
}

/// Per strategy other than the baseline: its first two collisions and time-outs where the
/// baseline succeeded, and its two largest regrets (baseline SGT - its SGT on the same seed).
fn worst_episodes(
    map: &str,
    global: &str,
    local: &str,
    baseline: &str,
    rows: &[String],
    members: &[&Tagged],
) -> Vec<WorstEpisode> {
    let base: BTreeMap<u64, &EpisodeRecord> = members
        .iter()
        .filter(|t| t.row == baseline)
        .map(|t| (t.rec.seed, &t.rec))
        .collect();
    let command = |strategy: &str, seed: u64, model: bool| {
        format!(
            "replan view --map {map} --global {global} --local {local} --seed {seed} --strategy {strategy},{baseline}{} --out view-{seed}.html",
            if model { " --model MODEL" } else { "" }
        )
    };
    let mut out = Vec::new();
    for name in rows.iter().filter(|r| *r != baseline) {
        let ts: Vec<&Tagged> = members.iter().copied().filter(|t| t.row == *name).collect();
        let mut seen = Vec::new();
        let mut push = |t: &Tagged, kind: &str, detail: String, out: &mut Vec<WorstEpisode>| {
            if seen.contains(&(t.rec.seed, t.member.clone())) {
                return;
            }
            seen.push((t.rec.seed, t.member.clone()));
            let member = t
                .member
                .as_ref()
                .map(|m| format!(" (training seed {m})"))
                .unwrap_or_default();
            out.push(WorstEpisode {
                strategy: name.clone(),
                seed: t.rec.seed,
                kind: kind.to_owned(),
                detail: format!("{detail}{member}"),
                command: command(name, t.rec.seed, name == "dqn" && t.model.is_none()),
                link: None,
            });
        };
        let base_ok = |t: &Tagged| {
            base.get(&t.rec.seed)
                .is_some_and(|b| b.outcome == Outcome::Success)
        };
        for (kind, outcome) in [
            ("collision", Outcome::Collision),
            ("timeout", Outcome::Timeout),
        ] {
            for t in ts
                .iter()
                .filter(|t| t.rec.outcome == outcome && base_ok(t))
                .take(2)
            {
                push(
                    t,
                    kind,
                    format!(
                        "{} at step {} where {baseline} succeeded",
                        kind, t.rec.control_steps
                    ),
                    &mut out,
                );
            }
        }
        let mut regrets: Vec<(f64, &Tagged)> = ts
            .iter()
            .filter_map(|t| base.get(&t.rec.seed).map(|b| (b.sgt - t.rec.sgt, *t)))
            .filter(|(r, _)| *r > 0.0)
            .collect();
        // Largest first; seed order breaks ties so the list is deterministic.
        regrets.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.rec.seed.cmp(&b.1.rec.seed)));
        for (r, t) in regrets.into_iter().take(2) {
            let b = base[&t.rec.seed];
            push(
                t,
                "regret",
                format!(
                    "SGT {:.2} against {baseline}'s {:.2} (regret {r:.2})",
                    t.rec.sgt, b.sgt
                ),
                &mut out,
            );
        }
    }
    out
}
