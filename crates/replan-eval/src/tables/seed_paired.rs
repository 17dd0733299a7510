//! Paired differences A - B when A or B (or both) are trained with several seeds: per block, the
//! episodes are paired within each training seed on common episode seeds and aggregated with the
//! two-stage bootstrap ([`paired_seed_difference`]); a side without training seeds (a rule, a
//! single model) is the same sample for every seed. SR and CR also get the exact McNemar test
//! pooled over the pairs of all seeds and a sign test over seeds (see `paired.rs` for what each
//! one conditions on).

use super::paired::{PairedRow, paired_rows};
use crate::episode::EpisodeRecord;
use crate::metrics::SeedGroup;
use crate::metrics::{GroupKey, Metric, Summary};
use crate::stats::{BootstrapConfig, PairedDifference};
use crate::stats::{mcnemar, paired_outcomes, sign_test};
use crate::stats::{paired_seed_difference, paired_values};

/// One side of a paired comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairSide<'a> {
    /// A row label without training seeds: the same sample for every seed.
    Label(&'a str),
    /// The per-seed rows of a training entry.
    Seeds(&'a SeedGroup),
}

impl PairSide<'_> {
    /// The row label for training seed `seed`.
    fn label(&self, seed: u64) -> Option<&str> {
        match self {
            PairSide::Label(l) => Some(l),
            PairSide::Seeds(g) => g.label_of(seed),
        }
    }
}

/// Errors of [`paired_seed_rows`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SeedPairError {
    /// Both sides are trained, with different training seeds.
    #[error(
        "{a} has training seeds {a_seeds:?} but {b} has {b_seeds:?}; expected the same seeds to pair within each"
    )]
    SeedsDiffer {
        /// Side A's base label.
        a: String,
        /// Its training seeds.
        a_seeds: Vec<u64>,
        /// Side B's base label.
        b: String,
        /// Its training seeds.
        b_seeds: Vec<u64>,
    },
}

/// The paired rows of `a` - `b` in every block of `summaries` (the per-seed summaries, blocks in
/// their order) where both have common episodes in at least one training seed; each difference is
/// scaled to its shown unit ([`Metric::display`]) and `pairs` counts the pairs of all seeds. A
/// training seed missing on either side in a block (its job not done) is left out of that block.
/// Without a seed group on either side this is exactly [`paired_rows`].
///
/// # Errors
/// [`SeedPairError::SeedsDiffer`] when both sides are seed groups with different seed sets.
pub fn paired_seed_rows(
    records: &[EpisodeRecord],
    summaries: &[Summary],
    a: PairSide<'_>,
    b: PairSide<'_>,
    cfg: &BootstrapConfig,
) -> Result<Vec<PairedRow>, SeedPairError> {
    let seeds = match (a, b) {
        (PairSide::Label(x), PairSide::Label(y)) => {
            return Ok(paired_rows(records, summaries, x, y, cfg));
        }
        (PairSide::Seeds(g), PairSide::Label(_)) | (PairSide::Label(_), PairSide::Seeds(g)) => {
            g.seeds()
        }
        (PairSide::Seeds(ga), PairSide::Seeds(gb)) => {
            let (mut sa, mut sb) = (ga.seeds(), gb.seeds());
            sa.sort_unstable();
            sb.sort_unstable();
            if sa != sb {
                return Err(SeedPairError::SeedsDiffer {
                    a: ga.base.clone(),
                    a_seeds: ga.seeds(),
                    b: gb.base.clone(),
                    b_seeds: gb.seeds(),
                });
            }
            ga.seeds()
        }
    };
    let blocks = super::paired::blocks_of(summaries);
    Ok(blocks
        .into_iter()
        .filter_map(|block| block_row(records, block, a, b, &seeds, cfg))
        .collect())
}

/// `(episode seed, value)` pairs of one row in one block.
type Sample = Vec<(u64, f64)>;

/// The sample of `metric` for row `label` in `block`.
fn sample(records: &[EpisodeRecord], block: &GroupKey, label: &str, metric: Metric) -> Sample {
    records
        .iter()
        .filter(|r| block.holds(r, label))
        .map(|r| (r.seed, metric.value(r)))
        .collect()
}

