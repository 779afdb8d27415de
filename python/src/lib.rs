//! The native half of the `harmesh` Python package (`harmesh._harmesh`):
//! the same pipeline as the command line, on arrays instead of files.
//!
//! Arrays cross as little-endian bytes (float64 points, uint32 indices),
//! which the Python half (`python/harmesh/__init__.py`) makes from and
//! back into numpy arrays: no numpy dependency here, one copy each way.
//! Meshing runs with the GIL released; messages go to Python's `logging`
//! (logger "harmesh"); errors raise `harmesh.HarmeshError` with the same
//! located message the command line prints.

use std::path::PathBuf;

use pyo3::create_exception;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use harmesh::diag::Error;
use harmesh::femesh::{ElementType, FeMesh};
use harmesh::geo::{EvalSettings, Evaluator};
use harmesh::log;
use harmesh::model::Point;

create_exception!(_harmesh, HarmeshError, PyRuntimeError);

fn error(e: Error) -> PyErr {
    HarmeshError::new_err(e.to_string())
}

fn points_from(bytes: &[u8]) -> PyResult<Vec<Point>> {
    if !bytes.len().is_multiple_of(24) {
        return Err(HarmeshError::new_err(
            "points: not a whole number of (x, y, z) float64 rows",
        ));
    }
    Ok(bytes
        .chunks_exact(24)
        .map(|c| {
            [0, 1, 2].map(|k| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes")))
        })
        .collect())
}

fn indices_from<const N: usize>(bytes: &[u8], what: &str) -> PyResult<Vec<[u32; N]>> {
    if !bytes.len().is_multiple_of(4 * N) {
        return Err(HarmeshError::new_err(format!(
            "{what}: not a whole number of rows of {N} uint32 indices"
        )));
    }
    Ok(bytes
        .chunks_exact(4 * N)
        .map(|c| {
            std::array::from_fn(|k| {
                u32::from_le_bytes(c[4 * k..4 * k + 4].try_into().expect("4 bytes"))
            })
        })
        .collect())
}

fn point_bytes(points: &[Point]) -> Vec<u8> {
    points
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect()
}

fn index_bytes(indices: impl Iterator<Item = u32>) -> Vec<u8> {
    indices.flat_map(|x| x.to_le_bytes()).collect()
}

/// Messages to the `logging` logger "harmesh" while `f` runs (without the
/// GIL), then back to stderr.
fn with_logging<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, Error> + Send,
) -> PyResult<T> {
    let logger: PyObject = py
        .import("logging")?
        .call_method1("getLogger", ("harmesh",))?
        .unbind();
    log::set_sink(Some(Box::new(move |level, msg| {
        Python::with_gil(|py| {
            let method = match level {
                log::Level::Warning => "warning",
                log::Level::Info => "info",
                log::Level::Debug => "debug",
            };
            // a failing log handler must not stop the meshing
            let _ = logger.call_method1(py, method, (msg,));
        })
    })));
    let out = py.allow_threads(f);
    log::set_sink(None);
    out.map_err(error)
}

/// The size options as the command line's -clmax / -clmin, and the others.
#[allow(clippy::too_many_arguments)]
fn settings(
    size: Option<f64>,
    size_min: Option<f64>,
    size_max: Option<f64>,
    feature_angle: Option<f64>,
    chordal_error: Option<f64>,
    threads: Option<usize>,
) -> PyResult<EvalSettings> {
    let mut s = EvalSettings {
        mesher: Some(harmesh::pipeline::mesh_model),
        ..EvalSettings::default()
    };
    let max = match (size, size_max) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    for (name, v) in [
        ("Mesh.MeshSizeMax", max),
        ("Mesh.MeshSizeMin", size_min),
        ("Mesh.RemeshFeatureAngle", feature_angle),
        ("Mesh.RemeshChordalError", chordal_error),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && (v > 0.0 || (name == "Mesh.MeshSizeMin" && v == 0.0))) {
                return Err(HarmeshError::new_err(format!(
                    "{name} = {v}: must be a positive number"
                )));
            }
            s.option_overrides.push((name.to_string(), v));
        }
    }
    if let (Some(lo), Some(hi)) = (size_min, max) {
        if lo > hi {
            return Err(HarmeshError::new_err(format!(
                "size_min {lo} is above the size {hi}"
            )));
        }
    }
    if let Some(n) = threads {
        s.option_overrides
            .push(("General.NumThreads".into(), n as f64));
    }
    Ok(s)
}

