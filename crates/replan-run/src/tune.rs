//! `replan tune`: a grid over a strategy's parameters, evaluated as a sweep (same folders,
//! shards and resume), then compared with the Nav2 default and the time-based rule: paired
//! intervals, replans per minute, the Pareto front of SR against replans per minute, and a
//! recommended value.
//!
//! The recommendation maximises the success rate averaged over the maps; ties (within 1e-9)
//! go to fewer replans per minute.

use replan_pomdp::SettingError;
use replan_strategies::StrategySpec;

use replan_eval::EpisodeRecord;
use replan_eval::{BootstrapConfig, PairedDifference};
use replan_eval::{GroupKey, Metric, Summary, paired_metric_difference};

/// Largest number of grid points `replan tune` accepts.
pub const MAX_GRID: usize = 1000;

/// One `--param name=start:stop:step` (both ends included).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamRange {
    pub name: String,
    pub values: Vec<f64>,
}

impl ParamRange {
    /// Parses `name=start:stop:step`, `name=a,b,c` or `name=value`.
    ///
    /// # Errors
    /// A one-line message saying what was expected.
    pub fn parse(s: &str) -> Result<ParamRange, String> {
        let bad = |why: &str| {
            format!("{s:?}: {why} (expected NAME=START:STOP:STEP, e.g. seconds=2:30:2)")
        };
        let (name, spec) = s.split_once('=').ok_or_else(|| bad("no '='"))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("empty name"));
        }
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("{:?} is not a number", t.trim())))
        };
        let values = if spec.contains(':') {
            let parts: Vec<&str> = spec.split(':').collect();
            let [a, b, c] = parts[..] else {
                return Err(bad("a range has three parts"));
            };
            let (start, stop, step) = (num(a)?, num(b)?, num(c)?);
            if step <= 0.0 {
                return Err(bad("the step must be > 0"));
            }
            if stop < start {
                return Err(bad("stop is below start"));
            }
            let n = ((stop - start) / step + 1e-9).floor();
            if n + 1.0 > MAX_GRID as f64 {
                return Err(bad(&format!("more than {MAX_GRID} values")));
            }
            // start + k step, rounded to 12 significant digits so 0.1 steps print as typed
            (0..=n as usize)
                .map(|k| round12(start + k as f64 * step))
                .collect()
        } else {
            spec.split(',').map(num).collect::<Result<Vec<_>, _>>()?
        };
        Ok(ParamRange {
            name: name.to_owned(),
            values,
        })
    }
}

fn round12(v: f64) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let digits = 12 - (v.abs().log10().floor() as i32) - 1;
    let f = 10f64.powi(digits);
    (v * f).round() / f
}

/// The strategies of the grid (cartesian product, the first range varying slowest).
/// `fixed`: the parameter keys written in the strategy (`nav2-rate:hz=3` fixes `hz`, see
/// [`replan_strategies::written_params`]). Each point sets all its values, then is checked
/// once (`min_speed` below `max_speed` ...).
///
/// # Errors
/// A parameter given in two `--param`s, or both fixed in the strategy and tuned; a parameter
/// the strategy does not have, or a value (or a combination) it refuses.
pub fn grid(
    base: &StrategySpec,
    fixed: &[String],
    ranges: &[ParamRange],
) -> Result<Vec<StrategySpec>, String> {
    for (i, r) in ranges.iter().enumerate() {
        if ranges[..i].iter().any(|q| q.name == r.name) {
            return Err(format!(
                "{} given twice (one {} per parameter; list the values in one: {}=A,B,C)",
                r.name,
                SettingError::refer("param"),
                r.name
            ));
        }
        if fixed.contains(&r.name) {
            return Err(format!(
                "{} is fixed in the strategy ({base}) and tuned at once; drop it from one of them",
                r.name
            ));
        }
    }
    let total = ranges
        .iter()
        .try_fold(1usize, |n, r| n.checked_mul(r.values.len()))
        .filter(|n| *n <= MAX_GRID);
    let Some(total) = total else {
        return Err(format!("more than {MAX_GRID} grid points"));
    };
    let mut out = Vec::with_capacity(total);
    // The point's index in mixed radix: the last range varies fastest.
    for k in 0..total {
        let mut rest = k;
        let mut pairs = vec![(String::new(), 0.0); ranges.len()];
        for (j, r) in ranges.iter().enumerate().rev() {
            let n = r.values.len();
            pairs[j] = (r.name.clone(), r.values[rest % n]);
            rest /= n;
        }
        out.push(base.with_params(&pairs).map_err(|e| e.to_string())?);
    }
    Ok(out)
}

