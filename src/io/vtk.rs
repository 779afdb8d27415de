//! Legacy ASCII VTK writer (unstructured grid) with the elementary entity tag
//! and the physical tag of each cell as cell data, and the physical names as
//! a field-data table (an array per group, named after it, holding its tag
//! and dimension, as meshio writes `field_data`).

use std::io::{self, Write};

use crate::femesh::{ElementType, FeMesh};

pub fn write_vtk(w: &mut dyn Write, mesh: &FeMesh) -> io::Result<()> {
    let blocks = mesh.saved_blocks();
    let mut number = vec![u32::MAX; mesh.nodes.len()];
    let mut used = Vec::new();
    for b in &blocks {
        for &n in &b.conn {
            if number[n as usize] == u32::MAX {
                number[n as usize] = used.len() as u32;
                used.push(n);
            }
        }
    }
    writeln!(
        w,
        "# vtk DataFile Version 3.0\nwritten by harmesh\nASCII\nDATASET UNSTRUCTURED_GRID"
    )?;
    // the physical names, as a name table: one (tag, dim) array per group
    let named: Vec<_> = mesh
        .physicals
        .iter()
        .filter(|g| g.name.as_deref().is_some_and(|n| !n.is_empty()))
        .collect();
    if !named.is_empty() {
        writeln!(w, "FIELD FieldData {}", named.len())?;
        for g in named {
            let name = g.name.as_deref().unwrap_or_default().replace(' ', "%20");
            writeln!(w, "{name} 2 1 int\n{} {}", g.tag, g.dim)?;
        }
    }
    writeln!(w, "POINTS {} double", used.len())?;
    for &n in &used {
        let p = mesh.nodes[n as usize];
        writeln!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    let ncells: usize = blocks.iter().map(|b| b.len()).sum();
    let size: usize = blocks.iter().map(|b| b.len() * (b.etype.nodes() + 1)).sum();
    writeln!(w, "CELLS {ncells} {size}")?;
    for b in &blocks {
        for e in b.elements() {
            write!(w, "{}", e.len())?;
            // a VTK wedge turns its first triangle the other way from Gmsh's prism
            let order: &[usize] = match b.etype {
                ElementType::Prism6 => &[0, 2, 1, 3, 5, 4],
                _ => &[0, 1, 2, 3, 4, 5][..e.len()],
            };
            for &k in order {
                write!(w, " {}", number[e[k] as usize])?;
            }
            writeln!(w)?;
        }
    }
    writeln!(w, "CELL_TYPES {ncells}")?;
    for b in &blocks {
        let code = b.etype.vtk_code();
        for _ in 0..b.len() {
            writeln!(w, "{code}")?;
        }
    }
    writeln!(
        w,
        "CELL_DATA {ncells}\nSCALARS entity int 1\nLOOKUP_TABLE default"
    )?;
    for b in &blocks {
        for _ in 0..b.len() {
            writeln!(w, "{}", b.tag)?;
        }
    }
    writeln!(w, "SCALARS physical int 1\nLOOKUP_TABLE default")?;
    for b in &blocks {
        let p = mesh
            .physical_tags(b.dim, b.tag)
            .first()
            .copied()
            .unwrap_or(0);
        for _ in 0..b.len() {
            writeln!(w, "{p}")?;
        }
    }
    Ok(())
}
