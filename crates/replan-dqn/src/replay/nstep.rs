//! n-step returns (`DqnConfig::n_step`, an extension beyond the paper): a window per
//! environment over the last n vector steps turns 1-step transitions into n-step ones before
//! they are stored, so both buffers, the PER priorities and the learner see ordinary
//! transitions that carry their own bootstrap discount.
//!
//! The transition starting at step t of env i is closed at step t + n - 1, or earlier at the end
//! of its episode (step t + k - 1, k <= n):
//! - return R = sum_{j<k} gamma^j r_{t+j} (in f64, then rounded to f32 like the 1-step rewards);
//! - next observation, done and timeout of its last step; discount gamma^k (f64, then f32).
//!
//! The learner's bootstrap mask is done * (1 - timeout) as for 1-step transitions, so a
//! terminated window does not bootstrap and a truncated one (the original's
//! `TimeLimit.truncated`, `replan_pomdp::Step::truncated`) bootstraps from its last
//! observation with gamma^k. Every env's window closes at the same vector step, so the buffer
//! still stores one slot per vector step (n - 1 steps behind the environments). The open
//! windows are part of a resumable checkpoint ([`PendingStep`]).

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::storage::VecTransition;

/// One vector step's 1-step transitions whose n-step windows are still open (owned
/// [`VecTransition`] fields; saved in a resumable checkpoint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PendingStep {
    pub obs: Vec<f32>,
    pub next_obs: Vec<f32>,
    pub actions: Vec<u32>,
    pub rewards: Vec<f32>,
    pub dones: Vec<bool>,
    pub timeouts: Vec<bool>,
}

impl PendingStep {
    fn of(t: &VecTransition<'_>) -> Self {
        PendingStep {
            obs: t.obs.to_vec(),
            next_obs: t.next_obs.to_vec(),
            actions: t.actions.to_vec(),
            rewards: t.rewards.to_vec(),
            dones: t.dones.to_vec(),
            timeouts: t.timeouts.to_vec(),
        }
    }

    fn fits(&self, n_envs: usize, obs_dim: usize) -> bool {
        self.obs.len() == n_envs * obs_dim
            && self.next_obs.len() == n_envs * obs_dim
            && [
                self.actions.len(),
                self.rewards.len(),
                self.dones.len(),
                self.timeouts.len(),
            ]
            .iter()
            .all(|&l| l == n_envs)
    }
}

/// A closed vector step of n-step transitions, ready for [`super::Replay::add`].
#[derive(Debug, Clone, PartialEq)]
pub struct NStepTransition {
    obs: Vec<f32>,
    next_obs: Vec<f32>,
    actions: Vec<u32>,
    rewards: Vec<f32>,
    dones: Vec<bool>,
    timeouts: Vec<bool>,
    discounts: Vec<f32>,
}

impl NStepTransition {
    /// The borrowed form the buffers take.
    pub fn as_transition(&self) -> VecTransition<'_> {
        VecTransition {
            obs: &self.obs,
            next_obs: &self.next_obs,
            actions: &self.actions,
            rewards: &self.rewards,
            dones: &self.dones,
            timeouts: &self.timeouts,
            discounts: Some(&self.discounts),
        }
    }
}

/// The open n-step windows of every environment.
#[derive(Debug, Clone, PartialEq)]
pub struct NStepWindow {
    n: usize,
    gamma: f64,
    n_envs: usize,
    obs_dim: usize,
    /// The last (at most n - 1 between pushes) vector steps, oldest first.
    pending: VecDeque<PendingStep>,
}

impl NStepWindow {
    /// Empty windows of `n` steps (n >= 1) over `n_envs` environments.
    pub fn new(n: usize, gamma: f64, n_envs: usize, obs_dim: usize) -> Self {
        assert!(n >= 1, "n-step window of 0 steps");
        NStepWindow {
            n,
            gamma,
            n_envs,
            obs_dim,
            pending: VecDeque::with_capacity(n),
        }
    }

    /// Windows reopened from a checkpoint's pending steps.
    ///
    /// # Errors
    /// Pending steps that do not fit the sizes, or n - 1 or more of them.
    pub fn with_pending(
        n: usize,
        gamma: f64,
        n_envs: usize,
        obs_dim: usize,
        pending: VecDeque<PendingStep>,
    ) -> Result<Self, String> {
        if pending.len() >= n {
            return Err(format!(
                "{} pending n-step transitions, at most {} expected",
                pending.len(),
                n - 1
            ));
        }
        if !pending.iter().all(|p| p.fits(n_envs, obs_dim)) {
            return Err("a pending n-step transition does not fit the env count".into());
        }
        let mut w = NStepWindow::new(n, gamma, n_envs, obs_dim);
        w.pending = pending;
        Ok(w)
    }

    /// The vector steps whose windows are open, oldest first.
    pub fn pending(&self) -> &VecDeque<PendingStep> {
        &self.pending
    }

