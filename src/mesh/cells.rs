//! The solids a closed surface with walls encloses: where closed solids
//! share walls (edges of three or more triangles, the rims), the surface
//! cuts space into cells, and each bounded cell is one solid, bounded by
//! some of the surface's sheets (the triangles joined across two-triangle
//! edges), each facing one way or the other.
//!
//! Method: around each rim the triangles are ordered by the angle at which
//! they leave it; the wedge of space between two neighbours in that order
//! touches one side of each, so those two sides (a sheet and whether its
//! normal points into the wedge) bound the same cell. The sides joined so,
//! rim by rim, are the cells. A cell's shell is its sheets, each turned so
//! that its normal points out of the cell; the cells whose shell encloses
//! a positive volume are the solids (the unbounded cell's is negative).
//!
//! Input: points and triangles, oriented consistently within each sheet,
//! every edge of two or more triangles. Output: the shells of the solids,
//! each a closed surface oriented outward, or None where the surface is
//! open or a sheet has the same cell on both sides (a wall inside one
//! solid, bounding nothing).

use super::around::around_edge;
use super::topology::{find_root, inconsistent_edges, sheets, EdgeTopology};
use super::vec3::{cross, dot, sub, Point};

/// The outward shells of the solids the surface `tris` encloses (module
/// doc), in the order of their first sheet.
pub(crate) fn solid_shells(nodes: &[Point], tris: &[[u32; 3]]) -> Option<Vec<Vec<[u32; 3]>>> {
    let topo = EdgeTopology::build(tris);
    if topo.boundary_edges().next().is_some() || inconsistent_edges(tris, &topo) > 0 {
        return None;
    }
    let (sheet, count) = sheets(tris.len(), &topo);
    // side 2s + 1 is where sheet s's normals point, 2s the other side
    let mut parent: Vec<u32> = (0..2 * count as u32).collect();
    for e in topo.non_manifold_edges() {
        let [a, b] = topo.edges[e];
        let around = around_edge(nodes, tris, topo.tris_of(e), a, b)?;
        // a triangle running a → b faces growing angle: the wedge after it
        // is on its normal's side
        for i in 0..around.len() {
            let (_, t, ab) = around[i];
            let (_, u, next_ab) = around[(i + 1) % around.len()];
            let this = 2 * sheet[t as usize] + u32::from(ab);
            let next = 2 * sheet[u as usize] + u32::from(!next_ab);
            let (r, q) = (find_root(&mut parent, this), find_root(&mut parent, next));
            parent[r.max(q) as usize] = r.min(q);
        }
    }
    let mut cells: Vec<(u32, Vec<[u32; 3]>)> = Vec::new();
    for s in 0..count as u32 {
        if find_root(&mut parent, 2 * s) == find_root(&mut parent, 2 * s + 1) {
            return None;
        }
    }
    for (t, &s) in tris.iter().zip(&sheet) {
        // the cell behind the normal keeps the triangle; the cell in front
        // of it takes it turned
        for (side, tri) in [(2 * s, *t), (2 * s + 1, [t[0], t[2], t[1]])] {
            let cell = find_root(&mut parent, side);
            match cells.iter_mut().find(|(c, _)| *c == cell) {
                Some((_, shell)) => shell.push(tri),
                None => cells.push((cell, vec![tri])),
            }
        }
    }
    let origin = nodes[tris.first()?[0] as usize];
    let volume = |shell: &[[u32; 3]]| -> f64 {
        shell
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|v| sub(nodes[v as usize], origin));
                dot(p, cross(q, r)) / 6.0
            })
            .sum()
    };
    Some(
        cells
            .into_iter()
            .map(|(_, shell)| shell)
            .filter(|shell| volume(shell) > 0.0)
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    /// Boxes as one surface, equal corners made one node, each face given
    /// once (the first box's copy kept).
    fn boxes(list: &[(Point, Point, usize)]) -> (Vec<Point>, Vec<[u32; 3]>) {
        let mut nodes: Vec<Point> = Vec::new();
        let mut index = std::collections::HashMap::new();
        let mut tris: Vec<[u32; 3]> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for &(lo, hi, n) in list {
            let (s, _) = shapes::box_surface(lo, hi, n);
            for t in &s.triangles {
                let t = t.map(|v| {
                    let p = s.nodes[v as usize];
                    *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                        nodes.push(p);
                        nodes.len() as u32 - 1
                    })
                });
                let mut key = t;
                key.sort_unstable();
                if seen.insert(key) {
                    tris.push(t);
                }
            }
        }
        (nodes, tris)
    }

    fn volume(nodes: &[Point], shell: &[[u32; 3]]) -> f64 {
        shell
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|v| nodes[v as usize]);
                dot(p, cross(q, r)) / 6.0
            })
            .sum()
    }

    fn closed(shell: &[[u32; 3]]) -> bool {
        let topo = EdgeTopology::build(shell);
        (0..topo.edges.len()).all(|e| topo.valence(e) == 2) && inconsistent_edges(shell, &topo) == 0
    }

    #[test]
    fn two_boxes_sharing_a_face_are_two_solids() {
        let (nodes, tris) = boxes(&[
            ([0.0; 3], [1.0; 3], 3),
            ([1.0, 0.0, 0.0], [3.0, 1.0, 1.0], 3),
        ]);
        let shells = solid_shells(&nodes, &tris).expect("cells");
        let mut volumes: Vec<f64> = shells.iter().map(|s| volume(&nodes, s)).collect();
        volumes.sort_by(f64::total_cmp);
        assert_eq!(volumes.len(), 2);
        assert!(
            (volumes[0] - 1.0).abs() < 1e-12 && (volumes[1] - 2.0).abs() < 1e-12,
            "{volumes:?}"
        );
        assert!(shells.iter().all(|s| closed(s)));
        // the wall is in both, once each way
        assert_eq!(shells.iter().map(Vec::len).sum::<usize>(), tris.len() + 18);
    }

    #[test]
    fn three_boxes_in_a_row_and_a_box_on_a_face_of_another() {
        let (nodes, tris) = boxes(&[
            ([0.0; 3], [1.0; 3], 2),
            ([1.0, 0.0, 0.0], [2.0, 1.0, 1.0], 2),
            ([2.0, 0.0, 0.0], [3.0, 1.0, 1.0], 2),
        ]);
        let shells = solid_shells(&nodes, &tris).expect("cells");
        assert_eq!(shells.len(), 3);
        assert!(shells
            .iter()
            .all(|s| closed(s) && (volume(&nodes, s) - 1.0).abs() < 1e-12));
        let (nodes, tris) = boxes(&[
            ([0.0; 3], [1.0; 3], 4),
            ([1.0, 0.25, 0.25], [1.5, 0.75, 0.75], 2),
        ]);
        let shells = solid_shells(&nodes, &tris).expect("cells");
        let mut volumes: Vec<f64> = shells.iter().map(|s| volume(&nodes, s)).collect();
        volumes.sort_by(f64::total_cmp);
        assert!(
            (volumes[0] - 0.125).abs() < 1e-12 && (volumes[1] - 1.0).abs() < 1e-12,
            "{volumes:?}"
        );
    }

    #[test]
    fn one_closed_surface_is_one_solid_and_an_open_one_none() {
        let s = shapes::icosphere(1.0, 2);
        let shells = solid_shells(&s.nodes, &s.triangles).expect("cells");
        assert_eq!(shells.len(), 1);
        assert_eq!(shells[0], s.triangles);
        let mut open = s.triangles.clone();
        open.pop();
        assert!(solid_shells(&s.nodes, &open).is_none());
        // a fin of two faces back to back on an edge of a box encloses
        // nothing: one solid, the box
        let (mut nodes, mut tris) = boxes(&[([0.0; 3], [1.0; 3], 2)]);
        let corner = |p: Point| nodes.iter().position(|q| *q == p).unwrap() as u32;
        let (a, b) = (corner([0.0, 0.0, 0.0]), corner([0.0, 0.0, 1.0]));
        nodes.push([0.5, 0.5, 0.5]);
        let c = nodes.len() as u32 - 1;
        tris.push([a, b, c]);
        tris.push([b, a, c]);
        let shells = solid_shells(&nodes, &tris).expect("cells");
        assert_eq!(shells.len(), 1);
        assert!((volume(&nodes, &shells[0]) - 1.0).abs() < 1e-12);
    }
}
