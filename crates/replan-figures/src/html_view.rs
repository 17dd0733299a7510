//! `replan view`: one self-contained HTML page of the episodes of several strategies on the same
//! seed, side by side, with a time slider. The page is the JSON of [`ViewData`] (in a
//! `<script type="application/json" id="replan-data">` block, so tests and notebooks can read it
//! back) plus the viewer's script and style (assets/view.js, assets/view.css), all inline: it
//! needs no network when opened. docs/viewer.md shows the page; docs/trace.md the fields.

use nav_world::{ROBOT_RADIUS_M, StaticLayer, Vec2};
use replan_eval::{Actor, EpisodeRecord, ForkError, episode_record};
use replan_pomdp::{Action, EpisodeTrace, ReplanEnv};
use serde::Serialize;

use crate::scene::{pillar_rects, rect_world};

/// The format tag of the embedded JSON (docs/trace.md).
pub const VIEW_FORMAT: &str = "replan-view/1";

const VIEW_JS: &str = include_str!("../assets/view.js");
const VIEW_CSS: &str = include_str!("../assets/view.css");

/// One decision of a strategy that scores both actions (oracle, lookahead, counterfactual).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewDecision {
    /// Control steps done when the decision was made (the trace index of its state).
    pub step: u32,
    /// The action taken.
    pub action: Action,
    /// Values of (keep, replan) behind it.
    pub values: [f64; 2],
}

/// One strategy's traced episode.
#[derive(Debug, Clone)]
pub struct ViewEpisode {
    pub strategy: String,
    pub record: EpisodeRecord,
    pub trace: EpisodeTrace,
    /// Only the scored decisions; empty for a strategy that scores none.
    pub decisions: Vec<ViewDecision>,
}

/// Plays the episode of `seed` with `actor` and the trace on, keeping the branch values of each
/// decision where the actor has them (the oracle's [`replan_eval::Oracle::last_decision`], a
/// policy's `branch_values`). The episode is the one [`replan_eval::run_episode`] plays.
///
/// # Errors
/// When the seed has no feasible scenario, or a branch cannot be forked.
pub fn trace_view_episode(
    env: &mut ReplanEnv,
    actor: &mut Actor,
    seed: u64,
    map_label: &str,
    strategy: &str,
) -> Result<ViewEpisode, ForkError> {
    env.enable_trace(true);
    actor.reset(seed);
    env.try_reset(seed)?;
    let mut decisions = Vec::new();
    while !env.is_done() {
        let step = env.info().control_steps;
        let action = actor.decide(env)?;
        let values = match actor {
            Actor::Oracle(o) => o
                .last_decision()
                .map(|d| [d.values[0].value, d.values[1].value]),
            Actor::Policy(p) => p.branch_values(),
        };
        if let Some(values) = values {
            decisions.push(ViewDecision {
                step,
                action,
                values,
            });
        }
        env.step_action(action);
    }
    Ok(ViewEpisode {
        strategy: strategy.to_owned(),
        record: episode_record(env, map_label, strategy),
        trace: env.trace().cloned().unwrap_or_default(),
        decisions,
    })
}

/// Rounds to centimetres (or hundredths) so the page stays small; docs/trace.md says so.
fn r2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

fn xy(p: Vec2) -> [f64; 2] {
    [r2(p.x), r2(p.y)]
}

/// The map part of the page.
#[derive(Debug, Clone, Serialize)]
pub struct ViewMap {
    pub label: String,
    /// Lower-left corner, metres.
    pub origin: [f64; 2],
    /// Width and height, metres.
    pub size: [f64; 2],
    /// Cell size, metres (lidar hits are cells).
    pub resolution: f64,
    /// Obstacle cells merged into rectangles `[x0, y0, x1, y1]`, metres.
    pub pillars: Vec<[f64; 4]>,
}

/// One replan of the page.
#[derive(Debug, Clone, Serialize)]
pub struct ViewReplan {
    pub step: u32,
    pub x: f64,
    pub y: f64,
    pub ok: bool,
}

/// One scored decision of the page.
#[derive(Debug, Clone, Serialize)]
pub struct ViewDecisionData {
    pub step: u32,
    pub action: &'static str,
    /// (keep, replan); `null` for a value that is not finite.
    pub values: [Option<f64>; 2],
}

/// One episode of the page (docs/trace.md, "The viewer's JSON").
#[derive(Debug, Clone, Serialize)]
pub struct ViewEpisodeData {
    pub strategy: String,
    pub outcome: String,
    pub collided: bool,
    pub control_steps: u64,
    pub nr: u64,
    pub failed_plans: u64,
    pub sgt: f64,
    pub spl: f64,
    pub at_s: f64,
    pub ot_s: f64,
    pub goal: [f64; 2],
    pub robot_radius_m: f64,
    pub obstacle_radius_m: f64,
    /// `robot[k] = [x, y, theta]` after control step k (k = 0: at reset).
    pub robot: Vec<[f64; 3]>,
    /// `obstacles[k] = [x0, y0, x1, y1, ...]`, the obstacle centres after step k.
    pub obstacles: Vec<Vec<f64>>,
    /// `lidar[k] = [i0, j0, i1, j1, ...]`, the lidar hit cells seen from `robot[k]`.
    pub lidar: Vec<Vec<u32>>,
    /// The steps k whose state is in collision.
    pub collision_steps: Vec<u32>,
    /// `paths[n] = [x0, y0, x1, y1, ...]`: the reset path, then the path after each replan.
    pub paths: Vec<Vec<f64>>,
    pub replans: Vec<ViewReplan>,
    pub decisions: Vec<ViewDecisionData>,
}

