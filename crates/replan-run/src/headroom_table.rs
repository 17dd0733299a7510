//! `replan table --headroom RULE,ORACLE`: for every other row X of each block, the share of the
//! SR gap between RULE and ORACLE that X closes, `(SR_X - SR_rule) / (SR_oracle - SR_rule)`,
//! paired on the episode seeds the three share (within each training seed of X), with the
//! two-stage interval of `replan_eval::headroom_share` (docs/metrics.md).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use replan_eval::{
    BootstrapConfig, EpisodeRecord, GroupKey, HeadroomShare, Metric, SeedGroup, Summary,
    TableFormat, headroom_share,
};
use replan_pomdp::SettingError;
use serde::Serialize;

/// One row of the headroom table.
#[derive(Debug, Clone, Serialize)]
pub struct HeadroomRow {
    /// Map label.
    pub map: String,
    /// Global planner.
    pub global: String,
    /// Local planner.
    pub local: String,
    /// The strategy X (a seed group by its base label).
    pub strategy: String,
    /// The share and its parts.
    #[serde(flatten)]
    pub headroom: HeadroomShare,
}

/// Success (0/1) by episode seed of `label` in the block of `key`.
fn successes(records: &[EpisodeRecord], key: &GroupKey, label: &str) -> BTreeMap<u64, f64> {
    records
        .iter()
        .filter(|r| {
            r.map == key.map
                && r.global == key.global
                && r.local == key.local
                && r.strategy == label
        })
        .map(|r| (r.seed, Metric::Success.value(r)))
        .collect()
}

/// The headroom rows of every block that has both `rule` and `oracle`, in table order.
///
/// # Errors
/// `rule` or `oracle` is a training-seed group (they must be single rows), or the same label.
pub fn headroom_rows(
    records: &[EpisodeRecord],
    shown: &[Summary],
    groups: &[SeedGroup],
    (rule, oracle): (&str, &str),
    cfg: &BootstrapConfig,
) -> Result<Vec<HeadroomRow>, SettingError> {
    let setting = || format!("{rule},{oracle}");
    if let Some(g) = groups.iter().find(|g| g.base == rule || g.base == oracle) {
        return Err(SettingError::new(
            "headroom",
            setting(),
            format!(
                "{:?} has several training seeds; the rule and the oracle must be single rows",
                g.base
            ),
        ));
    }
    if rule == oracle {
        return Err(SettingError::new(
            "headroom",
            setting(),
            "expected two different strategies",
        ));
    }
    let mut out = Vec::new();
    for s in shown
        .iter()
        .filter(|s| s.strategy != rule && s.strategy != oracle)
    {
        let key = s.key();
        let (r, o) = (
            successes(records, &key, rule),
            successes(records, &key, oracle),
        );
        if r.is_empty() || o.is_empty() {
            continue;
        }
        let members: Vec<&str> = match groups.iter().find(|g| g.base == s.strategy) {
            Some(g) => g.members.iter().map(|(_, l)| l.as_str()).collect(),
            None => vec![s.strategy.as_str()],
        };
        let per_seed: Vec<Vec<[f64; 3]>> = members
            .iter()
            .map(|m| {
                successes(records, &key, m)
                    .into_iter()
                    .filter_map(|(seed, x)| Some([x, *r.get(&seed)?, *o.get(&seed)?]))
                    .collect()
            })
            .collect();
        if let Some(h) = headroom_share(&per_seed, cfg) {
            out.push(HeadroomRow {
                map: s.map.clone(),
                global: s.global.clone(),
                local: s.local.clone(),
                strategy: s.strategy.clone(),
                headroom: h,
            });
        }
    }
    Ok(out)
}

/// `0.42 [0.30, 0.55]`, or `n/a` without a gap.
fn share_text(h: &HeadroomShare) -> String {
    match (h.share, h.interval) {
        (Some(v), Some(ci)) => format!("{v:.2} [{:.2}, {:.2}]", ci.lo, ci.hi),
        (Some(v), None) => format!("{v:.2}"),
        (None, _) => "n/a".to_owned(),
    }
}

/// The rows as Markdown, LaTeX or CSV, appended to `out` after a blank line.
pub fn render_headroom(
    out: &mut String,
    format: TableFormat,
    (rule, oracle): (&str, &str),
    rows: &[HeadroomRow],
) {
    out.push('\n');
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.6}"));
    match format {
        TableFormat::Csv => {
            out.push_str("map,global,local,strategy,rule,oracle,training_seeds,episodes,gain_pp,gap_pp,share,share_lo,share_hi\n");
            for r in rows {
                let h = &r.headroom;
                let _ = writeln!(
                    out,
                    "{},{},{},{},{rule},{oracle},{},{},{:.6},{:.6},{},{},{}",
                    r.map,
                    r.global,
                    r.local,
                    r.strategy,
                    h.seeds,
                    h.episodes,
                    100.0 * h.gain,
                    100.0 * h.gap,
                    opt(h.share),
                    opt(h.interval.map(|i| i.lo)),
                    opt(h.interval.map(|i| i.hi)),
                );
            }
        }
        TableFormat::Markdown => {
            let _ = writeln!(
                out,
                "Headroom share of the SR gap between {rule} and {oracle}: (SR_X - SR_{rule}) / (SR_{oracle} - SR_{rule}), paired on common episode seeds within each training seed; 95 % two-stage bootstrap interval.\n"
            );
            out.push_str("| Map | Planners | Strategy | Training seeds | Paired episodes | ΔSR vs rule [pp] | Gap rule to oracle [pp] | Headroom share |\n|---|---|---|---|---|---|---|---|\n");
            for r in rows {
                let h = &r.headroom;
                let _ = writeln!(
                    out,
                    "| {} | {} + {} | {} | {} | {} | {:+.1} | {:.1} | {} |",
                    r.map,
                    r.global,
                    r.local,
                    r.strategy,
                    h.seeds,
                    h.episodes,
                    100.0 * h.gain,
                    100.0 * h.gap,
                    share_text(h)
                );
            }
        }
        TableFormat::Latex => {
            out.push_str("\\begin{tabular}{lllrrrrl}\n\\toprule\n");
            out.push_str("Map & Planners & Strategy & Seeds & Episodes & $\\Delta$SR [pp] & Gap [pp] & Headroom share \\\\\n\\midrule\n");
            for r in rows {
                let h = &r.headroom;
                let _ = writeln!(
                    out,
                    "{} & {} + {} & {} & {} & {} & {:+.1} & {:.1} & {} \\\\",
                    r.map,
                    r.global,
                    r.local,
                    r.strategy.replace('_', "\\_"),
                    h.seeds,
                    h.episodes,
                    100.0 * h.gain,
                    100.0 * h.gap,
                    share_text(h)
                );
            }
            out.push_str("\\bottomrule\n\\end{tabular}\n");
        }
    }
}
