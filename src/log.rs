//! Gmsh-style messages on stderr ("Info    : ...", "Warning : ..."), filtered by
//! the verbosity level of `-v N` / `General.Verbosity`.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::RwLock;

static VERBOSITY: AtomicU32 = AtomicU32::new(5);

/// How serious a message is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Something the user should know (verbosity ≥ 2).
    Warning,
    /// Progress and results (verbosity ≥ 4).
    Info,
    /// Details for developers (verbosity ≥ 99).
    Debug,
}

/// Where messages go instead of stderr (the Python module's `logging`).
pub type Sink = Box<dyn Fn(Level, &str) + Send + Sync>;

static SINK: RwLock<Option<Sink>> = RwLock::new(None);

/// Send every message to `sink` (its own filtering applies, not the
/// verbosity), or back to stderr with `None`.
pub fn set_sink(sink: Option<Sink>) {
    *SINK.write().unwrap_or_else(|e| e.into_inner()) = sink;
}

/// Whether a sink took the message.
fn to_sink(level: Level, msg: &str) -> bool {
    let sink = SINK.read().unwrap_or_else(|e| e.into_inner());
    match sink.as_ref() {
        Some(f) => {
            f(level, msg);
            true
        }
        None => false,
    }
}

/// Set the verbosity level (Gmsh's `-v N`: 0 silent, 5 the default, 99 debug).
pub fn set_verbosity(v: u32) {
    VERBOSITY.store(v, Ordering::Relaxed);
}

/// The verbosity level.
pub fn verbosity() -> u32 {
    VERBOSITY.load(Ordering::Relaxed)
}

/// A warning, on stderr as `Warning : msg`.
pub fn warn(msg: &str) {
    if to_sink(Level::Warning, msg) {
        return;
    }
    if verbosity() >= 2 {
        eprintln!("Warning : {msg}");
    }
}

/// A progress line, on stderr as `Info    : msg`.
pub fn info(msg: &str) {
    if to_sink(Level::Info, msg) {
        return;
    }
    if verbosity() >= 4 {
        eprintln!("Info    : {msg}");
    }
}

/// A debug line, on stderr as `Debug   : msg`.
pub fn debug(msg: &str) {
    if verbosity() >= 99 && !to_sink(Level::Debug, msg) {
        eprintln!("Debug   : {msg}");
    }
}

/// A number for messages: four significant digits.
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if !(1e-3..1e6).contains(&x.abs()) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}
