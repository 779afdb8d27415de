//! Gmsh MSH 4.1 and 2.2 ASCII writers.
//!
//! Gmsh's rules: when physical groups exist only the elements of entities in a
//! group are saved (unless `Mesh.SaveAll`); nodes are numbered 1..n and each
//! node is written once, in the block of the lowest-dimensional saved entity
//! that uses it.

use std::io::{self, Write};

use crate::femesh::{ElementBlock, FeMesh};
use crate::model::Tag;

/// Nodes used by the saved blocks, grouped by owning entity.
struct NodeLayout {
    /// (dim, tag, node indices into mesh.nodes) in output order
    groups: Vec<(u8, Tag, Vec<u32>)>,
    /// 1-based output number of each mesh node (0 = not written)
    number: Vec<usize>,
    total: usize,
}

fn layout(mesh: &FeMesh, blocks: &[&ElementBlock]) -> NodeLayout {
    let mut order: Vec<&ElementBlock> = blocks.to_vec();
    order.sort_by_key(|b| b.dim); // stable: script order within a dimension
    let mut number = vec![0usize; mesh.nodes.len()];
    let mut groups: Vec<(u8, Tag, Vec<u32>)> = Vec::new();
    let mut next = 1usize;
    for b in order {
        let gi = match groups.iter().position(|g| g.0 == b.dim && g.1 == b.tag) {
            Some(i) => i,
            None => {
                groups.push((b.dim, b.tag, Vec::new()));
                groups.len() - 1
            }
        };
        for &n in &b.conn {
            if number[n as usize] == 0 {
                number[n as usize] = next;
                next += 1;
                groups[gi].2.push(n);
            }
        }
    }
    groups.retain(|g| !g.2.is_empty());
    NodeLayout {
        groups,
        number,
        total: next - 1,
    }
}

fn write_physical_names(w: &mut dyn Write, mesh: &FeMesh) -> io::Result<()> {
    let named: Vec<_> = mesh.physicals.iter().filter(|p| p.name.is_some()).collect();
    if named.is_empty() {
        return Ok(());
    }
    writeln!(w, "$PhysicalNames\n{}", named.len())?;
    for p in named {
        writeln!(
            w,
            "{} {} \"{}\"",
            p.dim,
            p.tag,
            p.name.as_deref().unwrap_or("")
        )?;
    }
    writeln!(w, "$EndPhysicalNames")
}

fn fmt_f(x: f64) -> String {
    // shortest representation that round-trips
    format!("{x:?}")
}

