//! The thread pool a run uses: `-nt` over `General.NumThreads`, both
//! capped at the machine's cores, one rayon pool for every stage of the run
//! (the command line and the Python package alike).

use crate::diag::{Error, Result};

/// Threads to use: `-nt` over `General.NumThreads`; 0 means all cores; never
/// more than the machine has.
pub fn thread_count(flag: Option<usize>, option: f64) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let asked = flag.unwrap_or(if option.is_finite() && option >= 1.0 {
        option as usize
    } else {
        0
    });
    if asked == 0 {
        cores
    } else {
        asked.min(cores)
    }
}

/// Run `f` on a thread pool of `threads` (capped at the machine's cores), or
/// on the default pool when `threads` is `None`.
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> Result<T> + Send,
) -> Result<T> {
    let Some(n) = threads else { return f() };
    let n = thread_count(Some(n), 0.0);
    if n == rayon::current_num_threads() {
        return f();
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| Error::other(format!("cannot start {n} threads: {e}")))?;
    pool.install(f)
}
