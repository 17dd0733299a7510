//! `replan export`: a policy as ONNX (docs/onnx.md) by `replan_onnx::export`; errors exit 2.

use std::path::PathBuf;

use clap::Args;

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The model: our model.safetensors, a checkpoint folder holding one, or an SB3 zip.
    #[arg(long)]
    pub model: PathBuf,
    /// The .onnx file to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let e = replan_onnx::export(&a.model, &a.out, a.force).map_err(crate::failure::bad_input)?;
    crate::output::print_text(&format!("{e}, written to {}", a.out.display()))
}
