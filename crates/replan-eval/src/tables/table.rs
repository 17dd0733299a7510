//! Results tables in the paper's layout (Tables I-III): rows = strategies, columns SR, CR, SGT,
//! SGT(paper alpha = 4, beta = 8), SPL, NR, one block per (map, planner pair).
//!
//! Every cell is `point [lo, hi]` with the 95 % interval. SR and CR are percent with one decimal,
//! SGT and SPL three decimals, NR the total over the block's episodes with no decimals. The best
//! point value of each column within a block (higher SR, SGT, SPL; lower CR, NR), compared at
//! the printed precision, is bold where its 95 % interval overlaps no other row's (ties are all
//! bold, or none); a block of one row has no bold.
//! Renderers write into `fmt::Write` (or `io::Write` through [`Table::write_io`]) and never print.
//!
//! Training seeds (`crate::metrics::seeds`, cells in `seed_cells.rs`): a table built by [`Table::with_spreads`] may hold rows
//! aggregated over training seeds. Such a row shows the mean over seeds of the per-seed means with
//! a two-stage bootstrap interval (seeds, then episodes within each; also for SR and CR, instead of
//! Wilson's) and, for NR, the per-seed total: the per-episode mean times the episodes per seed,
//! i.e. the mean over seeds of the per-seed totals, its interval scaled the same way. Then the
//! table gains a `Seeds` column (empty for other rows), a spread table under each block with
//! aggregated rows (per metric `SD (min-max)` of the per-seed means in the column's unit), a
//! sentence in the note, and in CSV the columns `seeds`, `<key>_seed_sd`, `<key>_seed_min`,
//! `<key>_seed_max`. A table without such rows renders exactly as before.

use std::fmt;
use std::io;

use super::seed_cells::{JsonRow, json_row, spread_cell};
use crate::metrics::{DEFS, MetricColumn, SeedSpread, Summary};

/// Output format of a [`Table`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableFormat {
    /// GitHub-flavoured Markdown, one `###` heading and table per block.
    Markdown,
    /// LaTeX with booktabs (`\toprule`, `\midrule`, `\bottomrule`) and `\textbf` for the best.
    Latex,
    /// CSV, one row per strategy with rounded point values, bounds and a `best` column.
    Csv,
}

/// The table's columns: one per metric of the registry (`metrics/registry.rs`), in its order.
fn columns() -> impl Iterator<Item = &'static MetricColumn> {
    DEFS.iter().map(|d| &d.column)
}

/// A rendered-on-demand results table over summaries (already in display order, e.g. from
/// `summarise`). Blocks follow the first appearance of each (map, global, local).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    blocks: Vec<Block>,
}

#[derive(Debug, Clone, PartialEq)]
struct Block {
    map: String,
    global: String,
    local: String,
    rows: Vec<Summary>,
    /// Parallel to `rows`: the seed spread of a row aggregated over training seeds.
    spreads: Vec<Option<SeedSpread>>,
}

impl Block {
    fn episodes_label(&self) -> String {
        let min = self.rows.iter().map(|s| s.episodes).min().unwrap_or(0);
        let max = self.rows.iter().map(|s| s.episodes).max().unwrap_or(0);
        if min == max {
            format!("{min} episodes")
        } else {
            format!("{min}-{max} episodes")
        }
    }

    /// `best[row][col]`: the row's printed value is the best of its column in this block.
    fn best(&self) -> Vec<Vec<bool>> {
        let mut best = vec![vec![false; DEFS.len()]; self.rows.len()];
        if self.rows.len() < 2 {
            return best;
        }
        for (c, def) in DEFS.iter().enumerate() {
            let col = &def.column;
            let printed: Vec<f64> = self
                .rows
                .iter()
                .map(|s| rounded(def.shown(s)[0], col.decimals))
                .collect();
            let target = printed.iter().copied().reduce(|a, b| {
                let better = if col.higher_is_better { b > a } else { b < a };
                if better { b } else { a }
            });
            let shown: Vec<[f64; 3]> = self.rows.iter().map(|s| def.shown(s)).collect();
            let tied: Vec<usize> = (0..printed.len())
                .filter(|&r| Some(printed[r]) == target)
                .collect();
            // Bold only where the intervals separate the best from every other row: the best
            // point alone says nothing when the intervals overlap (`--paired` tests a pair).
            let separated = tied.len() < shown.len()
                && tied.iter().all(|&t| {
                    (0..shown.len())
                        .filter(|r| !tied.contains(r))
                        .all(|r| intervals_disjoint(shown[t], shown[r]))
                });
            if separated {
                for &r in &tied {
                    best[r][c] = true;
                }
            }
        }
        best
    }

