//! One DAgger episode: the teacher is asked at every decision of the episode (its label, and
//! its branch values when it scores both actions), the student too (so its history stays that
//! of the episode), and the mixture picks which of the two acts: the teacher with probability
//! beta, drawn from the episode's own stream. The teacher's state depends on the decisions it
//! is shown, never on which action was taken (docs/metrics.md §6), so it labels the student's
//! states as it would its own.

use nav_world::rng::{mix, rng_from_u64, uniform01};
use replan_eval::{EpisodeRecord, episode_record};
use replan_pomdp::{ReplanEnv, ReplanPolicy};

use crate::data::Decision;
use crate::error::ImitateError;

/// The random stream of the mixture's choices (nav_world's streams go to 11, the lookahead
/// has 12).
pub const MIXTURE_STREAM: u64 = 13;

/// A played DAgger episode.
#[derive(Debug, Clone)]
pub struct Played {
    pub seed: u64,
    pub decisions: Vec<Decision>,
    pub record: EpisodeRecord,
    /// Decisions where the student was asked and agreed with the teacher.
    pub agreed: u32,
    /// Decisions where the student was asked.
    pub asked: u32,
}

/// Plays the episode of `seed`; `student` is `None` when the teacher drives alone.
///
/// # Errors
/// [`ImitateError::Env`] when the seed has no feasible scenario.
pub fn play(
    env: &mut ReplanEnv,
    teacher: &mut dyn ReplanPolicy,
    mut student: Option<&mut dyn ReplanPolicy>,
    beta: f64,
    seed: u64,
    mixture_key: u64,
    map_label: &str,
) -> Result<Played, ImitateError> {
    teacher.reset(seed);
    if let Some(s) = student.as_deref_mut() {
        s.reset(seed);
    }
    env.try_reset(seed).map_err(|e| ImitateError::Env {
        seed,
        detail: e.to_string(),
    })?;
    let mut rng = rng_from_u64(mix(mixture_key, &[MIXTURE_STREAM]));
    let (mut agreed, mut asked) = (0, 0);
    let mut decisions = Vec::new();
    while !env.is_done() {
        let obs = *env.observation();
        let ctx = env.policy_context();
        let t = teacher.act(&ctx);
        let values = teacher.branch_values();
        let s = student.as_deref_mut().map(|s| s.act(&ctx));
        // One draw per decision whatever beta is, so the streams line up across settings.
        let u = uniform01(&mut rng);
        let taken = match s {
            Some(s) if u >= beta => s,
            _ => t,
        };
        if let Some(s) = s {
            asked += 1;
            agreed += u32::from(s == t);
        }
        decisions.push(Decision {
            obs,
            label: t.index() as u8,
            values,
            taken: taken.index() as u8,
        });
        env.step_action(taken);
    }
    let strategy = "imitate";
    Ok(Played {
        seed,
        decisions,
        record: episode_record(env, map_label, strategy),
        agreed,
        asked,
    })
}
