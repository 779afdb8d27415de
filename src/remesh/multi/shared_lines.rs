//! Lines shared by surfaces remeshed apart. Where two compounds, or a
//! compound and a surface kept as it is, meet along input edges that bound
//! both, those edges are discretised once, here, and both sides take these
//! points as their boundary (`BoundaryPoints`), so the meshes meet node to
//! node: a multi-region model (`Compound Surface{1}; Compound Surface{2};`
//! over two solids with a common wall) stays conforming.
//!
//! Input: the model's surfaces, compounds and size field. Output: for every
//! such line, points on it (input nodes at its ends; nodes appended to the
//! pool in between: every input node where one side is kept as it is), and
//! for each compound the part that lies on its boundary, in its local node
//! numbering. A remeshed compound's points at the same coordinates are then
//! these nodes (`SharedLines::node_at`).

use std::collections::{BTreeMap, HashMap, HashSet};

use crate::diag::Result;
use crate::mesh::topology::EdgeTopology;
use crate::model::{Model, Point, Tag};
use crate::remesh::initial::lines::{discretise_at_least, polylines, Discretisation, ModelEdge};
use crate::remesh::size::SizeField;

/// Who remeshes a surface: its compound (true, compound tag), or nobody: it
/// is kept as it is (false, surface tag).
pub type Owner = (bool, Tag);

/// The owner of surface `s`.
pub fn owner_of(model: &Model, s: Tag) -> Owner {
    match model.compound_of(s) {
        Some(c) => (true, c.tag),
        None => (false, s),
    }
}

/// The lines shared between owners, discretised once (global node ids).
#[derive(Debug, Default)]
pub struct SharedLines {
    /// Input nodes that are points of a shared line.
    at_node: HashSet<u32>,
    /// Ends of the shared lines (where they meet, or stop being shared):
    /// every side must end a boundary piece there.
    ends: HashSet<u32>,
    /// Every input edge ([lo, hi]) of a shared line, with the points strictly
    /// inside it: (fraction from lo, node id), in order.
    on_edge: HashMap<[u32; 2], Vec<(f64, u32)>>,
    /// Every point of a shared line by its exact coordinates.
    by_position: HashMap<[u64; 3], u32>,
    /// Every input node on a shared line.
    pub nodes_on_lines: HashSet<u32>,
    pub lines: usize,
}

fn key(p: Point) -> [u64; 3] {
    p.map(f64::to_bits)
}

/// One chain of shared edges between ends (or a closed one).
struct Chain {
    vertices: Vec<u32>,
    closed: bool,
    /// Some side keeps its triangles: the line is every input node.
    exact: bool,
}

/// The size field on a line bounding some surfaces (compounds and members).
pub type SizeOnLine<'a> = dyn Fn(&[Tag]) -> Result<Box<dyn SizeField>> + 'a;

