//! Where outputs go, and the guarantees around them: an output is checked
//! before any work (its directory exists, it is not a directory, it is none of
//! the files the run reads, no two outputs are the same file), then written to
//! a temporary sibling and renamed into place, so a failure or a signal never
//! leaves a half-written file. A special file (a device such as /dev/null, a
//! FIFO, a socket) is written in place, never replaced; a symbolic link is
//! followed, so the file it points to is replaced and the link stays.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::diag::{Error, Result};

/// Whether two paths name the same existing file (an output must never
/// replace an input).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

fn is_special(meta: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        t.is_char_device() || t.is_block_device() || t.is_fifo() || t.is_socket()
    }
    #[cfg(not(unix))]
    {
        !meta.is_file() && !meta.is_dir()
    }
}

/// Check an output path before any work: its directory exists, it is not a
/// directory itself, and it is not one of `inputs` (the files the run reads).
/// `what` names the output in messages ("the output", "--report", ...).
pub fn check_output(path: &Path, inputs: &[PathBuf], what: &str) -> Result<()> {
    let err = |m: String| Error::Output {
        path: path.to_path_buf(),
        message: m,
    };
    if std::fs::metadata(path).is_ok_and(|m| m.is_dir()) {
        return Err(err(format!("{what} is a directory")));
    }
    if path.as_os_str().is_empty() || path.file_name().is_none() {
        return Err(err(format!("{what}: not a file name")));
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(err(format!(
            "{what}: the directory {} does not exist",
            dir.display()
        )));
    }
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(Error::other(format!(
            "{what} {} would overwrite {}, which this run reads",
            path.display(),
            input.display()
        ))
        .with_hint("choose another name; harmesh never writes a file it reads"));
    }
    Ok(())
}

/// Check several outputs (as `check_output`) and that no two are the same file.
pub fn check_outputs(outputs: &[(&Path, &str)], inputs: &[PathBuf]) -> Result<()> {
    for (i, (p, what)) in outputs.iter().enumerate() {
        check_output(p, inputs, what)?;
        if let Some((q, other)) = outputs[..i].iter().find(|(q, _)| q == p || same_file(p, q)) {
            return Err(Error::other(format!(
                "{what} and {other} are the same file, {}",
                q.display()
            ))
            .with_hint("give each output its own name"));
        }
    }
    Ok(())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Write `path` through a temporary sibling file, renamed into place on
/// success; a special file is written in place and a symbolic link followed.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let out_err = |e: std::io::Error| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    if let Ok(meta) = std::fs::metadata(path) {
        if is_special(&meta) {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(out_err)?;
            let mut w = BufWriter::new(file);
            return write(&mut w).and_then(|_| w.flush()).map_err(out_err);
        }
        if meta.is_dir() {
            return Err(out_err(std::io::Error::other("is a directory")));
        }
    }
    // a link is followed: its target is what gets replaced
    let target = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => path.canonicalize().map_err(out_err)?,
        _ => path.to_path_buf(),
    };
    if target.file_name().is_none() {
        return Err(out_err(std::io::Error::other("not a file name")));
    }
    let tmp = temporary_sibling(&target);
    crate::cleanup::register_file(&tmp);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush()?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, &target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    crate::cleanup::forget_file(&tmp);
    result.map_err(out_err)
}

/// A short hidden name in the same directory, unique in this process (short,
/// so that an output name near the file system's limit still has a temporary).
fn temporary_sibling(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    parent_dir(path).join(format!(
        ".harmesh-{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_is_renamed_into_place_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, |w| w.write_all(b"hello")).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, b"old").unwrap();
        let r = write_atomic(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("boom"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_followed_and_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.txt");
        std::fs::write(&target, b"old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, |w| w.write_all(b"new")).unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place_not_replaced() {
        write_atomic(Path::new("/dev/null"), |w| w.write_all(b"x")).unwrap();
        let meta = std::fs::metadata("/dev/null").unwrap();
        assert!(is_special(&meta));
    }

    #[test]
    fn an_output_onto_an_input_a_directory_or_a_missing_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.stl");
        std::fs::write(&input, b"x").unwrap();
        let inputs = vec![input.clone()];
        assert!(check_output(&input, &inputs, "the output").is_err());
        // the same file by another path
        let other = dir.path().join(".").join("in.stl");
        assert!(check_output(&other, &inputs, "the output").is_err());
        assert!(check_output(dir.path(), &inputs, "the output").is_err());
        assert!(check_output(&dir.path().join("no/x.msh"), &inputs, "the output").is_err());
        assert!(check_output(&dir.path().join("x.msh"), &inputs, "the output").is_ok());
        let a = dir.path().join("x.msh");
        assert!(check_outputs(&[(&a, "-o"), (&a, "--report")], &inputs).is_err());
    }

    #[test]
    fn a_name_near_the_length_limit_still_has_a_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(format!("{}.msh", "a".repeat(245)));
        write_atomic(&p, |w| w.write_all(b"x")).unwrap();
        assert!(p.exists());
    }
}
