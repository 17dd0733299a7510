//! Slot storage shared by both buffers: one slot per vector step, holding n_envs transitions
//! (SB3's `[buffer_size / n_envs, n_envs, ...]` arrays), plain `Vec`s, no tensors.

/// One vector step's transitions, env-ordered.
#[derive(Debug, Clone, Copy)]
pub struct VecTransition<'a> {
    /// `[n_envs * obs_dim]` observations before the step.
    pub obs: &'a [f32],
    /// `[n_envs * obs_dim]` next observations (terminal observation for done envs).
    pub next_obs: &'a [f32],
    pub actions: &'a [u32],
    pub rewards: &'a [f32],
    /// terminated || truncated.
    pub dones: &'a [bool],
    /// truncated (the original's TimeLimit.truncated).
    pub timeouts: &'a [bool],
    /// Discount of each transition's bootstrap (n-step returns: gamma^k for a window of k
    /// steps); `None` for 1-step transitions, whose discount is the loss's gamma.
    pub discounts: Option<&'a [f32]>,
}

/// A sampled mini-batch (row-major host arrays).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    pub n: usize,
    pub obs_dim: usize,
    pub obs: Vec<f32>,
    pub next_obs: Vec<f32>,
    pub actions: Vec<u32>,
    pub rewards: Vec<f32>,
    /// done * (1 - timeout): 1 only where the TD target must not bootstrap.
    pub dones: Vec<f32>,
    /// Discount of each sample's bootstrap (n-step replay); empty: the loss's gamma for all.
    pub discounts: Vec<f32>,
    /// Importance weights (all 1 for uniform replay).
    pub weights: Vec<f32>,
    /// Sum-tree indices of the samples (PER only).
    pub tree_idx: Vec<usize>,
    /// (slot, env) of each sample.
    pub slots: Vec<(usize, usize)>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Storage {
    pub slots: usize,
    pub n_envs: usize,
    pub obs_dim: usize,
    pub obs: Vec<f32>,
    pub next_obs: Vec<f32>,
    pub actions: Vec<u32>,
    pub rewards: Vec<f32>,
    pub dones: Vec<f32>,
    pub timeouts: Vec<f32>,
    /// Per-transition bootstrap discounts (n-step replay only; empty otherwise).
    pub discounts: Vec<f32>,
    pub pos: usize,
    pub full: bool,
}

impl Storage {
    pub(crate) fn new(slots: usize, n_envs: usize, obs_dim: usize) -> Self {
        let n = slots * n_envs;
        Storage {
            slots,
            n_envs,
            obs_dim,
            obs: vec![0.0; n * obs_dim],
            next_obs: vec![0.0; n * obs_dim],
            actions: vec![0; n],
            rewards: vec![0.0; n],
            dones: vec![0.0; n],
            timeouts: vec![0.0; n],
            discounts: Vec::new(),
            pos: 0,
            full: false,
        }
    }

    /// Writes slot `pos`, then advances `pos` (wrapping). Returns the slot written.
    pub(crate) fn add(&mut self, t: &VecTransition<'_>) -> usize {
        let (e, d) = (self.n_envs, self.obs_dim);
        assert_eq!(t.obs.len(), e * d, "obs batch size");
        assert_eq!(t.next_obs.len(), e * d, "next_obs batch size");
        let slot = self.pos;
        let base = slot * e;
        self.obs[base * d..(base + e) * d].copy_from_slice(t.obs);
        self.next_obs[base * d..(base + e) * d].copy_from_slice(t.next_obs);
        for i in 0..e {
            self.actions[base + i] = t.actions[i];
            self.rewards[base + i] = t.rewards[i];
            self.dones[base + i] = f32::from(u8::from(t.dones[i]));
            self.timeouts[base + i] = f32::from(u8::from(t.timeouts[i]));
        }
        if let Some(g) = t.discounts {
            assert_eq!(g.len(), e, "discounts batch size");
            if self.discounts.is_empty() {
                self.discounts = vec![0.0; self.slots * e];
            }
            self.discounts[base..base + e].copy_from_slice(g);
        }
        self.pos += 1;
        if self.pos == self.slots {
            self.full = true;
            self.pos = 0;
        }
        slot
    }

    /// Keeps a bootstrap discount per transition from now on (n-step replay), `fill` in the
    /// slots not yet written (which the PER's off-by-one leaf can sample).
    pub(crate) fn enable_discounts(&mut self, fill: f32) {
        if self.discounts.is_empty() {
            self.discounts = vec![fill; self.slots * self.n_envs];
        }
    }

    /// Transitions stored.
    pub(crate) fn len(&self) -> usize {
        (if self.full { self.slots } else { self.pos }) * self.n_envs
    }

    pub(crate) fn start_batch(&self, n: usize) -> Batch {
        Batch {
            n: 0,
            obs_dim: self.obs_dim,
            obs: Vec::with_capacity(n * self.obs_dim),
            next_obs: Vec::with_capacity(n * self.obs_dim),
            actions: Vec::with_capacity(n),
            rewards: Vec::with_capacity(n),
            dones: Vec::with_capacity(n),
            discounts: Vec::new(),
            weights: Vec::with_capacity(n),
            tree_idx: Vec::new(),
            slots: Vec::with_capacity(n),
        }
    }

    /// Appends transition (slot, env) to `b`.
    pub(crate) fn push_sample(&self, b: &mut Batch, slot: usize, env: usize) {
        let k = slot * self.n_envs + env;
        let d = self.obs_dim;
        b.obs.extend_from_slice(&self.obs[k * d..(k + 1) * d]);
        b.next_obs
            .extend_from_slice(&self.next_obs[k * d..(k + 1) * d]);
        b.actions.push(self.actions[k]);
        b.rewards.push(self.rewards[k]);
        b.dones.push(self.dones[k] * (1.0 - self.timeouts[k]));
        if !self.discounts.is_empty() {
            b.discounts.push(self.discounts[k]);
        }
        b.slots.push((slot, env));
        b.n += 1;
    }
}