    /// Takes in one vector step of 1-step transitions; returns the vector step of n-step
    /// transitions that closes with it (the one n - 1 steps earlier), if any.
    pub fn push(&mut self, t: &VecTransition<'_>) -> Option<NStepTransition> {
        self.pending.push_back(PendingStep::of(t));
        if self.pending.len() < self.n {
            return None;
        }
        let (e, d) = (self.n_envs, self.obs_dim);
        let first = &self.pending[0];
        let mut out = NStepTransition {
            obs: first.obs.clone(),
            next_obs: vec![0.0; e * d],
            actions: first.actions.clone(),
            rewards: vec![0.0; e],
            dones: vec![false; e],
            timeouts: vec![false; e],
            discounts: vec![0.0; e],
        };
        for i in 0..e {
            let (mut ret, mut discount) = (0.0f64, 1.0f64);
            let mut last = self.n - 1;
            for (j, step) in self.pending.iter().enumerate() {
                ret += discount * f64::from(step.rewards[i]);
                discount *= self.gamma;
                if step.dones[i] {
                    last = j;
                    break;
                }
            }
            let end = &self.pending[last];
            out.next_obs[i * d..(i + 1) * d].copy_from_slice(&end.next_obs[i * d..(i + 1) * d]);
            out.rewards[i] = ret as f32;
            out.dones[i] = end.dones[i];
            out.timeouts[i] = end.timeouts[i];
            out.discounts[i] = discount as f32;
        }
        self.pending.pop_front();
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-made sequence of one env (obs = the step's index t, next_obs = t + 1, reward
    /// r_t = t + 1), gamma 0.5, n = 3: an episode terminated at step 3, the next truncated at
    /// step 6, then one running on.
    #[test]
    fn n_step_returns_stop_at_termination_and_bootstrap_at_truncation() {
        let steps: [(f32, bool, bool); 9] = [
            // (reward, terminated, truncated)
            (1.0, false, false),
            (2.0, false, false),
            (3.0, false, false),
            (4.0, true, false), // t = 3: terminated
            (5.0, false, false),
            (6.0, false, false),
            (7.0, false, true), // t = 6: truncated
            (8.0, false, false),
            (9.0, false, false),
        ];
        let mut w = NStepWindow::new(3, 0.5, 1, 1);
        let mut closed = Vec::new();
        for (t, &(r, term, trunc)) in steps.iter().enumerate() {
            let (o, no) = ([t as f32], [t as f32 + 1.0]);
            let out = w.push(&VecTransition {
                obs: &o,
                next_obs: &no,
                actions: &[t as u32 % 2],
                rewards: &[r],
                dones: &[term || trunc],
                timeouts: &[trunc],
                discounts: None,
            });
            assert_eq!(out.is_some(), t >= 2, "step {t}");
            closed.extend(out);
        }
        // (obs, action, R, next_obs, done, timeout, discount) of each stored transition
        let expect: [(f32, u32, f32, f32, bool, bool, f32); 7] = [
            // t = 0: a full window, bootstrap from s_3 with gamma^3
            (
                0.0,
                0,
                1.0 + 0.5 * 2.0 + 0.25 * 3.0,
                3.0,
                false,
                false,
                0.125,
            ),
            (
                1.0,
                1,
                2.0 + 0.5 * 3.0 + 0.25 * 4.0,
                4.0,
                true,
                false,
                0.125,
            ),
            // t = 2, 3: the window stops at the termination (no bootstrap: done, no timeout)
            (2.0, 0, 3.0 + 0.5 * 4.0, 4.0, true, false, 0.25),
            (3.0, 1, 4.0, 4.0, true, false, 0.5),
            // t = 4..6: the window stops at the truncation and bootstraps from s_7 with
            // gamma^k (done and timeout: the learner's mask done (1 - timeout) is 0)
            (4.0, 0, 5.0 + 0.5 * 6.0 + 0.25 * 7.0, 7.0, true, true, 0.125),
            (5.0, 1, 6.0 + 0.5 * 7.0, 7.0, true, true, 0.25),
            (6.0, 0, 7.0, 7.0, true, true, 0.5),
        ];
        assert_eq!(closed.len(), expect.len());
        for (k, (c, e)) in closed.iter().zip(&expect).enumerate() {
            let t = c.as_transition();
            let got = (
                t.obs[0],
                t.actions[0],
                t.rewards[0],
                t.next_obs[0],
                t.dones[0],
                t.timeouts[0],
                t.discounts.unwrap()[0],
            );
            assert_eq!(got, *e, "transition {k}");
        }
        // steps 7 and 8 are pending; a reopened window closes them the same way
        assert_eq!(w.pending().len(), 2);
        let mut back = NStepWindow::with_pending(3, 0.5, 1, 1, w.pending().clone()).unwrap();
        let next = VecTransition {
            obs: &[9.0],
            next_obs: &[10.0],
            actions: &[1],
            rewards: &[10.0],
            dones: &[false],
            timeouts: &[false],
            discounts: None,
        };
        let a = w.push(&next).unwrap();
        assert_eq!(back.push(&next).unwrap(), a);
        let t = a.as_transition();
        assert_eq!(t.obs[0], 7.0);
        assert_eq!(t.rewards[0], 8.0 + 0.5 * 9.0 + 0.25 * 10.0);
        assert_eq!((t.next_obs[0], t.dones[0]), (10.0, false));
        assert!(NStepWindow::with_pending(2, 0.5, 1, 1, w.pending().clone()).is_err());
        assert!(NStepWindow::with_pending(3, 0.5, 2, 1, w.pending().clone()).is_err());
    }

    #[test]
    fn one_step_windows_pass_transitions_through() {
        let mut w = NStepWindow::new(1, 0.9, 2, 1);
        let out = w
            .push(&VecTransition {
                obs: &[1.0, 2.0],
                next_obs: &[3.0, 4.0],
                actions: &[0, 1],
                rewards: &[0.5, -0.25],
                dones: &[false, true],
                timeouts: &[false, false],
                discounts: None,
            })
            .unwrap();
        let t = out.as_transition();
        assert_eq!(t.rewards, &[0.5, -0.25]);
        assert_eq!(t.next_obs, &[3.0, 4.0]);
        assert_eq!(t.discounts.unwrap(), &[0.9f32, 0.9]);
        assert!(w.pending().is_empty());
    }
}
