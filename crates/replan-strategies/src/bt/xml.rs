//! XML to a plain node tree: BT.CPP v3/v4 root, main tree selection, the generic
//! `<Action ID="...">` forms, and SubTree inlining, within the importer's limits
//! ([`super::MAX_DEPTH`], [`super::MAX_NODES`]; docs/nav2.md "Limits").

use super::{MAX_DEPTH, MAX_NODES};

/// A node of the main tree; it borrows names and attributes from the parsed document.
#[derive(Debug, Clone)]
pub(crate) struct XNode<'a, 'i> {
    pub name: &'a str,
    pub line: u32,
    node: roxmltree::Node<'a, 'i>,
    pub children: Vec<XNode<'a, 'i>>,
}

impl<'a> XNode<'a, '_> {
    pub(crate) fn attr(&self, key: &str) -> Option<&'a str> {
        self.node.attribute(key)
    }
}

pub(crate) struct Doc<'a, 'i> {
    pub format: u8,
    pub main: XNode<'a, 'i>,
}

type Fail = (Option<u32>, String);

/// Nav2's planning subtrees that files reference without defining.
pub(crate) const PLANNING_SUBTREES: [&str; 1] = ["PlanWithLookahead"];

/// The name given to an undefined planning SubTree.
pub(crate) const PLANNER: &str = "ComputePathToPose";

/// Parses the text; roxmltree parses nested elements iteratively, so only the walk below
/// recurses, and it checks the depth before each level.
pub(crate) fn parse_document(text: &str) -> Result<roxmltree::Document<'_>, Fail> {
    roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        (Some(p.row), format!("malformed XML: {e}"))
    })
}

pub(crate) fn parse<'a, 'i>(doc: &'a roxmltree::Document<'i>) -> Result<Doc<'a, 'i>, Fail> {
    // Line numbers by binary search over the newlines: `Document::text_pos_at` scans the text
    // from its start, which made the import quadratic in the number of nodes.
    let text = doc.input_text();
    let newlines: Vec<usize> = text
        .bytes()
        .enumerate()
        .filter_map(|(i, b)| (b == b'\n').then_some(i))
        .collect();
    let mut cx = Cx {
        newlines,
        trees: Vec::new(),
        stack: Vec::new(),
        nodes: 0,
    };
    let root = doc.root_element();
    if root.tag_name().name() != "root" {
        return Err((
            Some(cx.line(root)),
            format!(
                "expected a <root> element, found <{}>",
                root.tag_name().name()
            ),
        ));
    }
    let format = match root.attribute("BTCPP_format") {
        None | Some("3") => 3,
        Some("4") => 4,
        Some(v) => {
            return Err((
                Some(cx.line(root)),
                format!("BTCPP_format={v:?}: expected 3 or 4"),
            ));
        }
    };
    cx.trees = root
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "BehaviorTree")
        .collect();
    let main = match root.attribute("main_tree_to_execute") {
        Some(id) => *cx
            .trees
            .iter()
            .find(|t| t.attribute("ID") == Some(id))
            .ok_or_else(|| {
                (
                    Some(cx.line(root)),
                    format!("main_tree_to_execute={id:?}: no <BehaviorTree ID={id:?}>"),
                )
            })?,
        None if cx.trees.len() == 1 => cx.trees[0],
        None => {
            return Err((
                Some(cx.line(root)),
                format!(
                    "{} <BehaviorTree> elements and no main_tree_to_execute",
                    cx.trees.len()
                ),
            ));
        }
    };
    if let Some(id) = main.attribute("ID") {
        cx.stack.push(id);
    }
    let main = cx.tree_root(main, 1)?;
    Ok(Doc { format, main })
}

struct Cx<'a, 'i> {
    /// Byte offsets of the text's newlines.
    newlines: Vec<usize>,
    trees: Vec<roxmltree::Node<'a, 'i>>,
    /// The SubTree IDs being inlined, outermost first (recursion detection).
    stack: Vec<&'a str>,
    /// Nodes made so far, SubTree expansions included.
    nodes: usize,
}

