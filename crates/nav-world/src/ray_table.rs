//! Precomputed cell sequences of the lidar's float32 rays (docs/original-behaviour.md §5.2), for
//! `Lidar::scan`.
//!
//! A ray from the observer corner (oi, oj) steps `fi <- fl(fi + di)`, `fj <- fl(fj + dj)`
//! independently per axis, so the truncated i-coordinates depend only on (di, oi) and the
//! j-coordinates only on (dj, oj). They are *not* translation invariant: the float32 grid
//! spacing grows with the coordinate, so trunc(fl(o + ... + d)) - o may differ between two
//! origins o (e.g. at 127 and 128, or 0 and 1 where the 0.99999994 components shift a cell).
//! Instead of assuming invariance, every origin 0..n of every axis is simulated exactly and
//! origins with the same relative sequence share a class; a ray's tested cells are then a
//! function of (ray, class of oi, class of oj). Repeated cells (a sub-step that stays in the
//! same cell) and the observer cell itself (never a hit) are dropped, so every tested cell is
//! one unit step along i or along j from the previous one: a pair of classes is stored as one
//! bit per tested cell (1 = i step), cut at the range stop. Since each axis moves by at most
//! one cell per step and never returns to 0, the number of tested cells up to step n is
//! |rel_i(n)| + |rel_j(n)|: the border stop (max_inc), which depends on the absolute position,
//! is applied at scan time by that count; the border itself is checked per ray on the last
//! cell (each axis is monotone).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Largest table built (64-bit words of all step patterns); larger setups skip ahead instead.
const MAX_WORDS: usize = 16 << 20;
/// Tables kept process-wide (one per lidar setup and grid size).
const CACHE_SIZE: usize = 4;

/// What a table is valid for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TableKey {
    pub n_rays: usize,
    pub width: usize,
    pub height: usize,
    pub range_d2: i64,
}

/// One ray's part of the table.
#[derive(Debug, Clone, Default)]
struct RayPart {
    /// Simulated steps per axis sequence (entries 0..=steps, entry 0 = 0).
    steps: usize,
    /// Class of each i origin (0..width) and each j origin (0..height).
    class_i: Vec<u16>,
    class_j: Vec<u16>,
    /// Start of each class's relative sequence in `RayTable::rel`.
    rel_i: Vec<u32>,
    rel_j: Vec<u32>,
    /// Unit step of each axis when it moves: the sign of the direction component.
    sign_i: i8,
    sign_j: i8,
    /// Per (class i, class j), row-major in class i: first word in `RayTable::bits`, and the
    /// step of the range stop.
    combos: Vec<(u32, u16)>,
}

/// The exact tested-cell sequences of every ray for one grid size (see the module doc).
pub(crate) struct RayTable {
    pub key: TableKey,
    /// Bits of the ray directions the table was built for (compared exactly on lookup).
    dirs: Vec<(u32, u32)>,
    rays: Vec<RayPart>,
    rel: Vec<i16>,
    /// Step patterns, each starting on a word: bit e (LSB first) is 1 when tested cell e is one
    /// i step from the previous one, 0 for a j step.
    bits: Vec<u64>,
}

impl std::fmt::Debug for RayTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RayTable")
            .field("key", &self.key)
            .field("words", &self.bits.len())
            .finish()
    }
}

/// The tested cells of one ray from one observer cell, up to the range stop.
pub(crate) struct RaySeq<'a> {
    /// Step pattern of the tested cells (see `RayTable::bits`), from the ray's first word.
    pub bits: &'a [u64],
    /// Unit steps along i and j (-1, 0 or 1).
    pub sign_i: i64,
    pub sign_j: i64,
    /// Relative truncated coordinate after step n, per axis (index n = 0..=steps).
    pub rel_i: &'a [i16],
    pub rel_j: &'a [i16],
    /// Step at which the range stop ends the ray.
    pub stop: u64,
}

impl RayTable {
    /// Builds the table, or `None` when it would be too large.
    pub(crate) fn build(dirs: &[(f32, f32)], key: TableKey) -> Option<Self> {
        let range_d2 = key.range_d2;
        if range_d2 < 0 || key.width == 0 || key.height == 0 {
            return None;
        }
        // The larger component is >= 0.99999994, so after n steps its offset is >= n - 1 and
        // the range stop comes within isqrt(range_d2) + 2 steps (checked below).
        let steps = (range_d2 as f64).sqrt() as usize + 3;
        if steps >= u16::MAX as usize || steps >= i16::MAX as usize / 2 {
            return None;
        }
        let mut rel: Vec<i16> = Vec::new();
        let mut bits: Vec<u64> = Vec::new();
        let mut rays = Vec::with_capacity(dirs.len());
        for &(di, dj) in dirs {
            let (class_i, rel_i) = axis_classes(di, key.width, steps, &mut rel)?;
            let (class_j, rel_j) = axis_classes(dj, key.height, steps, &mut rel)?;
            let mut combos = Vec::with_capacity(rel_i.len() * rel_j.len());
            for &si in &rel_i {
                for &sj in &rel_j {
                    let ri = &rel[si as usize..=si as usize + steps];
                    let rj = &rel[sj as usize..=sj as usize + steps];
                    let start = bits.len();
                    let mut e = 0usize;
                    let mut push = |i_step: bool| {
                        if e.is_multiple_of(64) {
                            bits.push(0);
                        }
                        if i_step {
                            *bits.last_mut().expect("pushed above") |= 1 << (e % 64);
                        }
                        e += 1;
                    };
                    let mut prev = (0i64, 0i64);
                    let mut stop = None;
                    for n in 1..=steps {
                        let (a, b) = (ri[n] as i64, rj[n] as i64);
                        // i sub-step tests (a, prev j), the j sub-step (a, b); a cell equal to
                        // the previous tested one cannot be a new hit. `axis_classes` checked
                        // that a changed axis is nonzero, so the observer is never re-tested.
                        if a != prev.0 {
                            push(true);
                        }
                        if b != prev.1 {
                            push(false);
                        }
                        prev = (a, b);
                        if a * a + b * b > range_d2 {
                            stop = Some(n as u16);
                            break;
                        }
                    }
                    // Unreachable for |major component| >= 0.5; a table that would be wrong is
                    // not built.
                    let stop = stop?;
                    combos.push((start as u32, stop));
                    if bits.len() > MAX_WORDS {
                        return None;
                    }
                }
            }
            rays.push(RayPart {
                steps,
                class_i,
                class_j,
                rel_i,
                rel_j,
                sign_i: sign(di),
                sign_j: sign(dj),
                combos,
            });
        }
        Some(Self {
            key,
            dirs: dir_bits(dirs),
            rays,
            rel,
            bits,
        })
    }

