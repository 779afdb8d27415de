//! Wall-clock seconds per pipeline stage, for `--report` and `scripts/bench`.
//!
//! A process-wide list, like the log level: the stages run in many modules
//! (reading, welding, remeshing, TetGen, writing), and threading a collector
//! through all of their signatures would hide what they do. Repeated stages
//! (one per compound or volume) add up.

use std::sync::Mutex;
use std::time::Instant;

static STAGES: Mutex<Vec<(&'static str, f64)>> = Mutex::new(Vec::new());

/// Add `seconds` to `stage` (created on first use, in first-use order).
pub fn record(stage: &'static str, seconds: f64) {
    let mut stages = STAGES.lock().unwrap_or_else(|e| e.into_inner());
    match stages.iter_mut().find(|(s, _)| *s == stage) {
        Some((_, t)) => *t += seconds,
        None => stages.push((stage, seconds)),
    }
}

/// Run `f`, recording its wall time under `stage`.
pub fn time<T>(stage: &'static str, f: impl FnOnce() -> T) -> T {
    let clock = Instant::now();
    let out = f();
    record(stage, clock.elapsed().as_secs_f64());
    out
}

/// The stages recorded so far, in first-use order.
pub fn stages() -> Vec<(&'static str, f64)> {
    STAGES.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_stages_add_up_in_first_use_order() {
        record("test: a", 1.0);
        record("test: b", 2.0);
        record("test: a", 0.5);
        let mine: Vec<_> = stages()
            .into_iter()
            .filter(|(s, _)| s.starts_with("test: "))
            .collect();
        assert_eq!(mine, vec![("test: a", 1.5), ("test: b", 2.0)]);
        assert_eq!(time("test: c", || 7), 7);
    }
}
