//! Nav2's replanning behaviour-tree nodes on simulated time, and the `ReplanPolicy` that ticks
//! such a tree once per decision (docs/nav2.md describes the semantics and the mapping).
//!
//! A tree is described by a [`NodeSpec`] (built by the `nav2-*` strategies or imported from a
//! Nav2 XML file by `crate::bt`) and instantiated with [`NodeSpec::build`]. The leaf
//! [`NodeSpec::ComputePathToPose`] requests a replan and stays RUNNING until the environment
//! has made the plan (one POMDP step later); it then succeeds, or fails when the planner found
//! no path. The plan made at reset counts as the tree's first plan: before the first decision
//! the tree is ticked once at time 0 with that plan already made (see [`BtPolicy`]).

mod compute_path;
mod distance_controller;
mod global_updated_goal;
mod goal_updated;
mod inverter;
mod is_goal_nearby;
mod is_path_valid;
mod no_op;
mod ordered;
mod path_expiring_timer;
mod pipeline_sequence;
mod rate_controller;
mod reactive;
mod recovery_node;
mod speed_controller;

mod strategy;
mod throttle;

pub(crate) use is_goal_nearby::remaining_length;
pub use is_path_valid::path_is_valid;
pub use speed_controller::scaled_rate;
pub use strategy::{Bound, Nav2Kind, Param};

use replan_pomdp::Action;
use replan_pomdp::{PolicyContext, ReplanPolicy};

/// Result of ticking a node (BT.CPP's NodeStatus without SKIPPED).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Not ticked since the last halt.
    Idle,
    Running,
    Success,
    Failure,
}

/// What a node sees during one tick.
pub struct Tick<'c, 'a> {
    pub ctx: &'c PolicyContext<'a>,
    /// The priming tick: ComputePathToPose succeeds at once (the reset plan).
    pub prime: bool,
    /// Set by ComputePathToPose when it asks for a plan.
    pub replan: bool,
}

impl Tick<'_, '_> {
    /// Simulated time of the tick, seconds.
    pub fn now(&self) -> f64 {
        self.ctx.time_s
    }
}

/// Tolerance of timer comparisons: simulated times are multiples of dt, and 0.1 s steps do not
/// add up exactly in binary floating point.
pub(crate) const TIME_EPS: f64 = 1e-9;

/// `now - start >= period` on simulated time.
pub(crate) fn elapsed(now: f64, start: f64, period: f64) -> bool {
    now - start + TIME_EPS >= period
}

/// One behaviour-tree node.
pub trait BtNode: Send + std::fmt::Debug {
    fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status;
    /// Back to idle, as a parent's halt does (conditions keep their timers, as in Nav2).
    fn halt(&mut self);
    /// A new episode: every flag and timer back to its initial value.
    fn reset(&mut self);
}

/// A child slot: the node and the status it last returned.
#[derive(Debug)]
pub struct Child {
    node: Box<dyn BtNode>,
    status: Status,
}

impl Child {
    pub fn new(node: Box<dyn BtNode>) -> Self {
        Self {
            node,
            status: Status::Idle,
        }
    }
    pub fn tick(&mut self, t: &mut Tick<'_, '_>) -> Status {
        self.status = self.node.tick(t);
        self.status
    }
    pub fn halt(&mut self) {
        self.node.halt();
        self.status = Status::Idle;
    }
    pub fn reset(&mut self) {
        self.node.reset();
        self.status = Status::Idle;
    }
    pub fn status(&self) -> Status {
        self.status
    }
}

pub(crate) fn halt_all(children: &mut [Child]) {
    children.iter_mut().for_each(Child::halt);
}