    /// The aggregated rows with their spread.
    fn spread_rows(&self) -> impl Iterator<Item = (&Summary, &SeedSpread)> {
        self.rows
            .iter()
            .zip(&self.spreads)
            .filter_map(|(s, p)| p.as_ref().map(|p| (s, p)))
    }
}

/// `[point, lo, hi]` intervals that do not overlap.
fn intervals_disjoint(a: [f64; 3], b: [f64; 3]) -> bool {
    a[1] > b[2] || b[1] > a[2]
}

/// `v` rounded to `decimals` exactly as it is printed.
fn rounded(v: f64, decimals: usize) -> f64 {
    format!("{v:.decimals$}").parse().unwrap_or(v)
}

impl Table {
    /// Groups the summaries into blocks by (map, global, local), keeping their order.
    pub fn new(summaries: &[Summary]) -> Table {
        Table::with_spreads(summaries, &[])
    }

    /// [`Table::new`] with the seed spread of rows aggregated over training seeds (`spreads`
    /// parallel to `summaries`; a missing entry is `None`), e.g. from
    /// [`crate::aggregate_seeds`].
    pub fn with_spreads(summaries: &[Summary], spreads: &[Option<SeedSpread>]) -> Table {
        let mut blocks: Vec<Block> = Vec::new();
        for (i, s) in summaries.iter().enumerate() {
            let spread = spreads.get(i).cloned().flatten();
            let found = blocks
                .iter_mut()
                .find(|b| b.map == s.map && b.global == s.global && b.local == s.local);
            match found {
                Some(b) => {
                    b.rows.push(s.clone());
                    b.spreads.push(spread);
                }
                None => blocks.push(Block {
                    map: s.map.clone(),
                    global: s.global.clone(),
                    local: s.local.clone(),
                    rows: vec![s.clone()],
                    spreads: vec![spread],
                }),
            }
        }
        Table { blocks }
    }

    /// Whether any row is aggregated over training seeds (adds the seed columns).
    fn has_seeds(&self) -> bool {
        self.blocks
            .iter()
            .any(|b| b.spreads.iter().any(Option::is_some))
    }

    /// The note under (Markdown) or above (LaTeX caption) the table.
    fn note(&self) -> String {
        if self.has_seeds() {
            format!("{NOTE} {SEED_NOTE}")
        } else {
            NOTE.to_owned()
        }
    }

