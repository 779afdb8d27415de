//! What a run leaves behind if it is interrupted: temporary files and
//! directories it created and child processes it started (TetGen). Each is
//! registered while it exists; on SIGINT, SIGTERM or SIGHUP the command line's
//! signal thread kills the children and removes the files, then exits with
//! 128 + the signal number, as a shell expects.
//!
//! The signals are blocked in every thread but the one that waits for them
//! (`install_signal_thread`, called before any other thread starts), so the
//! cleanup runs in an ordinary thread, not in a signal handler. Children get
//! the default signal mask back (`unblock_signals_in_child`).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

#[derive(Default)]
struct Registry {
    files: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
    children: Vec<u32>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    files: Vec::new(),
    dirs: Vec::new(),
    children: Vec::new(),
});

fn registry() -> std::sync::MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

/// A temporary file removed on a signal until `forget_file` is called.
pub(crate) fn register_file(path: &Path) {
    registry().files.push(path.to_path_buf());
}

pub(crate) fn forget_file(path: &Path) {
    registry().files.retain(|p| p != path);
}

/// A temporary directory (removed with its content on a signal).
pub(crate) fn register_dir(path: &Path) {
    registry().dirs.push(path.to_path_buf());
}

pub(crate) fn forget_dir(path: &Path) {
    registry().dirs.retain(|p| p != path);
}

/// A child process killed on a signal until `forget_child` is called.
pub(crate) fn register_child(pid: u32) {
    registry().children.push(pid);
}

pub(crate) fn forget_child(pid: u32) {
    registry().children.retain(|&p| p != pid);
}

#[cfg(unix)]
const SIGNALS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

#[cfg(unix)]
fn signal_set() -> libc::sigset_t {
    // SAFETY: sigemptyset/sigaddset only write the set they are given.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for s in SIGNALS {
            libc::sigaddset(&mut set, s);
        }
        set
    }
}

/// Block SIGINT, SIGTERM and SIGHUP in this thread (and in every thread it
/// starts from now on) and start the thread that waits for them and cleans up.
/// Call it first thing in `main`.
pub fn install_signal_thread() {
    #[cfg(unix)]
    {
        let set = signal_set();
        // SAFETY: pthread_sigmask on the calling thread with a valid set.
        unsafe {
            libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        }
        let _ = std::thread::Builder::new()
            .name("harmesh-signals".into())
            .spawn(move || loop {
                let mut sig: libc::c_int = 0;
                // SAFETY: sigwait with a valid set and an out-parameter.
                if unsafe { libc::sigwait(&set, &mut sig) } != 0 {
                    continue;
                }
                clean_up();
                std::process::exit(128 + sig);
            });
    }
}

/// Kill the registered children and remove the registered files and directories.
fn clean_up() {
    let r = registry();
    #[cfg(unix)]
    for &pid in &r.children {
        // SAFETY: kill on a pid this process started and has not reaped yet.
        unsafe {
            libc::kill(pid as libc::pid_t, libc::SIGKILL);
        }
    }
    for f in &r.files {
        let _ = std::fs::remove_file(f);
    }
    for d in &r.dirs {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// For `Command::pre_exec`: give the child the default signal mask, so that
/// the signals this process blocks still reach it.
#[cfg(unix)]
pub(crate) fn unblock_signals_in_child() -> std::io::Result<()> {
    let set = signal_set();
    // SAFETY: pthread_sigmask is async-signal-safe and the set is valid.
    unsafe {
        libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_registered_file_and_directory_are_removed_and_forgotten_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let tmp = dir.path().join(".x.tmp");
        let kept = dir.path().join("kept.txt");
        let work = dir.path().join("work");
        std::fs::write(&tmp, b"partial").unwrap();
        std::fs::write(&kept, b"done").unwrap();
        std::fs::create_dir(&work).unwrap();
        std::fs::write(work.join("surface.smesh"), b"x").unwrap();
        register_file(&tmp);
        register_file(&kept);
        forget_file(&kept);
        register_dir(&work);
        clean_up();
        forget_file(&tmp);
        forget_dir(&work);
        assert!(!tmp.exists() && !work.exists());
        assert!(kept.exists());
    }
}
