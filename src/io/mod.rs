//! Input and output of mesh files. Every output goes to a temporary file in the
//! destination directory and is renamed into place, so a failure never leaves a
//! half-written file; inputs are only ever opened for reading.

pub mod msh;
pub mod msh_read;
pub mod paths;
pub mod stl;
pub mod vtk;
pub mod vtk_read;

use std::path::Path;

pub use paths::{check_output, check_outputs, same_file, write_atomic};

use crate::diag::{Error, Result};
use crate::femesh::FeMesh;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Msh41,
    Msh22,
    Stl,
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

/// Read a mesh file for statistics: STL (corners merged only where their
/// coordinates are equal, as a plain STL reader does, so the numbers are those
/// of the file itself) or ASCII MSH.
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
                near_duplicate_nodes: Some(near),
            })
        }
        "msh" => msh_read::read_msh(path),
        _ => Err(Error::input(path, None, "unknown mesh format")
            .with_hint("harmesh reads .stl and .msh files")),
    }
}
