use super::*;
use crate::remesh::size::Uniform;

/// The input: a square in z = 0 (normal +z).
const PLANE: [Point; 4] = [
    [-5.0, -5.0, 0.0],
    [5.0, -5.0, 0.0],
    [5.0, 5.0, 0.0],
    [-5.0, 5.0, 0.0],
];
const UP: Point = [0.0, 0.0, 1.0];

/// The free corner of a face on the x axis whose normal is `deg` degrees
/// from +z.
fn tilt(deg: f64) -> Point {
    let a = deg.to_radians();
    [0.0, a.cos(), a.sin()]
}

/// Runs `check` on an optimiser over the plane whose mesh is one face,
/// (0,0,0) (1,0,0) locked and `tilt(deg)` free.
fn with_face_tilted(deg: f64, check: impl FnOnce(&mut Optimiser)) {
    let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
    let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
    let size = Uniform(1.0);
    let mesh = EditMesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], tilt(deg)],
        vec![[0, 1, 2]],
        vec![true, true, false],
    );
    let mut opt = Optimiser::new(mesh, &projector, &size);
    check(&mut opt);
}

/// A bar of radius 0.3 (a cylinder along z): a and b on one generator,
/// c and d on opposite sides. The chord cd through the axis makes two
/// almost equilateral faces out of abc and abd (κ 0.999 against 0.862), but
/// stands off the input by the radius, so the flip for κ is refused; the
/// reverse flip, back onto the surface, is allowed.
#[test]
fn a_flip_may_not_cut_through_a_thin_bar() {
    let bar = crate::mesh::shapes::open_cylinder(0.3, 4.0, 64, 40);
    let shifted: Vec<Point> = bar.nodes.iter().map(|p| [p[0], p[1], p[2] - 2.0]).collect();
    let projector = SurfaceProjector::new(&shifted, &bar.triangles, 0.2);
    let size = Uniform(1.0);
    let (a, b, c, d) = (
        [0.3, 0.0, -0.4],
        [0.3, 0.0, 0.4],
        [0.0, 0.3, 0.0],
        [0.0, -0.3, 0.0],
    );
    let quad = |tris: Vec<[u32; 3]>| {
        let mesh = EditMesh::new(vec![a, b, c, d], tris, vec![false; 4]);
        Optimiser::new(mesh, &projector, &size)
    };
    // along the surface: ab shared by abc and bad
    let mut opt = quad(vec![[0, 1, 2], [1, 0, 3]]);
    let (t1, t2, _, _) = opt.mesh.flip_result(0, 1).unwrap();
    let q_new = min_kappa(&[t1, t2], |v| opt.mesh.pos(v));
    let q_old = opt.mesh.face_kappa(0).min(opt.mesh.face_kappa(1));
    assert!(q_new > q_old + 0.05, "{q_new} {q_old}");
    assert!(!opt.flip_keeps_to_input(t1, t2));
    assert!(!opt.try_flip_quality(0, 1));
    assert_eq!(opt.mesh.edge_faces(0, 1).len(), 2);
    // through the bar: cd shared by cda and dcb; back onto the surface
    let opt = quad(vec![[2, 3, 0], [3, 2, 1]]);
    let (t1, t2, _, _) = opt.mesh.flip_result(2, 3).unwrap();
    assert!(opt.flip_keeps_to_input(t1, t2));
}

/// A face already tilted 70° away from the input may not be turned a
/// further 50° to 120°: each step alone passes the face-to-face check
/// (cos 50° > 0.5), but the result is turned over.
#[test]
fn a_node_move_that_turns_a_face_over_against_the_input_is_refused() {
    with_face_tilted(70.0, |opt| {
        assert_eq!(opt.input_normals, vec![UP; 3]);
        // the same face turned 20° more is still fine
        assert!(opt.star_quality(2, tilt(90.0), UP).is_some());
        let over = tilt(120.0);
        let f = opt.mesh.face_normal(0);
        let [x, y, _] = opt.mesh.face_points(0);
        let turned = cross(sub(y, x), sub(over, x));
        assert!(
            normal_cos(turned, f) > MIN_NORMAL_COS,
            "the old check alone passes"
        );
        assert!(opt.star_quality(2, over, UP).is_none());
    });
}

