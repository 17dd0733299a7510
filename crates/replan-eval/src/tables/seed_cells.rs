//! The seed columns of the results tables: the spread cell `SD (min-max)` and the JSON row with
//! the seed fields (`crate::metrics::seeds` computes them).

use serde::Serialize;

use crate::metrics::{MetricSpread, SeedSpread, Summary};

/// `SD (min-max)` at `decimals`, with `dash` between the bounds (`-` in Markdown, `--` in LaTeX).
pub(crate) fn spread_cell(m: &MetricSpread, decimals: usize, dash: &str) -> String {
    let d = decimals;
    let sd =
        m.sd.map_or_else(|| "n/a".to_owned(), |sd| format!("{sd:.d$}"));
    format!("{sd} ({:.d$}{dash}{:.d$})", m.min, m.max)
}

/// The JSON object of one row: every [`Summary`] field in its order, then `seeds` and per metric
/// key `<key>_seed_sd`, `<key>_seed_min`, `<key>_seed_max` (null for a row without seeds).
pub(crate) fn json_row<'a>(
    s: &'a Summary,
    spread: Option<&SeedSpread>,
    keys: &[&str],
) -> JsonRow<'a> {
    let mut fields: Vec<(String, Option<f64>)> = Vec::with_capacity(3 * keys.len());
    for (k, key) in keys.iter().enumerate() {
        let m = spread.and_then(|p| p.metrics.get(k));
        fields.push((format!("{key}_seed_sd"), m.and_then(|m| m.sd)));
        fields.push((format!("{key}_seed_min"), m.map(|m| m.min)));
        fields.push((format!("{key}_seed_max"), m.map(|m| m.max)));
    }
    JsonRow {
        summary: s,
        seeds: spread.map(|p| p.seeds),
        spread: InOrder(fields),
    }
}

/// One row of `replan table --format json`; `flatten` keeps the keys in this order (a
/// `serde_json::Map` would sort them).
#[derive(Serialize)]
pub(crate) struct JsonRow<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    seeds: Option<usize>,
    #[serde(flatten)]
    spread: InOrder,
}

struct InOrder(Vec<(String, Option<f64>)>);

impl Serialize for InOrder {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::seeds::tests::{rows, three_seeds};
    use crate::tables::{Table, TableFormat};

    #[test]
    fn rendered_with_seed_columns_and_spread() {
        let (records, group) = three_seeds();
        let (summaries, agg) = rows(&records, &group);
        let t = Table::with_spreads(&agg.summaries, &agg.spreads);
        let md = t.to_string_in(TableFormat::Markdown);
        assert!(md.contains("| Strategy | Seeds | SR [%] ↑ |"), "{md}");
        assert!(md.contains("\n|:--|--:|--:|"), "{md}");
        assert!(
            md.contains("| time-based |  | 100.0 [51.0, 100.0] |"),
            "{md}"
        ); // intervals overlap: no bold
        assert!(md.contains("| dqn | 3 | 66.7 ["), "{md}");
        // SD of 75, 25, 100 % is 38.2; NR totals 8, 16, 24
        assert!(
            md.contains("Spread over training seeds")
                && md.contains("| Strategy | Seeds | SR [%] | CR [%] |")
                && md.contains("| dqn | 3 | 38.2 (25.0-100.0) |")
                && md.contains("| 8 (8-24) |"),
            "{md}"
        );
        assert!(
            md.trim_end()
                .ends_with("spread over seeds under the block."),
            "{md}"
        );
        let tex = t.to_string_in(TableFormat::Latex);
        assert!(
            tex.contains("Strategy & Seeds & SR")
                && tex.contains("\\begin{tabular}{lrrrrrrr}")
                && tex.contains("\\multicolumn{8}{l}")
                && tex.contains("dqn & 3 & 38.2 (25.0--100.0) &")
                && tex.contains("time-based &  & "),
            "{tex}"
        );
        let csv = t.to_string_in(TableFormat::Csv);
        let lines: Vec<&str> = csv.lines().collect();
        assert!(
            lines[0].ends_with(",best,seeds,sr_seed_sd,sr_seed_min,sr_seed_max,cr_seed_sd,cr_seed_min,cr_seed_max,sgt_seed_sd,sgt_seed_min,sgt_seed_max,sgt_paper_seed_sd,sgt_paper_seed_min,sgt_paper_seed_max,spl_seed_sd,spl_seed_min,spl_seed_max,nr_seed_sd,nr_seed_min,nr_seed_max"),
            "{}",
            lines[0]
        );
        assert!(lines[1].ends_with(&",".repeat(19)), "{}", lines[1]);
        assert!(lines[2].contains(",3,38.2,25.0,100.0,"), "{}", lines[2]);
        let width = lines[0].split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == width));
        // the per-seed rows render exactly as a table without seeds always did
        let plain = Table::with_spreads(&summaries, &vec![None; summaries.len()]);
        for f in [TableFormat::Markdown, TableFormat::Latex, TableFormat::Csv] {
            assert_eq!(
                plain.to_string_in(f),
                Table::new(&summaries).to_string_in(f)
            );
        }
        assert!(
            !Table::new(&summaries)
                .to_string_in(TableFormat::Markdown)
                .contains("Seeds")
        );
    }

    #[test]
    fn json_rows_carry_every_summary_field_and_the_seeds() {
        let (records, group) = three_seeds();
        let (_, agg) = rows(&records, &group);
        let json = Table::with_spreads(&agg.summaries, &agg.spreads).to_json();
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let rows = v.as_array().unwrap();
        assert_eq!(rows.len(), 2);
        let fields = serde_json::to_value(Summary::default()).unwrap();
        for r in rows {
            for key in fields.as_object().unwrap().keys() {
                assert!(r.get(key).is_some(), "missing {key}");
            }
        }
        assert_eq!(rows[0]["strategy"], "time-based");
        assert!(rows[0]["seeds"].is_null() && rows[0]["sr_seed_sd"].is_null());
        assert_eq!(rows[1]["strategy"], "dqn");
        assert_eq!(rows[1]["seeds"], 3);
        assert_eq!(rows[1]["sr_seed_min"], 25.0);
        assert_eq!(rows[1]["nr_seed_max"], 24.0);
        assert_eq!(rows[1]["nr_total"], 16);
        assert!((rows[1]["sr"].as_f64().unwrap() - 200.0 / 3.0).abs() < 1e-12);
        // a table without seeds: every seed field null
        let plain = Table::new(&agg.summaries[..1]).to_json();
        let v: serde_json::Value = serde_json::from_str(&plain).unwrap();
        assert!(v[0]["seeds"].is_null() && v[0]["nr_seed_max"].is_null());
    }

    #[test]
    fn spread_cells() {
        let m = MetricSpread {
            sd: Some(4.26),
            min: 72.0,
            max: 80.04,
        };
        assert_eq!(spread_cell(&m, 1, "-"), "4.3 (72.0-80.0)");
        let one = MetricSpread { sd: None, ..m };
        assert_eq!(spread_cell(&one, 0, "--"), "n/a (72--80)");
    }
}