impl SharedLines {
    /// Find and discretise the lines where owners meet; the points between
    /// input nodes are appended to `nodes` (the pool the meshes index).
    /// `size_on(surfaces)` is the size field on a line bounding those
    /// surfaces (compounds and their members).
    pub fn build(
        model: &Model,
        size_on: &SizeOnLine,
        nodes: &mut Vec<Point>,
    ) -> Result<SharedLines> {
        let mut out = SharedLines::default();
        // one owner (the usual script: one compound over everything), or no
        // compound: nothing is shared, and nothing is counted
        let owners: std::collections::BTreeSet<Owner> =
            model.surfaces.keys().map(|&s| owner_of(model, s)).collect();
        if owners.len() < 2 || !owners.iter().any(|o| o.0) {
            return Ok(out);
        }
        // per owner: how many of its triangles hold each edge
        let mut per_owner: BTreeMap<Owner, HashMap<[u32; 2], u32>> = BTreeMap::new();
        for s in model.surfaces.values() {
            let count = per_owner.entry(owner_of(model, s.tag)).or_default();
            for t in &s.triangles {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    *count.entry([a.min(b), a.max(b)]).or_default() += 1;
                }
            }
        }
        // edges that bound two or more owners (and are inside none), with
        // the owners they bound
        let mut bounding: HashMap<[u32; 2], Vec<Owner>> = HashMap::new();
        let mut inside: HashSet<[u32; 2]> = HashSet::new();
        for (&o, count) in &per_owner {
            for (&e, &n) in count {
                if n == 1 {
                    bounding.entry(e).or_default().push(o);
                } else {
                    inside.insert(e);
                }
            }
        }
        let shared: BTreeMap<[u32; 2], Vec<Owner>> = bounding
            .into_iter()
            .filter(|(e, os)| os.len() >= 2 && os.iter().any(|o| o.0) && !inside.contains(e))
            .collect();
        if shared.is_empty() {
            return Ok(out);
        }
        let chains = chains(&shared, &mut out.ends);
        let mut same_ends: HashMap<(u32, u32), usize> = HashMap::new();
        let ends_of = |c: &Chain| {
            let (a, b) = (c.vertices[0], *c.vertices.last().expect("chain"));
            (a.min(b), a.max(b))
        };
        for c in chains.iter().filter(|c| !c.closed) {
            *same_ends.entry(ends_of(c)).or_default() += 1;
        }
        let mut sizes: HashMap<Vec<Owner>, Box<dyn SizeField>> = HashMap::new();
        for chain in &chains {
            out.lines += 1;
            let n = chain.vertices.len();
            let segments = if chain.closed { n } else { n - 1 };
            for i in 0..segments {
                let (a, b) = (chain.vertices[i], chain.vertices[(i + 1) % n]);
                out.on_edge.entry([a.min(b), a.max(b)]).or_default();
            }
            out.nodes_on_lines.extend(chain.vertices.iter().copied());
            if !chain.closed {
                out.at_node.insert(chain.vertices[0]);
                out.at_node.insert(chain.vertices[n - 1]);
            }
            if chain.exact {
                out.at_node.extend(chain.vertices.iter().copied());
                continue;
            }
            let edge = ModelEdge {
                charts: (0, None),
                vertices: chain.vertices.clone(),
                closed: chain.closed,
            };
            let (lo, hi) = ends_of(chain);
            let min = if chain.closed || lo == hi {
                3
            } else if same_ends[&(lo, hi)] > 1 {
                2
            } else {
                1
            };
            let (a, b) = (chain.vertices[0], chain.vertices[1]);
            let owners = shared[&[a.min(b), a.max(b)]].clone();
            if !sizes.contains_key(&owners) {
                let surfaces: Vec<Tag> = owners
                    .iter()
                    .flat_map(|&(compound, t)| {
                        let members = match compound {
                            true => model.compounds[&t].members.clone(),
                            false => Vec::new(),
                        };
                        std::iter::once(t).chain(members)
                    })
                    .collect();
                sizes.insert(owners.clone(), size_on(&surfaces)?);
            }
            let size = &sizes[&owners];
            let d: Discretisation = discretise_at_least(&edge, nodes, size.as_ref(), min);
            let inner = if chain.closed {
                0..d.points.len()
            } else {
                1..d.points.len() - 1
            };
            for k in inner {
                let (seg, t) = d.location[k];
                let (a, b) = (chain.vertices[seg], chain.vertices[(seg + 1) % n]);
                if t <= 0.0 {
                    out.at_node.insert(a);
                } else if t >= 1.0 {
                    out.at_node.insert(b);
                } else {
                    let id = nodes.len() as u32;
                    nodes.push(d.points[k]);
                    let along = if a < b { t } else { 1.0 - t };
                    out.on_edge
                        .get_mut(&[a.min(b), a.max(b)])
                        .expect("edge of the chain")
                        .push((along, id));
                }
            }
        }
        for list in out.on_edge.values_mut() {
            list.sort_by(|x, y| x.0.total_cmp(&y.0));
        }
        for &v in &out.at_node {
            out.by_position.insert(key(nodes[v as usize]), v);
        }
        for list in out.on_edge.values() {
            for &(_, id) in list {
                out.by_position.insert(key(nodes[id as usize]), id);
            }
        }
        Ok(out)
    }

    pub fn is_empty(&self) -> bool {
        self.on_edge.is_empty()
    }

    /// The shared point at exactly `p`, if there is one.
    pub fn node_at(&self, p: Point) -> Option<u32> {
        self.by_position.get(&key(p)).copied()
    }

    /// The points on the boundary of a surface given by its local copy
    /// (`local_nodes[i]`: the pool node of local node i; `tris` local), or
    /// None when none of its boundary is shared.
    pub fn for_local(
        &self,
        local_nodes: &[u32],
        nodes: &[Point],
        tris: &[[u32; 3]],
    ) -> Option<BoundaryPoints> {
        if self.is_empty() {
            return None;
        }
        let topo = EdgeTopology::build(tris);
        let mut bp = BoundaryPoints::default();
        for e in topo.boundary_edges() {
            let [a, b] = topo.edges[e];
            let (ga, gb) = (local_nodes[a as usize], local_nodes[b as usize]);
            let Some(list) = self.on_edge.get(&[ga.min(gb), ga.max(gb)]) else {
                continue;
            };
            // fractions from the local lo end
            let flip = (a < b) != (ga < gb);
            let mut pts: Vec<(f64, Point)> = list
                .iter()
                .map(|&(t, id)| (if flip { 1.0 - t } else { t }, nodes[id as usize]))
                .collect();
            if flip {
                pts.reverse();
            }
            bp.on_edge.insert([a.min(b), a.max(b)], pts);
            for (v, g) in [(a, ga), (b, gb)] {
                if self.at_node.contains(&g) {
                    bp.at_node.insert(v);
                }
                if self.ends.contains(&g) {
                    bp.ends.insert(v);
                }
            }
        }
        (!bp.on_edge.is_empty()).then_some(bp)
    }
}

