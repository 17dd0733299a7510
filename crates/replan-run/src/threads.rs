//! The explicitly sized thread pool that runs environments (the DQN learner stays on one thread).

use replan_pomdp::SettingError;

use crate::job::JobError;

/// Most worker threads a job accepts.
pub const MAX_THREADS: usize = 1024;

/// The pool that runs environments: `threads`, else all available cores.
///
/// # Errors
/// More than [`MAX_THREADS`] (the `threads` setting), or a pool the OS refuses.
pub fn env_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, JobError> {
    if let Some(n) = threads.filter(|&n| n > MAX_THREADS) {
        return Err(JobError::Setting(SettingError::new(
            "threads",
            n,
            format!("expected at most {MAX_THREADS}"),
        )));
    }
    let n = threads
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|k| format!("env-{k}"))
        .build()
        .map_err(|e| JobError::Failed(format!("cannot start {n} threads: {e}")))
}
