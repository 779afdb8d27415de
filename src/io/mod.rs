//! Input and output of mesh files. Every output goes to a temporary file in the
//! destination directory and is renamed into place, so a failure never leaves a
//! half-written file; inputs are only ever opened for reading.

pub(crate) mod centerlines;
pub(crate) mod msh;
pub mod msh_read;
pub(crate) mod paths;
pub mod stl;
pub(crate) mod vtk;
pub(crate) mod vtk_read;

use std::path::Path;

pub(crate) use paths::{check_output, check_outputs, same_file, write_atomic};

use crate::diag::{Error, Result};
use crate::femesh::FeMesh;

/// The formats harmesh writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Gmsh's MSH 4.1, ASCII (the default).
    Msh41,
    /// Gmsh's MSH 2.2, ASCII (for older solvers and readers).
    Msh22,
    /// Binary STL, triangles only.
    Stl,
    /// Legacy VTK unstructured grid, ASCII.
    Vtk,
}

impl Format {
    /// Parse a `-format` value (Gmsh's names).
    pub fn from_name(s: &str) -> Option<Format> {
        Some(match s.to_ascii_lowercase().as_str() {
            "msh" | "msh4" | "msh41" => Format::Msh41,
            "msh2" | "msh22" => Format::Msh22,
            "stl" => Format::Stl,
            "vtk" => Format::Vtk,
            _ => return None,
        })
    }

    /// The format implied by a file name, with `msh_version` (Mesh.MshFileVersion) for .msh.
    pub fn from_path(path: &Path, msh_version: f64) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "msh" => {
                if msh_version < 3.0 {
                    Format::Msh22
                } else {
                    Format::Msh41
                }
            }
            "stl" => Format::Stl,
            "vtk" => Format::Vtk,
            _ => return None,
        })
    }
}

/// Write a mesh in the given format.
pub fn write_mesh(mesh: &FeMesh, path: &Path, format: Format) -> Result<()> {
    match format {
        Format::Msh41 => write_atomic(path, |w| msh::write_msh41(w, mesh)),
        Format::Msh22 => write_atomic(path, |w| msh::write_msh22(w, mesh)),
        Format::Vtk => write_atomic(path, |w| vtk::write_vtk(w, mesh)),
        Format::Stl => {
            let tris: Vec<[u32; 3]> = mesh
                .saved_blocks()
                .iter()
                .filter(|b| b.etype == crate::femesh::ElementType::Triangle3)
                .flat_map(|b| b.elements().map(|e| [e[0], e[1], e[2]]))
                .collect();
            write_atomic(path, |w| {
                stl::write_binary_stl(w, &mesh.nodes, tris.into_iter())
            })
        }
    }
}

/// Read a mesh file for statistics and conversion: STL (corners merged only
/// where their coordinates are equal, as a plain STL reader does, so the
/// numbers are those of the file itself), ASCII MSH, or legacy VTK (ASCII or
/// binary; the `entity` and `physical` cell data harmesh and Gmsh write give
/// the entities and groups).
pub fn read_mesh(path: &Path) -> Result<msh_read::ReadMesh> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let ext = if msh_read::looks_like_msh(path) {
        "msh".to_string()
    } else {
        ext
    };
    match ext.as_str() {
        "stl" => {
            let (solids, _) = stl::read_stl(path)?;
            let corners: Vec<crate::mesh::vec3::Point> = solids
                .iter()
                .flat_map(|s| s.triangles.iter().flatten().copied())
                .collect();
            let w = crate::mesh::weld::weld(&corners, 0.0);
            // what Merge's tolerance (Geometry.Tolerance = 1e-8 of the diagonal) would weld on top
            let tol = 1e-8 * crate::mesh::weld::bbox_diagonal(corners.iter());
            let near = w.nodes.len() - crate::mesh::weld::weld(&w.nodes, tol).nodes.len();
            let triangles = w
                .corner_to_node
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect();
            let triangle_entity = solids
                .iter()
                .enumerate()
                .flat_map(|(i, s)| std::iter::repeat_n(i as i32 + 1, s.triangles.len()))
                .collect();
            Ok(msh_read::ReadMesh {
                nodes: w.nodes,
                lines: Vec::new(),
                triangles,
                tetrahedra: Vec::new(),
                quadrangles: Vec::new(),
                prisms: Vec::new(),
                triangle_entity,
                other_entity: Default::default(),
                physicals: Vec::new(),
                near_duplicate_nodes: Some(near),
            })
        }
        "msh" => msh_read::read_msh(path),
        "vtk" => Ok(from_vtk(&vtk_read::read_vtk(path)?)),
        _ => Err(Error::input(path, None, "unknown mesh format")
            .with_hint("harmesh reads .stl, .msh and legacy .vtk files")),
    }
}

/// The elements of a VTK file as a read mesh: entities from its `entity`
/// (or `gmsh:geometrical`) cell data, groups from `physical` (or
/// `gmsh:physical`), 1 and none without them.
fn from_vtk(v: &vtk_read::VtkData) -> msh_read::ReadMesh {
    use vtk_read::cell;
    let data = |names: [&str; 2]| {
        names
            .iter()
            .find_map(|n| v.cell_data.get(*n))
            .filter(|(k, d)| *k == 1 && d.len() == v.cells.len())
            .map(|(_, d)| d.clone())
    };
    let entity = data(["entity", "gmsh:geometrical"]);
    let physical = data(["physical", "gmsh:physical"]);
    let mut m = msh_read::ReadMesh {
        nodes: v.points.clone(),
        lines: Vec::new(),
        triangles: Vec::new(),
        tetrahedra: Vec::new(),
        quadrangles: Vec::new(),
        prisms: Vec::new(),
        triangle_entity: Vec::new(),
        other_entity: Default::default(),
        physicals: Vec::new(),
        near_duplicate_nodes: None,
    };
    let mut triples = Vec::new();
    for (i, (t, c)) in v.cells.iter().enumerate() {
        let e = entity.as_ref().map_or(1, |d| d[i] as i32);
        let dim = match (*t, c.len()) {
            (cell::LINE, 2) => {
                m.lines.push([c[0], c[1]]);
                m.other_entity.lines.push(e);
                1
            }
            (cell::TRIANGLE, 3) | (cell::POLYGON, 3) => {
                m.triangles.push([c[0], c[1], c[2]]);
                m.triangle_entity.push(e);
                2
            }
            (cell::QUAD, 4) => {
                m.quadrangles.push([c[0], c[1], c[2], c[3]]);
                m.other_entity.quadrangles.push(e);
                2
            }
            (cell::TETRA, 4) => {
                m.tetrahedra.push([c[0], c[1], c[2], c[3]]);
                m.other_entity.tetrahedra.push(e);
                3
            }
            // a VTK wedge turns its first triangle the other way from Gmsh's prism
            (cell::WEDGE, 6) => {
                m.prisms.push([c[0], c[2], c[1], c[3], c[5], c[4]]);
                m.other_entity.prisms.push(e);
                3
            }
            _ => continue,
        };
        if let Some(p) = physical.as_ref().map(|d| d[i] as i32).filter(|p| *p != 0) {
            triples.push((dim, p, e));
        }
    }
    m.physicals = msh_read::physical_groups(triples, &v.physical_names());
    m
}