/// One grid point on one map, against the two references.
#[derive(Debug, Clone)]
pub struct TuneRow {
    pub map: String,
    pub strategy: String,
    /// The point's summary (SR, CR, SGT, NR with their intervals).
    pub summary: Summary,
    /// Replans per minute of simulated time.
    pub replans_per_min: f64,
    /// SR (percentage points) and SGT differences against the Nav2 default.
    pub vs_default: [Option<PairedDifference>; 2],
    /// The same against the time-based rule.
    pub vs_time: [Option<PairedDifference>; 2],
}

/// Replans per minute over `records` of one group.
pub fn replans_per_minute(records: &[&EpisodeRecord]) -> f64 {
    let nr: u64 = records.iter().map(|r| r.nr).sum();
    let minutes: f64 = records.iter().map(|r| r.at_s).sum::<f64>() / 60.0;
    if minutes > 0.0 {
        nr as f64 / minutes
    } else {
        0.0
    }
}

/// The rows of `strategies` (labels) on every map of `summaries`, with paired differences
/// against `default` and `time` (labels).
pub fn analyse(
    records: &[EpisodeRecord],
    summaries: &[Summary],
    strategies: &[String],
    default: &str,
    time: &str,
) -> Vec<TuneRow> {
    let cfg = BootstrapConfig::default();
    let mut rows = Vec::new();
    for s in summaries
        .iter()
        .filter(|s| strategies.contains(&s.strategy))
    {
        let key = s.key();
        let against = |other: &str| {
            let o = GroupKey {
                strategy: other.to_owned(),
                ..key.clone()
            };
            let d = |m: Metric, scale: f64| {
                paired_metric_difference(records, &key, &o, m, &cfg).map(|p| PairedDifference {
                    mean: p.mean * scale,
                    lo: p.lo * scale,
                    hi: p.hi * scale,
                    ..p
                })
            };
            [d(Metric::Success, 100.0), d(Metric::Sgt, 1.0)]
        };
        let mine: Vec<&EpisodeRecord> = records.iter().filter(|r| GroupKey::of(r) == key).collect();
        rows.push(TuneRow {
            map: s.map.clone(),
            strategy: s.strategy.clone(),
            summary: s.clone(),
            replans_per_min: replans_per_minute(&mine),
            vs_default: against(default),
            vs_time: against(time),
        });
    }
    rows
}

/// The recommended grid strategy: the highest SR averaged over the maps, ties to fewer
/// replans per minute; `None` without rows.
pub fn recommend<'a>(rows: &[TuneRow], strategies: &'a [String]) -> Option<&'a String> {
    let mean = |s: &str, f: &dyn Fn(&TuneRow) -> f64| {
        let v: Vec<f64> = rows.iter().filter(|r| r.strategy == s).map(f).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let mut best: Option<(&String, f64, f64)> = None;
    for s in strategies {
        let (Some(sr), Some(rpm)) = (mean(s, &|r| r.summary.sr), mean(s, &|r| r.replans_per_min))
        else {
            continue;
        };
        let better = match best {
            None => true,
            Some((_, bsr, brpm)) => sr > bsr + 1e-9 || ((sr - bsr).abs() <= 1e-9 && rpm < brpm),
        };
        if better {
            best = Some((s, sr, rpm));
        }
    }
    best.map(|b| b.0)
}

fn diff(d: &Option<PairedDifference>, decimals: usize) -> String {
    match d {
        Some(p) => format!(
            "{:+.d$} [{:+.d$}, {:+.d$}]",
            p.mean,
            p.lo,
            p.hi,
            d = decimals
        ),
        None => "-".to_owned(),
    }
}

