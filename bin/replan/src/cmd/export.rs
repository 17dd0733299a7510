//! `replan export`: a trained policy (`--model`, as `--strategy dqn` loads it) as an ONNX file
//! for onnxruntime and other runtimes (docs/onnx.md). The work is `replan_onnx::export`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::failure::bad_input;
use crate::output::print_text;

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

pub fn run(a: ExportArgs) -> Result<()> {
    // Every error of the export is bad input (exit 2), found before anything is written.
    let e = replan_onnx::export(&a.model, &a.out, a.force).map_err(bad_input)?;
    print_text(&format!(
        "{} (history k = {}, input {}, {} layers, sha256 {}) written to {} ({} bytes, ONNX opset {}, IR {})",
        e.model_file.display(),
        e.history,
        e.in_dim,
        e.layers,
        &e.source.sha256[..12],
        a.out.display(),
        e.bytes,
        replan_onnx::OPSET,
        replan_onnx::IR_VERSION
    ))
}
