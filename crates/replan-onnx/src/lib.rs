//! replan-onnx: a trained replanning policy (any network `replan_dqn` loads as a
//! [`QMlp`](replan_dqn::QMlp)) as an ONNX model, for runtimes outside this workspace
//! (onnxruntime in a Nav2 behaviour-tree condition node, Python, ...). docs/onnx.md describes
//! the graph and how to feed it.
//!
//! The graph maps one float32 input `obs` of shape `(N, 62 (k + 1))` (N a symbolic batch
//! dimension; the current and the `k` previous observations, newest first) to one float32
//! output `q` of shape `(N, 2)`: Q(keep), Q(replan). It is the network's layers as they are,
//! `Gemm` (with `transB = 1`, so the weights stay row-major `[out, in]` as PyTorch and
//! `QMlp` keep them) and `Relu`, at opset [`OPSET`] of the default domain and IR version
//! [`IR_VERSION`]. `metadata_props` carry the history, the observation size, the meaning of
//! the actions, the producer and the source model's file name and SHA-256.
//!
//! The protobuf types are prost's, generated at build time from `proto/onnx.proto`, the subset
//! of the official ONNX schema that we write (same field numbers), parsed by the pure-Rust
//! protox: no `protoc` binary, no hand-written encoder.
//!
//! Main functions: [`export`] (a model file to an `.onnx` file, atomically), [`policy_model`]
//! (a network to a [`onnx::ModelProto`]), [`encode`] and [`decode`].
//!
//! **Invariant:** the export is a pure function of the network and the source's name and
//! digest: the same model gives the same bytes.

#![warn(unreachable_pub)]

mod error;
mod export;
mod graph;

/// prost's types of the ONNX schema subset in `proto/onnx.proto` (package `onnx`).
#[allow(missing_docs, clippy::all, unreachable_pub)]
pub mod onnx {
    include!(concat!(env!("OUT_DIR"), "/onnx.rs"));
}

pub use crate::error::OnnxError;
pub use crate::export::{Exported, Source, decode, encode, export, source_of};
pub use crate::graph::{INPUT, IR_VERSION, OPSET, OUTPUT, policy_model};
