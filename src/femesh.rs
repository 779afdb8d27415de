//! The finite-element mesh that the pipeline produces and the writers save:
//! nodes, element blocks per elementary entity, entity boundaries and physical groups.

use crate::model::{PhysicalGroup, Point, Tag};

/// The kinds of element a mesh holds, all linear (first order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementType {
    /// A line segment, 2 nodes.
    Line2,
    /// A triangle, 3 nodes, counter-clockwise seen from outside a closed surface.
    Triangle3,
    /// A quadrangle, 4 nodes.
    Quadrangle4,
    /// A tetrahedron, 4 nodes, positively oriented.
    Tetrahedron4,
    /// A prism (wedge): triangle 0-1-2 and, above it, 3-4-5 with i+3 over i;
    /// 0-1-2 turns counter-clockwise seen from 3-4-5 (Gmsh's order).
    Prism6,
}

impl ElementType {
    /// Nodes per element.
    pub fn nodes(self) -> usize {
        match self {
            ElementType::Line2 => 2,
            ElementType::Triangle3 => 3,
            ElementType::Quadrangle4 => 4,
            ElementType::Tetrahedron4 => 4,
            ElementType::Prism6 => 6,
        }
    }
    /// Topological dimension: 1 for lines, 2 for faces, 3 for volumes.
    pub fn dim(self) -> u8 {
        match self {
            ElementType::Line2 => 1,
            ElementType::Triangle3 | ElementType::Quadrangle4 => 2,
            ElementType::Tetrahedron4 | ElementType::Prism6 => 3,
        }
    }
    /// Gmsh's element type number in MSH files.
    pub fn msh_code(self) -> u32 {
        match self {
            ElementType::Line2 => 1,
            ElementType::Triangle3 => 2,
            ElementType::Quadrangle4 => 3,
            ElementType::Tetrahedron4 => 4,
            ElementType::Prism6 => 6,
        }
    }
    /// The VTK cell type number.
    pub fn vtk_code(self) -> u8 {
        match self {
            ElementType::Line2 => 3,
            ElementType::Triangle3 => 5,
            ElementType::Quadrangle4 => 9,
            ElementType::Tetrahedron4 => 10,
            ElementType::Prism6 => 13,
        }
    }
}

/// The elements of one elementary entity.
#[derive(Debug, Clone)]
pub struct ElementBlock {
    /// Dimension of the entity (0 to 3).
    pub dim: u8,
    /// Tag of the entity.
    pub tag: Tag,
    /// The one element type of the block.
    pub etype: ElementType,
    /// Node indices (0-based into `FeMesh::nodes`), `etype.nodes()` per element.
    pub conn: Vec<u32>,
}

impl ElementBlock {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.conn.len() / self.etype.nodes()
    }
    /// Whether the block has no element.
    pub fn is_empty(&self) -> bool {
        self.conn.is_empty()
    }
    /// The node indices of each element in turn.
    pub fn elements(&self) -> impl Iterator<Item = &[u32]> {
        self.conn.chunks_exact(self.etype.nodes())
    }
}

/// An elementary entity with the (signed) tags of the entities that bound it.
#[derive(Debug, Clone)]
pub struct EntityInfo {
    /// Dimension of the entity.
    pub dim: u8,
    /// Tag of the entity.
    pub tag: Tag,
    /// Tags of the entities of dimension `dim - 1` that bound it, negative
    /// where the orientation is reversed.
    pub boundary: Vec<Tag>,
}

/// A finite-element mesh: what `Mesh 2;` or `Mesh 3;` produces and the
/// writers save.
#[derive(Debug, Clone, Default)]
pub struct FeMesh {
    /// Every node; elements index into it (0-based).
    pub nodes: Vec<Point>,
    /// The elementary entities, with their boundaries.
    pub entities: Vec<EntityInfo>,
    /// The elements, one block per entity and element type.
    pub blocks: Vec<ElementBlock>,
    /// The physical groups, as the script defined them.
    pub physicals: Vec<PhysicalGroup>,
    /// Write every element, not only those in physical groups (`Mesh.SaveAll`).
    pub save_all: bool,
}