/// Everything the page shows.
#[derive(Debug, Clone, Serialize)]
pub struct ViewData {
    pub format: &'static str,
    pub map: ViewMap,
    pub seed: u64,
    pub global: String,
    pub local: String,
    pub control_dt_s: f64,
    pub episodes: Vec<ViewEpisodeData>,
}

impl ViewData {
    /// The page's data of `episodes` (same map and seed) on `layer`.
    pub fn new(layer: &StaticLayer, map_label: &str, seed: u64, episodes: &[ViewEpisode]) -> Self {
        let geom = &layer.grid.geom;
        let pillars = pillar_rects(layer)
            .iter()
            .map(|r| {
                let (a, b) = rect_world(geom, r);
                [r2(a.x), r2(a.y), r2(b.x), r2(b.y)]
            })
            .collect();
        let ext = geom.extent_m();
        let first = episodes.first().map(|e| &e.record);
        Self {
            format: VIEW_FORMAT,
            map: ViewMap {
                label: map_label.to_owned(),
                origin: xy(geom.origin),
                size: xy(ext),
                resolution: geom.res(),
                pillars,
            },
            seed,
            global: first.map(|r| r.global.clone()).unwrap_or_default(),
            local: first.map(|r| r.local.clone()).unwrap_or_default(),
            control_dt_s: replan_eval::CONTROL_DT_S,
            episodes: episodes.iter().map(episode_data).collect(),
        }
    }
}

fn episode_data(e: &ViewEpisode) -> ViewEpisodeData {
    let t = &e.trace;
    let r = &e.record;
    let flat = |ps: &[Vec2]| ps.iter().flat_map(|p| xy(*p)).collect::<Vec<f64>>();
    let finite = |v: f64| v.is_finite().then(|| r2(v));
    ViewEpisodeData {
        strategy: e.strategy.clone(),
        outcome: r.outcome.as_str().to_owned(),
        collided: r.collided,
        control_steps: r.control_steps,
        nr: r.nr,
        failed_plans: r.failed_plans,
        sgt: r2(r.sgt),
        spl: r2(r.spl),
        at_s: r2(r.at_s),
        ot_s: r2(r.ot_s),
        goal: xy(t.goal),
        robot_radius_m: ROBOT_RADIUS_M,
        obstacle_radius_m: t.obstacle_radius_m,
        robot: t
            .robot
            .iter()
            .map(|p| [r2(p.x), r2(p.y), r2(p.yaw)])
            .collect(),
        obstacles: t.obstacles.iter().map(|o| flat(o)).collect(),
        lidar: t
            .lidar
            .iter()
            .map(|hits| hits.iter().flat_map(|c| [c.i as u32, c.j as u32]).collect())
            .collect(),
        collision_steps: t
            .collision
            .iter()
            .enumerate()
            .filter(|(_, c)| **c)
            .map(|(k, _)| k as u32)
            .collect(),
        paths: t.paths.iter().map(|p| flat(p)).collect(),
        replans: t
            .replans
            .iter()
            .map(|m| ViewReplan {
                step: m.control_step,
                x: r2(m.pos.x),
                y: r2(m.pos.y),
                ok: m.success,
            })
            .collect(),
        decisions: e
            .decisions
            .iter()
            .map(|d| ViewDecisionData {
                step: d.step,
                action: match d.action {
                    Action::Keep => "keep",
                    Action::Replan => "replan",
                },
                values: [finite(d.values[0]), finite(d.values[1])],
            })
            .collect(),
    }
}

/// Escapes HTML text.
pub(crate) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// JSON for a `<script>` block: `</` cannot close the element early.
pub(crate) fn script_json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value)
        .unwrap_or_else(|_| "null".to_owned())
        .replace("</", "<\\/")
}

/// The self-contained page of `data`.
pub fn view_html(data: &ViewData) -> String {
    let names: Vec<&str> = data.episodes.iter().map(|e| e.strategy.as_str()).collect();
    let title = format!(
        "replan view: map {}, seed {}, {}",
        data.map.label,
        data.seed,
        names.join(" vs ")
    );
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>\n{VIEW_CSS}</style>\n</head>\n<body>\n\
         <noscript>This page draws the episodes with JavaScript.</noscript>\n\
         <div id=\"app\"></div>\n\
         <script type=\"application/json\" id=\"replan-data\">{json}</script>\n\
         <script>\n{VIEW_JS}</script>\n</body>\n</html>\n",
        title = html_escape(&title),
        json = script_json(data),
    )
}

/// Reads the embedded JSON back from a page (tests and tools).
pub fn embedded_json(html: &str) -> Option<&str> {
    let open = "id=\"replan-data\">";
    let start = html.find(open)? + open.len();
    let len = html[start..].find("</script>")?;
    Some(&html[start..start + len])
}