    /// The rows as a JSON array: one object per row with every [`Summary`] field, `seeds` and
    /// per metric key `<key>_seed_sd`, `<key>_seed_min`, `<key>_seed_max` (null without seeds).
    /// Values are unrounded; the seed spread is in the table's unit (percent, NR total).
    pub fn to_json(&self) -> String {
        let keys: Vec<&str> = columns().map(|c| c.key).collect();
        let rows: Vec<JsonRow<'_>> = self
            .blocks
            .iter()
            .flat_map(|b| b.rows.iter().zip(&b.spreads))
            .map(|(s, p)| json_row(s, p.as_ref(), &keys))
            .collect();
        // plain data (strings, finite or non-finite numbers, null) always serialises
        let mut text = serde_json::to_string_pretty(&rows).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Writes the table in `format`.
    pub fn render(&self, format: TableFormat, out: &mut dyn fmt::Write) -> fmt::Result {
        let seeds = self.has_seeds();
        match format {
            TableFormat::Markdown => self.write(&Markdown { seeds }, out),
            TableFormat::Latex => {
                let ncols = DEFS.len() + 1 + usize::from(seeds);
                self.write(&Latex { seeds, ncols }, out)
            }
            TableFormat::Csv => self.write(&Csv { seeds }, out),
        }
    }

    /// The table in `format` as a `String`.
    pub fn to_string_in(&self, format: TableFormat) -> String {
        let mut s = String::new();
        // Writing into a String cannot fail.
        let _ = self.render(format, &mut s);
        s
    }

    /// Writes the table in `format` into an `io::Write`.
    ///
    /// # Errors
    /// The writer's I/O error.
    pub fn write_io(&self, format: TableFormat, out: &mut dyn io::Write) -> io::Result<()> {
        out.write_all(self.to_string_in(format).as_bytes())
    }

    /// The one table writer: blocks, their rows, and per row one cell per metric of the
    /// registry; `syntax` spells them in its format.
    fn write(&self, syntax: &dyn Syntax, out: &mut dyn fmt::Write) -> fmt::Result {
        syntax.begin(self, out)?;
        for (i, b) in self.blocks.iter().enumerate() {
            syntax.block(i, b, out)?;
            for ((s, best), spread) in b.rows.iter().zip(b.best()).zip(&b.spreads) {
                syntax.row_start(s, spread.as_ref(), out)?;
                for (def, &is_best) in DEFS.iter().zip(&best) {
                    syntax.cell(&def.column, def.shown(s), is_best, out)?;
                }
                syntax.row_end(&best, spread.as_ref(), out)?;
            }
            syntax.block_end(b, out)?;
        }
        syntax.end(self, out)
    }
}

/// How one output format spells the parts of a table; [`Table::write`] calls these in order.
trait Syntax {
    /// Before the first block.
    fn begin(&self, table: &Table, out: &mut dyn fmt::Write) -> fmt::Result;
    /// At the start of block `index`.
    fn block(&self, index: usize, block: &Block, out: &mut dyn fmt::Write) -> fmt::Result;
    /// The cells of a row before its metrics.
    fn row_start(
        &self,
        s: &Summary,
        spread: Option<&SeedSpread>,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result;
    /// One metric's cell: `[point, lo, hi]` as the column shows it, bold when `best`.
    fn cell(
        &self,
        col: &MetricColumn,
        value: [f64; 3],
        best: bool,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result;
    /// After a row's metric cells (`best` per column).
    fn row_end(
        &self,
        best: &[bool],
        spread: Option<&SeedSpread>,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result;
    /// After a block's rows.
    fn block_end(&self, block: &Block, out: &mut dyn fmt::Write) -> fmt::Result;
    /// After the last block.
    fn end(&self, table: &Table, out: &mut dyn fmt::Write) -> fmt::Result;
}

/// GitHub-flavoured Markdown.
struct Markdown {
    seeds: bool,
}

impl Syntax for Markdown {
    fn begin(&self, _: &Table, _: &mut dyn fmt::Write) -> fmt::Result {
        Ok(())
    }

    fn block(&self, index: usize, b: &Block, out: &mut dyn fmt::Write) -> fmt::Result {
        if index > 0 {
            writeln!(out)?;
        }
        writeln!(
            out,
            "### Map {}, {} + {} ({})\n",
            md_escape(&b.map),
            md_escape(&b.global),
            md_escape(&b.local),
            b.episodes_label()
        )?;
        write!(
            out,
            "| Strategy |{}",
            if self.seeds { " Seeds |" } else { "" }
        )?;
        for c in columns() {
            write!(out, " {} |", c.md)?;
        }
        write!(out, "\n|:--|{}", if self.seeds { "--:|" } else { "" })?;
        for _ in columns() {
            write!(out, "--:|")?;
        }
        writeln!(out)
    }

    fn row_start(
        &self,
        s: &Summary,
        spread: Option<&SeedSpread>,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        write!(out, "| {} |", md_escape(&s.strategy))?;
        if self.seeds {
            write!(out, " {} |", seeds_cell(spread))?;
        }
        Ok(())
    }

    fn cell(
        &self,
        col: &MetricColumn,
        [v, lo, hi]: [f64; 3],
        best: bool,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        let d = col.decimals;
        if best {
            write!(out, " **{v:.d$}** [{lo:.d$}, {hi:.d$}] |")
        } else {
            write!(out, " {v:.d$} [{lo:.d$}, {hi:.d$}] |")
        }
    }

    fn row_end(&self, _: &[bool], _: Option<&SeedSpread>, out: &mut dyn fmt::Write) -> fmt::Result {
        writeln!(out)
    }

    fn block_end(&self, b: &Block, out: &mut dyn fmt::Write) -> fmt::Result {
        if b.spread_rows().next().is_none() {
            return Ok(());
        }
        writeln!(
            out,
            "\nSpread over training seeds: SD (min-max) of the per-seed values.\n"
        )?;
        write!(out, "| Strategy | Seeds |")?;
        for c in columns() {
            // no best-direction arrows: a spread has none
            write!(out, " {} |", c.md.trim_end_matches(['↑', '↓']).trim_end())?;
        }
        writeln!(out, "\n|:--|--:|{}", "--:|".repeat(DEFS.len()))?;
        for (s, p) in b.spread_rows() {
            write!(out, "| {} | {} |", md_escape(&s.strategy), p.seeds)?;
            for (m, col) in p.metrics.iter().zip(columns()) {
                write!(out, " {} |", spread_cell(m, col.decimals, "-"))?;
            }
            writeln!(out)?;
        }
        Ok(())
    }

    fn end(&self, table: &Table, out: &mut dyn fmt::Write) -> fmt::Result {
        writeln!(out, "\n{}", table.note())
    }
}

/// LaTeX with booktabs.
struct Latex {
    seeds: bool,
    /// Columns of the tabular (strategy, seeds, metrics).
    ncols: usize,
}

impl Syntax for Latex {
    fn begin(&self, table: &Table, out: &mut dyn fmt::Write) -> fmt::Result {
        writeln!(
            out,
            "% Generated by replan-eval; needs \\usepackage{{booktabs}}."
        )?;
        writeln!(out, "\\begin{{table}}[t]\n\\centering")?;
        writeln!(out, "\\caption{{{}}}", tex_escape(&table.note()))?;
        writeln!(out, "\\begin{{tabular}}{{l{}}}", "r".repeat(self.ncols - 1))?;
        writeln!(out, "\\toprule")?;
        write!(out, "Strategy{}", if self.seeds { " & Seeds" } else { "" })?;
        for c in columns() {
            write!(out, " & {}", c.tex)?;
        }
        writeln!(out, " \\\\")
    }

    fn block(&self, _: usize, b: &Block, out: &mut dyn fmt::Write) -> fmt::Result {
        writeln!(out, "\\midrule")?;
        writeln!(
            out,
            "\\multicolumn{{{}}}{{l}}{{\\emph{{Map {}, {} + {} ({})}}}} \\\\",
            self.ncols,
            tex_escape(&b.map),
            tex_escape(&b.global),
            tex_escape(&b.local),
            b.episodes_label()
        )
    }

    fn row_start(
        &self,
        s: &Summary,
        spread: Option<&SeedSpread>,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        write!(out, "{}", tex_escape(&s.strategy))?;
        if self.seeds {
            write!(out, " & {}", seeds_cell(spread))?;
        }
        Ok(())
    }

    fn cell(
        &self,
        col: &MetricColumn,
        [v, lo, hi]: [f64; 3],
        best: bool,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        let d = col.decimals;
        if best {
            write!(out, " & \\textbf{{{v:.d$}}} [{lo:.d$}, {hi:.d$}]")
        } else {
            write!(out, " & {v:.d$} [{lo:.d$}, {hi:.d$}]")
        }
    }

    fn row_end(&self, _: &[bool], _: Option<&SeedSpread>, out: &mut dyn fmt::Write) -> fmt::Result {
        writeln!(out, " \\\\")
    }

    fn block_end(&self, b: &Block, out: &mut dyn fmt::Write) -> fmt::Result {
        if b.spread_rows().next().is_none() {
            return Ok(());
        }
        writeln!(out, "\\addlinespace")?;
        writeln!(
            out,
            "\\multicolumn{{{}}}{{l}}{{\\emph{{Spread over training seeds: SD (min--max) of the per-seed values}}}} \\\\",
            self.ncols
        )?;
        for (s, p) in b.spread_rows() {
            write!(out, "{} & {}", tex_escape(&s.strategy), p.seeds)?;
            for (m, col) in p.metrics.iter().zip(columns()) {
                write!(out, " & {}", spread_cell(m, col.decimals, "--"))?;
            }
            writeln!(out, " \\\\")?;
        }
        Ok(())
    }

    fn end(&self, _: &Table, out: &mut dyn fmt::Write) -> fmt::Result {
        writeln!(out, "\\bottomrule\n\\end{{tabular}}\n\\end{{table}}")
    }
}

/// CSV: per metric `<key>,<key>_lo,<key>_hi` at the column's decimals, then `best`.
struct Csv {
    seeds: bool,
}

impl Syntax for Csv {
    fn begin(&self, _: &Table, out: &mut dyn fmt::Write) -> fmt::Result {
        write!(out, "map,global,local,strategy,episodes")?;
        for c in columns() {
            write!(out, ",{k},{k}_lo,{k}_hi", k = c.key)?;
        }
        write!(out, ",best")?;
        if self.seeds {
            write!(out, ",seeds")?;
            for c in columns() {
                write!(out, ",{k}_seed_sd,{k}_seed_min,{k}_seed_max", k = c.key)?;
            }
        }
        writeln!(out)
    }

    fn block(&self, _: usize, _: &Block, _: &mut dyn fmt::Write) -> fmt::Result {
        Ok(())
    }

    fn row_start(
        &self,
        s: &Summary,
        _: Option<&SeedSpread>,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        write!(
            out,
            "{},{},{},{},{}",
            csv_field(&s.map),
            csv_field(&s.global),
            csv_field(&s.local),
            csv_field(&s.strategy),
            s.episodes
        )
    }

    fn cell(
        &self,
        col: &MetricColumn,
        [v, lo, hi]: [f64; 3],
        _: bool,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        let d = col.decimals;
        write!(out, ",{v:.d$},{lo:.d$},{hi:.d$}")
    }

    fn row_end(
        &self,
        best: &[bool],
        spread: Option<&SeedSpread>,
        out: &mut dyn fmt::Write,
    ) -> fmt::Result {
        let names: Vec<&str> = columns()
            .zip(best)
            .filter(|(_, b)| **b)
            .map(|(c, _)| c.key)
            .collect();
        write!(out, ",{}", names.join(" "))?;
        if self.seeds {
            csv_spread(out, spread)?;
        }
        writeln!(out)
    }

    fn block_end(&self, _: &Block, _: &mut dyn fmt::Write) -> fmt::Result {
        Ok(())
    }

    fn end(&self, _: &Table, _: &mut dyn fmt::Write) -> fmt::Result {
        Ok(())
    }
}

/// The `Seeds` cell: the number of training seeds, empty for a row without.
fn seeds_cell(spread: Option<&SeedSpread>) -> String {
    spread.map_or_else(String::new, |p| p.seeds.to_string())
}

/// The CSV seed columns of one row (empty fields for a row without seeds).
fn csv_spread(out: &mut dyn fmt::Write, spread: Option<&SeedSpread>) -> fmt::Result {
    write!(out, ",{}", seeds_cell(spread))?;
    for (k, col) in columns().enumerate() {
        let d = col.decimals;
        match spread.and_then(|p| p.metrics.get(k)) {
            Some(m) => {
                let sd = m.sd.map_or_else(String::new, |sd| format!("{sd:.d$}"));
                write!(out, ",{sd},{:.d$},{:.d$}", m.min, m.max)?;
            }
            None => write!(out, ",,,")?,
        }
    }
    Ok(())
}

const NOTE: &str = "Point estimate [95 % interval]. SR: success rate, CR: collision rate \
(percent of episodes, Wilson interval; the rest timed out). SGT: success-weighted goal time, the \
code's OT/clip(AT, OT, 4 OT) with OT the optimal and AT the actual time, time-outs included; \
SGT alpha=4,beta=8: the paper's formula of it, successes only. SPL: success weighted by path \
length (optimal over driven). SGT and SPL are means with percentile bootstrap intervals. NR: \
number of replans, summed over the episodes of the row, bootstrap interval. Bold: the best of a \
column where its interval overlaps no other row's (overlapping intervals can still differ: \
`replan table DIR --paired A,B` tests a pair on common seeds).";

const SEED_NOTE: &str = "Rows with Seeds: mean over training seeds of the per-seed means, \
two-stage bootstrap interval (seeds, then episodes within each); NR: the per-seed total (mean \
over seeds); spread over seeds under the block.";

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

fn tex_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '\\' => o.push_str(r"\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                o.push('\\');
                o.push(ch);
            }
            '~' => o.push_str(r"\textasciitilde{}"),
            '^' => o.push_str(r"\textasciicircum{}"),
            _ => o.push(ch),
        }
    }
    o
}

/// RFC 4180 quoting when the field needs it.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        let mut o = String::from("\"");
        for ch in s.chars() {
            if ch == '"' {
                o.push('"');
            }
            o.push(ch);
        }
        o.push('"');
        o
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Metric;

