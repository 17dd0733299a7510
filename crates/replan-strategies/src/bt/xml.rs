//! XML to a plain node tree: BT.CPP v3/v4 root, main tree selection, the generic
//! `<Action ID="...">` forms, and SubTree inlining.

/// A node of the main tree.
#[derive(Debug, Clone)]
pub(crate) struct XNode {
    pub name: String,
    pub line: u32,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<XNode>,
}

impl XNode {
    pub(crate) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

pub(crate) struct Doc {
    pub format: u8,
    pub main: XNode,
}

type Fail = (Option<u32>, String);

/// Nav2's planning subtrees that files reference without defining.
pub(crate) const PLANNING_SUBTREES: [&str; 1] = ["PlanWithLookahead"];

/// The name given to an undefined planning SubTree.
pub(crate) const PLANNER: &str = "ComputePathToPose";

pub(crate) fn parse(text: &str) -> Result<Doc, Fail> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        (Some(p.row), format!("malformed XML: {e}"))
    })?;
    let cx = Cx {
        doc: &doc,
        trees: Vec::new(),
    };
    let line = |n: roxmltree::Node<'_, '_>| cx.line(n);
    let root = doc.root_element();
    if root.tag_name().name() != "root" {
        return Err((
            Some(line(root)),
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
                Some(line(root)),
                format!("BTCPP_format={v:?}: expected 3 or 4"),
            ));
        }
    };
    let trees: Vec<roxmltree::Node<'_, '_>> = root
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "BehaviorTree")
        .collect();
    let main = match root.attribute("main_tree_to_execute") {
        Some(id) => trees
            .iter()
            .find(|t| t.attribute("ID") == Some(id))
            .ok_or_else(|| {
                (
                    Some(line(root)),
                    format!("main_tree_to_execute={id:?}: no <BehaviorTree ID={id:?}>"),
                )
            })?,
        None if trees.len() == 1 => &trees[0],
        None => {
            return Err((
                Some(line(root)),
                format!(
                    "{} <BehaviorTree> elements and no main_tree_to_execute",
                    trees.len()
                ),
            ));
        }
    };
    let main = *main;
    let cx = Cx { doc: &doc, trees };
    let main = cx.tree_root(main, &mut Vec::new())?;
    Ok(Doc { format, main })
}

struct Cx<'a, 'i> {
    doc: &'a roxmltree::Document<'i>,
    trees: Vec<roxmltree::Node<'a, 'i>>,
}

impl<'a, 'i> Cx<'a, 'i> {
    fn line(&self, n: roxmltree::Node<'_, '_>) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }

    /// The single root node of a `<BehaviorTree>`.
    fn tree_root(
        &self,
        tree: roxmltree::Node<'a, 'i>,
        stack: &mut Vec<String>,
    ) -> Result<XNode, Fail> {
        let kids: Vec<_> = tree.children().filter(|n| n.is_element()).collect();
        if kids.len() != 1 {
            return Err((
                Some(self.line(tree)),
                format!(
                    "<BehaviorTree ID={:?}> must have exactly one root node, has {}",
                    tree.attribute("ID").unwrap_or(""),
                    kids.len()
                ),
            ));
        }
        self.node(kids[0], stack)
    }

    fn node(&self, n: roxmltree::Node<'a, 'i>, stack: &mut Vec<String>) -> Result<XNode, Fail> {
        let line = self.line(n);
        let tag = n.tag_name().name();
        let attrs: Vec<(String, String)> = n
            .attributes()
            .map(|a| (a.name().to_owned(), a.value().to_owned()))
            .collect();
        let id = || {
            n.attribute("ID")
                .map(str::to_owned)
                .ok_or_else(|| (Some(line), format!("<{tag}> without an ID attribute")))
        };
        if matches!(tag, "SubTree" | "SubTreePlus") {
            let id = id()?;
            if let Some(t) = self
                .trees
                .iter()
                .find(|t| t.attribute("ID") == Some(id.as_str()))
            {
                if stack.contains(&id) {
                    return Err((Some(line), format!("SubTree {id:?} includes itself")));
                }
                stack.push(id);
                let inner = self.tree_root(*t, stack);
                stack.pop();
                return inner;
            }
            let name = if PLANNING_SUBTREES.contains(&id.as_str()) {
                PLANNER.to_owned()
            } else {
                format!("SubTree {id}")
            };
            return Ok(XNode {
                name,
                line,
                attrs,
                children: Vec::new(),
            });
        }
        let name = if matches!(tag, "Action" | "Condition" | "Decorator" | "Control") {
            id()?
        } else {
            tag.to_owned()
        };
        let children = n
            .children()
            .filter(|c| c.is_element())
            .map(|c| self.node(c, stack))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(XNode {
            name,
            line,
            attrs,
            children,
        })
    }
}
