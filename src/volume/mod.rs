//! Tetrahedral meshing of `Volume`s: each volume's surface loops (the outer
//! shell first, then cavities) are taken from the surface mesh, checked for
//! closedness, filled by TetGen (`tetgen`), and the tetrahedra of the regions
//! inside the shell and outside the cavities are kept. A single loop
//! around solids that share walls (`mesh::cells`) is filled solid by solid.
//!
//! The surface of the result is exactly the surface mesh (TetGen's `-Y`), so
//! volumes (and solids) that share a surface are conforming.

pub(crate) mod flips;
mod insert;
pub(crate) mod optimize;
pub(crate) mod split;
mod star;
mod tet;
pub(crate) mod tetgen;

use std::collections::HashMap;

use crate::diag::{Error, Result};
use crate::femesh::{ElementBlock, ElementType, EntityInfo, FeMesh};
use crate::log;
use crate::mesh::quality::{self, QualityStats};
use crate::mesh::topology::{boundary_loops, EdgeTopology};
use crate::model::{Model, Point, Tag};

/// Fill every volume of the model with tetrahedra, appending to `mesh`, whose
/// surfaces (dimension 2 blocks) must already be meshed.
pub fn mesh_volumes(model: &Model, mesh: &mut FeMesh) -> Result<()> {
    let program = tetgen::tetgen_program(&model.options.string("General.TetgenPath"));
    for (&vtag, loops) in &model.volumes {
        let started = std::time::Instant::now();
        let mut shells: Vec<Vec<[u32; 3]>> = Vec::new();
        let mut boundary: Vec<Tag> = Vec::new();
        for &l in loops {
            let surfaces = &model.surface_loops[&l.abs()];
            let mut tris = Vec::new();
            for &s in surfaces {
                let block = mesh
                    .blocks
                    .iter()
                    .find(|b| b.dim == 2 && b.tag == s.abs())
                    .ok_or_else(|| {
                        Error::other(format!(
                            "Volume {vtag}: Surface {} of Surface Loop {} has no mesh",
                            s.abs(),
                            l.abs()
                        ))
                    })?;
                let flip = (s < 0) != (l < 0);
                tris.extend(block.elements().map(|e| {
                    if flip {
                        [e[0], e[2], e[1]]
                    } else {
                        [e[0], e[1], e[2]]
                    }
                }));
                boundary.push(s);
            }
            shells.push(tris);
        }
        if shells.is_empty() {
            return Err(Error::other(format!("Volume {vtag} has no surface loop")));
        }
        let groups = shell_groups(vtag, loops, shells, &mesh.nodes)?;
        let mut conn = Vec::new();
        let mut gammas = Vec::new();
        for shells in &groups {
            let (c, g) = fill(model, &program, vtag, loops[0].abs(), shells, mesh)?;
            conn.extend(c);
            gammas.extend(g);
        }
        mesh.entities.push(EntityInfo {
            dim: 3,
            tag: vtag,
            boundary,
        });
        mesh.blocks.push(ElementBlock {
            dim: 3,
            tag: vtag,
            etype: ElementType::Tetrahedron4,
            conn,
        });
        if let Some(q) = QualityStats::of(&gammas) {
            log::info(&format!(
                "Volume {vtag}: {} tetrahedra, gamma min {:.3} mean {:.3} ({:.2} s)",
                gammas.len(),
                q.min,
                q.mean,
                started.elapsed().as_secs_f64()
            ));
        }
    }
    Ok(())
}

/// The shells TetGen fills at once, in groups: one group of every loop (the
/// outer shell first, then cavities), each checked closed; or, for a single
/// loop around solids that share walls (`mesh::cells`), one group per
/// solid, each meshed on its own and meeting the others at the walls, whose
/// faces both keep.
fn shell_groups(
    vtag: Tag,
    loops: &[Tag],
    shells: Vec<Vec<[u32; 3]>>,
    nodes: &[Point],
) -> Result<Vec<Vec<Vec<[u32; 3]>>>> {
    let mut closed = Ok(());
    for (shell, &l) in shells.iter().zip(loops) {
        closed = closed.and(check_closed(vtag, l.abs(), shell, nodes));
    }
    let Err(refusal) = closed else {
        return Ok(vec![shells]);
    };
    let walled = match &shells[..] {
        [one] => crate::mesh::cells::solid_shells(nodes, one).filter(|solids| {
            solids.len() > 1
                && solids
                    .iter()
                    .all(|s| check_closed(vtag, loops[0].abs(), s, nodes).is_ok())
        }),
        _ => None,
    };
    let Some(solids) = walled else {
        return Err(refusal);
    };
    log::info(&format!(
        "Volume {vtag}: Surface Loop {} bounds {} solids that share walls: each is meshed on its own, and they meet node to node at the walls (a loop and a volume for each tells them apart)",
        loops[0].abs(),
        solids.len()
    ));
    Ok(solids.into_iter().map(|s| vec![s]).collect())
}

