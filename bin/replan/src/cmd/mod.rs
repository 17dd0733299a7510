//! One module per subcommand.

pub mod compare;
pub mod counterfactual;
pub mod dataset;
pub mod drive;
pub mod eval;
pub mod map;
pub mod plan;
pub mod plot;
pub mod render;
pub mod sweep;
pub mod table;
pub mod threads;
pub mod train;

/// Options shared by every subcommand.
#[derive(Debug, Clone, Copy)]
pub struct Common {
    pub quiet: bool,
    pub threads: Option<usize>,
}

/// Parses "X,Y" into a point.
pub fn parse_point(s: &str) -> Result<nav_world::Vec2, String> {
    let mut it = s.split(',').map(|t| t.trim().parse::<f64>());
    match (it.next(), it.next(), it.next()) {
        (Some(Ok(x)), Some(Ok(y)), None) if x.is_finite() && y.is_finite() => {
            Ok(nav_world::Vec2::new(x, y))
        }
        _ => Err(format!("expected X,Y in metres (e.g. 1,24), got {s:?}")),
    }
}

/// `--global NAME` (dijkstra, prm, rrt-star), as an input error naming the flag.
pub fn global_kind(name: &str) -> anyhow::Result<nav_global::GlobalPlannerKind> {
    name.parse()
        .map_err(|e| crate::failure::bad_input(format!("--global: {e}")))
}

/// `--local NAME` (dwa, mpc), as an input error naming the flag.
pub fn local_kind(name: &str) -> anyhow::Result<nav_local::LocalPlannerKind> {
    name.parse()
        .map_err(|e| crate::failure::bad_input(format!("--local: {e}")))
}