    /// A hand-made summary; the intervals are arbitrary but ordered.
    fn row(strategy: &str, sr: f64, cr: f64, sgt: f64, spl: f64, nr: u64) -> Summary {
        Summary {
            map: "16".into(),
            global: "dijkstra".into(),
            local: "dwa".into(),
            strategy: strategy.into(),
            episodes: 100,
            successes: sr as u64,
            collisions: cr as u64,
            timeouts: 100 - sr as u64 - cr as u64,
            sr,
            sr_lo: sr - 9.4,
            sr_hi: sr + 9.8,
            cr,
            cr_lo: cr - 4.5,
            cr_hi: cr + 7.1,
            sgt,
            sgt_lo: sgt - 0.0314,
            sgt_hi: sgt + 0.0286,
            sgt_paper: sgt / 4.0,
            sgt_paper_lo: sgt / 4.0 - 0.01,
            sgt_paper_hi: sgt / 4.0 + 0.01,
            spl,
            spl_lo: spl - 0.05,
            spl_hi: spl + 0.05,
            nr_total: nr,
            nr_per_episode: nr as f64 / 100.0,
            nr_per_episode_lo: nr as f64 / 100.0 * 0.9,
            nr_per_episode_hi: nr as f64 / 100.0 * 1.1,
            mean_control_steps: 300.0,
            // the rest (failed plans, any later metric) zero
            ..Summary::default()
        }
    }

