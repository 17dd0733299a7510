//! Binary snapshot of a replay buffer (little-endian; only the filled slots are written).
//!
//! Layout: magic `RPLNRB01`, kind u8 (0 uniform, 1 PER), slots, n_envs, obs_dim, pos (u64),
//! full u8, then for the filled slots: obs, next_obs (f32), actions (u32), rewards, dones,
//! timeouts (f32); PER adds alpha, beta0, beta_increment, eps (f64), off_by_one u8, beta,
//! max_priority (f64), the tree nodes (f64), payloads, write, n_entries (u64). An n-step
//! buffer (per-transition discounts) appends the tag `DISC` and the discounts of every slot
//! (f32, slots x n_envs); a 1-step buffer's snapshot is unchanged.

use super::Replay;
use super::per::{PerConfig, PerReplay};
use super::storage::Storage;
use super::sum_tree::SumTree;
use super::uniform::UniformReplay;

const MAGIC: &[u8; 8] = b"RPLNRB01";
const DISCOUNTS_TAG: &[u8; 4] = b"DISC";

struct W(Vec<u8>);
impl W {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f32s(&mut self, v: &[f32]) {
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn u32s(&mut self, v: &[u32]) {
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
}

struct R<'a>(&'a [u8]);
impl R<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.0.len() < n {
            return Err("truncated replay snapshot".into());
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn usize(&mut self) -> Result<usize, String> {
        usize::try_from(self.u64()?).map_err(|_| "value too large".to_string())
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f32s_into(&mut self, out: &mut [f32]) -> Result<(), String> {
        let b = self.take(out.len() * 4)?;
        for (o, c) in out.iter_mut().zip(b.chunks_exact(4)) {
            *o = f32::from_le_bytes(c.try_into().expect("4 bytes"));
        }
        Ok(())
    }
    fn u32s_into(&mut self, out: &mut [u32]) -> Result<(), String> {
        let b = self.take(out.len() * 4)?;
        for (o, c) in out.iter_mut().zip(b.chunks_exact(4)) {
            *o = u32::from_le_bytes(c.try_into().expect("4 bytes"));
        }
        Ok(())
    }
}

fn write_storage(w: &mut W, s: &Storage) {
    w.u64(s.slots as u64);
    w.u64(s.n_envs as u64);
    w.u64(s.obs_dim as u64);
    w.u64(s.pos as u64);
    w.u8(u8::from(s.full));
    let n = s.len();
    let d = s.obs_dim;
    w.f32s(&s.obs[..n * d]);
    w.f32s(&s.next_obs[..n * d]);
    w.u32s(&s.actions[..n]);
    w.f32s(&s.rewards[..n]);
    w.f32s(&s.dones[..n]);
    w.f32s(&s.timeouts[..n]);
}

fn read_storage(r: &mut R<'_>) -> Result<Storage, String> {
    let (slots, n_envs, obs_dim, pos) = (r.usize()?, r.usize()?, r.usize()?, r.usize()?);
    let full = r.u8()? != 0;
    if slots == 0
        || n_envs == 0
        || pos >= slots
        || slots.saturating_mul(n_envs).saturating_mul(obs_dim) > (1 << 34)
    {
        return Err("implausible replay dimensions".into());
    }
    let mut s = Storage::new(slots, n_envs, obs_dim);
    s.pos = pos;
    s.full = full;
    let n = s.len();
    r.f32s_into(&mut s.obs[..n * obs_dim])?;
    r.f32s_into(&mut s.next_obs[..n * obs_dim])?;
    r.u32s_into(&mut s.actions[..n])?;
    r.f32s_into(&mut s.rewards[..n])?;
    r.f32s_into(&mut s.dones[..n])?;
    r.f32s_into(&mut s.timeouts[..n])?;
    Ok(s)
}

/// Serialises a buffer.
pub fn encode(replay: &Replay) -> Vec<u8> {
    let mut w = W(MAGIC.to_vec());
    match replay {
        Replay::Uniform(u) => {
            w.u8(0);
            write_storage(&mut w, &u.storage);
        }
        Replay::Per(p) => {
            w.u8(1);
            write_storage(&mut w, &p.storage);
            let q = p.params;
            for v in [q.alpha, q.beta0, q.beta_increment, q.eps] {
                w.f64(v);
            }
            w.u8(u8::from(q.off_by_one));
            w.f64(p.beta);
            w.f64(p.max_priority);
            let (nodes, payload, write, n_entries) = p.tree.raw_parts();
            for &x in nodes {
                w.f64(x);
            }
            for &x in payload {
                w.u64(x as u64);
            }
            w.u64(write as u64);
            w.u64(n_entries as u64);
        }
    }
    let storage = match replay {
        Replay::Uniform(u) => &u.storage,
        Replay::Per(p) => &p.storage,
    };
    if !storage.discounts.is_empty() {
        w.0.extend_from_slice(DISCOUNTS_TAG);
        w.f32s(&storage.discounts);
    }
    w.0
}

/// Restores a buffer written by [`encode`].
pub fn decode(bytes: &[u8]) -> Result<Replay, String> {
    let mut r = R(bytes);
    if r.take(8)? != MAGIC {
        return Err("not a replay snapshot (bad magic)".into());
    }
    let mut out = match r.u8()? {
        0 => Replay::Uniform(UniformReplay {
            storage: read_storage(&mut r)?,
        }),
        1 => {
            let storage = read_storage(&mut r)?;
            let (alpha, beta0, beta_increment, eps) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
            let off_by_one = r.u8()? != 0;
            let (beta, max_priority) = (r.f64()?, r.f64()?);
            let cap = storage.slots;
            let mut nodes = Vec::with_capacity(2 * cap - 1);
            for _ in 0..2 * cap - 1 {
                nodes.push(r.f64()?);
            }
            let mut payload = Vec::with_capacity(cap);
            for _ in 0..cap {
                payload.push(r.usize()?);
            }
            let (write, n_entries) = (r.usize()?, r.usize()?);
            let tree = SumTree::from_raw(nodes, payload, write, n_entries)
                .ok_or("inconsistent sum tree")?;
            Replay::Per(PerReplay {
                storage,
                tree,
                params: PerConfig {
                    alpha,
                    beta0,
                    beta_increment,
                    eps,
                    off_by_one,
                },
                beta,
                max_priority,
            })
        }
        k => return Err(format!("unknown replay kind {k}")),
    };
    if r.0.starts_with(DISCOUNTS_TAG) {
        r.take(DISCOUNTS_TAG.len())?;
        let storage = match &mut out {
            Replay::Uniform(u) => &mut u.storage,
            Replay::Per(p) => &mut p.storage,
        };
        let mut d = vec![0.0; storage.slots * storage.n_envs];
        r.f32s_into(&mut d)?;
        storage.discounts = d;
    }
    if !r.0.is_empty() {
        return Err("trailing bytes after replay snapshot".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::VecTransition;
    use nav_world::rng::stream_rng;

    #[test]
    fn round_trip_both_kinds() {
        for per in [false, true] {
            let mut r = if per {
                Replay::Per(PerReplay::new(5, 2, 3, PerConfig::default()))
            } else {
                Replay::Uniform(UniformReplay::new(5, 2, 3))
            };
            for k in 0..3 {
                let o: Vec<f32> = (0..6).map(|i| (k * 10 + i) as f32).collect();
                r.add(&VecTransition {
                    obs: &o,
                    next_obs: &o,
                    actions: &[1, 0],
                    rewards: &[0.5, 0.25],
                    dones: &[true, false],
                    timeouts: &[true, false],
                    discounts: None,
                });
            }
            let mut rng = stream_rng(0, 0);
            r.sample(4, &mut rng);
            if let Replay::Per(p) = &mut r {
                p.update_priorities(&[4, 5], &[0.3, 0.7]);
            }
            let back = decode(&encode(&r)).unwrap();
            assert_eq!(back, r);
            assert!(decode(&encode(&r)[..20]).is_err());
            // an n-step buffer keeps its discounts; a 1-step snapshot is a prefix of its bytes
            let plain = encode(&r);
            let mut n = r.clone();
            n.enable_discounts(0.81);
            let o = vec![1.0; 6];
            n.add(&VecTransition {
                obs: &o,
                next_obs: &o,
                actions: &[0, 1],
                rewards: &[1.0, 0.0],
                dones: &[false, true],
                timeouts: &[false, true],
                discounts: Some(&[0.729, 0.9]),
            });
            let bytes = encode(&n);
            assert_eq!(decode(&bytes).unwrap(), n);
            assert!(bytes.len() > plain.len() + 4 * 10);
            assert!(decode(&bytes[..bytes.len() - 4]).is_err());
        }
    }
}
