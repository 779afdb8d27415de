use super::*;
use crate::mesh::shapes::square_grid;
use crate::remesh::kernel::edit_mesh::EditMesh;
use crate::remesh::size::Uniform;

/// The worst κ of the live faces.
fn kappa_min(mesh: &EditMesh) -> f64 {
    (0..mesh.tris.len() as u32)
        .filter(|&f| mesh.alive[f as usize])
        .map(|f| mesh.face_kappa(f))
        .fold(1.0, f64::min)
}

/// The input: the 4 × 4 square in z = 0, in steps of 0.05, with its
/// node at (2.8, 2.15) raised to `spike` (a spike 0.05 wide). The mesh:
/// the unit grid (δ = 1) with its node (2, 2) pulled onto the spike's
/// top and locked (a feature node; the rim is the boundary). Returns the
/// repair's count, the worst κ before and after, the worst distance
/// from the input's nodes to the mesh after, and whether every face
/// still faces up.
fn repair_at_spike(spike: f64, target: f64) -> (usize, f64, f64, f64, bool) {
    let mut input = square_grid(4.0, 80);
    let top = [2.8, 2.15, spike];
    let at = input
        .nodes
        .iter()
        .position(|p| dist(*p, [top[0], top[1], 0.0]) < 1e-9)
        .expect("a node under the spike");
    input.nodes[at] = top;
    let projector = SurfaceProjector::new(&input.nodes, &input.triangles, 0.25);
    let size = Uniform(1.0);
    let grid = square_grid(4.0, 4);
    let mut nodes = grid.nodes.clone();
    nodes[12] = top;
    let locked = nodes
        .iter()
        .enumerate()
        .map(|(v, p)| v == 12 || p[0] == 0.0 || p[1] == 0.0 || p[0] == 4.0 || p[1] == 4.0)
        .collect();
    let mesh = EditMesh::new(nodes, grid.triangles, locked);
    let mut opt = Optimiser::new(mesh, &projector, &size);
    let before = kappa_min(&opt.mesh);
    let n = opt.repair_worst_faces(&|_| target);
    let after = kappa_min(&opt.mesh);
    let (points, tris, _) = opt.mesh.compact();
    let up = tris.iter().all(|t| {
        let [a, b, c] = t.map(|v| points[v as usize]);
        cross(sub(b, a), sub(c, a))[2] > 0.0
    });
    let proj = SurfaceProjector::new(&points, &tris, 1.0);
    let worst = input
        .nodes
        .iter()
        .map(|&p| proj.project(p, None).distance)
        .fold(0.0, f64::max);
    // every node on the input (moves and collapses are projected)
    for p in &points {
        assert!(projector.project(*p, None).distance < 1e-9, "{p:?}");
    }
    (n, before, after, worst, up)
}

/// A locked node pulled 0.8 δ sideways leaves slivers (κ 0.32) that no
/// other move may mend; here it gives way, and the faces reach 0.7.
/// On a flat input (a spike of 0) nothing stands off.
#[test]
fn a_sliver_at_a_locked_node_is_repaired_on_the_input() {
    let (n, before, after, worst, up) = repair_at_spike(0.0, 0.5);
    assert!(before < 0.33, "{before}");
    assert!(
        n > 0 && after >= REPAIR_BELOW,
        "{n} repairs: {before} -> {after}"
    );
    assert!(worst < 1e-9 && up, "{worst} {up}");
}

/// The same node on top of a spike 0.3 high: with the target 0.5 it may
/// leave it (the spike then stands 0.3 off, within 0.9 × the target);
/// with the target 0.25 the spike must stay within 0.9 × 0.25 of the
/// mesh, whatever the repair does.
#[test]
fn a_repair_keeps_the_input_within_the_target() {
    let (n, before, after, worst, up) = repair_at_spike(0.3, 0.5);
    assert!(before < REPAIR_BELOW, "{before}");
    assert!(
        n > 0 && after >= REPAIR_BELOW && up,
        "{n}: {before} -> {after}"
    );
    assert!(worst <= WORST_REPAIR_MARGIN * 0.5, "{worst}");
    let (_, before, after, worst, up) = repair_at_spike(0.3, 0.25);
    assert!(worst <= WORST_REPAIR_MARGIN * 0.25 && up, "{worst}");
    assert!(after >= before, "{before} -> {after}");
}