    fn two_rows() -> Vec<Summary> {
        vec![
            row("stuck-based", 64.0, 13.0, 0.493, 0.605, 739),
            row("dqn", 77.0, 4.0, 0.563, 0.605, 2577),
        ]
    }

    #[test]
    fn markdown_snapshot() {
        let got = Table::new(&two_rows()).to_string_in(TableFormat::Markdown);
        let expected = "\
### Map 16, dijkstra + dwa (100 episodes)

| Strategy | SR [%] ↑ | CR [%] ↓ | SGT ↑ | SGT α=4,β=8 ↑ | SPL ↑ | NR ↓ |
|:--|--:|--:|--:|--:|--:|--:|
| stuck-based | 64.0 [54.6, 73.8] | 13.0 [8.5, 20.1] | 0.493 [0.462, 0.522] | 0.123 [0.113, 0.133] | 0.605 [0.555, 0.655] | **739** [665, 813] |
| dqn | 77.0 [67.6, 86.8] | 4.0 [-0.5, 11.1] | **0.563** [0.532, 0.592] | 0.141 [0.131, 0.151] | 0.605 [0.555, 0.655] | 2577 [2319, 2835] |
";
        assert_eq!(got, format!("{expected}\n{NOTE}\n"));
    }

    #[test]
    fn latex_snapshot() {
        let got = Table::new(&two_rows()).to_string_in(TableFormat::Latex);
        let expected = format!(
            "\
% Generated by replan-eval; needs \\usepackage{{booktabs}}.
\\begin{{table}}[t]
\\centering
\\caption{{{}}}
\\begin{{tabular}}{{lrrrrrr}}
\\toprule
Strategy & SR [\\%]$\\uparrow$ & CR [\\%]$\\downarrow$ & SGT$\\uparrow$ & SGT$_{{\\alpha=4,\\beta=8}}\\uparrow$ & SPL$\\uparrow$ & NR$\\downarrow$ \\\\
\\midrule
\\multicolumn{{7}}{{l}}{{\\emph{{Map 16, dijkstra + dwa (100 episodes)}}}} \\\\
stuck-based & 64.0 [54.6, 73.8] & 13.0 [8.5, 20.1] & 0.493 [0.462, 0.522] & 0.123 [0.113, 0.133] & 0.605 [0.555, 0.655] & \\textbf{{739}} [665, 813] \\\\
dqn & 77.0 [67.6, 86.8] & 4.0 [-0.5, 11.1] & \\textbf{{0.563}} [0.532, 0.592] & 0.141 [0.131, 0.151] & 0.605 [0.555, 0.655] & 2577 [2319, 2835] \\\\
\\bottomrule
\\end{{tabular}}
\\end{{table}}
",
            tex_escape(NOTE)
        );
        assert_eq!(got, expected);
        assert!(tex_escape(NOTE).contains(r"95 \% interval"));
    }