/// The table as Markdown: one row per (map, grid point).
pub fn render_markdown(rows: &[TuneRow], default: &str, time: &str) -> String {
    let mut s = format!(
        "| map | strategy | SR % | CR % | SGT | NR/ep | replans/min | ΔSR vs {default} (pp) | ΔSGT vs {default} | ΔSR vs {time} (pp) | ΔSGT vs {time} |\n|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let m = &r.summary;
        s.push_str(&format!(
            "| {} | {} | {:.1} [{:.1}, {:.1}] | {:.1} [{:.1}, {:.1}] | {:.3} [{:.3}, {:.3}] | {:.2} | {:.1} | {} | {} | {} | {} |\n",
            r.map,
            r.strategy,
            m.sr,
            m.sr_lo,
            m.sr_hi,
            m.cr,
            m.cr_lo,
            m.cr_hi,
            m.sgt,
            m.sgt_lo,
            m.sgt_hi,
            m.nr_per_episode,
            r.replans_per_min,
            diff(&r.vs_default[0], 1),
            diff(&r.vs_default[1], 3),
            diff(&r.vs_time[0], 1),
            diff(&r.vs_time[1], 3),
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_both_ends() {
        let r = ParamRange::parse("seconds=2:30:2").unwrap();
        assert_eq!(r.name, "seconds");
        assert_eq!(r.values.len(), 15);
        assert_eq!((r.values[0], r.values[14]), (2.0, 30.0));
        let r = ParamRange::parse("hz=0.1:0.5:0.1").unwrap();
        assert_eq!(r.values, [0.1, 0.2, 0.3, 0.4, 0.5]);
        assert_eq!(ParamRange::parse("hz=1,2.5").unwrap().values, [1.0, 2.5]);
        assert_eq!(ParamRange::parse("hz=3").unwrap().values, [3.0]);
        for bad in [
            "hz",
            "hz=1:2",
            "hz=2:1:1",
            "hz=1:2:0",
            "hz=a:2:1",
            "=1",
            "hz=0:1e6:1",
        ] {
            assert!(ParamRange::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn grids_validate_every_point() {
        let base = StrategySpec::nav2_default(replan_strategies::nav2::Nav2Kind::Consistent);
        let g = grid(
            &base,
            &[],
            &[
                ParamRange::parse("hz=1,2").unwrap(),
                ParamRange::parse("seconds=5:15:5").unwrap(),
            ],
        )
        .unwrap();
        let names: Vec<String> = g.iter().map(ToString::to_string).collect();
        assert_eq!(names[0], "nav2-consistent:hz=1,seconds=5");
        // hz=2, seconds=10 is the default point: its canonical name has no parameters.
        assert_eq!(names[4], "nav2-consistent");
        assert_eq!(names.len(), 6);
        let e = grid(&base, &[], &[ParamRange::parse("hz=0:1:1").unwrap()]).unwrap_err();
        assert!(e.contains("hz=0"), "{e}");
        let e = grid(&base, &[], &[ParamRange::parse("rate=1").unwrap()]).unwrap_err();
        assert!(e.contains("unknown parameter"), "{e}");
    }

    fn ranges(v: &[&str]) -> Vec<ParamRange> {
        v.iter().map(|s| ParamRange::parse(s).unwrap()).collect()
    }

    #[test]
    fn grids_check_across_parameters_once_per_point() {
        // max_speed's default (0.26) is below min_speed=0.5: checking after each key refused it.
        let base = StrategySpec::nav2_default(replan_strategies::nav2::Nav2Kind::Speed);
        for order in [
            ["min_speed=0.5", "max_speed=1,2"],
            ["max_speed=1,2", "min_speed=0.5"],
        ] {
            let g = grid(&base, &[], &ranges(&order)).unwrap();
            assert_eq!(g.len(), 2, "{order:?}");
            assert_eq!(g[0].param("min_speed"), Some(0.5));
            assert!(g.iter().all(|s| s.param("max_speed") >= Some(1.0)));
        }
        let e = grid(&base, &[], &ranges(&["min_rate=2", "max_rate=1.5,3"])).unwrap_err();
        assert!(e.contains("min_rate=2 must not exceed max_rate=1.5"), "{e}");
        let g = grid(&base, &[], &ranges(&["max_rate=3,4", "min_rate=2"])).unwrap();
        assert_eq!(g.len(), 2);
    }

    #[test]
    fn grids_refuse_a_parameter_given_twice_or_fixed() {
        let rate = StrategySpec::nav2_default(replan_strategies::nav2::Nav2Kind::Rate);
        let e = grid(&rate, &[], &ranges(&["hz=1,2", "hz=3"])).unwrap_err();
        assert!(e.starts_with("hz given twice"), "{e}");
        let fixed: StrategySpec = "nav2-rate:hz=3".parse().unwrap();
        let written = replan_strategies::written_params("nav2-rate:hz=3");
        let e = grid(&fixed, &written, &ranges(&["hz=1,2"])).unwrap_err();
        assert!(
            e.starts_with("hz is fixed in the strategy (nav2-rate:hz=3) and tuned at once"),
            "{e}"
        );
        // a fixed key at its default is still fixed
        let written = replan_strategies::written_params("nav2-rate:hz=1");
        assert!(grid(&rate, &written, &ranges(&["hz=1,2"])).is_err());
        // fixing one parameter and tuning another is fine
        let c: StrategySpec = "nav2-consistent:hz=4".parse().unwrap();
        let written = replan_strategies::written_params("nav2-consistent:hz=4");
        let g = grid(&c, &written, &ranges(&["seconds=5,6"])).unwrap();
        assert_eq!(g[1].to_string(), "nav2-consistent:hz=4,seconds=6");
    }
}
