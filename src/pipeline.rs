//! From a model to a mesh: curves (dimension 1), surfaces and compounds
//! (dimension 2, via `remesh`), volumes (dimension 3, via `volume`).

use crate::diag::Result;
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::model::{CompoundStyle, Model, Tag};
use crate::{remesh, volume};

/// Mesh the model up to dimension `dim` (1, 2 or 3).
pub fn mesh_model(model: &Model, dim: u8) -> Result<FeMesh> {
    let mut fe = FeMesh {
        nodes: model.nodes.clone(),
        physicals: model.physicals.clone(),
        save_all: model.options.num("Mesh.SaveAll") != 0.0,
        ..FeMesh::default()
    };
    // each compound's boundary edges after the remesh: where its curves now lie
    let mut remeshed_boundary: std::collections::HashMap<Tag, Vec<[u32; 2]>> = Default::default();
    if dim >= 2 {
        let bounding_curves = |members: &[Tag]| -> Vec<Tag> {
            model
                .curves
                .values()
                .filter(|c| c.surfaces.iter().any(|s| members.contains(s)))
                .map(|c| c.tag)
                .collect()
        };
        let push_surface = |fe: &mut FeMesh, tag: Tag, members: &[Tag], tris: Vec<[u32; 3]>| {
            fe.entities.push(EntityInfo {
                dim: 2,
                tag,
                boundary: bounding_curves(members),
            });
            fe.blocks.push(ElementBlock {
                dim: 2,
                tag,
                etype: ElementType::Triangle3,
                conn: tris.into_iter().flatten().collect(),
            });
        };
        for s in model.surfaces.values() {
            if model.compound_of(s.tag).is_none() {
                push_surface(&mut fe, s.tag, &[s.tag], s.triangles.clone());
            }
        }
        // lines where compounds meet each other or surfaces kept as they
        // are: discretised once, so that the meshes meet node to node
        let shared = if model.compounds.is_empty() {
            remesh::shared_lines::SharedLines::default()
        } else {
            let size = remesh::size::for_model(model)?;
            remesh::shared_lines::SharedLines::build(model, size.as_ref(), &mut fe.nodes)
        };
        warn_unshared_boundaries(model, &shared);
        warn_coincident_boundaries(model);
        for c in model.compounds.values() {
            let (parts, report) = remesh::remesh_compound(model, c, &mut fe.nodes, &shared)?;
            fe.remesh_reports.push(report);
            remeshed_boundary.insert(
                c.tag,
                boundary_edges(parts.iter().flat_map(|(_, t)| t.iter())),
            );
            for (tag, tris) in parts {
                let members = match c.style {
                    CompoundStyle::NewEntity => c.members.clone(),
                    CompoundStyle::InPlace => vec![tag],
                };
                push_surface(&mut fe, tag, &members, tris);
            }
        }
    }
    if dim >= 1 {
        push_curves(model, &mut fe, &remeshed_boundary);
    }
    if dim >= 3 {
        volume::mesh_volumes(model, &mut fe)?;
    }
    let scale = model.options.num("Mesh.ScalingFactor");
    if scale != 1.0 {
        for p in fe.nodes.iter_mut() {
            *p = p.map(|x| x * scale);
        }
    }
    Ok(fe)
}