/// A behaviour tree made of the supported Nav2 nodes, with their ports (SI units).
#[derive(Debug, Clone, PartialEq)]
pub enum NodeSpec {
    /// Ticks the child at `hz` (timer restarted when the child succeeds).
    RateController {
        hz: f64,
        child: Box<NodeSpec>,
    },
    /// Ticks the child each time the robot is `distance` metres (straight line) from where it
    /// was at the last success.
    DistanceController {
        distance: f64,
        child: Box<NodeSpec>,
    },
    /// Ticks the child at a rate scaled with the robot's speed.
    SpeedController {
        min_rate: f64,
        max_rate: f64,
        min_speed: f64,
        max_speed: f64,
        child: Box<NodeSpec>,
    },
    /// SUCCESS once the path is `seconds` old (timer restarted by a new path and by success).
    PathExpiringTimer {
        seconds: f64,
    },
    /// SUCCESS while the path, from the pose nearest the robot on, is collision-free.
    IsPathValid,
    /// SUCCESS when the remaining path is shorter than `proximity_threshold` metres.
    IsGoalNearby {
        proximity_threshold: f64,
        max_robot_pose_search_dist: f64,
    },
    /// Never true: the goal of an episode is fixed.
    GoalUpdated,
    /// Never true: the goal of an episode is fixed.
    GlobalUpdatedGoal,
    Inverter(Box<NodeSpec>),
    Sequence(Vec<NodeSpec>),
    ReactiveSequence(Vec<NodeSpec>),
    Fallback(Vec<NodeSpec>),
    ReactiveFallback(Vec<NodeSpec>),
    PipelineSequence(Vec<NodeSpec>),
    RecoveryNode {
        number_of_retries: u32,
        children: Vec<NodeSpec>,
    },
    /// An action outside the replanning decision (selectors, recovery actions): SUCCESS.
    NoOp(String),
    /// Requests a plan; RUNNING until it is made, then SUCCESS (FAILURE if no path was found).
    ComputePathToPose,
}

impl NodeSpec {
    /// Instantiates the tree.
    pub fn build(&self) -> Child {
        let b = |n: &NodeSpec| n.build();
        let many = |v: &[NodeSpec]| v.iter().map(NodeSpec::build).collect::<Vec<_>>();
        Child::new(match self {
            NodeSpec::RateController { hz, child } => {
                Box::new(rate_controller::RateController::new(*hz, b(child)))
            }
            NodeSpec::DistanceController { distance, child } => Box::new(
                distance_controller::DistanceController::new(*distance, b(child)),
            ),
            NodeSpec::SpeedController {
                min_rate,
                max_rate,
                min_speed,
                max_speed,
                child,
            } => Box::new(speed_controller::SpeedController::new(
                speed_controller::SpeedConfig {
                    min_rate: *min_rate,
                    max_rate: *max_rate,
                    min_speed: *min_speed,
                    max_speed: *max_speed,
                },
                b(child),
            )),
            NodeSpec::PathExpiringTimer { seconds } => {
                Box::new(path_expiring_timer::PathExpiringTimer::new(*seconds))
            }
            NodeSpec::IsPathValid => Box::new(is_path_valid::IsPathValid),
            NodeSpec::IsGoalNearby {
                proximity_threshold,
                max_robot_pose_search_dist,
            } => Box::new(is_goal_nearby::IsGoalNearby::new(
                *proximity_threshold,
                *max_robot_pose_search_dist,
            )),
            NodeSpec::GoalUpdated => Box::new(goal_updated::GoalUpdated),
            NodeSpec::GlobalUpdatedGoal => Box::new(global_updated_goal::GlobalUpdatedGoal),
            NodeSpec::Inverter(c) => Box::new(inverter::Inverter::new(b(c))),
            NodeSpec::Sequence(v) => Box::new(ordered::Ordered::sequence(many(v))),
            NodeSpec::ReactiveSequence(v) => Box::new(reactive::Reactive::sequence(many(v))),
            NodeSpec::Fallback(v) => Box::new(ordered::Ordered::fallback(many(v))),
            NodeSpec::ReactiveFallback(v) => Box::new(reactive::Reactive::fallback(many(v))),
            NodeSpec::PipelineSequence(v) => {
                Box::new(pipeline_sequence::PipelineSequence::new(many(v)))
            }
            NodeSpec::RecoveryNode {
                number_of_retries,
                children,
            } => Box::new(recovery_node::RecoveryNode::new(
                *number_of_retries,
                many(children),
            )),
            NodeSpec::NoOp(_) => Box::new(no_op::NoOp),
            NodeSpec::ComputePathToPose => Box::new(compute_path::ComputePathToPose::default()),
        })
    }
}

/// A `ReplanPolicy` ticking a Nav2 tree once per decision: it replans when the tree's
/// ComputePathToPose asks for a plan.
///
/// The tree stands for the replanning branch of a `PipelineSequence` whose other children
/// (FollowPath ...) keep running: a branch that fails is halted, as that PipelineSequence
/// does, and starts over at the next tick.
#[derive(Debug)]
pub struct BtPolicy {
    name: String,
    spec: NodeSpec,
    root: Child,
    primed: bool,
}

