use super::*;
use crate::mesh::shapes::{icosphere, open_cylinder, torus};
use crate::mesh::topology::{boundary_loops, component_topology, inconsistent_edges, EdgeTopology};

fn free(n: usize) -> Vec<bool> {
    vec![false; n]
}

fn check_manifold(d: &Decimated) -> (f64, usize) {
    let topo = EdgeTopology::build(&d.tris);
    assert_eq!(topo.non_manifold_edges().count(), 0);
    assert_eq!(inconsistent_edges(&d.tris, &topo), 0, "orientation kept");
    for t in &d.tris {
        assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }
    let comps = component_topology(&d.tris, &topo);
    assert_eq!(comps.len(), 1);
    (comps[0].genus, comps[0].boundary_loops)
}

#[test]
fn a_fine_sphere_becomes_a_coarse_sphere_within_the_error() {
    let s = icosphere(1.0, 5); // 20,480 triangles
    let err = 2e-3;
    let d = decimate(
        &s.nodes,
        &s.triangles,
        &free(s.nodes.len()),
        &|_| 0.3,
        &|_| err,
        &DecimateParams::default(),
    );
    assert!(
        d.tris.len() * 4 < s.triangles.len(),
        "{} triangles",
        d.tris.len()
    );
    assert_eq!(check_manifold(&d), (0.0, 0));
    // the points stay near the sphere (the planes' distance bounds the
    // point's distance to the surface up to the curvature over one edge)
    for p in &d.points {
        assert!((norm(*p) - 1.0).abs() < 3.0 * err, "{p:?} at {}", norm(*p));
    }
    let topo = EdgeTopology::build(&d.tris);
    for e in &topo.edges {
        let l = dist(d.points[e[0] as usize], d.points[e[1] as usize]);
        assert!(l <= 0.3 + 1e-12, "edge {l}");
    }
    let kmin = d
        .tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| d.points[v as usize]);
            kappa(a, b, c)
        })
        .fold(1.0, f64::min);
    assert!(kmin >= 0.3, "κ min {kmin}");
}

#[test]
fn no_error_allowed_keeps_a_curved_surface_as_it_is() {
    let s = icosphere(1.0, 3);
    let d = decimate(
        &s.nodes,
        &s.triangles,
        &free(s.nodes.len()),
        &|_| 1.0,
        &|_| 0.0,
        &DecimateParams::default(),
    );
    assert_eq!(d.tris.len(), s.triangles.len());
}

#[test]
fn a_torus_keeps_its_genus() {
    let s = torus(1.0, 0.3, 200, 60);
    let d = decimate(
        &s.nodes,
        &s.triangles,
        &free(s.nodes.len()),
        &|_| 0.5,
        &|_| 5e-3,
        &DecimateParams::default(),
    );
    assert!(
        d.tris.len() * 4 < s.triangles.len(),
        "{} triangles",
        d.tris.len()
    );
    assert_eq!(check_manifold(&d), (1.0, 0));
}

#[test]
fn a_large_bound_stops_at_the_smallest_closed_surface() {
    let s = icosphere(1.0, 3);
    let d = decimate(
        &s.nodes,
        &s.triangles,
        &free(s.nodes.len()),
        &|_| 10.0,
        &|_| 10.0,
        &DecimateParams {
            min_kappa: 0.0,
            max_normal_turn: std::f64::consts::PI,
            ..DecimateParams::default()
        },
    );
    assert_eq!(check_manifold(&d), (0.0, 0));
    assert!(d.points.len() >= 4, "{} points", d.points.len());
}

#[test]
fn locked_points_stay_and_the_rims_are_kept() {
    let s = open_cylinder(1.0, 2.0, 64, 80);
    let topo = EdgeTopology::build(&s.triangles);
    let mut locked = free(s.nodes.len());
    for e in topo.boundary_edges() {
        for &v in &topo.edges[e] {
            locked[v as usize] = true;
        }
    }
    let d = decimate(
        &s.nodes,
        &s.triangles,
        &locked,
        &|_| 0.6,
        &|_| 1e-2,
        &DecimateParams::default(),
    );
    assert!(
        d.tris.len() * 2 < s.triangles.len(),
        "{} triangles",
        d.tris.len()
    );
    assert_eq!(check_manifold(&d), (0.0, 2));
    let kept: usize = d
        .source
        .iter()
        .enumerate()
        .filter(|&(_, &v)| locked[v as usize])
        .inspect(|&(i, &v)| assert_eq!(d.points[i], s.nodes[v as usize]))
        .count();
    assert_eq!(kept, locked.iter().filter(|&&l| l).count());
    let loops = boundary_loops(&d.tris, &EdgeTopology::build(&d.tris));
    assert_eq!(loops.iter().map(Vec::len).collect::<Vec<_>>(), vec![64, 64]);
}