/// A compound is remeshed on its own; where it meets a surface outside it
/// (another compound, or a surface kept as it is) along edges that bound
/// both, the shared lines keep the meshes conforming. Where they share
/// input nodes elsewhere (a surface that touches another's inside, a
/// non-manifold corner) the meshes do not meet node to node there: say so,
/// once per pair, with a place; nothing is changed.
fn warn_unshared_boundaries(model: &Model, shared: &remesh::shared_lines::SharedLines) {
    use remesh::shared_lines::{owner_of, Owner};
    use std::collections::HashMap;
    // one compound over every surface (the usual script): nothing to check
    let owners: Vec<Owner> = model.surfaces.keys().map(|&s| owner_of(model, s)).collect();
    if !owners.iter().any(|o| o.0) || owners.iter().all(|o| *o == owners[0]) {
        return;
    }
    let mut first: HashMap<u32, Owner> = HashMap::new();
    // (owner, owner, a node they share, how many they share)
    let mut pairs: Vec<(Owner, Owner, u32, usize)> = Vec::new();
    // the compound named first, then by tag
    let rank = |o: Owner| (!o.0, o.1);
    for (s, &me) in model.surfaces.values().zip(&owners) {
        let mut nodes: Vec<u32> = s.triangles.iter().flatten().copied().collect();
        nodes.sort_unstable();
        nodes.dedup();
        for v in nodes {
            if shared.nodes_on_lines.contains(&v) {
                continue; // on a shared line: conforming
            }
            let other = *first.entry(v).or_insert(me);
            if other == me || !(me.0 || other.0) {
                continue; // the same owner, or two surfaces both kept as they are
            }
            let key = if rank(other) < rank(me) {
                (other, me)
            } else {
                (me, other)
            };
            match pairs.iter_mut().find(|p| (p.0, p.1) == key) {
                Some(p) => p.3 += 1,
                None => pairs.push((key.0, key.1, v, 1)),
            }
        }
    }
    let name = |(compound, tag): Owner| {
        if compound {
            format!("Compound Surface {tag}")
        } else {
            format!("Surface {tag}")
        }
    };
    for (a, b, v, n) in pairs {
        let p = model.nodes[v as usize];
        crate::log::warn(&format!(
            "{} and {} share {n} input node(s) (one at ({:.6}, {:.6}, {:.6})) but are remeshed apart: their meshes will not be conforming along that boundary (one Compound Surface over both remeshes them together, where they form a manifold)",
            name(a),
            name(b),
            p[0],
            p[1],
            p[2]
        ));
    }
}

/// Surfaces merged from separate STL files meet along a curve without
/// sharing its nodes unless `Coherence Mesh;` joins them: their meshes are
/// then not conforming there and a volume they bound is not closed. Where
/// boundary nodes of two surfaces lie at the same place (within
/// `Geometry.Tolerance` of the model size) but are different nodes, say so
/// once per pair, with a place and the remedy; nothing is changed.
fn warn_coincident_boundaries(model: &Model) {
    use std::collections::{BTreeMap, HashMap};
    if model.surfaces.len() < 2 {
        return;
    }
    // (surface, node) for every node on a surface's boundary
    let mut on_boundary: Vec<(Tag, u32)> = Vec::new();
    for s in model.surfaces.values() {
        let mut count: HashMap<[u32; 2], u32> = HashMap::new();
        for t in &s.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry([a.min(b), a.max(b)]).or_default() += 1;
            }
        }
        let mut nodes: Vec<u32> = count
            .into_iter()
            .filter(|&(_, n)| n == 1)
            .flat_map(|(e, _)| e)
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        on_boundary.extend(nodes.into_iter().map(|v| (s.tag, v)));
    }
    if on_boundary.is_empty() {
        return;
    }
    let points: Vec<crate::model::Point> = on_boundary
        .iter()
        .map(|&(_, v)| model.nodes[v as usize])
        .collect();
    let diag = crate::mesh::weld::bbox_diagonal(model.nodes.iter());
    let tol = model.options.num("Geometry.Tolerance") * diag;
    let welded = crate::mesh::weld::weld(&points, tol);
    // per place: the (surface, node) pairs there
    let mut at: HashMap<u32, Vec<(Tag, u32)>> = HashMap::new();
    for (i, &w) in welded.corner_to_node.iter().enumerate() {
        at.entry(w).or_default().push(on_boundary[i]);
    }
    // (surface, surface) → (how many places, one of them)
    let mut pairs: BTreeMap<(Tag, Tag), (usize, u32)> = BTreeMap::new();
    for group in at.values() {
        for (i, &(s, v)) in group.iter().enumerate() {
            for &(t, w) in &group[i + 1..] {
                if s != t && v != w {
                    let e = pairs.entry((s.min(t), s.max(t))).or_insert((0, v));
                    e.0 += 1;
                }
            }
        }
    }
    for ((a, b), (n, v)) in pairs {
        let p = model.nodes[v as usize];
        crate::log::warn(&format!(
            "Surfaces {a} and {b} have {n} boundary node(s) at the same place as each other's (one at ({:.6}, {:.6}, {:.6})) but not the same nodes: their meshes will not be conforming there, and a volume they bound would not be closed; `Coherence Mesh;` after the Merges joins them",
            p[0], p[1], p[2]
        ));
    }
}