/// The triangles of a mesh (every surface block), on the nodes they use,
/// renumbered in node order as the MSH writer numbers them.
fn surface_of(fe: &FeMesh) -> (Vec<Point>, Vec<u32>) {
    let conn: Vec<u32> = fe
        .blocks
        .iter()
        .filter(|b| b.etype == ElementType::Triangle3)
        .flat_map(|b| b.conn.iter().copied())
        .collect();
    compact(&fe.nodes, &conn)
}

fn compact(nodes: &[Point], conn: &[u32]) -> (Vec<Point>, Vec<u32>) {
    let mut used = vec![false; nodes.len()];
    for &v in conn {
        used[v as usize] = true;
    }
    let mut id = vec![u32::MAX; nodes.len()];
    let mut points = Vec::new();
    for (i, u) in used.iter().enumerate() {
        if *u {
            id[i] = points.len() as u32;
            points.push(nodes[i]);
        }
    }
    (points, conn.iter().map(|&v| id[v as usize]).collect())
}

/// remesh(points, triangles, size, size_min, size_max, feature_angle, chordal_error, threads)
/// -> (points, triangles) as bytes.
#[pyfunction]
#[pyo3(signature = (points, triangles, size=None, size_min=None, size_max=None, feature_angle=None, chordal_error=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn remesh<'py>(
    py: Python<'py>,
    points: &[u8],
    triangles: &[u8],
    size: Option<f64>,
    size_min: Option<f64>,
    size_max: Option<f64>,
    feature_angle: Option<f64>,
    chordal_error: Option<f64>,
    threads: Option<usize>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>)> {
    let points = points_from(points)?;
    let triangles = indices_from::<3>(triangles, "triangles")?;
    let s = settings(
        size,
        size_min,
        size_max,
        feature_angle,
        chordal_error,
        threads,
    )?;
    let size_given = size.is_some() || size_min.is_some() || size_max.is_some();
    let (p, t) = with_logging(py, move || {
        harmesh::threads::with_threads(threads, || {
            let mut ev = Evaluator::new(&s);
            ev.merge_arrays("<arrays>", &points, &triangles)?;
            ev.remesh_every_surface(size_given);
            let fe = harmesh::pipeline::mesh_model(&ev.model, 2)?;
            Ok(surface_of(&fe))
        })
    })?;
    Ok((
        PyBytes::new(py, &point_bytes(&p)),
        PyBytes::new(py, &index_bytes(t.into_iter())),
    ))
}

/// tetrahedralize(points, triangles, threads) -> (points, tetrahedra) as bytes:
/// the closed surface kept as it is, filled by TetGen.
#[pyfunction]
#[pyo3(signature = (points, triangles, threads=None))]
fn tetrahedralize<'py>(
    py: Python<'py>,
    points: &[u8],
    triangles: &[u8],
    threads: Option<usize>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>)> {
    let points = points_from(points)?;
    let triangles = indices_from::<3>(triangles, "triangles")?;
    let s = settings(None, None, None, None, None, threads)?;
    let (p, t) = with_logging(py, move || {
        harmesh::threads::with_threads(threads, || {
            let mut ev = Evaluator::new(&s);
            ev.merge_arrays("<arrays>", &points, &triangles)?;
            ev.add_volume_per_surface();
            let fe = harmesh::pipeline::mesh_model(&ev.model, 3)?;
            let conn: Vec<u32> = fe
                .blocks
                .iter()
                .filter(|b| b.etype == ElementType::Tetrahedron4)
                .flat_map(|b| b.conn.iter().copied())
                .collect();
            Ok(compact(&fe.nodes, &conn))
        })
    })?;
    Ok((
        PyBytes::new(py, &point_bytes(&p)),
        PyBytes::new(py, &index_bytes(t.into_iter())),
    ))
}

fn type_name(t: ElementType) -> &'static str {
    match t {
        ElementType::Line2 => "line",
        ElementType::Triangle3 => "triangle",
        ElementType::Quadrangle4 => "quad",
        ElementType::Tetrahedron4 => "tetra",
        ElementType::Prism6 => "wedge",
    }
}

