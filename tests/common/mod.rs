//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use harmesh::geo::{EvalSettings, Evaluator};
use harmesh::mesh::shapes;

pub mod defects;

/// Run `source` as a script named `test.geo` inside `dir`, meshed by the
/// pipeline unless `settings` names another mesher.
pub fn run_in(
    dir: &Path,
    source: &str,
    settings: &EvalSettings,
) -> Result<Evaluator, harmesh::diag::Error> {
    let mut settings = settings.clone();
    settings.mesher.get_or_insert(harmesh::pipeline::mesh_model);
    let mut ev = Evaluator::new(&settings);
    ev.run_source(&dir.join("test.geo"), source.to_string())?;
    Ok(ev)
}

pub fn run(source: &str) -> Result<Evaluator, harmesh::diag::Error> {
    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), source, &EvalSettings::default())
}

/// Write a generated shape as a binary STL file.
pub fn write_shape(path: &Path, s: &shapes::Shape) {
    std::fs::write(path, harmesh::io::stl::to_bytes(s)).unwrap();
}

/// A temp directory holding sphere.stl (closed), tube.stl (open, 2 loops), torus.stl.
pub fn fixture_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write_shape(
        &dir.path().join("sphere.stl"),
        &shapes::uv_sphere(1.0, 10, 20),
    );
    write_shape(
        &dir.path().join("tube.stl"),
        &shapes::open_cylinder(1.0, 4.0, 16, 8),
    );
    write_shape(
        &dir.path().join("torus.stl"),
        &shapes::torus(2.0, 0.5, 24, 10),
    );
    dir
}

/// The harmesh binary, with its temporary files (the scratch directory a
/// failed TetGen run keeps for its log) under the build's own `target/tmp`
/// rather than the system's.
pub fn harmesh() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harmesh"));
    c.env("TMPDIR", env!("CARGO_TARGET_TMPDIR"));
    c
}

pub fn run_cli(args: &[&str], cwd: &Path) -> Output {
    harmesh()
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run harmesh")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `../shared` next to the repository (read-only inputs), if present.
pub fn shared_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared")
}