impl<'a, 'i> Cx<'a, 'i> {
    fn line(&self, n: roxmltree::Node<'_, '_>) -> u32 {
        let pos = n.range().start;
        let row = self.newlines.partition_point(|&p| p < pos) + 1;
        u32::try_from(row).unwrap_or(u32::MAX)
    }

    /// The single root node of a `<BehaviorTree>`, at nesting level `depth`.
    fn tree_root(
        &mut self,
        tree: roxmltree::Node<'a, 'i>,
        depth: usize,
    ) -> Result<XNode<'a, 'i>, Fail> {
        let mut kids = tree.children().filter(|n| n.is_element());
        match (kids.next(), kids.next()) {
            (Some(only), None) => self.node(only, depth),
            (first, second) => Err((
                Some(self.line(tree)),
                format!(
                    "<BehaviorTree ID={:?}> must have exactly one root node, has {}",
                    tree.attribute("ID").unwrap_or(""),
                    usize::from(first.is_some()) + usize::from(second.is_some()) + kids.count()
                ),
            )),
        }
    }

    /// The node `n` at nesting level `depth` (the main tree's root is level 1; an inlined
    /// SubTree's root takes the level of its `<SubTree>` element).
    fn node(&mut self, n: roxmltree::Node<'a, 'i>, depth: usize) -> Result<XNode<'a, 'i>, Fail> {
        let line = self.line(n);
        // Checked before going one level down, so the walk never recurses deeper than this.
        if depth > MAX_DEPTH {
            return Err((
                Some(line),
                format!(
                    "nodes nested deeper than {MAX_DEPTH} levels (the importer's nesting-depth limit, SubTrees inlined; docs/nav2.md)"
                ),
            ));
        }
        self.nodes += 1;
        if self.nodes > MAX_NODES {
            return Err((
                Some(line),
                format!(
                    "the tree has more than {MAX_NODES} nodes after SubTree expansion (the importer's tree-size limit; docs/nav2.md)"
                ),
            ));
        }
        let tag: &'a str = n.tag_name().name();
        let id = || {
            n.attribute("ID")
                .ok_or_else(|| (Some(line), format!("<{tag}> without an ID attribute")))
        };
        if matches!(tag, "SubTree" | "SubTreePlus") {
            let id = id()?;
            if let Some(&t) = self.trees.iter().find(|t| t.attribute("ID") == Some(id)) {
                if self.stack.contains(&id) {
                    let mut cycle = self.stack.clone();
                    cycle.push(id);
                    return Err((
                        Some(line),
                        format!(
                            "SubTree {id:?} includes itself ({}): recursive SubTrees never end",
                            cycle.join(" -> ")
                        ),
                    ));
                }
                self.stack.push(id);
                let inner = self.tree_root(t, depth);
                self.stack.pop();
                return inner;
            }
            if PLANNING_SUBTREES.contains(&id) {
                return Ok(XNode {
                    name: PLANNER,
                    line,
                    node: n,
                    children: Vec::new(),
                });
            }
            let defined: Vec<&str> = self
                .trees
                .iter()
                .filter_map(|t| t.attribute("ID"))
                .collect();
            return Err((
                Some(line),
                format!(
                    "<{tag} ID={id:?}>: the file defines no <BehaviorTree ID={id:?}> (defined: {}; undefined, only {} is taken as ComputePathToPose)",
                    if defined.is_empty() {
                        "none".to_owned()
                    } else {
                        defined.join(", ")
                    },
                    PLANNING_SUBTREES.join(", ")
                ),
            ));
        }
        let name = if matches!(tag, "Action" | "Condition" | "Decorator" | "Control") {
            id()?
        } else {
            tag
        };
        let mut children = Vec::new();
        for c in n.children().filter(|c| c.is_element()) {
            children.push(self.node(c, depth + 1)?);
        }
        Ok(XNode {
            name,
            line,
            node: n,
            children,
        })
    }
}
