//! TetGen as a subprocess: write the closed surface of a volume as a `.smesh`,
//! run `tetgen`, read `.node`/`.ele` back.
//!
//! TetGen (AGPL) stays a separate process; harmesh only exchanges files with it.
//! Facts this relies on (TetGen 1.5, Debian): `-p` meshes a piecewise linear
//! complex, `-Y` keeps the surface mesh exactly (the input nodes come first in
//! the output, in input order), `-z` numbers from 0, `-A` gives every region
//! enclosed by facets its own attribute; stdout is fully buffered so it is run
//! through `stdbuf -oL` when available, and errors end in SIGABRT.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::diag::{Error, Result};
use crate::mesh::vec3::Point;

/// One TetGen run: the surface triangles (local node numbering) to fill.
pub struct TetgenInput<'a> {
    pub nodes: &'a [Point],
    pub triangles: &'a [[u32; 3]],
    /// Maximum tetrahedron volume (`-a`), if any.
    pub max_volume: Option<f64>,
}

pub struct TetgenOutput {
    /// All output nodes; the first `input.nodes.len()` are the input nodes, unchanged.
    pub nodes: Vec<Point>,
    pub tets: Vec<[u32; 4]>,
    /// Region attribute of each tetrahedron (from `-A`).
    pub region: Vec<i64>,
}

/// Where the tetgen executable is: `HARMESH_TETGEN`, else `General.TetgenPath`.
pub fn tetgen_program(option: &str) -> PathBuf {
    match std::env::var_os("HARMESH_TETGEN") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => PathBuf::from(option),
    }
}

fn find_in_path(prog: &Path) -> Option<PathBuf> {
    if prog.components().count() > 1 {
        return prog.is_file().then(|| prog.to_path_buf());
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(prog))
            .find(|p| p.is_file())
    })
}

/// A scratch directory that is removed on success and kept (for the log) on failure.
struct WorkDir {
    path: PathBuf,
    keep: bool,
}

/// How many work directories this process has named.
static WORK_DIRS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