/// The shared edges as chains between ends: nodes where other than two
/// shared edges meet, or where the owners of the edges change.
fn chains(shared: &BTreeMap<[u32; 2], Vec<Owner>>, ends: &mut HashSet<u32>) -> Vec<Chain> {
    let edges: Vec<[u32; 2]> = shared.keys().copied().collect();
    let mut at: BTreeMap<u32, Vec<Vec<Owner>>> = BTreeMap::new();
    for (e, owners) in shared {
        let mut o = owners.clone();
        o.sort_unstable();
        at.entry(e[0]).or_default().push(o.clone());
        at.entry(e[1]).or_default().push(o);
    }
    for (&v, os) in &at {
        if os.len() != 2 || os[0] != os[1] {
            ends.insert(v);
        }
    }
    polylines(&edges, &|v| ends.contains(&v))
        .into_iter()
        .map(|(vertices, closed)| {
            let (a, b) = (vertices[0], vertices[1]);
            let exact = shared[&[a.min(b), a.max(b)]].iter().any(|o| !o.0);
            Chain {
                vertices,
                closed,
                exact,
            }
        })
        .collect()
}

/// The shared part of one surface's boundary, in its local node numbering:
/// a remesh takes these points as its boundary there instead of its own.
#[derive(Debug, Default, Clone)]
pub struct BoundaryPoints {
    /// Nodes that are points.
    pub at_node: HashSet<u32>,
    /// Nodes where a shared line ends: a boundary piece must end there.
    pub ends: HashSet<u32>,
    /// Boundary edges ([lo, hi]) on a shared line, with the points strictly
    /// inside them (fraction from lo, position), in order.
    pub on_edge: HashMap<[u32; 2], Vec<(f64, Point)>>,
}

impl BoundaryPoints {
    pub fn is_prescribed(&self, a: u32, b: u32) -> bool {
        self.on_edge.contains_key(&[a.min(b), a.max(b)])
    }