/// A face that is already turned over (130° from the input) may be
/// turned back towards it, though it stays over the line at first.
#[test]
fn a_face_already_turned_over_may_be_turned_back() {
    with_face_tilted(130.0, |opt| {
        opt.input_normals = vec![UP; 3];
        assert!(opt.input_cos([0, 1, 2], None) < 0.0);
        assert!(
            opt.star_quality(2, tilt(100.0), UP).is_some(),
            "back towards the input"
        );
        assert!(
            opt.star_quality(2, tilt(160.0), UP).is_none(),
            "further over"
        );
    });
}

/// A closed triangular bipyramid: equator of radius 1 in z = 0, apex
/// `top` above it (node 3) and a tall one at z = −5 below (node 4).
fn bipyramid(top: f64) -> (Vec<Point>, Vec<[u32; 3]>) {
    let ring: Vec<Point> = (0..3)
        .map(|k| {
            let a = k as f64 * 2.0 * std::f64::consts::PI / 3.0;
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    let mut nodes = ring;
    nodes.push([0.0, 0.0, top]);
    nodes.push([0.0, 0.0, -5.0]);
    let tris = vec![
        [0, 1, 3],
        [1, 2, 3],
        [2, 0, 3],
        [1, 0, 4],
        [2, 1, 4],
        [0, 2, 4],
    ];
    (nodes, tris)
}

fn valence_three_removed(top: f64, delta: f64) -> bool {
    let (nodes, tris) = bipyramid(top);
    // the input: the plane of the ring (the corner sits over it)
    let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
    let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
    let size = Uniform(delta);
    let mesh = EditMesh::new(nodes.clone(), tris.clone(), vec![false; 5]);
    let mut opt = Optimiser::new(mesh, &projector, &size);
    let removed = opt.remove_valence_three();
    let (_, left, _) = opt.mesh.compact();
    assert_eq!(left.len(), if removed == 1 { 4 } else { 6 });
    removed == 1 && opt.mesh.vfaces[3].is_empty()
}

/// Only a flat corner goes: a sharp cone within δ/2 of its ring's plane
/// (its tetrahedron would be a sliver); not a well-shaped corner (γ ≥
/// 0.3), not a real tip that stands out more than δ/2.
#[test]
fn a_flat_corner_of_valence_three_is_removed_and_real_corners_stay() {
    assert!(valence_three_removed(0.15, 4.0), "flat: γ 0.21");
    assert!(!valence_three_removed(0.3, 4.0), "γ 0.39");
    assert!(
        !valence_three_removed(1.4, 4.0),
        "a regular tetrahedron's corner"
    );
    assert!(
        !valence_three_removed(0.15, 0.25),
        "0.15 above the ring, δ/2 = 0.125"
    );
    let (nodes, _) = bipyramid(0.15);
    let g = crate::mesh::quality::gamma(nodes[3], nodes[0], nodes[1], nodes[2]).abs();
    assert!(g < SHARP_CORNER_GAMMA, "{g}");
}

/// A node snapped onto a far input point may still improve its star, but
/// only within TETHER × δ of that point; a free node goes all the way.
#[test]
fn a_snapped_node_moves_only_within_its_tether() {
    let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
    let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
    let size = Uniform(1.0);
    let mut points: Vec<Point> = (0..6)
        .map(|k| {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    let start = [0.6, 0.0, 0.0];
    points.push(start);
    let tris: Vec<[u32; 3]> = (0..6).map(|k| [6, k, (k + 1) % 6]).collect();
    let mut locked = vec![true; 6];
    locked.push(false);
    let moved = |anchor: Option<(Point, f64)>| {
        let mesh = EditMesh::new(points.clone(), tris.clone(), locked.clone());
        let mut opt = Optimiser::new(mesh, &projector, &size);
        opt.anchors[6] = anchor;
        for _ in 0..20 {
            opt.smooth(true);
        }
        dist(opt.mesh.pos(6), start)
    };
    let free = moved(None);
    assert!(free > 0.4, "{free}");
    let tethered = moved(Some((start, TETHER)));
    assert!(tethered > 0.0 && tethered <= TETHER + 1e-12, "{tethered}");
}

/// A star whose worst face stands on a short locked edge: the centroid
/// and the mean equilateral apex leave that face thin, part of the way
/// to its own equilateral apex is better.
#[test]
fn a_bad_star_moves_towards_its_worst_faces_apex() {
    let plane_tris = vec![[0, 1, 2], [0, 2, 3]];
    let projector = SurfaceProjector::new(&PLANE, &plane_tris, 1.0);
    let size = Uniform(1.0);
    let mut points: Vec<Point> = vec![
        [0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0],
        [2.0, 1.5, 0.0],
        [0.25, 3.0, 0.0],
        [-1.5, 1.5, 0.0],
    ];
    points.push([0.25, 1.5, 0.0]);
    let tris: Vec<[u32; 3]> = (0..5).map(|k| [5, k, (k + 1) % 5]).collect();
    let mut locked = vec![true; 5];
    locked.push(false);
    let mesh = EditMesh::new(points, tris.clone(), locked);
    let mut opt = Optimiser::new(mesh, &projector, &size);
    let before = min_kappa(&tris, |v| opt.mesh.pos(v));
    for _ in 0..20 {
        opt.smooth(true);
    }
    let after = min_kappa(&tris, |v| opt.mesh.pos(v));
    // 0.549 at the start; the centroid and mean apex alone stop at 0.649
    assert!(before < 0.55 && after > 0.7, "{before} -> {after}");
}

/// A cone (apex and ring locked; the input) and a mesh of it whose face
/// (apex, 0, 1) has a node of valence 3 pulled out through the far
/// side of the cone: its faces cross the cone's.
fn cone_with_pocket() -> (Vec<Point>, Vec<[u32; 3]>, EditMesh) {
    let mut points: Vec<Point> = (0..6)
        .map(|k| {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    points.push([0.0, 0.0, 1.0]);
    let cone: Vec<[u32; 3]> = (0..6).map(|k| [6, k, (k + 1) % 6]).collect();
    let mut tris: Vec<[u32; 3]> = cone[1..].to_vec();
    tris.extend([[7, 6, 0], [7, 0, 1], [7, 1, 6]]);
    let mut mesh_points = points.clone();
    mesh_points.push([-0.9, 0.52, 0.53]);
    let mut locked = vec![true; 7];
    locked.push(false);
    let mesh = EditMesh::new(mesh_points, tris, locked);
    (points, cone, mesh)
}

/// `untangle` takes the pocket away.
#[test]
fn a_pocket_through_the_surface_is_untangled() {
    let (points, cone, mesh) = cone_with_pocket();
    let projector = SurfaceProjector::new(&points, &cone, 1.0);
    let size = Uniform(1.0);
    let mut opt = Optimiser::new(mesh, &projector, &size);
    assert!(
        !opt.crossing_faces().is_empty(),
        "the test's pocket crosses the cone"
    );
    assert!(opt.untangle(4).is_empty());
    assert!(opt.crossing_faces().is_empty());
}

/// The same pocket with its tip on a feature line (locked: the rounds
/// and the last resort leave it where it is, a scanned squirrel's claw
/// had two such): the pocket tips' removal still takes it away, and the
/// feature line runs on along the ring's face.
#[test]
fn a_locked_pocket_tip_is_removed_and_its_feature_line_kept() {
    let (points, cone, mut mesh) = cone_with_pocket();
    mesh.locked[7] = true;
    mesh.fixed_edges = [[0, 7], [1, 7]].into_iter().collect();
    let projector = SurfaceProjector::new(&points, &cone, 1.0);
    let size = Uniform(1.0);
    let mut opt = Optimiser::new(mesh, &projector, &size);
    let crossing = opt.crossing_faces();
    assert!(!crossing.is_empty());
    assert_eq!(
        opt.dissolve_crossings(crossing.clone()).len(),
        crossing.len(),
        "the last resort does not move a locked tip"
    );
    assert!(opt.remove_pocket_tips(crossing).is_empty());
    assert!(opt.crossing_faces().is_empty());
    assert!(opt.mesh.vfaces[7].is_empty(), "the tip is gone");
    assert!(opt.mesh.is_fixed(0, 1), "the feature line runs 0-1 now");
    assert!(opt.untangle(4).is_empty());
}

/// The same pocket given straight to the last resort: the forced
/// collapse of its tip into a ring node restores the cone's face (a
/// collapse that left the surface crossing would have been undone).
#[test]
fn the_last_resort_dissolves_a_pocket() {
    let (points, cone, mesh) = cone_with_pocket();
    let projector = SurfaceProjector::new(&points, &cone, 1.0);
    let size = Uniform(1.0);
    let mut opt = Optimiser::new(mesh, &projector, &size);
    let crossing = opt.crossing_faces();
    assert!(!crossing.is_empty());
    assert!(opt.dissolve_crossings(crossing).is_empty());
    assert!(opt.crossing_faces().is_empty());
    assert!(opt.mesh.vfaces[7].is_empty(), "the tip is gone");
    assert_eq!(opt.stats.collapses, 1);
}

/// The surface of a tetrahedron, every face turned outward.
fn tetrahedron(points: [Point; 4]) -> Vec<[u32; 3]> {
    let centre = [0, 1, 2].map(|k| points.iter().map(|p| p[k]).sum::<f64>() / 4.0);
    [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
        .map(|[a, b, c]: [u32; 3]| {
            let [x, y, z] = [a, b, c].map(|v| points[v as usize]);
            let n = cross(sub(y, x), sub(z, x));
            if dot(n, sub(x, centre)) > 0.0 {
                [a, b, c]
            } else {
                [a, c, b]
            }
        })
        .to_vec()
}

/// Every edge of a tetrahedron's surface has its apexes joined: a flat
/// one (γ ≈ 0.1) is split, a regular one is left alone.
#[test]
fn a_flat_four_clique_is_split_and_a_regular_one_kept() {
    let splits = |points: [Point; 4]| {
        let tris = tetrahedron(points);
        let projector = SurfaceProjector::new(&points, &tris, 1.0);
        let size = Uniform(1.0);
        let mesh = EditMesh::new(points.to_vec(), tris.clone(), vec![false; 4]);
        let mut opt = Optimiser::new(mesh, &projector, &size);
        opt.split_flat_cliques()
    };
    let flat = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [1.0, 1.5, 0.15],
        [1.0, -1.5, 0.15],
    ];
    assert!(gamma(flat[0], flat[1], flat[2], flat[3]).abs() < 0.2);
    assert!(splits(flat) >= 1);
    let h = (2.0f64 / 3.0).sqrt();
    let regular = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 3f64.sqrt() / 2.0, 0.0],
        [0.5, 3f64.sqrt() / 6.0, h],
    ];
    assert_eq!(splits(regular), 0);
}

/// A pyramid's apex 0.8 δ above a mesh whose nodes are all pinned: no
/// node can be snapped to it, so the face under it is split, the new
/// node lands on the input near the apex (and would be snapped onto it
/// if the apex were still more than 0.3 δ away).
#[test]
fn a_far_input_point_no_node_can_reach_gets_a_new_node() {
    let input: Vec<Point> = vec![
        [-2.0, -2.0, 0.0],
        [2.0, -2.0, 0.0],
        [2.0, 2.0, 0.0],
        [-2.0, 2.0, 0.0],
        [0.0, 0.0, 0.8],
    ];
    let sides: Vec<[u32; 3]> = (0..4).map(|k| [k, (k + 1) % 4, 4]).collect();
    let projector = SurfaceProjector::new(&input, &sides, 1.0);
    let size = Uniform(1.0);
    let mesh = EditMesh::new(
        input[..4].to_vec(),
        vec![[0, 1, 2], [0, 2, 3]],
        vec![true; 4],
    );
    let mut opt = Optimiser::new(mesh, &projector, &size);
    for _ in 0..2 {
        opt.snap_to_far_input(&input, 0.3);
    }
    let nearest = opt
        .mesh
        .points
        .iter()
        .map(|&p| dist(p, input[4]))
        .fold(f64::INFINITY, f64::min);
    // the corners, the only nodes before, are 2.94 away
    assert!(
        nearest < SPLIT_FOR_FAR_INPUT,
        "the apex is {nearest} from the nearest node"
    );
}

/// A roof whose ridge runs between the mesh's nodes: the two faces pass
/// 0.74 under it. At δ = 10 with a fidelity size of 1 (the limit is
/// 0.45) their shared edge is split, the new node lies on the input and
/// the ridge comes within 0.3 of the mesh. Without the fidelity size,
/// or at δ = 1 (not above it), nothing is split.
#[test]
fn faces_cutting_under_a_ridge_are_split_onto_it() {
    let input: Vec<Point> = vec![
        [-2.0, -2.0, 0.0],
        [0.0, -2.0, 0.8],
        [2.0, -2.0, 0.0],
        [-2.0, 2.0, 0.0],
        [0.0, 2.0, 0.8],
        [2.0, 2.0, 0.0],
    ];
    let roof = vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]];
    let projector = SurfaceProjector::new(&input, &roof, 1.0);
    let corners = vec![input[0], input[2], input[5], input[3]];
    let coarse = || EditMesh::new(corners.clone(), vec![[0, 1, 2], [0, 2, 3]], vec![true; 4]);
    // how far the middle of the ridge is from the mesh
    let ridge_gap = |opt: &Optimiser| {
        let (pts, tris, _) = opt.mesh.compact();
        SurfaceProjector::new(&pts, &tris, 1.0)
            .project([0.0, 0.0, 0.8], None)
            .distance
    };
    let size = Uniform(10.0);
    let mut opt = Optimiser::new(coarse(), &projector, &size);
    opt.fidelity_size = 1.0;
    let before = ridge_gap(&opt);
    assert!(before > 0.7, "{before}");
    assert_eq!(opt.split_deviating_faces(), 1);
    let new_node = opt.mesh.points[4];
    assert!(projector.project(new_node, None).distance < 1e-9);
    let after = ridge_gap(&opt);
    assert!(after < 0.3, "the ridge is {after} from the mesh");

    let mut opt = Optimiser::new(coarse(), &projector, &size);
    assert_eq!(opt.split_deviating_faces(), 0);
    let small = Uniform(1.0);
    let mut opt = Optimiser::new(coarse(), &projector, &small);
    opt.fidelity_size = 1.0;
    assert_eq!(opt.split_deviating_faces(), 0);
}

/// Two faces on an edge, folded to a 6.5° wedge (the liver's flat
/// tetrahedron) or opened to 90°: only the wedge is sharp.
#[test]
fn a_razor_wedge_is_a_sharp_fold() {
    let wedge = |degrees: f64| {
        let t = degrees.to_radians();
        let points = vec![
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.5, 0.0],
            [t.cos(), 0.5, t.sin()],
            [-1.0, 0.5, 0.0],
        ];
        // faces 0 (0,1,2) and 1 (1,0,3) share the edge 0-1; face 2 is a
        // stand-in for the faces a split replaces
        let mesh = EditMesh::new(points, vec![[0, 1, 2], [1, 0, 4]], vec![true; 5]);
        let input = mesh.points.clone();
        (mesh, input)
    };
    for (degrees, sharp) in [(6.5, true), (90.0, false)] {
        let (mesh, input) = wedge(degrees);
        let projector = SurfaceProjector::new(&input, &[[0, 1, 2]], 1.0);
        let size = Uniform(1.0);
        let opt = Optimiser::new(mesh, &projector, &size);
        // a new face (1, 0, 3) next to the kept face (0, 1, 2); face 1 is replaced
        let new = [[1, 0, 3]];
        let pos = |v: u32| opt.mesh.pos(v);
        assert_eq!(opt.folds_sharply(&new, &[1], pos), sharp, "{degrees}°");
    }
}
