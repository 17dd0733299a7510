//! Import of Nav2 behaviour trees (BT.CPP v3 and v4 XML): the branch that ticks
//! ComputePathToPose becomes a [`NodeSpec`] for [`crate::nav2::BtPolicy`].
//!
//! The branch is the child of the nearest PipelineSequence above ComputePathToPose (the whole
//! main tree when there is none): the part that runs beside FollowPath and decides when to
//! plan. Every node outside it (FollowPath, selectors, recoveries ...) is ignored and listed
//! once in [`Imported::ignored`]. Inside it every node must be one of the supported ones
//! (docs/nav2.md); an unknown node is an error naming the node and its line. Within the
//! branch, the recovery child of a RecoveryNode (the child that does not plan) and the planner
//! and controller selectors are taken as actions that succeed at once, and listed as ignored.
//! `SubTree` references are inlined; a SubTree that the file does not define and whose ID is
//! Nav2's planning subtree `PlanWithLookahead` (it ticks ComputePathToPose from a pose ahead
//! on the path) is taken as ComputePathToPose.

mod branch;
mod write;
mod xml;

pub use write::{to_xml, to_xml_file};

use std::path::{Path, PathBuf};

use crate::nav2::NodeSpec;

/// A tree that cannot be read or imported; one line naming the file (and line).
#[derive(Debug, thiserror::Error)]
pub enum BtError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        path: PathBuf,
        /// 1-based line of the node at fault.
        line: Option<u32>,
        message: String,
    },
}

/// An imported tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The replanning branch.
    pub tree: NodeSpec,
    /// Names of the nodes that play no part in when to replan, each once, in document order.
    pub ignored: Vec<String>,
    /// The BT.CPP format of the file (3 or 4).
    pub format: u8,
}

/// Reads and imports a tree file.
///
/// # Errors
/// [`BtError`] when the file cannot be read, is not well-formed XML, or has no supported
/// replanning branch.
pub fn import_file(path: &Path) -> Result<Imported, BtError> {
    let text = std::fs::read_to_string(path).map_err(|source| BtError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    import_str(&text, path)
}

/// Imports a tree from its text; `path` names it in messages.
///
/// # Errors
/// As [`import_file`].
pub fn import_str(text: &str, path: &Path) -> Result<Imported, BtError> {
    let fail = |line: Option<u32>, message: String| BtError::Invalid {
        path: path.to_path_buf(),
        line,
        message,
    };
    let doc = xml::parse(text).map_err(|(line, m)| fail(line, m))?;
    let (tree, ignored) =
        branch::replanning_branch(&doc.main).map_err(|(line, m)| fail(line, m))?;
    Ok(Imported {
        tree,
        ignored,
        format: doc.format,
    })
}