    /// The points of a model edge that lies on shared lines, located on its
    /// polyline as `lines::discretise` locates them; None when one of its
    /// segments is not on a shared line.
    pub fn discretisation(&self, edge: &ModelEdge, nodes: &[Point]) -> Option<Discretisation> {
        let vs = &edge.vertices;
        let n = vs.len();
        let segments = if edge.closed { n } else { n - 1 };
        if (0..segments).any(|i| !self.is_prescribed(vs[i], vs[(i + 1) % n])) {
            return None;
        }
        let mut points = Vec::new();
        let mut location = Vec::new();
        for i in 0..segments {
            let (a, b) = (vs[i], vs[(i + 1) % n]);
            if i == 0 && !edge.closed || self.at_node.contains(&a) {
                points.push(nodes[a as usize]);
                location.push((i, 0.0));
            }
            let inner = &self.on_edge[&[a.min(b), a.max(b)]];
            let oriented: Vec<(f64, Point)> = if a < b {
                inner.clone()
            } else {
                inner.iter().rev().map(|&(t, p)| (1.0 - t, p)).collect()
            };
            for (t, p) in oriented {
                points.push(p);
                location.push((i, t));
            }
        }
        if !edge.closed {
            points.push(nodes[vs[n - 1] as usize]);
            location.push((n - 2, 1.0));
        }
        let segments = if edge.closed {
            points.len()
        } else {
            points.len() - 1
        };
        Some(Discretisation {
            points,
            location,
            segments,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed model edge of four nodes on a unit square whose edges hold
    /// prescribed points: they come back in order, located on their segments.
    #[test]
    fn prescribed_points_follow_the_polyline_either_way() {
        let nodes = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut bp = BoundaryPoints::default();
        bp.at_node.insert(0);
        bp.on_edge.insert([0, 1], vec![(0.5, [0.5, 0.0, 0.0])]);
        bp.on_edge.insert([1, 2], vec![]);
        bp.on_edge.insert(
            [2, 3],
            vec![(0.25, [0.75, 1.0, 0.0]), (0.75, [0.25, 1.0, 0.0])],
        );
        bp.on_edge.insert([0, 3], vec![(0.5, [0.0, 0.5, 0.0])]);
        let forward = ModelEdge {
            charts: (0, None),
            vertices: vec![0, 1, 2, 3],
            closed: true,
        };
        let d = bp.discretisation(&forward, &nodes).unwrap();
        let expected: Vec<Point> = vec![
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
            [0.75, 1.0, 0.0],
            [0.25, 1.0, 0.0],
            [0.0, 0.5, 0.0],
        ];
        assert_eq!(d.points, expected);
        assert_eq!(d.segments, 5);
        assert_eq!(
            d.location,
            vec![(0, 0.0), (0, 0.5), (2, 0.25), (2, 0.75), (3, 0.5)]
        );
        // the other way round: the same points, reversed after the first
        let backward = ModelEdge {
            vertices: vec![0, 3, 2, 1],
            ..forward.clone()
        };
        let d = bp.discretisation(&backward, &nodes).unwrap();
        let mut reversed = expected[1..].to_vec();
        reversed.reverse();
        reversed.insert(0, expected[0]);
        assert_eq!(d.points, reversed);
        assert_eq!(d.location[2], (1, 0.25));
        // an open piece from node 1 to node 3: its ends, then what lies between
        let open = ModelEdge {
            vertices: vec![1, 2, 3],
            closed: false,
            ..forward.clone()
        };
        let d = bp.discretisation(&open, &nodes).unwrap();
        assert_eq!(d.points.len(), 4);
        assert_eq!((d.points[0], d.points[3]), (nodes[1], nodes[3]));
        assert_eq!(d.location[3], (1, 1.0));
        // a piece with an edge that is not shared is not prescribed
        bp.on_edge.remove(&[1, 2]);
        assert!(bp.discretisation(&open, &nodes).is_none());
    }
}
