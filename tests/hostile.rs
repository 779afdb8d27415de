//! Hostile inputs and faults, tried as a careful user would: no file is lost
//! (inputs are only read; outputs are atomic; special files are written in
//! place), nothing panics, aborts or runs without end, and every refusal is a
//! clear message with exit code 1.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::*;

const PHANTOM_COMPOUND: &str = "Merge \"sphere.stl\";\nCompound Surface(100) = {1};\n";

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let bytes = std::fs::read(&p).unwrap_or_default();
                out.push((p, bytes));
            }
        }
    }
    out.sort();
    out
}

/// Files changed, added or removed between two snapshots, but those in `declared`.
fn changed_besides(
    before: &[(PathBuf, Vec<u8>)],
    after: &[(PathBuf, Vec<u8>)],
    declared: &[&str],
) -> Vec<PathBuf> {
    let declared = |p: &Path| {
        let name = p.file_name().unwrap().to_string_lossy();
        declared.iter().any(|d| name == *d)
    };
    let mut out = Vec::new();
    for (p, b) in before {
        match after.iter().find(|(q, _)| q == p) {
            Some((_, a)) if a == b => {}
            _ if declared(p) => {}
            _ => out.push(p.clone()),
        }
    }
    for (p, _) in after {
        if !before.iter().any(|(q, _)| q == p) && !declared(p) {
            out.push(p.clone());
        }
    }
    out
}