fn block_row(
    records: &[EpisodeRecord],
    block: GroupKey,
    a: PairSide<'_>,
    b: PairSide<'_>,
    seeds: &[u64],
    cfg: &BootstrapConfig,
) -> Option<PairedRow> {
    // the row labels of A and B per training seed with common episodes in this block
    let labels: Vec<(&str, &str)> = seeds
        .iter()
        .filter_map(|&s| Some((a.label(s)?, b.label(s)?)))
        .filter(|(la, lb)| {
            let m = Metric::Success;
            !paired_values(
                &sample(records, &block, la, m),
                &sample(records, &block, lb, m),
            )
            .is_empty()
        })
        .collect();
    if labels.is_empty() {
        return None;
    }
    // per metric of Metric::ALL: the samples of A and of B, one per training seed
    let per_metric: Vec<(Vec<Sample>, Vec<Sample>)> = Metric::ALL
        .iter()
        .map(|&m| {
            labels
                .iter()
                .map(|(la, lb)| {
                    (
                        sample(records, &block, la, m),
                        sample(records, &block, lb, m),
                    )
                })
                .unzip()
        })
        .collect();
    let mut diffs = Vec::with_capacity(Metric::ALL.len());
    for ((sa, sb), m) in per_metric.iter().zip(Metric::ALL) {
        let ra: Vec<&[(u64, f64)]> = sa.iter().map(Vec::as_slice).collect();
        let rb: Vec<&[(u64, f64)]> = sb.iter().map(Vec::as_slice).collect();
        // paired_seed_difference gives its second argument minus its first: A - B
        let d = paired_seed_difference(&rb, &ra, cfg)?;
        let k = m.display().scale;
        diffs.push(PairedDifference {
            pairs: d.episodes,
            mean: d.mean * k,
            lo: d.interval.lo * k,
            hi: d.interval.hi * k,
        });
    }
    // McNemar pooled over the pairs of all seeds; sign test over the per-seed mean differences
    let tests = |k: usize| {
        let (sa, sb) = &per_metric[k];
        let mut pooled = Vec::new();
        let mut per_seed = Vec::new();
        for (x, y) in sa.iter().zip(sb) {
            let bools = |v: &[(u64, f64)]| -> Vec<(u64, bool)> {
                v.iter().map(|&(s, x)| (s, x > 0.5)).collect()
            };
            pooled.extend(paired_outcomes(&bools(x), &bools(y)));
            let d = paired_values(y, x);
            per_seed.push(d.iter().sum::<f64>() / d.len() as f64);
        }
        (mcnemar(&pooled), sign_test(&per_seed))
    };
    let (sr_test, sr_sign) = tests(Metric::Success as usize);
    let (cr_test, cr_sign) = tests(Metric::Collision as usize);
    Some(PairedRow {
        key: block,
        diffs,
        sr_test,
        cr_test,
        sr_sign: Some(sr_sign),
        cr_sign: Some(cr_sign),
        seeds: Some(labels.len()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::RawEpisode;
    use crate::episode::record::tests::raw;
    use crate::metrics::{SummaryConfig, summarise_with};
    use crate::stats::two_stage_bootstrap;
    use crate::tables::TableFormat;
    use crate::tables::render_paired;

    /// `dqn-t0..2` on episode seeds 0..10 (seed t succeeds on episodes >= 2 t, so SR 100, 80,
    /// 60 %) and a rule that succeeds on episodes >= 3 (SR 70 %).
    fn records() -> (Vec<EpisodeRecord>, SeedGroup) {
        let mut v = Vec::new();
        for e in 0..10u64 {
            v.push(EpisodeRecord::from_outcome(RawEpisode {
                reached_goal: e >= 3,
                ..raw("time-based", e)
            }));
        }
        for t in 0..3u64 {
            for e in 0..10u64 {
                v.push(EpisodeRecord::from_outcome(RawEpisode {
                    reached_goal: e >= 2 * t,
                    nr: t,
                    ..raw(&format!("dqn-t{t}"), e)
                }));
            }
        }
        let g = SeedGroup {
            base: "dqn".into(),
            members: (0..3).map(|t| (t, format!("dqn-t{t}"))).collect(),
        };
        (v, g)
    }

    #[test]
    fn seeds_against_a_rule() {
        let (recs, g) = records();
        let summaries = summarise_with(&recs, &SummaryConfig::default());
        let cfg = BootstrapConfig::default();
        let a = PairSide::Seeds(&g);
        let b = PairSide::Label("time-based");
        let rows = paired_seed_rows(&recs, &summaries, a, b, &cfg).unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!((r.seeds, r.diffs[0].pairs), (Some(3), 30));
        // SR per seed: +30, +10, -10 pp; mean +10 pp
        assert!((r.diffs[0].mean - 10.0).abs() < 1e-9, "{:?}", r.diffs[0]);
        // the interval is the two-stage bootstrap of the per-seed paired differences
        let d: Vec<Vec<f64>> = (0..3u64)
            .map(|t| {
                (0..10u64)
                    .map(|e| f64::from(u8::from(e >= 2 * t)) - f64::from(u8::from(e >= 3)))
                    .collect()
            })
            .collect();
        let groups: Vec<&[f64]> = d.iter().map(Vec::as_slice).collect();
        let direct = two_stage_bootstrap(&groups, &cfg).unwrap();
        assert!((r.diffs[0].lo - 100.0 * direct.interval.lo).abs() < 1e-9);
        assert!((r.diffs[0].hi - 100.0 * direct.interval.hi).abs() < 1e-9);
        // NR per episode: 0, 1, 2 minus 3 -> mean -2
        assert!((r.diffs[5].mean + 2.0).abs() < 1e-12);
        // pooled McNemar: seed 0 wins episodes 0..3, seed 1 episode 2; seed 2 loses episode 3
        assert_eq!(
            (r.sr_test.pairs, r.sr_test.a_only, r.sr_test.b_only),
            (30, 4, 1)
        );
        let sign = r.sr_sign.unwrap();
        assert_eq!((sign.seeds, sign.a_higher, sign.b_higher), (3, 2, 1));
        assert_eq!(sign.p_value, 1.0);
        let cr = r.cr_sign.unwrap();
        assert_eq!((cr.a_higher, cr.b_higher), (0, 0));
        // mirrored
        let m = paired_seed_rows(&recs, &summaries, b, a, &cfg).unwrap();
        assert!((m[0].diffs[0].mean + 10.0).abs() < 1e-9);
        assert_eq!(m[0].sr_sign.unwrap().a_higher, 1);
        // rendered with the seed columns
        let mut md = String::new();
        render_paired(&mut md, TableFormat::Markdown, "dqn", "time-based", &rows);
        assert!(md.contains("over training seeds"), "{md}");
        assert!(
            md.contains("| 16 | dijkstra + dwa | 3 | 30 | +10.0 ["),
            "{md}"
        );
        assert!(md.contains("| 2/1 (1.000) | 0/0 (1.000) |"), "{md}");
        let mut csv = String::new();
        render_paired(&mut csv, TableFormat::Csv, "dqn", "time-based", &rows);
        assert!(
            csv.contains("16,dijkstra,dwa,dqn,time-based,3,sr_sign_seeds,2,1,1.000000e0"),
            "{csv}"
        );
    }

    #[test]
    fn two_groups_need_the_same_seeds_and_labels_fall_back() {
        let (recs, g) = records();
        let summaries = summarise_with(&recs, &SummaryConfig::default());
        let cfg = BootstrapConfig::default();
        let other = SeedGroup {
            base: "dqn-per-td".into(),
            members: vec![(0, "dqn-t0".into()), (5, "x".into())],
        };
        let err = paired_seed_rows(
            &recs,
            &summaries,
            PairSide::Seeds(&g),
            PairSide::Seeds(&other),
            &cfg,
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "dqn has training seeds [0, 1, 2] but dqn-per-td has [0, 5]; expected the same seeds to pair within each"
        );
        // a group against itself: zero everywhere, every seed tied
        let same = paired_seed_rows(
            &recs,
            &summaries,
            PairSide::Seeds(&g),
            PairSide::Seeds(&g),
            &cfg,
        )
        .unwrap();
        assert_eq!(same[0].diffs[0].mean, 0.0);
        assert_eq!(same[0].sr_sign.unwrap().p_value, 1.0);
        // two plain labels: the old rows
        let plain = paired_seed_rows(
            &recs,
            &summaries,
            PairSide::Label("dqn-t0"),
            PairSide::Label("time-based"),
            &cfg,
        )
        .unwrap();
        assert_eq!(
            plain,
            paired_rows(&recs, &summaries, "dqn-t0", "time-based", &cfg)
        );
        assert_eq!(plain[0].seeds, None);
    }
}