/// Fill `shells` (the outer one first, then cavities) with tetrahedra by
/// TetGen and optimise them, the new nodes appended to `mesh`: the
/// tetrahedra (four global nodes each) and their γ.
fn fill(
    model: &Model,
    program: &std::path::Path,
    vtag: Tag,
    outer_loop: Tag,
    shells: &[Vec<[u32; 3]>],
    mesh: &mut FeMesh,
) -> Result<(Vec<u32>, Vec<f64>)> {
    // local numbering: the shells' nodes, in first-seen order
    let mut local: HashMap<u32, u32> = HashMap::new();
    let mut global: Vec<u32> = Vec::new();
    let mut local_tris = Vec::new();
    for t in shells.iter().flatten() {
        local_tris.push(t.map(|n| {
            *local.entry(n).or_insert_with(|| {
                global.push(n);
                (global.len() - 1) as u32
            })
        }));
    }
    let local_nodes: Vec<Point> = global.iter().map(|&n| mesh.nodes[n as usize]).collect();
    let max_volume = max_tet_volume(model, &local_nodes, &local_tris);
    let clock = std::time::Instant::now();
    let out = tetgen::run_tetgen(
        program,
        &tetgen::TetgenInput {
            nodes: &local_nodes,
            triangles: &local_tris,
            max_volume: Some(max_volume),
        },
    )
    .map_err(|e| match e {
        Error::Other { message, hint } => Error::Other {
            message: format!("Volume {vtag}: {message}"),
            hint,
        },
        e => e,
    })?;

    crate::timing::record("tetgen", clock.elapsed().as_secs_f64());

    // keep the regions inside the outer shell and outside every cavity
    let mut keep_region: HashMap<i64, bool> = HashMap::new();
    let inside = |p: Point, shell: &[[u32; 3]]| winding_number(p, shell, &mesh.nodes) > 0.5;
    let mut tets = Vec::new();
    for (t, &r) in out.tets.iter().zip(&out.region) {
        let keep = *keep_region.entry(r).or_insert_with(|| {
            let c = centroid(t.map(|i| out.nodes[i as usize]));
            inside(c, &shells[0]) && shells[1..].iter().all(|s| !inside(c, s))
        });
        if keep {
            tets.push(*t);
        }
    }
    if tets.is_empty() {
        return Err(Error::other(format!(
            "Volume {vtag}: no tetrahedron lies inside the outer Surface Loop {outer_loop} (are the loops given outer shell first?)"
        )));
    }

    // our optimisation pass: interior nodes only, the surface stays exact
    let mut vol_nodes = out.nodes.clone();
    for t in &mut tets {
        let p = t.map(|i| vol_nodes[i as usize]);
        if quality::tet_volume(p[0], p[1], p[2], p[3]) < 0.0 {
            t.swap(1, 2);
        }
    }
    if model.options.num("Mesh.Optimize") != 0.0 {
        tets = crate::timing::time("tet optimisation", || {
            optimize::optimise(&mut vol_nodes, tets, local_nodes.len())
        });
    }

    // append the new interior nodes and the tetrahedra, positively oriented
    let base = mesh.nodes.len() as u32;
    let n_surface = local_nodes.len() as u32;
    mesh.nodes
        .extend_from_slice(&vol_nodes[local_nodes.len()..]);
    let map = |i: u32| {
        if i < n_surface {
            global[i as usize]
        } else {
            base + i - n_surface
        }
    };
    let mut conn = Vec::with_capacity(tets.len() * 4);
    let mut gammas = Vec::with_capacity(tets.len());
    for t in &tets {
        // positively oriented since before the optimisation, which keeps that
        let g = t.map(map);
        let p = g.map(|i| mesh.nodes[i as usize]);
        gammas.push(quality::gamma(p[0], p[1], p[2], p[3]));
        conn.extend_from_slice(&g);
    }
    let inverted = gammas.iter().filter(|g| **g <= 0.0).count();
    if inverted > 0 {
        return Err(Error::other(format!(
            "Volume {vtag}: {inverted} degenerate tetrahedra in TetGen's output"
        )));
    }
    Ok((conn, gammas))
}