    #[test]
    fn csv_snapshot() {
        let got = Table::new(&two_rows()).to_string_in(TableFormat::Csv);
        let expected = "\
map,global,local,strategy,episodes,sr,sr_lo,sr_hi,cr,cr_lo,cr_hi,sgt,sgt_lo,sgt_hi,sgt_paper,sgt_paper_lo,sgt_paper_hi,spl,spl_lo,spl_hi,nr,nr_lo,nr_hi,best
16,dijkstra,dwa,stuck-based,100,64.0,54.6,73.8,13.0,8.5,20.1,0.493,0.462,0.522,0.123,0.113,0.133,0.605,0.555,0.655,739,665,813,nr
16,dijkstra,dwa,dqn,100,77.0,67.6,86.8,4.0,-0.5,11.1,0.563,0.532,0.592,0.141,0.131,0.151,0.605,0.555,0.655,2577,2319,2835,sgt
";
        assert_eq!(got, expected);
    }

    #[test]
    fn blocks_per_map_and_planner_pair() {
        let mut rows = two_rows();
        rows.push(Summary {
            map: "9".into(),
            ..row("dqn", 50.0, 5.0, 0.4, 0.5, 10)
        });
        rows.push(Summary {
            local: "mpc".into(),
            ..row("dqn", 50.0, 5.0, 0.4, 0.5, 10)
        });
        rows.push(Summary {
            map: "9".into(),
            episodes: 90,
            ..row("x", 1.0, 5.0, 0.4, 0.5, 10)
        });
        let t = Table::new(&rows);
        let md = t.to_string_in(TableFormat::Markdown);
        let headings: Vec<&str> = md.lines().filter(|l| l.starts_with("###")).collect();
        assert_eq!(
            headings,
            [
                "### Map 16, dijkstra + dwa (100 episodes)",
                "### Map 9, dijkstra + dwa (90-100 episodes)",
                "### Map 16, dijkstra + mpc (100 episodes)",
            ]
        );
        // A block of one row has nothing to compare, so no bold.
        let mpc_block = md.split("### ").nth(3).unwrap();
        assert!(
            !mpc_block.lines().take(5).any(|l| l.contains("**")),
            "{mpc_block}"
        );
        let tex = t.to_string_in(TableFormat::Latex);
        let width = format!("\\multicolumn{{{}}}", Metric::ALL.len() + 1);
        assert_eq!(tex.matches(&width).count(), 3);
        assert_eq!(tex.matches("\\midrule").count(), 3);
        let mut io_out = Vec::new();
        t.write_io(TableFormat::Csv, &mut io_out).unwrap();
        assert_eq!(String::from_utf8(io_out).unwrap().lines().count(), 6);
    }