impl FeMesh {
    /// A mesh file's elements as they are (a conversion): one block per
    /// element type and entity, in the file's order of entities, with its
    /// physical groups and names.
    pub fn from_read(m: &crate::io::msh_read::ReadMesh) -> FeMesh {
        let mut fe = FeMesh {
            nodes: m.nodes.clone(),
            physicals: m.physicals.clone(),
            ..FeMesh::default()
        };
        let mut add = |etype: ElementType, rows: &mut dyn Iterator<Item = (&[u32], i32)>| {
            let mut by_entity: indexmap::IndexMap<Tag, Vec<u32>> = Default::default();
            for (nodes, e) in rows {
                by_entity.entry(e).or_default().extend_from_slice(nodes);
            }
            for (tag, conn) in by_entity {
                let dim = etype.dim();
                if !fe.entities.iter().any(|x| x.dim == dim && x.tag == tag) {
                    fe.entities.push(EntityInfo {
                        dim,
                        tag,
                        boundary: Vec::new(),
                    });
                }
                fe.blocks.push(ElementBlock {
                    dim,
                    tag,
                    etype,
                    conn,
                });
            }
        };
        let o = &m.other_entity;
        let entity = |list: &[i32], i: usize| list.get(i).copied().unwrap_or(1);
        add(
            ElementType::Line2,
            &mut m
                .lines
                .iter()
                .enumerate()
                .map(|(i, l)| (&l[..], entity(&o.lines, i))),
        );
        add(
            ElementType::Triangle3,
            &mut m
                .triangles
                .iter()
                .enumerate()
                .map(|(i, t)| (&t[..], entity(&m.triangle_entity, i))),
        );
        add(
            ElementType::Quadrangle4,
            &mut m
                .quadrangles
                .iter()
                .enumerate()
                .map(|(i, q)| (&q[..], entity(&o.quadrangles, i))),
        );
        add(
            ElementType::Tetrahedron4,
            &mut m
                .tetrahedra
                .iter()
                .enumerate()
                .map(|(i, t)| (&t[..], entity(&o.tetrahedra, i))),
        );
        add(
            ElementType::Prism6,
            &mut m
                .prisms
                .iter()
                .enumerate()
                .map(|(i, p)| (&p[..], entity(&o.prisms, i))),
        );
        fe
    }

    /// The blocks that a file should contain: all of them when there are no physical
    /// groups or `save_all` is set, otherwise only those of entities in a group (Gmsh's rule).
    pub fn saved_blocks(&self) -> Vec<&ElementBlock> {
        self.blocks
            .iter()
            .filter(|b| {
                self.save_all
                    || self.physicals.is_empty()
                    || !self.physical_tags(b.dim, b.tag).is_empty()
            })
            .collect()
    }

    /// Physical tags of an elementary entity.
    pub fn physical_tags(&self, dim: u8, tag: Tag) -> Vec<Tag> {
        self.physicals
            .iter()
            .filter(|p| p.dim == dim && p.entities.iter().any(|e| e.abs() == tag))
            .map(|p| p.tag)
            .collect()
    }

    /// Nodes that some saved element uses (what a file holds; the merged
    /// input's nodes stay in `nodes` after remeshing but are not written).
    pub fn used_node_count(&self) -> usize {
        let mut used = vec![false; self.nodes.len()];
        for b in self.saved_blocks() {
            for &v in &b.conn {
                used[v as usize] = true;
            }
        }
        used.iter().filter(|&&u| u).count()
    }

    /// Number of elements of one type over all blocks.
    pub fn count(&self, etype: ElementType) -> usize {
        self.blocks
            .iter()
            .filter(|b| b.etype == etype)
            .map(|b| b.len())
            .sum()
    }

    /// All triangles of all blocks (for quality statistics and STL output).
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.blocks
            .iter()
            .filter(|b| b.etype == ElementType::Triangle3)
            .flat_map(|b| b.elements().map(|e| [e[0], e[1], e[2]]))
    }

    /// All tetrahedra of all blocks.
    pub fn tetrahedra(&self) -> impl Iterator<Item = [u32; 4]> + '_ {
        self.blocks
            .iter()
            .filter(|b| b.etype == ElementType::Tetrahedron4)
            .flat_map(|b| b.elements().map(|e| [e[0], e[1], e[2], e[3]]))
    }
}
