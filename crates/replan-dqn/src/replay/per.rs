//! The original's `PrioritizedReplayBuffer` (docs/original-behaviour.md §10.2), bugs included and
//! switchable.
//!
//! One sum-tree leaf per slot, shared by the slot's n_envs transitions. `add` writes slot `pos`,
//! advances `pos`, then adds a leaf with `max_priority` whose payload is the *advanced* pos
//! (QUIRK off-by-one: leaf k points at slot k+1; `off_by_one = false` stores the written slot).
//! `sample` raises beta, draws one value per equal segment of the total, descends the tree, then
//! draws the env index within each slot; weights w = (n_entries P)^-beta / max w.

use nav_world::rng::{SimRng, below, uniform};

use super::storage::{Batch, Storage, VecTransition};
use super::sum_tree::SumTree;

/// PER hyper-parameters (defaults: alpha 0.6, beta0 0.4, increment 1e-5, eps 1e-6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerConfig {
    pub alpha: f64,
    pub beta0: f64,
    pub beta_increment: f64,
    pub eps: f64,
    pub off_by_one: bool,
}

impl Default for PerConfig {
    fn default() -> Self {
        PerConfig {
            alpha: 0.6,
            beta0: 0.4,
            beta_increment: 1e-5,
            eps: 1e-6,
            off_by_one: true,
        }
    }
}

/// Prioritized replay over slots of n_envs transitions.
#[derive(Debug, Clone, PartialEq)]
pub struct PerReplay {
    pub(crate) storage: Storage,
    pub(crate) tree: SumTree,
    pub(crate) params: PerConfig,
    /// Current beta (raised on every sample call, capped at 1).
    pub(crate) beta: f64,
    /// Largest priority written so far (starts at eps).
    pub(crate) max_priority: f64,
}

impl PerReplay {
    /// `slots` = buffer_size / n_envs.
    pub fn new(slots: usize, n_envs: usize, obs_dim: usize, params: PerConfig) -> Self {
        PerReplay {
            storage: Storage::new(slots, n_envs, obs_dim),
            tree: SumTree::new(slots, params.eps),
            params,
            beta: params.beta0,
            max_priority: params.eps,
        }
    }

    /// The sum tree (read-only).
    pub fn tree(&self) -> &SumTree {
        &self.tree
    }