    #[test]
    fn best_compares_printed_values_and_needs_separated_intervals() {
        // 0.5004 and 0.4996 both print as 0.500: a tie. Against 0.499 (intervals overlapping)
        // nothing is bold; against 0.400 (intervals apart) both tied rows are.
        let near = vec![
            row("a", 10.0, 1.0, 0.5004, 0.1, 5),
            row("b", 10.0, 1.0, 0.4996, 0.1, 5),
            row("c", 10.0, 1.0, 0.499, 0.1, 5),
        ];
        let best = Table::new(&near).blocks[0].best();
        assert!(best.iter().all(|b| !b[2]), "{best:?}");
        // A column where every row ties has no best.
        assert!(best.iter().all(|b| !b[0] && !b[1] && !b[5]), "{best:?}");
        let apart = vec![
            row("a", 10.0, 1.0, 0.5004, 0.1, 5),
            row("b", 10.0, 1.0, 0.4996, 0.1, 5),
            row("c", 10.0, 1.0, 0.400, 0.1, 5),
        ];
        let best = Table::new(&apart).blocks[0].best();
        assert_eq!(
            best.iter().map(|b| b[2]).collect::<Vec<_>>(),
            [true, true, false]
        );
    }

    #[test]
    fn escaping() {
        assert_eq!(
            tex_escape("maps/my_map.yaml & 50%"),
            r"maps/my\_map.yaml \& 50\%"
        );
        assert_eq!(md_escape("a|b"), "a\\|b");
        assert_eq!(csv_field("a,\"b\""), "\"a,\"\"b\"\"\"");
        assert_eq!(csv_field("plain"), "plain");
    }
}