/// A mesh as a dict of bytes and lists, which `harmesh.Mesh` wraps.
fn mesh_dict<'py>(py: Python<'py>, fe: &FeMesh) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("nodes", PyBytes::new(py, &point_bytes(&fe.nodes)))?;
    let mut blocks = Vec::new();
    for b in &fe.blocks {
        blocks.push((
            b.dim,
            b.tag,
            type_name(b.etype),
            b.etype.nodes(),
            PyBytes::new(py, &index_bytes(b.conn.iter().copied())),
        ));
    }
    d.set_item("blocks", blocks)?;
    let physicals: Vec<(u8, i32, Option<String>, Vec<i32>)> = fe
        .physicals
        .iter()
        .map(|g| (g.dim, g.tag, g.name.clone(), g.entities.clone()))
        .collect();
    d.set_item("physicals", physicals)?;
    Ok(d)
}

/// run(script, is_path, setnumber, setstring, dim, threads) -> mesh dict
#[pyfunction]
#[pyo3(signature = (script, is_path, setnumber, setstring, dim, threads=None))]
fn run<'py>(
    py: Python<'py>,
    script: String,
    is_path: bool,
    setnumber: Vec<(String, f64)>,
    setstring: Vec<(String, String)>,
    dim: u8,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(1..=3).contains(&dim) {
        return Err(HarmeshError::new_err(format!("dim = {dim}: 1, 2 or 3")));
    }
    let mut s = settings(None, None, None, None, None, threads)?;
    s.numbers = setnumber;
    s.strings = setstring;
    let fe = with_logging(py, move || {
        harmesh::threads::with_threads(threads, || {
            let mut ev = Evaluator::new(&s);
            if is_path {
                ev.run_file(&PathBuf::from(&script))?;
            } else {
                let here = std::env::current_dir().unwrap_or_default();
                ev.run_source(&here.join("<script>.geo"), script)?;
            }
            harmesh::pipeline::mesh_model(&ev.model, dim)
        })
    })?;
    mesh_dict(py, &fe)
}

/// read(path) -> (points, triangles, tetrahedra) as bytes, for any file
/// `harmesh stats` reads.
#[pyfunction]
fn read<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
)> {
    let m = harmesh::io::read_mesh(&path).map_err(error)?;
    Ok((
        PyBytes::new(py, &point_bytes(&m.nodes)),
        PyBytes::new(py, &index_bytes(m.triangles.iter().flatten().copied())),
        PyBytes::new(py, &index_bytes(m.tetrahedra.iter().flatten().copied())),
    ))
}

/// quality(points, triangles) -> kappa per triangle as float64 bytes.
#[pyfunction]
fn quality<'py>(py: Python<'py>, points: &[u8], triangles: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
    let points = points_from(points)?;
    let triangles = indices_from::<3>(triangles, "triangles")?;
    check_indices(&triangles, points.len())?;
    let k = harmesh::mesh::quality::triangle_kappas(&points, &triangles);
    Ok(PyBytes::new(
        py,
        &k.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>(),
    ))
}

/// stats(points, triangles, tetrahedra) -> the JSON of `harmesh stats --json`.
#[pyfunction]
fn stats(points: &[u8], triangles: &[u8], tetrahedra: &[u8]) -> PyResult<String> {
    let points = points_from(points)?;
    let triangles = indices_from::<3>(triangles, "triangles")?;
    let tets = indices_from::<4>(tetrahedra, "tetrahedra")?;
    check_indices(&triangles, points.len())?;
    check_indices(&tets, points.len())?;
    let s = harmesh::mesh::stats::MeshStats::compute(&points, &triangles, &tets);
    Ok(s.to_json().to_string())
}

fn check_indices<const N: usize>(rows: &[[u32; N]], n: usize) -> PyResult<()> {
    match rows.iter().flatten().find(|&&v| v as usize >= n) {
        Some(v) => Err(HarmeshError::new_err(format!(
            "index {v} is past the {n} points"
        ))),
        None => Ok(()),
    }
}

#[pymodule]
fn _harmesh(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HarmeshError", m.py().get_type::<HarmeshError>())?;
    m.add_function(wrap_pyfunction!(remesh, m)?)?;
    m.add_function(wrap_pyfunction!(tetrahedralize, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(quality, m)?)?;
    m.add_function(wrap_pyfunction!(stats, m)?)?;
    Ok(())
}
