//! `replan report`: one or several results folders as one self-contained HTML page, optionally
//! with the forest plot as its own SVG and view pages of the worst episodes (docs/viewer.md).
//! The job is `replan_run::ReportRequest`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::write_atomic;
use replan_run::ReportRequest;

use crate::failure::{bad_input, job_error};
use crate::output::{Bars, print_text};

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Results folders of `replan eval` or sweep folders (one or more).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The page: an .html file.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the forest plot of paired differences as an SVG file.
    #[arg(long, value_name = "FILE")]
    pub forest_svg: Option<PathBuf>,
    /// The strategy the others are compared with [default: time-based, else each block's
    /// first strategy].
    #[arg(long)]
    pub baseline: Option<String>,
    /// View pages to write beside the report (in views/) for the first worst episodes; the
    /// others show their `replan view` command only.
    #[arg(long, default_value_t = 6)]
    pub views: usize,
}

pub fn run(a: ReportArgs) -> Result<()> {
    let ext_ok =
        |p: &PathBuf, ext: &str| p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !ext_ok(&a.out, "html") {
        return Err(bad_input(format!(
            "--out {}: expected a file ending in .html",
            a.out.display()
        )));
    }
    if let Some(f) = &a.forest_svg
        && !ext_ok(f, "svg")
    {
        return Err(bad_input(format!(
            "--forest-svg {}: expected a file ending in .svg",
            f.display()
        )));
    }
    let req = ReportRequest {
        dirs: a.dirs.clone(),
        baseline: a.baseline.clone(),
        views: a.views,
    };
    let out = req.run(&Bars::new(true)).map_err(job_error)?;
    let base = a.out.parent().map(PathBuf::from).unwrap_or_default();
    for (rel, html) in &out.views {
        let path = base.join(rel);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| bad_input(format!("{}: {e}", dir.display())))?;
        }
        write_atomic(&path, html.as_bytes()).map_err(bad_input)?;
    }
    write_atomic(&a.out, out.html.as_bytes()).map_err(bad_input)?;
    if let Some(f) = &a.forest_svg {
        write_atomic(f, out.forest_svg.as_bytes()).map_err(bad_input)?;
    }
    print_text(&format!(
        "{} blocks from {} folders; {} ({:.2} MB) with {} view pages{}",
        out.blocks,
        a.dirs.len(),
        a.out.display(),
        out.html.len() as f64 / 1e6,
        out.views.len(),
        a.forest_svg
            .as_ref()
            .map(|f| format!("; forest plot {}", f.display()))
            .unwrap_or_default()
    ))
}
