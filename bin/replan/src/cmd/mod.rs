//! One module per subcommand.

pub mod compare;
pub mod counterfactual;
pub mod dataset;
pub mod drive;
pub mod env_args;
pub mod eval;
pub mod export;
pub mod imitate;
pub mod map;
pub mod plan;
pub mod plot;
pub mod render;
pub mod report;
pub mod scenarios;
pub mod sweep;
pub mod table;
pub mod threads;
pub mod train;
pub mod tune;
pub mod view;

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

/// A point of `flag` inside the map's extent, else an input error naming the flag.
pub fn check_inside(
    flag: &str,
    p: nav_world::Vec2,
    map: &replan_pomdp::LoadedMap,
) -> anyhow::Result<()> {
    let g = &map.grid.geom;
    let ext = g.extent_m();
    let (x0, y0) = (g.origin.x, g.origin.y);
    let (x1, y1) = (x0 + ext.x, y0 + ext.y);
    if p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1 {
        return Ok(());
    }
    Err(crate::failure::bad_input(format!(
        "{flag} {},{}: outside map {} (x in [{x0}, {x1:.1}], y in [{y0}, {y1:.1}] m)",
        p.x, p.y, map.label
    )))
}

/// The planners and preset given (the library's defaults for the others), for the commands that
/// run a planner on a bare map.
pub fn planners(
    global: Option<&str>,
    local: Option<&str>,
    preset: Option<&str>,
) -> anyhow::Result<replan_pomdp::EnvSpec> {
    let layer = replan_pomdp::EnvLayer::parse(replan_pomdp::EnvText {
        global,
        local,
        preset,
        ..replan_pomdp::EnvText::default()
    })
    .map_err(crate::failure::setting_error)?;
    Ok(layer.finish())
}

/// `--map` (a pillar count or a ROS map YAML), loaded; the default pillar map when not given.
pub fn load_map(map: Option<&str>) -> anyhow::Result<replan_pomdp::LoadedMap> {
    let default = replan_pomdp::DEFAULT_PILLARS.to_string();
    replan_pomdp::load_map_setting(map.unwrap_or(&default)).map_err(crate::failure::setting_error)
}
