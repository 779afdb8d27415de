//! Gmsh-style messages on stderr ("Info    : ...", "Warning : ..."), filtered by
//! the verbosity level of `-v N` / `General.Verbosity`.

use std::sync::atomic::{AtomicU32, Ordering};

static VERBOSITY: AtomicU32 = AtomicU32::new(5);

pub fn set_verbosity(v: u32) {
    VERBOSITY.store(v, Ordering::Relaxed);
}

pub fn verbosity() -> u32 {
    VERBOSITY.load(Ordering::Relaxed)
}

pub fn warn(msg: &str) {
    if verbosity() >= 2 {
        eprintln!("Warning : {msg}");
    }
}

pub fn info(msg: &str) {
    if verbosity() >= 4 {
        eprintln!("Info    : {msg}");
    }
}

pub fn debug(msg: &str) {
    if verbosity() >= 99 {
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
