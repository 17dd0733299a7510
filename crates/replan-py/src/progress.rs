//! A one-line episode counter on stderr for `replan.evaluate`, so a long evaluation shows that
//! it runs: `evaluate: 120/600 episodes`, redrawn in place at most ten times a second and
//! cleared at the end. Only where asked (the Python keyword `progress`, by default when stderr
//! is a terminal), so logs and CI stay quiet.

use std::io::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Counts finished episodes and redraws the line.
pub struct EpisodeCounter {
    total: u64,
    done: AtomicU64,
    last_draw: Mutex<Option<Instant>>,
    on: bool,
}

impl EpisodeCounter {
    /// A counter of `total` episodes; `on` = false counts without drawing.
    pub fn new(total: u64, on: bool) -> Self {
        Self {
            total,
            done: AtomicU64::new(0),
            last_draw: Mutex::new(None),
            on,
        }
    }

    /// One episode finished (called from the worker threads).
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if !self.on {
            return;
        }
        let Ok(mut last) = self.last_draw.lock() else {
            return;
        };
        let now = Instant::now();
        if done < self.total && last.is_some_and(|t| now - t < Duration::from_millis(100)) {
            return;
        }
        *last = Some(now);
        // A failed write to stderr is not worth failing an evaluation for.
        let _ = write!(
            std::io::stderr(),
            "\revaluate: {done}/{} episodes",
            self.total
        );
    }

    /// Episodes counted so far.
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Clears the line.
    pub fn finish(&self) {
        if self.on {
            let _ = write!(std::io::stderr(), "\r\x1b[2K");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_from_many_threads() {
        let c = EpisodeCounter::new(400, false);
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| (0..100).for_each(|_| c.tick()));
            }
        });
        assert_eq!(c.done(), 400);
    }
}