impl WorkDir {
    /// A new directory `harmesh-tetgen-<pid>-<n>` in the temporary root. A
    /// failed run keeps its directory (its error names the log there), and
    /// process ids come round again, so a name that exists is skipped.
    fn new() -> Result<Self> {
        use std::sync::atomic::Ordering;
        let tmp = temp_root()?;
        let mut tries = 0;
        loop {
            let path = tmp.join(format!(
                "harmesh-tetgen-{}-{}",
                std::process::id(),
                WORK_DIRS.fetch_add(1, Ordering::Relaxed)
            ));
            // create_dir, not create_dir_all: a missing TMPDIR is an error, not made
            match std::fs::create_dir(&path) {
                Ok(()) => {
                    crate::cleanup::register_dir(&path);
                    return Ok(WorkDir { path, keep: false });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && tries < 10_000 => {
                    tries += 1;
                }
                Err(e) => {
                    return Err(Error::other(format!(
                        "cannot create {}: {e}",
                        path.display()
                    )))
                }
            }
        }
    }
}

/// The directory for TetGen's files (`TMPDIR`, else /tmp), which must exist.
pub(crate) fn temp_root() -> Result<PathBuf> {
    let tmp = std::env::temp_dir();
    if !tmp.is_dir() {
        return Err(Error::other(format!(
            "the temporary directory {} does not exist (TMPDIR)",
            tmp.display()
        ))
        .with_hint("set TMPDIR to an existing, writable directory"));
    }
    Ok(tmp)
}

impl Drop for WorkDir {
    fn drop(&mut self) {
        crate::cleanup::forget_dir(&self.path);
        if !self.keep {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

/// The switches harmesh passes: PLC, keep the surface, 0-based, region
/// attributes, radius-edge ratio 1.2 with a 14° minimum dihedral angle, and the
/// strongest mesh optimisation (all local operations, 10 iterations).
pub fn switches(max_volume: Option<f64>) -> String {
    let mut s = String::from("-pYzAq1.2/14O10/7");
    if let Some(v) = max_volume {
        s += &format!("a{v:e}");
    }
    if let Ok(extra) = std::env::var("HARMESH_TETGEN_SWITCHES") {
        // for experiments only: replaces the quality part
        s = format!("-pYzA{extra}");
    }
    s
}

/// The tetgen executable `program` names (a path, or a name looked up on PATH).
pub fn locate_tetgen(program: &Path) -> Result<PathBuf> {
    find_in_path(program).ok_or_else(|| {
        Error::other(format!("tetgen not found (looked for '{}')", program.display())).with_hint(
            "install it with `apt-get install tetgen` (scripts/setup does), or set General.TetgenPath / HARMESH_TETGEN",
        )
    })
}

pub fn run_tetgen(program: &Path, input: &TetgenInput<'_>) -> Result<TetgenOutput> {
    let exe = locate_tetgen(program)?;
    let mut work = WorkDir::new()?;
    let smesh = work.path.join("surface.smesh");
    write_smesh(&smesh, input)
        .map_err(|e| Error::other(format!("cannot write {}: {e}", smesh.display())))?;
    let sw = switches(input.max_volume);
    let stdbuf = find_in_path(Path::new("stdbuf"));
    let mut cmd = match &stdbuf {
        Some(sb) => {
            let mut c = Command::new(sb);
            c.arg("-oL").arg(&exe);
            c
        }
        None => Command::new(&exe),
    };
    cmd.arg(&sw)
        .arg(&smesh)
        .current_dir(&work.path)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: the closure only calls pthread_sigmask, async-signal-safe.
        unsafe {
            cmd.pre_exec(crate::cleanup::unblock_signals_in_child);
        }
    }
    let child = cmd
        .spawn()
        .map_err(|e| Error::other(format!("cannot run {}: {e}", exe.display())))?;
    let pid = child.id();
    crate::cleanup::register_child(pid);
    let out = child.wait_with_output();
    crate::cleanup::forget_child(pid);
    let out = out.map_err(|e| Error::other(format!("cannot run {}: {e}", exe.display())))?;
    let log_path = work.path.join("tetgen.log");
    let mut log_text = String::from_utf8_lossy(&out.stdout).into_owned();
    log_text.push_str(&String::from_utf8_lossy(&out.stderr));
    let _ = std::fs::write(&log_path, &log_text);
    let node_file = work.path.join("surface.1.node");
    let ele_file = work.path.join("surface.1.ele");
    if !out.status.success() || !ele_file.exists() {
        work.keep = true;
        return Err(explain_failure(&log_text, out.status, &log_path, input));
    }
    let nodes = read_node_file(&node_file)?;
    let (tets, region) = read_ele_file(&ele_file)?;
    if tets.is_empty() {
        work.keep = true;
        return Err(Error::other(format!(
            "TetGen produced no tetrahedra (is the surface closed?); log: {}",
            log_path.display()
        )));
    }
    // the first surface node TetGen dropped or moved (it does so where the
    // surface touches itself, despite -Y)
    let changed = (0..input.nodes.len()).find(|&i| {
        nodes.get(i).is_none_or(|a| {
            let b = input.nodes[i];
            (0..3).any(|k| (a[k] - b[k]).abs() > 1e-9 * (1.0 + b[k].abs()))
        })
    });
    if let Some(i) = changed {
        work.keep = true;
        let p = input.nodes[i];
        return Err(Error::other(format!(
            "TetGen changed the surface nodes despite -Y, first the one at ({:.6}, {:.6}, {:.6}); log: {}",
            p[0],
            p[1],
            p[2],
            log_path.display()
        ))
        .with_hint("TetGen does so where the surface touches itself or another shell of the same loop (two solids touching along a line, say, as `Mesh.RepairNonManifold = 1` parts them): give each solid its own Surface Loop and Volume, or separate them"));
    }
    Ok(TetgenOutput {
        nodes,
        tets,
        region,
    })
}

/// Turn TetGen's failure into a message in the user's terms.
fn explain_failure(
    log: &str,
    status: std::process::ExitStatus,
    log_path: &Path,
    input: &TetgenInput<'_>,
) -> Error {
    let lower = log.to_lowercase();
    if lower.contains("self-intersect") || lower.contains("intersect") {
        // "Found two (nearly) self-intersecting facets." followed by "1st: [a, b, c] #m" lines
        let mut pairs = Vec::new();
        for line in log.lines() {
            if let Some(start) = line.find('[') {
                if let Some(end) = line[start..].find(']') {
                    let ids: Vec<usize> = line[start + 1..start + end]
                        .split(',')
                        .filter_map(|t| t.trim().parse().ok())
                        .collect();
                    if ids.len() == 3 && ids.iter().all(|&i| i < input.nodes.len()) {
                        pairs.push(ids);
                    }
                }
            }
        }
        let described: Vec<String> = pairs
            .iter()
            .take(2)
            .map(|ids| {
                let p: Vec<String> = ids
                    .iter()
                    .map(|&i| {
                        let q = input.nodes[i];
                        format!("({:.6}, {:.6}, {:.6})", q[0], q[1], q[2])
                    })
                    .collect();
                format!("triangle [{}]", p.join(", "))
            })
            .collect();
        let what = if described.is_empty() {
            String::new()
        } else {
            format!(": {}", described.join(" and "))
        };
        return Error::other(format!(
            "the surface mesh intersects itself{what} (TetGen: {}); log: {}",
            first_error_line(log),
            log_path.display()
        ))
        .with_hint("a surface remeshed here was warned about above if it crosses itself, with the place: a part of the input narrower than the mesh size (a thin wall or a small tunnel), which a smaller size there (a lower Mesh.MeshSizeMin) lets it follow; a surface taken as it is: remesh it (Compound Surface) or repair the STL; `harmesh stats` reports the input's defects");
    }
    let code = match status.code() {
        Some(c) => format!("exit code {c}"),
        None => "killed by a signal".to_string(),
    };
    Error::other(format!(
        "TetGen failed ({code}): {}; log: {}",
        first_error_line(log),
        log_path.display()
    ))
}

fn first_error_line(log: &str) -> String {
    log.lines()
        .map(str::trim)
        .find(|l| {
            let l = l.to_lowercase();
            l.contains("error")
                || l.contains("found")
                || l.contains("invalid")
                || l.contains("intersect")
        })
        .unwrap_or("no message")
        .to_string()
}

fn write_smesh(path: &Path, input: &TetgenInput<'_>) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "# part 1: nodes\n{} 3 0 0", input.nodes.len())?;
    for (i, p) in input.nodes.iter().enumerate() {
        writeln!(w, "{i} {:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    writeln!(w, "# part 2: facets\n{} 0", input.triangles.len())?;
    for t in input.triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    writeln!(w, "# part 3: holes\n0\n# part 4: regions\n0")?;
    w.flush()
}

fn numbers_of(path: &Path) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, None, format!("cannot read TetGen output: {e}")))?;
    Ok(text
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            l.split_whitespace()
                .filter_map(|t| t.parse::<f64>().ok())
                .collect()
        })
        .collect())
}