fn assert_refused(o: &Output, what: &str) {
    assert_eq!(o.status.code(), Some(1), "{what}: {}", stderr(o));
    let err = stderr(o);
    assert!(err.contains("Error"), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
}

/// Run harmesh in `dir`, killed after `limit` (a hang is a failure).
fn run_bounded(args: &[&str], dir: &Path, limit: Duration) -> Output {
    let child = harmesh()
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_bounded(child, limit, &format!("{args:?}"))
}

fn wait_bounded(mut child: std::process::Child, limit: Duration, what: &str) -> Output {
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let o = child.wait_with_output().unwrap();
            panic!("{what} ran past {limit:?}: {}", stderr(&o));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

// ---- files lost -----------------------------------------------------------

#[test]
fn subcommands_and_the_report_never_write_their_input() {
    let dir = fixture_dir();
    let before = snapshot(dir.path());
    for args in [
        &["view", "sphere.stl", "-o", "sphere.stl"][..],
        &["stats", "sphere.stl", "--png", "sphere.stl"],
        &[
            "stats",
            "sphere.stl",
            "--compare",
            "torus.stl",
            "--png",
            "torus.stl",
        ],
        &["atlas", "sphere.stl", "-o", "sphere.stl"],
        &["atlas", "sphere.stl", "--png", "sphere.stl"],
        &["sphere.stl", "-2", "-o", "b.msh", "--report", "sphere.stl"],
        &["sphere.stl", "-2", "-o", "b.msh", "--report", "b.msh"],
    ] {
        let o = run_cli(args, dir.path());
        assert_refused(&o, &format!("{args:?}"));
    }
    assert_eq!(snapshot(dir.path()), before);
}

#[test]
fn an_output_onto_an_included_script_or_of_unknown_format_is_refused() {
    let dir = fixture_dir();
    write(dir.path(), "inc.geo", "Merge \"sphere.stl\";\n");
    write(dir.path(), "main.geo", "Include \"inc.geo\";\n");
    let before = snapshot(dir.path());
    for args in [
        &["main.geo", "-2", "-o", "inc.geo"][..],
        &["main.geo", "-2", "-o", "main.geo"],
        &["main.geo", "-2", "-o", "out.xyz"],
    ] {
        let o = run_cli(args, dir.path());
        assert_refused(&o, &format!("{args:?}"));
    }
    assert!(
        stderr(&run_cli(&["main.geo", "-2", "-o", "out.xyz"], dir.path()))
            .contains("cannot tell the output format")
    );
    assert_eq!(snapshot(dir.path()), before);
    // with -format the name is free
    let o = run_cli(
        &["main.geo", "-2", "-o", "out.xyz", "-format", "stl"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn printf_never_truncates_an_input_and_writes_atomically() {
    let dir = fixture_dir();
    write(
        dir.path(),
        "p.geo",
        "Merge \"sphere.stl\";\nPrintf(\"x\") > \"sphere.stl\";\n",
    );
    let before = std::fs::read(dir.path().join("sphere.stl")).unwrap();
    let o = run_cli(&["p.geo"], dir.path());
    assert_refused(&o, "Printf onto a merged file");
    assert!(
        stderr(&o).contains("which this run reads"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(dir.path().join("sphere.stl")).unwrap(),
        before
    );
    // onto the script itself
    write(dir.path(), "q.geo", "Printf(\"x\") > \"q.geo\";\n");
    assert_refused(&run_cli(&["q.geo"], dir.path()), "Printf onto the script");
    // '>' replaces, '>>' appends, and no temporary is left
    write(
        dir.path(),
        "r.geo",
        "Printf(\"a\") > \"t.txt\";\nPrintf(\"b\") >> \"t.txt\";\n",
    );
    let o = run_cli(&["r.geo"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("t.txt")).unwrap(),
        "a\nb\n"
    );
    assert!(!std::fs::read_dir(dir.path()).unwrap().any(|e| e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .contains(".tmp")));
}

#[cfg(unix)]
#[test]
fn special_files_are_written_in_place_and_links_followed() {
    use std::os::unix::fs::FileTypeExt;
    let dir = fixture_dir();
    // a device
    let o = run_cli(
        &["sphere.stl", "-2", "-o", "/dev/null", "-format", "msh41"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    // a link to standard output: the mesh goes there, the link stays
    let link = dir.path().join("out.msh");
    std::os::unix::fs::symlink("/proc/self/fd/1", &link).unwrap();
    let o = run_cli(&["sphere.stl", "-2", "-o", "out.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("$MeshFormat"), "{}", stdout(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    // a FIFO, read by another process
    let fifo = dir.path().join("pipe.msh");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = Command::new("cat")
        .arg(&fifo)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let o = run_cli(&["sphere.stl", "-2", "-o", "pipe.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let read = reader.wait_with_output().unwrap();
    assert!(String::from_utf8_lossy(&read.stdout).starts_with("$MeshFormat"));
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_long_legal_output_name_is_written() {
    let dir = fixture_dir();
    let name = format!("{}.msh", "a".repeat(245));
    let o = run_cli(&["sphere.stl", "-2", "-o", &name], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join(&name).exists());
}

// ---- panics, aborts and unbounded work --------------------------------------

#[test]
fn malformed_msh_files_are_errors_with_a_line_in_every_command() {
    let dir = fixture_dir();
    let cases = [
        ("e41.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n\n", "line 5"),
        ("e22.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n\n", "line 5"),
        (
            "huge.msh",
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1000000000000 1 1000000000000\n2 1 0 1000000000000\n1\n",
            "more than the file holds",
        ),
        (
            "nan.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 nan 0 0\n3 0 1 0\n$EndNodes\n$Elements\n1\n1 2 2 1 1 1 2 3\n$EndElements\n",
            "not finite",
        ),
        (
            "twonode.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n$Elements\n1\n1 2 2 1 1 1 2\n$EndElements\n",
            "2 nodes, 3 expected",
        ),
        (
            "tag.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n$Elements\n1\n1 2 2 1 99999999999 1 2 3\n$EndElements\n",
            "out of range",
        ),
        (
            "unknown.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n$Elements\n1\n1 2 2 1 1 1 2 7\n$EndElements\n",
            "line 12: element refers to unknown node 7",
        ),
    ];
    for (name, text, msg) in cases {
        write(dir.path(), name, text);
        for args in [
            vec!["stats", name],
            vec![name, "-2", "-o", "x.msh"],
            vec!["view", name, "-o", "x.png"],
            vec!["stats", "sphere.stl", "--compare", name],
        ] {
            let o = run_bounded(&args, dir.path(), Duration::from_secs(30));
            assert_refused(&o, &format!("{args:?}"));
            assert!(stderr(&o).contains(msg), "{args:?}: {}", stderr(&o));
        }
    }
}

#[cfg(unix)]
#[test]
fn file_names_that_are_not_utf8_work() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let dir = fixture_dir();
    let input = OsStr::from_bytes(b"caf\xe9.stl");
    let output = OsStr::from_bytes(b"caf\xe9.msh");
    std::fs::copy(dir.path().join("sphere.stl"), dir.path().join(input)).unwrap();
    let o = harmesh()
        .arg(input)
        .arg("-2")
        .arg("-o")
        .arg(output)
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join(output).exists());
}

#[test]
fn printf_widths_and_precisions_are_bounded() {
    let dir = fixture_dir();
    for f in ["%.999999999f", "%999999999g", "%99999999999999999999999d"] {
        write(dir.path(), "p.geo", &format!("Printf(\"{f}\", 1);\n"));
        let o = run_bounded(&["p.geo"], dir.path(), Duration::from_secs(10));
        assert_refused(&o, f);
    }
    write(
        dir.path(),
        "p.geo",
        "Printf(\"%12.3f|%-5d|\", 3.14159, 7);\n",
    );
    let o = run_cli(&["p.geo"], dir.path());
    assert_eq!(stdout(&o), "       3.142|7    |\n");
}

#[test]
fn long_flat_scripts_run_and_deep_nesting_is_refused_at_its_place() {
    let dir = fixture_dir();
    let sum = format!("x = {};\nPrintf(\"%g\", x);\n", vec!["1"; 20_000].join("+"));
    write(dir.path(), "sum.geo", &sum);
    let o = run_bounded(&["sum.geo"], dir.path(), Duration::from_secs(30));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "20000");
    let and = format!(
        "x = {};\nPrintf(\"%g\", x);\n",
        vec!["1"; 20_000].join(" && ")
    );
    write(dir.path(), "and.geo", &and);
    let o = run_bounded(&["and.geo"], dir.path(), Duration::from_secs(30));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "1");
    for (name, text) in [
        (
            "if.geo",
            format!(
                "{}x = 1;\n{}",
                "If(1)\n".repeat(5000),
                "EndIf\n".repeat(5000)
            ),
        ),
        (
            "for.geo",
            format!(
                "{}x = 1;\n{}",
                "For (1:1)\n".repeat(20_000),
                "EndFor\n".repeat(20_000)
            ),
        ),
        (
            "par.geo",
            format!("x = {}1{};\n", "(".repeat(50_000), ")".repeat(50_000)),
        ),
    ] {
        write(dir.path(), name, &text);
        let o = run_bounded(&[name], dir.path(), Duration::from_secs(30));
        assert_refused(&o, name);
        assert!(
            stderr(&o).contains("nested more than"),
            "{name}: {}",
            stderr(&o)
        );
        // the quoted line is cut, not printed whole
        assert!(
            stderr(&o).len() < 2000,
            "{name}: {} bytes",
            stderr(&o).len()
        );
    }
}

#[test]
fn runaway_loops_strings_and_lists_stop_with_a_message() {
    let dir = fixture_dir();
    for (name, text, msg) in [
        (
            "loop.geo",
            "For i In {1:1e6}\nFor j In {1:1e6}\nEndFor\nEndFor\n",
            "statements and loop iterations",
        ),
        (
            "str.geo",
            "s = \"ab\";\nFor i In {1:40}\ns = StrCat(s, s);\nEndFor\n",
            "a string of",
        ),
        (
            "list.geo",
            "l() = {1};\nFor i In {1:40}\nl() += l();\nEndFor\n",
            "a list of",
        ),
    ] {
        write(dir.path(), name, text);
        let o = run_bounded(&[name], dir.path(), Duration::from_secs(60));
        assert_refused(&o, name);
        assert!(stderr(&o).contains(msg), "{name}: {}", stderr(&o));
    }
}

#[test]
fn a_size_that_would_make_an_absurd_mesh_is_refused_with_the_estimate() {
    let dir = fixture_dir();
    write(dir.path(), "c.geo", PHANTOM_COMPOUND);
    write(
        dir.path(),
        "s.geo",
        &format!("Mesh.MeshSizeMax = 1e-9;\n{PHANTOM_COMPOUND}"),
    );
    write(
        dir.path(),
        "f.geo",
        &format!(
            "Field[1] = MathEval; Field[1].F = \"1e-9\"; Background Field = 1;\n{PHANTOM_COMPOUND}"
        ),
    );
    for args in [
        &["c.geo", "-2", "-clmax", "1e-9"][..],
        &["c.geo", "-2", "-clscale", "1e-9"],
        &["s.geo", "-2"],
        &["f.geo", "-2"],
        &["c.geo", "-2", "-clmax", "1e-4"],
    ] {
        let o = run_bounded(args, dir.path(), Duration::from_secs(30));
        assert_refused(&o, &format!("{args:?}"));
        assert!(
            stderr(&o).contains("Mesh.RemeshMaxTriangles"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    // the option raises the bound (here to what this size needs: it then meshes)
    let o = run_cli(
        &["c.geo", "-2", "-clmax", "0.05", "-o", "fine.msh"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    write(
        dir.path(),
        "low.geo",
        &format!("Mesh.RemeshMaxTriangles = 100;\n{PHANTOM_COMPOUND}"),
    );
    let o = run_cli(&["low.geo", "-2", "-clmax", "0.05"], dir.path());
    assert_refused(&o, "a lowered limit");
    // tetrahedra too
    write(
        dir.path(),
        "v.geo",
        &format!("Mesh.MaxTetrahedra = 10;\n{PHANTOM_COMPOUND}Surface Loop(1) = {{100}};\nVolume(1) = {{1}};\n"),
    );
    let o = run_cli(&["v.geo", "-3"], dir.path());
    assert_refused(&o, "tetrahedra");
    assert!(stderr(&o).contains("Mesh.MaxTetrahedra"), "{}", stderr(&o));
}

#[test]
fn a_size_far_larger_than_the_model_ends_quickly() {
    let dir = fixture_dir();
    write(dir.path(), "c.geo", PHANTOM_COMPOUND);
    for scale in ["1e4", "1e9"] {
        let o = run_bounded(
            &["c.geo", "-2", "-clscale", scale, "-o", "big.msh"],
            dir.path(),
            Duration::from_secs(60),
        );
        assert!(o.status.success(), "{scale}: {}", stderr(&o));
    }
}

#[test]
fn threads_follow_nt_and_general_numthreads_capped_at_the_cores() {
    let dir = fixture_dir();
    write(dir.path(), "c.geo", PHANTOM_COMPOUND);
    let cores = std::thread::available_parallelism().unwrap().get();
    let threads = |args: &[&str]| {
        let mut all = vec!["c.geo", "-2", "-o", "t.msh", "--report", "r.json"];
        all.extend_from_slice(args);
        let o = run_bounded(&all, dir.path(), Duration::from_secs(60));
        assert!(o.status.success(), "{}", stderr(&o));
        let r: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.path().join("r.json")).unwrap()).unwrap();
        r["threads"].as_u64().unwrap() as usize
    };
    assert_eq!(threads(&["-nt", "1"]), 1);
    assert_eq!(threads(&["-nt", "1000000"]), cores);
    assert_eq!(threads(&[]), cores);
    write(
        dir.path(),
        "c.geo",
        &format!("General.NumThreads = 1;\n{PHANTOM_COMPOUND}"),
    );
    assert_eq!(threads(&[]), 1);
    let o = run_bounded(
        &["atlas", "sphere.stl", "--nt", "1000000", "--json"],
        dir.path(),
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

// ---- faults -----------------------------------------------------------------

#[cfg(unix)]
#[test]
fn a_signal_during_tetgen_kills_it_and_removes_the_scratch_directory() {
    use std::os::unix::fs::PermissionsExt;
    let dir = fixture_dir();
    let tmp = tempfile::tempdir().unwrap();
    // a TetGen that never ends, and tells where it runs
    let fake = dir.path().join("slow-tetgen");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho $$ > \"$HARMESH_TEST_MARK.pid\"\npwd > \"$HARMESH_TEST_MARK\"\nexec sleep 600\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mark = dir.path().join("mark");
    write(
        dir.path(),
        "v.geo",
        &format!("{PHANTOM_COMPOUND}Surface Loop(1) = {{100}};\nVolume(1) = {{1}};\n"),
    );
    let child = harmesh()
        .args(["v.geo", "-3", "-o", "v.msh"])
        .current_dir(dir.path())
        .env("HARMESH_TETGEN", &fake)
        .env("HARMESH_TEST_MARK", &mark)
        .env("TMPDIR", tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !mark.exists() || std::fs::read_to_string(&mark).unwrap().is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "TetGen never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let work = PathBuf::from(std::fs::read_to_string(&mark).unwrap().trim());
    assert!(work.starts_with(tmp.path()), "{}", work.display());
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
    }
    let o = wait_bounded(child, Duration::from_secs(20), "harmesh after SIGTERM");
    assert_eq!(o.status.code(), Some(128 + libc::SIGTERM), "{}", stderr(&o));
    assert!(!work.exists(), "{} left behind", work.display());
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
    // the fake TetGen (the shell became `sleep` by exec, same pid) is gone too
    let pid = std::fs::read_to_string(mark.with_extension("pid")).unwrap();
    let stat = PathBuf::from(format!("/proc/{}/stat", pid.trim()));
    let start = Instant::now();
    while std::fs::read_to_string(&stat).is_ok_and(|s| !s.contains(") Z ")) {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "TetGen still runs"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!dir.path().join("v.msh").exists());
}

#[test]
fn outputs_tetgen_and_the_temporary_directory_are_checked_before_meshing() {
    let dir = fixture_dir();
    write(
        dir.path(),
        "v.geo",
        &format!("{PHANTOM_COMPOUND}Surface Loop(1) = {{100}};\nVolume(1) = {{1}};\n"),
    );
    let quick = Duration::from_secs(10);
    for (args, msg) in [
        (
            &["v.geo", "-2", "-o", "missing/dir/x.msh"][..],
            "does not exist",
        ),
        (&["v.geo", "-2", "-o", "."][..], "is a directory"),
        (&["v.geo", "-2", "-o", "v.geo"][..], "which this run reads"),
    ] {
        let o = run_bounded(args, dir.path(), quick);
        assert_refused(&o, &format!("{args:?}"));
        assert!(stderr(&o).contains(msg), "{args:?}: {}", stderr(&o));
        assert!(
            !stderr(&o).contains("charts"),
            "meshed first: {}",
            stderr(&o)
        );
    }
    let o = harmesh()
        .args(["v.geo", "-3", "-o", "v.msh"])
        .current_dir(dir.path())
        .env("HARMESH_TETGEN", "/nonexistent/tetgen")
        .output()
        .unwrap();
    assert_refused(&o, "no tetgen");
    assert!(stderr(&o).contains("tetgen not found"), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("charts"),
        "meshed first: {}",
        stderr(&o)
    );
    let missing = dir.path().join("no-such-tmp");
    let o = harmesh()
        .args(["v.geo", "-3", "-o", "v.msh"])
        .current_dir(dir.path())
        .env("TMPDIR", &missing)
        .output()
        .unwrap();
    assert_refused(&o, "no TMPDIR");
    assert!(stderr(&o).contains("TMPDIR"), "{}", stderr(&o));
    assert!(!missing.exists(), "TMPDIR was created");
}

// ---- wrong results with exit 0 ---------------------------------------------

#[test]
fn empty_degenerate_and_out_of_range_inputs_are_refused() {
    let dir = fixture_dir();
    // a binary STL of 0 triangles
    let mut empty = vec![0u8; 80];
    empty.extend_from_slice(&0u32.to_le_bytes());
    std::fs::write(dir.path().join("zero.stl"), &empty).unwrap();
    let o = run_cli(&["zero.stl", "-3", "-o", "z.msh"], dir.path());
    assert_refused(&o, "0 triangles");
    assert!(stderr(&o).contains("no triangles"), "{}", stderr(&o));
    // every triangle degenerate (a repeated corner, or collinear)
    std::fs::write(
        dir.path().join("degen.stl"),
        "solid d\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 0\nvertex 1 1 1\nendloop\nendfacet\nendsolid d\n",
    )
    .unwrap();
    let o = run_cli(&["degen.stl", "-2", "-o", "d.msh"], dir.path());
    assert_refused(&o, "degenerate");
    // a tetrahedron scaled by 1e300 and by 1e-300 (MSH keeps doubles)
    for scale in ["1e300", "1e-300"] {
        let text = format!(
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 {scale} 0 0\n3 0 {scale} 0\n4 0 0 {scale}\n$EndNodes\n$Elements\n4\n1 2 2 1 1 1 3 2\n2 2 2 1 1 1 2 4\n3 2 2 1 1 1 4 3\n4 2 2 1 1 2 3 4\n$EndElements\n"
        );
        write(dir.path(), "tet.msh", &text);
        write(
            dir.path(),
            "tet.geo",
            "Merge \"tet.msh\";\nCompound Surface(10) = {1};\n",
        );
        let o = run_cli(&["tet.geo", "-2", "-o", "t.msh"], dir.path());
        assert_refused(&o, scale);
        assert!(
            stderr(&o).contains("outside what harmesh meshes"),
            "{}",
            stderr(&o)
        );
    }
    // a negative tag for a new entity
    write(
        dir.path(),
        "neg.geo",
        "Merge \"sphere.stl\";\nCompound Surface(-5) = {1};\n",
    );
    let o = run_cli(&["neg.geo", "-2"], dir.path());
    assert_refused(&o, "negative tag");
    assert!(stderr(&o).contains("positive integer"), "{}", stderr(&o));
}

#[test]
fn a_stray_triangle_far_away_does_not_weld_the_rest() {
    let dir = fixture_dir();
    // ASCII STL keeps doubles: four unit triangles and one 1e20 away, which
    // makes the diagonal (and a tolerance relative to it) 1e20 times larger
    let facet = |o: f64, h: f64| {
        format!("facet normal 0 0 1\nouter loop\nvertex {o} 0 0\nvertex {} 0 0\nvertex {o} {h} 0\nendloop\nendfacet\n", o + h)
    };
    let text: String = [(0.0, 1.0), (2.0, 1.0), (4.0, 1.0), (6.0, 1.0), (1e20, 1e6)]
        .iter()
        .map(|&(o, h)| facet(o, h))
        .collect();
    write(
        dir.path(),
        "stray.stl",
        &format!("solid s\n{text}endsolid s\n"),
    );
    let o = run_cli(&["stray.stl", "-0", "-o", "s.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let m = harmesh::io::msh_read::parse_msh(
        &std::fs::read_to_string(dir.path().join("s.msh")).unwrap(),
    )
    .unwrap();
    assert_eq!((m.triangles.len(), m.nodes.len()), (5, 15));
}

#[test]
fn settings_that_cannot_take_effect_are_refused() {
    let dir = fixture_dir();
    for (f, msg) in [
        ("0", "not a positive size"),
        ("-1", "not a positive size"),
        ("Sqrt(-1)", "not a positive size"),
        ("x/0", "not a positive size"),
    ] {
        write(
            dir.path(),
            "f.geo",
            &format!("Field[1] = MathEval; Field[1].F = \"{f}\"; Background Field = 1;\n{PHANTOM_COMPOUND}"),
        );
        let o = run_cli(&["f.geo", "-2"], dir.path());
        assert_refused(&o, f);
        assert!(stderr(&o).contains(msg), "{f}: {}", stderr(&o));
    }
    write(dir.path(), "v.geo", "Mesh.MshFileVersion = 1;\n");
    let o = run_cli(&["v.geo"], dir.path());
    assert_refused(&o, "MSH version 1");
    assert!(stderr(&o).contains("2.2 and 4.1"), "{}", stderr(&o));
    write(dir.path(), "c.geo", PHANTOM_COMPOUND);
    let o = run_cli(&["c.geo", "-2", "-clmin", "2", "-clmax", "1"], dir.path());
    assert_refused(&o, "clmin above clmax");
}

// ---- messages -----------------------------------------------------------------

#[test]
fn messages_are_located_short_and_in_the_users_words() {
    let dir = fixture_dir();
    // a Latin-1 byte in a comment: the script runs, and the line is named
    std::fs::write(
        dir.path().join("latin.geo"),
        b"// caf\xe9\nPrintf(\"ok\");\n",
    )
    .unwrap();
    let o = run_cli(&["latin.geo"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "ok");
    assert!(
        stderr(&o).contains("latin.geo:1: not UTF-8"),
        "{}",
        stderr(&o)
    );
    // grammar rule names never leak
    for text in [
        "x ;\n",
        "x+ = 2;\n",
        "Printf(\"a\") > ;\n",
        "DefineConstant[ = ];\n",
    ] {
        write(dir.path(), "g.geo", text);
        let o = run_cli(&["g.geo"], dir.path());
        assert_refused(&o, text);
        let first = stderr(&o).lines().next().unwrap_or("").to_string();
        assert!(!first.contains('_'), "{text:?}: {first}");
    }
    // a 5 MB token is quoted cut, in the message as in the source line
    for text in [
        format!("x = {};\n", "a".repeat(5 << 20)),
        format!("x = {} b;\n", "a".repeat(5 << 20)),
    ] {
        write(dir.path(), "tok.geo", &text);
        let o = run_cli(&["tok.geo"], dir.path());
        assert_refused(&o, "5 MB token");
        assert!(stderr(&o).len() < 3000, "{} bytes", stderr(&o).len());
    }
    // an MSH file named .stl is read as MSH
    let o = run_cli(&["sphere.stl", "-2", "-o", "real.msh"], dir.path());
    assert!(o.status.success());
    std::fs::rename(dir.path().join("real.msh"), dir.path().join("fake.stl")).unwrap();
    let o = run_cli(&["fake.stl", "-2", "-o", "back.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run_cli(&["stats", "fake.stl"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    // -2 -3: the last one counts, as in Gmsh
    let o = run_cli(&["sphere.stl", "-2", "-3", "-o", "both.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let m = harmesh::io::msh_read::parse_msh(
        &std::fs::read_to_string(dir.path().join("both.msh")).unwrap(),
    )
    .unwrap();
    assert!(!m.tetrahedra.is_empty());
}

// ---- property tests -------------------------------------------------------------

/// A small deterministic generator (xorshift), so that failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

const TOKENS: &[&str] = &[
    "Merge \"sphere.stl\";",
    "Merge \"g.stl\";",
    "Merge \"g.msh\";",
    "Include \"g.geo\";",
    "Compound Surface(100) = {1};",
    "Compound Surface{1};",
    "Surface Loop(2) = {100};",
    "Volume(3) = {2};",
    "Physical Surface(\"w\") = {100};",
    "Save \"out.msh\";",
    "Mesh 2;",
    "Printf(\"%g\", x) > \"p.txt\";",
    "Printf(\"%s\", s) >> \"p.txt\";",
    "x = 1;",
    "x += 2;",
    "s = \"a\";",
    "s = StrCat(s, s);",
    "l() = {1:5};",
    "l() += l();",
    "For i In {1:3}",
    "EndFor",
    "If (x > 1)",
    "Else",
    "EndIf",
    "Mesh.MeshSizeFactor = 0.5;",
    "Mesh.MeshSizeMax = 0;",
    "Field[1] = MathEval;",
    "Field[1].F = \"x\";",
    "Background Field = 1;",
    "CreateTopology;",
    "ClassifySurfaces{Pi, 1, 1, Pi};",
    "CreateGeometry;",
    "(",
    ")",
    "{",
    "}",
    ";",
    "=",
    "+",
    "/*",
    "*/",
    "//",
    "\n",
    "\"",
    "%",
    "Printf(\"%.99999f\", 1);",
    "Exit;",
    "1e308*1e308",
    "Sqrt(-1)",
    "0/0",
];

#[test]
fn garbage_scripts_and_files_end_with_a_result_or_a_message_and_touch_no_other_file() {
    let dir = fixture_dir();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let declared = ["out.msh", "p.txt", "run.msh"];
    let mut counts = [0usize; 2];
    for case in 0..60 {
        // garbage inputs next to the script: bytes, a mutated STL, a mutated MSH
        let garbage: Vec<u8> = (0..rng.below(400)).map(|_| rng.next() as u8).collect();
        std::fs::write(dir.path().join("g.stl"), &garbage).unwrap();
        let mut msh = b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n$Elements\n1\n1 2 2 1 1 1 2 3\n$EndElements\n".to_vec();
        for _ in 0..rng.below(6) {
            let i = rng.below(msh.len());
            msh[i] = b"0123456789 \n-e.$"[rng.below(16)];
        }
        std::fs::write(dir.path().join("g.msh"), &msh).unwrap();
        let script: Vec<&str> = (0..rng.below(12))
            .map(|_| TOKENS[rng.below(TOKENS.len())])
            .collect();
        std::fs::write(dir.path().join("g.geo"), script.join("\n")).unwrap();
        let before = snapshot(dir.path());
        let args: &[&str] = match case % 4 {
            0 => &["g.geo", "-2", "-o", "run.msh"],
            1 => &["g.stl", "-2", "-o", "run.msh"],
            2 => &["g.msh", "-2", "-o", "run.msh"],
            _ => &["stats", "g.msh"],
        };
        let o = run_bounded(args, dir.path(), Duration::from_secs(60));
        let code = o.status.code();
        assert!(
            matches!(code, Some(0) | Some(1)),
            "case {case} {args:?} ended with {:?}: {}\nscript:\n{}",
            o.status,
            stderr(&o),
            script.join("\n")
        );
        assert!(
            !stderr(&o).contains("panicked"),
            "case {case}: {}",
            stderr(&o)
        );
        if code == Some(1) {
            assert!(stderr(&o).contains("Error"), "case {case}: {}", stderr(&o));
        }
        counts[code.unwrap() as usize] += 1;
        let after = snapshot(dir.path());
        let changed = changed_besides(&before, &after, &declared);
        assert!(
            changed.is_empty(),
            "case {case} changed {changed:?}\nscript:\n{}",
            script.join("\n")
        );
        for d in declared {
            let _ = std::fs::remove_file(dir.path().join(d));
        }
    }
    // both outcomes occur: the generator reaches the meshing and the refusals
    assert!(counts[0] > 0 && counts[1] > 0, "{counts:?}");
    eprintln!(
        "garbage runs: {} succeeded, {} refused",
        counts[0], counts[1]
    );
}

#[test]
fn failing_and_succeeding_runs_change_nothing_but_their_declared_outputs() {
    let dir = fixture_dir();
    write(
        dir.path(),
        "ok.geo",
        &format!("{PHANTOM_COMPOUND}Save \"saved.msh\";\n"),
    );
    write(
        dir.path(),
        "bad.geo",
        "Merge \"sphere.stl\";\nCompound Surface(100) = {1;\n",
    );
    write(
        dir.path(),
        "late.geo",
        &format!("{PHANTOM_COMPOUND}Printf(\"%g\", 1) > \"note.txt\";\nx = y;\n"),
    );
    write(dir.path(), "inc.geo", "Include \"ok.geo\";\n");
    let runs: &[(&[&str], &[&str])] = &[
        (&["ok.geo", "-2", "-o", "a.msh"], &["a.msh", "saved.msh"]),
        (&["bad.geo", "-2", "-o", "b.msh"], &[]),
        (&["late.geo", "-2", "-o", "c.msh"], &["note.txt"]),
        (&["inc.geo", "-2", "-o", "ok.geo"], &[]),
        (
            &["sphere.stl", "-3", "-o", "d.vtk", "--report", "d.json"],
            &["d.vtk", "d.json"],
        ),
        (&["stats", "sphere.stl", "--png", "e.png"], &["e.png"]),
        (&["view", "torus.stl", "-o", "torus.stl"], &[]),
        (
            &["atlas", "tube.stl", "-o", "f.msh", "--png", "f.png"],
            &["f.msh", "f.png"],
        ),
    ];
    for (args, outputs) in runs {
        let before = snapshot(dir.path());
        let _ = run_bounded(args, dir.path(), Duration::from_secs(120));
        let after = snapshot(dir.path());
        let changed = changed_besides(&before, &after, outputs);
        assert!(changed.is_empty(), "{args:?} changed {changed:?}");
    }
}