impl BtPolicy {
    pub fn new(name: impl Into<String>, spec: NodeSpec) -> Self {
        Self {
            name: name.into(),
            root: spec.build(),
            spec,
            primed: false,
        }
    }

    /// The tree it ticks.
    pub fn spec(&self) -> &NodeSpec {
        &self.spec
    }

    fn tick(&mut self, ctx: &PolicyContext<'_>, prime: bool) -> bool {
        let mut t = Tick {
            ctx,
            prime,
            replan: false,
        };
        if self.root.tick(&mut t) == Status::Failure {
            self.root.halt();
        }
        t.replan
    }
}

impl Clone for BtPolicy {
    fn clone(&self) -> Self {
        Self::new(self.name.clone(), self.spec.clone())
    }
}

impl ReplanPolicy for BtPolicy {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn reset(&mut self, _seed: u64) {
        self.root.reset();
        self.primed = false;
    }
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        if !self.primed {
            // The reset plan is the tree's first plan, made at time 0.
            let mut at_reset = *ctx;
            at_reset.time_s = 0.0;
            at_reset.step_count = 0;
            self.tick(&at_reset, true);
            self.primed = true;
        }
        if self.tick(ctx, false) {
            Action::Replan
        } else {
            Action::Keep
        }
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    //! Hand-made timelines: a context per decision, and a driver that plays the environment's
    //! part (a requested plan is made before the next decision).

    use super::*;
    use nav_world::{GridGeometry, OccupancyGrid, Pose, StaticLayer, Twist, Vec2};
    use replan_pomdp::CostmapView;
    use replan_pomdp::OBS_DIM;
    use std::sync::OnceLock;

    pub(crate) static OBS: [f32; OBS_DIM] = [0.0; OBS_DIM];

    /// A free 5 m x 5 m map of 0.1 m cells.
    pub(crate) fn free_layer() -> &'static StaticLayer {
        static L: OnceLock<StaticLayer> = OnceLock::new();
        L.get_or_init(|| {
            StaticLayer::new(OccupancyGrid::new_free(GridGeometry {
                width: 50,
                height: 50,
                resolution: 0.1,
                origin: Vec2::ZERO,
            }))
        })
    }

    pub(crate) static PATH: [Vec2; 2] = [Vec2::new(1.0, 1.0), Vec2::new(4.0, 1.0)];

    /// The state of one decision.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Moment {
        pub step: u32,
        pub x: f64,
        pub speed: f64,
        pub plans: u32,
        pub replans: u32,
    }

    impl Moment {
        pub(crate) fn ctx(&self) -> PolicyContext<'static> {
            PolicyContext {
                obs: &OBS,
                step_count: self.step,
                stuck_time: 0.0,
                travelled: self.x,
                dist_to_goal: 10.0,
                time_s: self.step as f64 * 0.1,
                pose: Pose::new(self.x, 1.0, 0.0),
                velocity: Twist::new(self.speed, 0.0, 0.0),
                path: &PATH,
                plans: self.plans,
                replans: self.replans,
                costmap: CostmapView {
                    layer: free_layer(),
                    hits: &[],
                    robot_radius_m: 1.0,
                },
                env: None,
            }
        }
    }

    /// Plays `decisions` decisions: a keep lasts one control step, a replan ten (the plan
    /// succeeds unless `fail_plans`), the robot moving at `speed(step)` along x. Returns the
    /// control steps at which the policy replanned.
    pub(crate) fn drive(
        policy: &mut dyn ReplanPolicy,
        decisions: usize,
        speed: &dyn Fn(u32) -> f64,
        fail_plans: bool,
    ) -> Vec<u32> {
        policy.reset(0);
        let mut m = Moment {
            step: 1,
            x: 0.0,
            speed: speed(1),
            plans: 1,
            replans: 0,
        };
        let mut out = Vec::new();
        for _ in 0..decisions {
            let a = policy.act(&m.ctx());
            let n = if a == Action::Replan {
                out.push(m.step);
                m.replans += 1;
                if !fail_plans {
                    m.plans += 1;
                }
                10
            } else {
                1
            };
            for _ in 0..n {
                m.step += 1;
                m.speed = speed(m.step);
                m.x += m.speed * 0.1;
            }
        }
        out
    }

    pub(crate) fn policy(spec: NodeSpec) -> BtPolicy {
        BtPolicy::new("test", spec)
    }

    pub(crate) fn cptp() -> Box<NodeSpec> {
        Box::new(NodeSpec::ComputePathToPose)
    }
}
