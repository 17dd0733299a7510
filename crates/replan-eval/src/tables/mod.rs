//! Rendering: the results table in Markdown, LaTeX, CSV and JSON (`table`, with the seed
//! columns of `seed_cells`), the paired-difference tables (`paired`, and within training seeds
//! `seed_paired`), and the comparison with the paper's published numbers (`paper`).

mod paired;
mod paper;
mod seed_cells;
mod seed_paired;
mod table;

pub use self::paired::{PairedRow, paired_rows, render_paired};
pub use self::paper::{
    Comparison, MetricComparison, PAPER_ROWS, PaperRow, PaperTable, compare_with_paper, paper_row,
    render_comparison, variant_of,
};
pub use self::seed_paired::{PairSide, SeedPairError, paired_seed_rows};
pub use self::table::{Table, TableFormat};