fn read_node_file(path: &Path) -> Result<Vec<Point>> {
    let rows = numbers_of(path)?;
    let n = rows.first().and_then(|r| r.first()).copied().unwrap_or(0.0) as usize;
    let mut nodes = vec![[0.0; 3]; n];
    for r in rows.iter().skip(1).take(n) {
        if r.len() < 4 || r[0] as usize >= n {
            return Err(Error::input(path, None, "malformed TetGen .node file"));
        }
        nodes[r[0] as usize] = [r[1], r[2], r[3]];
    }
    Ok(nodes)
}

fn read_ele_file(path: &Path) -> Result<(Vec<[u32; 4]>, Vec<i64>)> {
    let rows = numbers_of(path)?;
    let header = rows.first().cloned().unwrap_or_default();
    let n = header.first().copied().unwrap_or(0.0) as usize;
    let nattr = header.get(2).copied().unwrap_or(0.0) as usize;
    let mut tets = Vec::with_capacity(n);
    let mut region = Vec::with_capacity(n);
    for r in rows.iter().skip(1).take(n) {
        if r.len() < 5 {
            return Err(Error::input(path, None, "malformed TetGen .ele file"));
        }
        tets.push([r[1] as u32, r[2] as u32, r[3] as u32, r[4] as u32]);
        region.push(if nattr > 0 && r.len() > 5 {
            r[5] as i64
        } else {
            0
        });
    }
    Ok((tets, region))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::Ordering;

    #[test]
    fn a_directory_left_by_an_earlier_process_of_the_same_id_is_skipped() {
        let tmp = temp_root().unwrap();
        let next = WORK_DIRS.load(Ordering::Relaxed);
        // (only those this test made: another test may take a name first)
        let left: Vec<PathBuf> = (next..next + 3)
            .map(|n| tmp.join(format!("harmesh-tetgen-{}-{n}", std::process::id())))
            .filter(|d| std::fs::create_dir(d).is_ok())
            .collect();
        let work = WorkDir::new().unwrap();
        assert!(work.path.is_dir());
        assert!(!left.contains(&work.path), "{}", work.path.display());
        let made = work.path.clone();
        drop(work);
        assert!(!made.exists(), "the new directory is removed");
        for d in &left {
            assert!(d.is_dir(), "a directory it did not make is left alone");
            std::fs::remove_dir(d).unwrap();
        }
    }
}