    /// Whether the table was built for these directions and this key.
    pub(crate) fn fits(&self, dirs: &[(f32, f32)], key: TableKey) -> bool {
        self.key == key
            && self.dirs.len() == dirs.len()
            && self
                .dirs
                .iter()
                .zip(dirs)
                .all(|(&(a, b), &(c, d))| a == c.to_bits() && b == d.to_bits())
    }

    /// The sequence of ray `k` from observer cell (oi, oj) (inside the grid).
    #[inline]
    pub(crate) fn ray(&self, k: usize, oi: usize, oj: usize) -> RaySeq<'_> {
        let r = &self.rays[k];
        let (ci, cj) = (r.class_i[oi] as usize, r.class_j[oj] as usize);
        let (s, stop) = r.combos[ci * r.rel_j.len() + cj];
        let (si, sj) = (r.rel_i[ci] as usize, r.rel_j[cj] as usize);
        RaySeq {
            bits: &self.bits[s as usize..],
            sign_i: r.sign_i as i64,
            sign_j: r.sign_j as i64,
            rel_i: &self.rel[si..=si + r.steps],
            rel_j: &self.rel[sj..=sj + r.steps],
            stop: stop as u64,
        }
    }

    /// Number of distinct relative sequences per axis, summed over rays (tests and docs).
    #[cfg(test)]
    pub(crate) fn class_counts(&self) -> (usize, usize) {
        (
            self.rays.iter().map(|r| r.rel_i.len()).sum(),
            self.rays.iter().map(|r| r.rel_j.len()).sum(),
        )
    }
}

/// Simulates `steps` float32 additions of `d` from every integer origin 0..n and groups origins
/// by their relative truncated sequence. Returns the class of each origin and the start of each
/// class's sequence (steps + 1 values, the first 0) in `rel`. `None` if a sequence is not a
/// walk of unit steps in the direction of `d` (the step patterns rely on it).
fn axis_classes(
    d: f32,
    n: usize,
    steps: usize,
    rel: &mut Vec<i16>,
) -> Option<(Vec<u16>, Vec<u32>)> {
    let mut seen: HashMap<Vec<i16>, u16> = HashMap::new();
    let mut class = Vec::with_capacity(n);
    let mut starts = Vec::new();
    let mut seq = vec![0i16; steps + 1];
    for o in 0..n {
        let mut x = o as f32;
        for t in 1..=steps {
            x += d;
            // Truncation toward zero, as the plain stepping's `as i64`.
            let v = x as i64 - o as i64;
            let change = v - seq[t - 1] as i64;
            if !(change == 0 || change == sign(d) as i64) || v.abs() > i16::MAX as i64 {
                return None;
            }
            seq[t] = v as i16;
        }
        // Only a lookup: class ids follow the origins' order, never the map's iteration order.
        let id = match seen.get(&seq) {
            Some(&id) => id,
            None => {
                let id = starts.len() as u16;
                starts.push(rel.len() as u32);
                rel.extend_from_slice(&seq);
                seen.insert(seq.clone(), id);
                id
            }
        };
        class.push(id);
    }
    Some((class, starts))
}

fn sign(d: f32) -> i8 {
    if d > 0.0 {
        1
    } else if d < 0.0 {
        -1
    } else {
        0
    }
}

/// Process-wide cache: building a table costs milliseconds, and every simulator of a run uses
/// the same lidar on the same grid size.
static CACHE: Mutex<Vec<Arc<RayTable>>> = Mutex::new(Vec::new());

/// The table for `key` (built on first use), or `None` when none can be built.
pub(crate) fn table_for(dirs: &[(f32, f32)], key: TableKey) -> Option<Arc<RayTable>> {
    {
        let cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = cache.iter().find(|t| t.fits(dirs, key)) {
            return Some(t.clone());
        }
    }
    // Built outside the lock; two threads racing build equal tables, one is kept.
    let t = Arc::new(RayTable::build(dirs, key)?);
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(old) = cache.iter().find(|o| o.fits(dirs, key)) {
        return Some(old.clone());
    }
    if cache.len() >= CACHE_SIZE {
        cache.remove(0);
    }
    cache.push(t.clone());
    Some(t)
}

fn dir_bits(dirs: &[(f32, f32)]) -> Vec<(u32, u32)> {
    dirs.iter()
        .map(|&(a, b)| (a.to_bits(), b.to_bits()))
        .collect()
}