/// Edges used by one triangle of `tris`.
fn boundary_edges<'a>(tris: impl Iterator<Item = &'a [u32; 3]>) -> Vec<[u32; 2]> {
    let mut count: std::collections::HashMap<[u32; 2], (u32, [u32; 2])> = Default::default();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            count.entry([a.min(b), a.max(b)]).or_insert((0, [a, b])).0 += 1;
        }
    }
    let mut out: Vec<[u32; 2]> = count
        .into_values()
        .filter(|(n, _)| *n == 1)
        .map(|(_, e)| e)
        .collect();
    out.sort_unstable();
    out
}

/// The line elements of every curve, before the surfaces' blocks: a curve
/// that bounds a remeshed compound runs along the compound's new boundary
/// edges (`remesh::curves`), any other along its input nodes. A `Compound
/// Line` is the union of its curves' elements.
fn push_curves(
    model: &Model,
    fe: &mut FeMesh,
    remeshed_boundary: &std::collections::HashMap<Tag, Vec<[u32; 2]>>,
) {
    let diag = crate::mesh::weld::bbox_diagonal(model.nodes.iter());
    let mut entities = Vec::new();
    let mut blocks = Vec::new();
    let mut conns: std::collections::HashMap<Tag, Vec<u32>> = Default::default();
    for c in model.curves.values() {
        let remeshed: Vec<&Vec<[u32; 2]>> = c
            .surfaces
            .iter()
            .filter_map(|&s| model.compound_of(s))
            .filter_map(|k| remeshed_boundary.get(&k.tag))
            .collect();
        let conn: Vec<u32> = if remeshed.is_empty() {
            let n = c.nodes.len();
            let segs = if c.closed { n } else { n.saturating_sub(1) };
            (0..segs)
                .flat_map(|i| [c.nodes[i], c.nodes[(i + 1) % n]])
                .collect()
        } else {
            let poly: Vec<crate::model::Point> =
                c.nodes.iter().map(|&v| model.nodes[v as usize]).collect();
            let mut edges: Vec<[u32; 2]> = remeshed.into_iter().flatten().copied().collect();
            edges.sort_unstable_by_key(|e| [e[0].min(e[1]), e[0].max(e[1])]);
            edges.dedup_by_key(|e| [e[0].min(e[1]), e[0].max(e[1])]);
            remesh::curves::curve_on_mesh(&poly, c.closed, &fe.nodes, &edges, 1e-9 * diag)
                .into_iter()
                .flatten()
                .collect()
        };
        conns.insert(c.tag, conn.clone());
        entities.push(EntityInfo {
            dim: 1,
            tag: c.tag,
            boundary: Vec::new(),
        });
        blocks.push(ElementBlock {
            dim: 1,
            tag: c.tag,
            etype: ElementType::Line2,
            conn,
        });
    }
    for (&tag, members) in &model.compound_curves {
        let conn: Vec<u32> = members
            .iter()
            .filter_map(|m| conns.get(m))
            .flatten()
            .copied()
            .collect();
        entities.push(EntityInfo {
            dim: 1,
            tag,
            boundary: Vec::new(),
        });
        blocks.push(ElementBlock {
            dim: 1,
            tag,
            etype: ElementType::Line2,
            conn,
        });
    }
    fe.entities.splice(0..0, entities);
    fe.blocks.splice(0..0, blocks);
}
