//! Warnings where the meshes of two surfaces will not meet node to node:
//! surfaces remeshed apart that share input nodes off any shared line, and
//! surfaces from separate files whose boundaries coincide without sharing
//! nodes. Input: the model (and its shared lines); output: `Warning` lines
//! that name the pair, a place and the remedy. Nothing is changed.

use crate::model::{Model, Tag};
use crate::remesh;

/// A compound is remeshed on its own; where it meets a surface outside it
/// (another compound, or a surface kept as it is) along edges that bound
/// both, the shared lines keep the meshes conforming. Where they share
/// input nodes elsewhere (a surface that touches another's inside, a
/// non-manifold corner) the meshes do not meet node to node there: say so,
/// once per pair, with a place; nothing is changed.
pub fn warn_unshared_boundaries(model: &Model, shared: &remesh::multi::shared_lines::SharedLines) {
    use remesh::multi::shared_lines::{owner_of, Owner};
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
pub fn warn_coincident_boundaries(model: &Model) {
    use std::collections::{BTreeMap, HashMap};
    // one file's solids are welded together on Merge: only surfaces from
    // different files can meet without sharing nodes
    let first = model.surfaces.values().next().map(|s| &s.source);
    if model.surfaces.values().all(|s| Some(&s.source) == first) {
        return;
    }
    // (surface, node) for every node on a surface's boundary
    let mut on_boundary: Vec<(Tag, u32)> = Vec::new();
    for s in model.surfaces.values() {
        let topo = crate::mesh::topology::EdgeTopology::build(&s.triangles);
        let mut nodes: Vec<u32> = topo.boundary_edges().flat_map(|e| topo.edges[e]).collect();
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
