//! One row per evaluated episode (`episodes.csv`) and one row of wall-clock timings (`timings.csv`).
//!
//! The records are plain data: the runner fills a [`RawEpisode`] from the simulator's counters and
//! [`EpisodeRecord::from_outcome`] derives the scores, so every formula lives in `scores.rs`.

use serde::{Deserialize, Serialize};

use super::scores::{sgt_episode, sgt_paper, spl};

pub use replan_pomdp::CONTROL_DT_S;
/// How an episode ended (the simulator's own decision, one rule for both crates).
pub use replan_pomdp::EpisodeEnd as Outcome;

/// What the runner measures in one episode, before any score is derived.
#[derive(Debug, Clone, PartialEq)]
pub struct RawEpisode {
    /// Episode seed (one seed = one episode).
    pub seed: u64,
    /// Map name as given on the command line (`16`, or a map YAML path).
    pub map: String,
    /// Global planner name (`dijkstra`, `prm`, `rrt-star`).
    pub global: String,
    /// Local planner name (`dwa`, `mpc`).
    pub local: String,
    /// Strategy name (`no-replan`, ..., `dqn`).
    pub strategy: String,
    /// The goal flag of the final step.
    pub reached_goal: bool,
    /// The collision flag (maximum over the logged steps).
    pub collided: bool,
    /// Control steps of the episode (can reach 509, docs/original-behaviour.md §12.4).
    pub control_steps: u64,
    /// Optimal time OT = OL / speed_max, seconds (docs/original-behaviour.md §11.2).
    pub ot_s: f64,
    /// Optimal length OL of the smoothed reset-time Dijkstra path, metres.
    pub ol_m: f64,
    /// Actual travelled length AL, metres.
    pub al_m: f64,
    /// Replans decided by the strategy; the reset-time plan is not counted
    /// (docs/original-behaviour.md §11.3).
    pub nr: u64,
    /// Replans whose planner returned no path (they still count in `nr`, docs/original-behaviour.md
    /// §12.2).
    pub failed_plans: u64,
}

/// One evaluated episode: a row of `episodes.csv`. Field order is the CSV column order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeRecord {
    /// Episode seed.
    pub seed: u64,
    /// Map name.
    pub map: String,
    /// Global planner name.
    pub global: String,
    /// Local planner name.
    pub local: String,
    /// Strategy name.
    pub strategy: String,
    /// success | collision | timeout (precedence of docs/original-behaviour.md §11.3).
    pub outcome: Outcome,
    /// The collision flag. It is set on a success too when goal and collision coincide; CR counts
    /// this flag, as the original's `sum(collision)` does (docs/original-behaviour.md §11.3), not
    /// `outcome == collision`.
    pub collided: bool,
    /// Actual time AT = control steps x 0.1, seconds.
    pub at_s: f64,
    /// Optimal time OT, seconds.
    pub ot_s: f64,
    /// Optimal length OL, metres.
    pub ol_m: f64,
    /// Actual travelled length AL, metres.
    pub al_m: f64,
    /// The code's SGT (see [`sgt_episode`]): in {0} U [0.25, 1].
    pub sgt: f64,
    /// The paper's SGT with alpha = 4, beta = 8 (see [`sgt_paper`]): in {0} U [0.125, 0.25].
    pub sgt_paper: f64,
    /// SPL (see [`spl`]): in [0, 1].
    pub spl: f64,
    /// Replans, the reset plan not counted.
    pub nr: u64,
    /// Control steps.
    pub control_steps: u64,
    /// Replans whose planner found no path.
    pub failed_plans: u64,
}

impl EpisodeRecord {
    /// Derives the outcome and all scores from the raw counters, with AT = `control_steps` x the
    /// default control interval (records made without an environment, e.g. in tests).
    pub fn from_outcome(raw: RawEpisode) -> EpisodeRecord {
        let at_s = raw.control_steps as f64 * CONTROL_DT_S;
        Self::with_elapsed(raw, at_s)
    }

    /// Derives the outcome and all scores from the raw counters and the environment's own
    /// elapsed time AT (`EpisodeInfo::at_s`, seconds).
    pub fn with_elapsed(raw: RawEpisode, at_s: f64) -> EpisodeRecord {
        let outcome = Outcome::from_flags(raw.reached_goal, raw.collided);
        EpisodeRecord {
            sgt: sgt_episode(raw.reached_goal, raw.collided, at_s, raw.ot_s),
            sgt_paper: sgt_paper(raw.reached_goal, raw.collided, at_s, raw.ot_s),
            spl: spl(raw.reached_goal, raw.ol_m, raw.al_m),
            seed: raw.seed,
            map: raw.map,
            global: raw.global,
            local: raw.local,
            strategy: raw.strategy,
            outcome,
            collided: raw.collided,
            at_s,
            ot_s: raw.ot_s,
            ol_m: raw.ol_m,
            al_m: raw.al_m,
            nr: raw.nr,
            control_steps: raw.control_steps,
            failed_plans: raw.failed_plans,
        }
    }

    /// True when the goal flag was set.
    pub fn is_success(&self) -> bool {
        self.outcome == Outcome::Success
    }
}

