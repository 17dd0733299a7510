//! Thread setup: candle single-threaded, episodes on an explicitly sized rayon pool.

use anyhow::Result;

/// Sets RAYON_NUM_THREADS=1 (read by candle's CPU kernels through rayon's global pool) unless
/// the user set it. Called first thing in `main`, before any thread exists.
pub fn pin_candle_to_one_thread() {
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        // SAFETY: called at the start of main before any other thread is spawned, so no other
        // thread can read or write the environment concurrently.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("RAYON_NUM_THREADS", "1");
        }
    }
}

/// The pool that runs environments: `--threads N`, else all available cores.
pub fn env_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    replan_run::env_pool(threads).map_err(crate::failure::job_error)
}