pub fn write_msh41(w: &mut dyn Write, mesh: &FeMesh) -> io::Result<()> {
    let blocks = mesh.saved_blocks();
    let nodes = layout(mesh, &blocks);
    writeln!(w, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    write_physical_names(w, mesh)?;

    // entities: every entity that has a saved block, plus the entities they reference
    let saved: Vec<(u8, Tag)> = {
        let mut v: Vec<(u8, Tag)> = Vec::new();
        for b in &blocks {
            if !v.contains(&(b.dim, b.tag)) {
                v.push((b.dim, b.tag));
            }
        }
        v
    };
    let bbox_of = |dim: u8, tag: Tag| {
        let (lo, hi) = crate::mesh::vec3::bounds(
            blocks
                .iter()
                .filter(|b| b.dim == dim && b.tag == tag)
                .flat_map(|b| b.conn.iter().map(|&n| mesh.nodes[n as usize])),
        );
        if lo[0] > hi[0] {
            ([0.0; 3], [0.0; 3])
        } else {
            (lo, hi)
        }
    };
    let count_dim = |d: u8| saved.iter().filter(|e| e.0 == d).count();
    writeln!(w, "$Entities")?;
    writeln!(
        w,
        "{} {} {} {}",
        count_dim(0),
        count_dim(1),
        count_dim(2),
        count_dim(3)
    )?;
    for dim in 0..=3u8 {
        for &(d, tag) in saved.iter().filter(|e| e.0 == dim) {
            let (lo, hi) = bbox_of(d, tag);
            let phys = mesh.physical_tags(d, tag);
            let mut line = format!("{tag} ");
            if dim == 0 {
                line += &format!("{} {} {}", fmt_f(lo[0]), fmt_f(lo[1]), fmt_f(lo[2]));
            } else {
                line += &format!(
                    "{} {} {} {} {} {}",
                    fmt_f(lo[0]),
                    fmt_f(lo[1]),
                    fmt_f(lo[2]),
                    fmt_f(hi[0]),
                    fmt_f(hi[1]),
                    fmt_f(hi[2])
                );
            }
            line += &format!(" {}", phys.len());
            for p in &phys {
                line += &format!(" {p}");
            }
            if dim > 0 {
                // only reference bounding entities that are themselves written
                let boundary: Vec<Tag> = mesh
                    .entities
                    .iter()
                    .find(|e| e.dim == dim && e.tag == tag)
                    .map(|e| {
                        e.boundary
                            .iter()
                            .copied()
                            .filter(|b| saved.contains(&(dim - 1, b.abs())))
                            .collect()
                    })
                    .unwrap_or_default();
                line += &format!(" {}", boundary.len());
                for b in &boundary {
                    line += &format!(" {b}");
                }
            }
            writeln!(w, "{line}")?;
        }
    }
    writeln!(w, "$EndEntities")?;

    writeln!(w, "$Nodes")?;
    writeln!(
        w,
        "{} {} {} {}",
        nodes.groups.len(),
        nodes.total,
        usize::from(nodes.total > 0),
        nodes.total
    )?;
    for (dim, tag, list) in &nodes.groups {
        writeln!(w, "{dim} {tag} 0 {}", list.len())?;
        for &n in list {
            writeln!(w, "{}", nodes.number[n as usize])?;
        }
        for &n in list {
            let p = mesh.nodes[n as usize];
            writeln!(w, "{} {} {}", fmt_f(p[0]), fmt_f(p[1]), fmt_f(p[2]))?;
        }
    }
    writeln!(w, "$EndNodes")?;

    let total: usize = blocks.iter().map(|b| b.len()).sum();
    writeln!(w, "$Elements")?;
    writeln!(
        w,
        "{} {} {} {}",
        blocks.len(),
        total,
        usize::from(total > 0),
        total
    )?;
    let mut id = 1usize;
    for b in &blocks {
        writeln!(w, "{} {} {} {}", b.dim, b.tag, b.etype.msh_code(), b.len())?;
        for e in b.elements() {
            write!(w, "{id}")?;
            for &n in e {
                write!(w, " {}", nodes.number[n as usize])?;
            }
            writeln!(w)?;
            id += 1;
        }
    }
    writeln!(w, "$EndElements")
}

pub fn write_msh22(w: &mut dyn Write, mesh: &FeMesh) -> io::Result<()> {
    let blocks = mesh.saved_blocks();
    let nodes = layout(mesh, &blocks);
    writeln!(w, "$MeshFormat\n2.2 0 8\n$EndMeshFormat")?;
    write_physical_names(w, mesh)?;
    writeln!(w, "$Nodes\n{}", nodes.total)?;
    for (_, _, list) in &nodes.groups {
        for &n in list {
            let p = mesh.nodes[n as usize];
            writeln!(
                w,
                "{} {} {} {}",
                nodes.number[n as usize],
                fmt_f(p[0]),
                fmt_f(p[1]),
                fmt_f(p[2])
            )?;
        }
    }
    writeln!(w, "$EndNodes")?;
    // an element in several physical groups is written once per group (Gmsh 2 does the same)
    let mut lines = Vec::new();
    for b in &blocks {
        let phys = mesh.physical_tags(b.dim, b.tag);
        let phys = if phys.is_empty() { vec![0] } else { phys };
        for p in phys {
            for e in b.elements() {
                let mut s = format!("{} 2 {} {}", b.etype.msh_code(), p, b.tag);
                for &n in e {
                    s += &format!(" {}", nodes.number[n as usize]);
                }
                lines.push(s);
            }
        }
    }
    writeln!(w, "$Elements\n{}", lines.len())?;
    for (i, l) in lines.iter().enumerate() {
        writeln!(w, "{} {l}", i + 1)?;
    }
    writeln!(w, "$EndElements")
}