/// Wall-clock cost of one episode: a row of `timings.csv` (never part of the byte-identical files).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimingRecord {
    /// Episode seed.
    pub seed: u64,
    /// Strategy name.
    pub strategy: String,
    /// Wall time of the whole episode, milliseconds.
    pub wall_ms: f64,
    /// Wall time spent in the global planner, milliseconds.
    pub plan_ms: f64,
    /// Control steps of the episode.
    pub control_steps: u64,
    /// POMDP decisions of the episode (absent from folders written before it: 0).
    #[serde(default)]
    pub decisions: u64,
    /// Wall time spent choosing actions (the strategy's own cost: a lookahead's rollouts, a
    /// network's forward pass), milliseconds.
    #[serde(default)]
    pub decide_ms: f64,
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A raw episode on map 16 with Dijkstra + DWA; tests override the fields they need.
    pub(crate) fn raw(strategy: &str, seed: u64) -> RawEpisode {
        RawEpisode {
            seed,
            map: "16".into(),
            global: "dijkstra".into(),
            local: "dwa".into(),
            strategy: strategy.into(),
            reached_goal: true,
            collided: false,
            control_steps: 200,
            ot_s: 15.0,
            ol_m: 30.0,
            al_m: 40.0,
            nr: 3,
            failed_plans: 0,
        }
    }

    /// The `episodes.csv` columns are this struct's fields, in order (pinned here, next to them:
    /// a new per-episode metric adds its column to this line). Seed 0 is a time-out at AT = OT:
    /// SGT 0.25, not 1 (docs/fidelity.md, deviation 7).
    #[test]
    fn episodes_csv_format_is_fixed() {
        let recs: Vec<EpisodeRecord> = (0..2u64)
            .map(|seed| {
                EpisodeRecord::from_outcome(RawEpisode {
                    reached_goal: seed % 3 != 0,
                    collided: false,
                    control_steps: 150 + 37 * seed,
                    al_m: 31.0 + seed as f64 / 3.0,
                    nr: 0,
                    ..raw("no-replan", seed)
                })
            })
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let rd = crate::ResultsDir::create(dir.path().join("run"), false).unwrap();
        rd.write_episodes(&recs).unwrap();
        let text = std::fs::read_to_string(rd.file(crate::EPISODES_FILE)).unwrap();
        let expected = "\
seed,map,global,local,strategy,outcome,collided,at_s,ot_s,ol_m,al_m,sgt,sgt_paper,spl,nr,control_steps,failed_plans
0,16,dijkstra,dwa,no-replan,timeout,false,15.000000,15.000000,30.000000,31.000000,0.250000,0.000000,0.000000,0,150,0
1,16,dijkstra,dwa,no-replan,success,false,18.700000,15.000000,30.000000,31.333333,0.802139,0.250000,0.957447,0,187,0
";
        assert_eq!(text, expected);
    }

    #[test]
    fn outcome_precedence_goal_then_collision_then_timeout() {
        assert_eq!(Outcome::from_flags(true, true), Outcome::Success);
        assert_eq!(Outcome::from_flags(true, false), Outcome::Success);
        assert_eq!(Outcome::from_flags(false, true), Outcome::Collision);
        assert_eq!(Outcome::from_flags(false, false), Outcome::Timeout);
    }

    #[test]
    fn from_outcome_success() {
        let r = EpisodeRecord::from_outcome(raw("time-based", 7));
        assert_eq!(r.outcome, Outcome::Success);
        assert_eq!(r.at_s, 20.0);
        // OT 15 s, AT 20 s: code 15/20; paper clip(20, 60, 120) = 60 -> 0.25; SPL 30/40.
        assert_eq!(r.sgt, 0.75);
        assert_eq!(r.sgt_paper, 0.25);
        assert_eq!(r.spl, 0.75);
        assert_eq!((r.nr, r.control_steps, r.seed), (3, 200, 7));
    }

    #[test]
    fn from_outcome_goal_and_collision_on_the_same_step() {
        // Success by precedence, but the code's SGT is 0 (collision flag) and SPL counts the goal.
        let r = EpisodeRecord::from_outcome(RawEpisode {
            collided: true,
            ..raw("x", 0)
        });
        assert_eq!(r.outcome, Outcome::Success);
        assert!(r.collided);
        assert_eq!(r.sgt, 0.0);
        assert_eq!(r.sgt_paper, 0.0);
        assert_eq!(r.spl, 0.75);
    }

    #[test]
    fn from_outcome_timeout_and_collision() {
        let t = EpisodeRecord::from_outcome(RawEpisode {
            reached_goal: false,
            control_steps: 500,
            ..raw("x", 0)
        });
        assert_eq!(t.outcome, Outcome::Timeout);
        // Time-outs keep the code's SGT: 15 / clip(50, 15, 60) = 0.3; paper and SPL give 0.
        assert!((t.sgt - 0.3).abs() < 1e-12);
        assert_eq!((t.sgt_paper, t.spl), (0.0, 0.0));
        let c = EpisodeRecord::from_outcome(RawEpisode {
            reached_goal: false,
            collided: true,
            ..raw("x", 0)
        });
        assert_eq!(c.outcome, Outcome::Collision);
        assert_eq!((c.sgt, c.sgt_paper, c.spl), (0.0, 0.0, 0.0));
    }

    #[test]
    fn outcome_serialises_lowercase() {
        let r = EpisodeRecord::from_outcome(raw("x", 0));
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!(json["outcome"], "success");
        assert_eq!(json["collided"], false);
        let back: Outcome = serde_json::from_str("\"timeout\"").unwrap();
        assert_eq!(back, Outcome::Timeout);
        assert!(serde_json::from_str::<Outcome>("\"Timeout\"").is_err());
        assert_eq!(Outcome::Collision.as_str(), "collision");
    }
}