    /// Current beta.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Current max priority.
    pub fn max_priority(&self) -> f64 {
        self.max_priority
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.storage.len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Stores one vector step and adds its leaf.
    pub fn add(&mut self, t: &VecTransition<'_>) {
        let written = self.storage.add(t);
        let payload = if self.params.off_by_one {
            self.storage.pos
        } else {
            written
        };
        self.tree.add(self.max_priority, payload);
    }

    /// Samples `n` transitions by stratified descent.
    pub fn sample(&mut self, n: usize, rng: &mut SimRng) -> Batch {
        self.beta = (self.beta + self.params.beta_increment).min(1.0);
        let total = self.tree.total();
        let seg = total / n as f64;
        let mut picks = Vec::with_capacity(n);
        for i in 0..n {
            let s = uniform(rng, seg * i as f64, seg * (i + 1) as f64);
            picks.push(self.tree.get(s));
        }
        let st = &self.storage;
        let envs: Vec<usize> = (0..n)
            .map(|_| below(rng, st.n_envs as u64) as usize)
            .collect();
        let n_entries = self.tree.n_entries().max(1) as f64;
        let w: Vec<f64> = picks
            .iter()
            .map(|&(_, p, _)| (n_entries * (p / total)).powf(-self.beta))
            .collect();
        let w_max = w.iter().cloned().fold(f64::MIN, f64::max);
        let mut b = st.start_batch(n);
        for (&(idx, _, slot), &env) in picks.iter().zip(&envs) {
            st.push_sample(&mut b, slot, env);
            b.tree_idx.push(idx);
        }
        b.weights = w.iter().map(|&x| (x / w_max) as f32).collect();
        b
    }

    /// Writes p = (|err| + eps)^alpha into the sampled leaves (in batch order, so a repeated
    /// leaf keeps the last value) and raises max_priority.
    pub fn update_priorities(&mut self, tree_idx: &[usize], errors: &[f64]) {
        for (&idx, &e) in tree_idx.iter().zip(errors) {
            let p = (e.abs() + self.params.eps).powf(self.params.alpha);
            self.tree.update(idx, p);
            self.max_priority = self.max_priority.max(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nav_world::rng::stream_rng;

    fn push(r: &mut PerReplay, val: f32) {
        let e = r.storage.n_envs;
        let d = r.storage.obs_dim;
        let obs = vec![val; e * d];
        r.add(&VecTransition {
            obs: &obs,
            next_obs: &obs,
            actions: &vec![0; e],
            rewards: &vec![val; e],
            dones: &vec![false; e],
            timeouts: &vec![false; e],
            discounts: None,
        });
    }

    #[test]
    fn off_by_one_payload_points_at_the_next_slot() {
        let mut r = PerReplay::new(4, 2, 1, PerConfig::default());
        push(&mut r, 1.0);
        push(&mut r, 2.0);
        // leaf 0 -> slot 1, leaf 1 -> slot 2 (not yet written: zeros)
        assert_eq!(r.tree().payload(0), 1);
        assert_eq!(r.tree().payload(1), 2);
        push(&mut r, 3.0);
        push(&mut r, 4.0);
        // the 4th add wraps pos to 0: leaf 3 -> slot 0 (the oldest)
        assert_eq!(r.tree().payload(3), 0);
        let mut fixed = PerReplay::new(
            4,
            2,
            1,
            PerConfig {
                off_by_one: false,
                ..Default::default()
            },
        );
        push(&mut fixed, 1.0);
        push(&mut fixed, 2.0);
        assert_eq!(fixed.tree().payload(0), 0);
        assert_eq!(fixed.tree().payload(1), 1);
    }

    #[test]
    fn sampling_the_newest_leaf_returns_an_unwritten_slot() {
        let mut r = PerReplay::new(4, 1, 1, PerConfig::default());
        push(&mut r, 5.0);
        // give leaf 0 (payload slot 1, never written) nearly all the mass
        r.update_priorities(&[3], &[100.0]);
        let mut rng = stream_rng(1, 2);
        let b = r.sample(8, &mut rng);
        assert!(b.slots.iter().all(|&(s, _)| s == 1 || s == 0));
        let at_one = b.slots.iter().filter(|&&(s, _)| s == 1).count();
        assert!(at_one >= 7, "{:?}", b.slots);
        // slot 1 was never written: zeros
        let k = b.slots.iter().position(|&(s, _)| s == 1).unwrap();
        assert_eq!(b.rewards[k], 0.0);
    }

    #[test]
    fn beta_weights_and_max_priority() {
        let mut r = PerReplay::new(8, 2, 1, PerConfig::default());
        for k in 0..8 {
            push(&mut r, k as f32);
        }
        let mut rng = stream_rng(3, 4);
        let b = r.sample(4, &mut rng);
        assert!((r.beta() - 0.40001).abs() < 1e-12);
        // all leaves equal: every weight is 1
        assert!(
            b.weights.iter().all(|&w| (w - 1.0).abs() < 1e-6),
            "{:?}",
            b.weights
        );
        r.update_priorities(&b.tree_idx[..1], &[2.0]);
        let p = (2.0f64 + 1e-6).powf(0.6);
        assert!((r.max_priority() - p).abs() < 1e-12);
        assert!((r.tree().node(b.tree_idx[0]) - p).abs() < 1e-12);
        let b2 = r.sample(4, &mut rng);
        let wmax = b2.weights.iter().cloned().fold(0f32, f32::max);
        assert!((wmax - 1.0).abs() < 1e-6);
        // the high-priority leaf has the smallest weight
        for _ in 0..100_000 {
            r.beta = (r.beta + r.params.beta_increment).min(1.0);
        }
        assert_eq!(r.beta(), 1.0);
    }
}
