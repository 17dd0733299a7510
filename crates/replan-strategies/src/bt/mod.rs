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
//! on the path) is taken as ComputePathToPose; any other undefined SubTree is an error.
//!
//! Limits (docs/nav2.md "Limits"), each refused in one line naming the file and the limit: the
//! file is a regular file of at most [`MAX_FILE_BYTES`]; nodes nest at most [`MAX_DEPTH`]
//! levels; the main tree has at most [`MAX_NODES`] nodes after SubTree expansion; a SubTree
//! that includes itself (directly or not) is refused. The import is linear in the file size.

mod branch;
mod write;
mod xml;

pub use write::{to_xml, to_xml_file};

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::nav2::NodeSpec;

/// Largest tree file the importer reads, bytes (4 MiB; Nav2's shipped trees are under 4 KB).
pub const MAX_FILE_BYTES: u64 = 4 << 20;

/// Deepest nesting of nodes in the main tree, SubTrees inlined (the main tree's root is level
/// 1). Nav2's shipped trees nest under 10 levels; the walk recurses once per level.
pub const MAX_DEPTH: usize = 64;

/// Most nodes of the main tree after SubTree expansion: 2^20, so that every file under
/// [`MAX_FILE_BYTES`] without SubTrees fits (a node takes at least 4 bytes, `<a/>`), while
/// SubTrees that fan out (each referencing the next twice) stop at it instead of growing
/// exponentially.
pub const MAX_NODES: usize = 1 << 20;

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
    let read = |source| BtError::Read {
        path: path.to_path_buf(),
        source,
    };
    let fail = |message: String| BtError::Invalid {
        path: path.to_path_buf(),
        line: None,
        message,
    };
    // A device or a FIFO (`/dev/urandom`, `/dev/stdin`) is refused before it is opened: it
    // could block or never end.
    let meta = std::fs::metadata(path).map_err(read)?;
    if !meta.is_file() {
        return Err(fail(
            "not a regular file (a tree is read from a regular file of at most 4 MiB; docs/nav2.md)"
                .to_owned(),
        ));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_large(path, Some(meta.len())));
    }
    // The cap holds even if the file grows after the check.
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(read)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(path, None));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "not UTF-8 text (byte {}): expected an XML file",
            e.utf8_error().valid_up_to()
        ))
    })?;
    import_str(&text, path)
}

fn too_large(path: &Path, len: Option<u64>) -> BtError {
    BtError::Invalid {
        path: path.to_path_buf(),
        line: None,
        message: format!(
            "{}larger than the importer's file-size limit of {MAX_FILE_BYTES} bytes (4 MiB; docs/nav2.md)",
            len.map(|n| format!("{n} bytes: ")).unwrap_or_default()
        ),
    }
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
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(path, Some(text.len() as u64)));
    }
    let parsed = xml::parse_document(text).map_err(|(line, m)| fail(line, m))?;
    let doc = xml::parse(&parsed).map_err(|(line, m)| fail(line, m))?;
    let (tree, ignored) =
        branch::replanning_branch(&doc.main).map_err(|(line, m)| fail(line, m))?;
    Ok(Imported {
        tree,
        ignored,
        format: doc.format,
    })
}