/// How much larger than the surface's mean edge the interior may grow.
const GROWTH: f64 = 3.0;

/// TetGen's `-a` bounds every tetrahedron; Delaunay refinement under the bound
/// leaves them about 3 times smaller on average. So the bound is 3 regular
/// tetrahedra of the wanted edge, which brings the mean edge to about the
/// size asked, as Gmsh's; a bound of one regular tetrahedron leaves edges
/// shorter than the size and about three times the tetrahedra.
const VOLUME_BOUND_IN_REGULAR_TETS: f64 = 3.0;

/// The largest tetrahedron volume allowed, for an edge of `GROWTH` times the
/// mean surface edge (or `Mesh.MeshSizeMax`, if smaller): TetGen grades from
/// the surface size inward up to that, so thick organs (a liver) do not get
/// surface-sized tetrahedra all through.
fn max_tet_volume(model: &Model, nodes: &[Point], tris: &[[u32; 3]]) -> f64 {
    let mean_edge = crate::mesh::stats::mean_edge(nodes, tris);
    let size = (GROWTH * mean_edge).min(model.options.num("Mesh.MeshSizeMax"));
    VOLUME_BOUND_IN_REGULAR_TETS * size.powi(3) / (6.0 * 2f64.sqrt())
}

/// A surface loop must be closed: every edge shared by exactly two triangles.
fn check_closed(vtag: Tag, ltag: Tag, tris: &[[u32; 3]], nodes: &[Point]) -> Result<()> {
    let topo = EdgeTopology::build(tris);
    let open = topo.boundary_edges().count();
    let non_manifold = topo.non_manifold_edges().count();
    if open == 0 && non_manifold == 0 {
        return Ok(());
    }
    if non_manifold > 0 {
        let e = topo.non_manifold_edges().next().unwrap();
        let p = nodes[topo.edges[e][0] as usize];
        return Err(Error::other(format!(
            "Volume {vtag}: Surface Loop {ltag} has {non_manifold} edge(s) shared by more than two triangles, e.g. at ({:.6}, {:.6}, {:.6})",
            p[0], p[1], p[2]
        ))
        .with_hint("a loop must bound one solid; where solids share a wall, give each its own loop of the surfaces around it (e.g. Compound Surface{Surface{:}}; Surface Loop(1) = {1, 2}; Surface Loop(2) = {-2, 3};), not one surface over all of them"));
    }
    let loops = boundary_loops(tris, &topo);
    let described: Vec<String> = loops
        .iter()
        .take(3)
        .map(|l| {
            let c = l.iter().fold([0.0; 3], |acc, &i| {
                let p = nodes[i as usize];
                [acc[0] + p[0], acc[1] + p[1], acc[2] + p[2]]
            });
            let n = l.len() as f64;
            format!(
                "{} edges around ({:.4}, {:.4}, {:.4})",
                l.len(),
                c[0] / n,
                c[1] / n,
                c[2] / n
            )
        })
        .collect();
    Err(Error::other(format!(
        "Volume {vtag}: Surface Loop {ltag} is not closed: {} boundary loop(s): {}",
        loops.len(),
        described.join("; ")
    ))
    .with_hint("a volume needs a watertight surface; close the holes, or add the surfaces that cap them to the Surface Loop"))
}

fn centroid(p: [Point; 4]) -> Point {
    [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k] + p[3][k]) / 4.0)
}

/// Generalised winding number of a closed triangulated surface at `p`
/// (≈ ±1 inside, ≈ 0 outside), from the solid angles of its triangles
/// (Van Oosterom–Strackee). Its absolute value is returned.
pub fn winding_number(p: Point, tris: &[[u32; 3]], nodes: &[Point]) -> f64 {
    let mut total = 0.0;
    for t in tris {
        let [a, b, c] = t.map(|i| {
            let q = nodes[i as usize];
            [q[0] - p[0], q[1] - p[1], q[2] - p[2]]
        });
        let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        let lc = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]);
        let dot = |u: Point, v: Point| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        let denom = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        total += 2.0 * det.atan2(denom);
    }
    (total / (4.0 * std::f64::consts::PI)).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn winding_number_inside_and_outside_a_sphere() {
        let s = shapes::icosphere(1.0, 2);
        assert!((winding_number([0.1, 0.2, -0.3], &s.triangles, &s.nodes) - 1.0).abs() < 1e-9);
        assert!(winding_number([2.0, 0.0, 0.0], &s.triangles, &s.nodes) < 1e-9);
    }
}
