//! Volumes through TetGen for real (CI installs `tetgen`): a cube, a sphere, a
//! shell with a cavity, two volumes sharing a face, and the failure cases.

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::*;
use harmesh::femesh::{ElementType, FeMesh};
use harmesh::geo::EvalSettings;
use harmesh::mesh::quality::{gamma, tet_volume};
use harmesh::mesh::shapes;
use harmesh::pipeline::mesh_model;

fn mesh3(dir: &Path, src: &str) -> FeMesh {
    let ev = run_in(dir, src, &EvalSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    mesh_model(&ev.model, 3).unwrap_or_else(|e| panic!("{e}"))
}

fn tets_of(m: &FeMesh, tag: i32) -> Vec<[u32; 4]> {
    m.blocks
        .iter()
        .filter(|b| b.etype == ElementType::Tetrahedron4 && b.tag == tag)
        .flat_map(|b| b.elements().map(|e| [e[0], e[1], e[2], e[3]]))
        .collect()
}

fn volume_of(m: &FeMesh, tets: &[[u32; 4]]) -> f64 {
    tets.iter()
        .map(|t| {
            let p = t.map(|i| m.nodes[i as usize]);
            tet_volume(p[0], p[1], p[2], p[3])
        })
        .sum()
}

/// Faces used by exactly one tetrahedron, as sorted node triples.
fn boundary_faces(tets: &[[u32; 4]]) -> Vec<[u32; 3]> {
    let mut count: HashMap<[u32; 3], usize> = HashMap::new();
    for t in tets {
        for skip in 0..4 {
            let mut f: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| t[k]).collect();
            f.sort_unstable();
            *count.entry([f[0], f[1], f[2]]).or_default() += 1;
        }
    }
    let mut out: Vec<[u32; 3]> = count
        .into_iter()
        .filter(|(_, c)| *c == 1)
        .map(|(f, _)| f)
        .collect();
    out.sort_unstable();
    out
}

fn sorted_tris(m: &FeMesh, tags: &[i32]) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = m
        .blocks
        .iter()
        .filter(|b| b.etype == ElementType::Triangle3 && tags.contains(&b.tag))
        .flat_map(|b| {
            b.elements().map(|e| {
                let mut t = [e[0], e[1], e[2]];
                t.sort_unstable();
                t
            })
        })
        .collect();
    v.sort_unstable();
    v
}

/// Volume enclosed by the (outward) triangles of surface entities, from the mesh's
/// own nodes (the STL stores single precision).
fn enclosed_volume(m: &FeMesh, tag: i32) -> f64 {
    m.blocks
        .iter()
        .filter(|b| b.etype == ElementType::Triangle3 && b.tag == tag)
        .flat_map(|b| b.elements())
        .map(|e| {
            let [a, b, c] = [e[0], e[1], e[2]].map(|i| m.nodes[i as usize]);
            tet_volume([0.0; 3], a, b, c)
        })
        .sum()
}

fn assert_positive(m: &FeMesh, tets: &[[u32; 4]]) {
    for t in tets {
        let p = t.map(|i| m.nodes[i as usize]);
        assert!(gamma(p[0], p[1], p[2], p[3]) > 0.0, "inverted or flat tet");
    }
}

#[test]
fn cube_is_filled_exactly_and_keeps_its_surface() {
    let dir = tempfile::tempdir().unwrap();
    let (s, _) = shapes::box_surface([0.0; 3], [1.0; 3], 4);
    write_shape(&dir.path().join("cube.stl"), &s);
    let m = mesh3(
        dir.path(),
        "Merge \"cube.stl\"; Surface Loop(1) = {1}; Volume(1) = {1};",
    );
    let tets = tets_of(&m, 1);
    assert!(tets.len() > 50);
    assert_positive(&m, &tets);
    assert!((volume_of(&m, &tets) - 1.0).abs() < 1e-12);
    assert_eq!(boundary_faces(&tets), sorted_tris(&m, &[1]));
}

#[test]
fn sphere_volume_equals_the_enclosed_volume() {
    let dir = tempfile::tempdir().unwrap();
    let s = shapes::icosphere(1.0, 2);
    write_shape(&dir.path().join("ball.stl"), &s);
    let m = mesh3(
        dir.path(),
        "Merge \"ball.stl\"; Surface Loop(1) = {1}; Volume(1) = {1};",
    );
    let tets = tets_of(&m, 1);
    assert_positive(&m, &tets);
    let enclosed = enclosed_volume(&m, 1);
    assert!(enclosed > 0.9 * 4.0 / 3.0 * std::f64::consts::PI);
    assert!((volume_of(&m, &tets) - enclosed).abs() < 1e-9 * enclosed);
    assert_eq!(boundary_faces(&tets), sorted_tris(&m, &[1]));
}

/// (min, mean) γ of a volume's tetrahedra.
fn gamma_stats(m: &FeMesh, tets: &[[u32; 4]]) -> (f64, f64) {
    let g: Vec<f64> = tets
        .iter()
        .map(|t| {
            let p = t.map(|i| m.nodes[i as usize]);
            gamma(p[0], p[1], p[2], p[3])
        })
        .collect();
    let min = g.iter().copied().fold(f64::INFINITY, f64::min);
    (min, g.iter().sum::<f64>() / g.len() as f64)
}

#[test]
fn our_tet_optimisation_reaches_the_quality_targets_on_a_sphere() {
    let dir = tempfile::tempdir().unwrap();
    write_shape(&dir.path().join("ball.stl"), &shapes::icosphere(1.0, 4));
    let script = "Merge \"ball.stl\"; Surface Loop(1) = {1}; Volume(1) = {1};";
    let raw = mesh3(dir.path(), &format!("Mesh.Optimize = 0; {script}"));
    let (raw_min, raw_mean) = gamma_stats(&raw, &tets_of(&raw, 1));
    let m = mesh3(dir.path(), script);
    let tets = tets_of(&m, 1);
    assert_positive(&m, &tets);
    let (min, mean) = gamma_stats(&m, &tets);
    assert!(
        min >= 0.25 && mean >= 0.70,
        "gamma min {min:.3} mean {mean:.3}"
    );
    assert!(
        min > raw_min && mean > raw_mean,
        "TetGen alone: {raw_min:.3} / {raw_mean:.3}"
    );
    // the surface is untouched and the volume is still exactly the enclosed one
    assert_eq!(boundary_faces(&tets), sorted_tris(&m, &[1]));
    let enclosed = enclosed_volume(&m, 1);
    assert!((volume_of(&m, &tets) - enclosed).abs() < 1e-9 * enclosed);
}

#[test]
fn shell_with_a_cavity_leaves_the_cavity_empty() {
    let dir = tempfile::tempdir().unwrap();
    write_shape(&dir.path().join("outer.stl"), &shapes::icosphere(2.0, 2));
    write_shape(&dir.path().join("inner.stl"), &shapes::icosphere(1.0, 2));
    let m = mesh3(
        dir.path(),
        "Merge \"outer.stl\"; Merge \"inner.stl\"; Surface Loop(1) = {1}; Surface Loop(2) = {2}; Volume(1) = {1, 2};",
    );
    let tets = tets_of(&m, 1);
    assert_positive(&m, &tets);
    let expected = enclosed_volume(&m, 1) - enclosed_volume(&m, 2);
    assert!(expected > 0.9 * 4.0 / 3.0 * std::f64::consts::PI * 7.0);
    assert!((volume_of(&m, &tets) - expected).abs() < 1e-9 * expected);
    assert_eq!(boundary_faces(&tets), sorted_tris(&m, &[1, 2]));
}

/// `two.stl` in `dir`: two unit boxes stacked in z as three solids: the lower
/// box without its top, the shared face z = 1, the upper box without its bottom.
fn write_two_boxes(dir: &Path) {
    let (lower, f1) = shapes::box_surface([0.0; 3], [1.0, 1.0, 1.0], 3);
    let (upper, f2) = shapes::box_surface([0.0, 0.0, 1.0], [1.0, 1.0, 2.0], 3);
    // solid 1: lower box without its top; 2: the shared face z = 1; 3: upper box without its bottom
    let mut nodes = lower.nodes.clone();
    let off = nodes.len() as u32;
    nodes.extend_from_slice(&upper.nodes);
    let pick = |s: &shapes::Shape, r: &std::ops::Range<usize>, o: u32| -> Vec<[u32; 3]> {
        s.triangles[r.clone()]
            .iter()
            .map(|t| t.map(|i| i + o))
            .collect()
    };
    let s1: Vec<[u32; 3]> = (0..5).flat_map(|k| pick(&lower, &f1[k], 0)).collect();
    let s2 = pick(&lower, &f1[5], 0);
    let s3: Vec<[u32; 3]> = (0..6)
        .filter(|&k| k != 4)
        .flat_map(|k| pick(&upper, &f2[k], off))
        .collect();
    std::fs::write(
        dir.join("two.stl"),
        shapes::to_multi_solid_ascii(&nodes, &[s1, s2, s3]),
    )
    .unwrap();
}

#[test]
fn two_volumes_sharing_a_face_are_conforming() {
    let dir = tempfile::tempdir().unwrap();
    write_two_boxes(dir.path());
    let m = mesh3(
        dir.path(),
        "Merge \"two.stl\"; Surface Loop(1) = {1, 2}; Surface Loop(2) = {-2, 3}; Volume(1) = {1}; Volume(2) = {2};\
         Physical Volume(\"low\") = {1}; Physical Volume(\"high\") = {2};",
    );
    let (t1, t2) = (tets_of(&m, 1), tets_of(&m, 2));
    assert_positive(&m, &t1);
    assert_positive(&m, &t2);
    assert!((volume_of(&m, &t1) - 1.0).abs() < 1e-12);
    assert!((volume_of(&m, &t2) - 1.0).abs() < 1e-12);
    // the shared face is the same triangles, on the same nodes, for both volumes
    let shared = sorted_tris(&m, &[2]);
    let b1 = boundary_faces(&t1);
    let b2 = boundary_faces(&t2);
    for f in &shared {
        assert!(b1.binary_search(f).is_ok() && b2.binary_search(f).is_ok());
    }
    // no hanging nodes: every node of the union's boundary is on the outer surface
    let mut all = t1.clone();
    all.extend_from_slice(&t2);
    assert_eq!(boundary_faces(&all), sorted_tris(&m, &[1, 3]));
}

/// The same two boxes under one compound over all three surfaces
/// (`Compound Surface{Surface{:}}`): they meet at the shared face's rim,
/// edges of three triangles, so the compound is remeshed in parts that meet
/// node to node there (`remesh/multi/junctions.rs`); both loops close, the new
/// shared face bounds both volumes, and they still fill one unit each.
#[test]
fn one_compound_over_solids_sharing_a_face_is_remeshed_in_parts_that_fill_both_volumes() {
    let dir = tempfile::tempdir().unwrap();
    write_two_boxes(dir.path());
    let m = mesh3(
        dir.path(),
        "Mesh.MeshSizeFactor = 0.5; Merge \"two.stl\"; Compound Surface{Surface{:}};\
         Surface Loop(1) = {1, 2}; Surface Loop(2) = {-2, 3}; Volume(1) = {1}; Volume(2) = {2};",
    );
    let (t1, t2) = (tets_of(&m, 1), tets_of(&m, 2));
    assert_positive(&m, &t1);
    assert_positive(&m, &t2);
    for t in [&t1, &t2] {
        assert!(
            (volume_of(&m, t) - 1.0).abs() < 1e-3,
            "{}",
            volume_of(&m, t)
        );
    }
    let shared = sorted_tris(&m, &[2]);
    // remeshed: not the input's 18 triangles of the shared face
    assert!(shared.len() > 50, "{}", shared.len());
    let (b1, b2) = (boundary_faces(&t1), boundary_faces(&t2));
    for f in &shared {
        assert!(b1.binary_search(f).is_ok() && b2.binary_search(f).is_ok());
    }
    let mut all = t1.clone();
    all.extend_from_slice(&t2);
    assert_eq!(boundary_faces(&all), sorted_tris(&m, &[1, 3]));
}

#[test]
fn seed_script_with_3_writes_a_valid_tet_mesh() {
    let dir = tempfile::tempdir().unwrap();
    write_shape(&dir.path().join("sphere.stl"), &shapes::icosphere(1.0, 2));
    std::fs::write(
        dir.path().join("seed.geo"),
        "Merge \"sphere.stl\";\nCompound Surface(100) = {1};\nSurface Loop(2) = {100};\nVolume(3) = {2};\n",
    )
    .unwrap();
    let o = run_cli(&["seed.geo", "-3", "-o", "out.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let m = harmesh::io::msh_read::parse_msh(
        &std::fs::read_to_string(dir.path().join("out.msh")).unwrap(),
    )
    .unwrap();
    assert!(!m.tetrahedra.is_empty());
    // the compound is remeshed (0.1 x diagonal: about 240 triangles, not the input's 320)
    assert!(
        (150..320).contains(&m.triangles.len()),
        "{}",
        m.triangles.len()
    );
    for t in &m.tetrahedra {
        let p = t.map(|i| m.nodes[i as usize]);
        assert!(
            tet_volume(p[0], p[1], p[2], p[3]) > 0.0,
            "MSH tets must be positively oriented"
        );
    }
}

/// One loop over solids that share a face bounds both: each is filled on
/// its own (`mesh::cells`), the two meet face to face at the wall, and
/// the info line says so.
#[test]
fn one_loop_over_two_solids_sharing_a_face_fills_both() {
    let dir = tempfile::tempdir().unwrap();
    write_two_boxes(dir.path());
    std::fs::write(
        dir.path().join("v.geo"),
        "Merge \"two.stl\"; Surface Loop(1) = {1, 2, 3}; Volume(1) = {1};",
    )
    .unwrap();
    let o = run_cli(&["v.geo", "-3", "-o", "out.msh", "-v", "4"], dir.path());
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("Surface Loop 1 bounds 2 solids that share walls"),
        "{err}"
    );
    let m = mesh3(
        dir.path(),
        "Merge \"two.stl\"; Surface Loop(1) = {1, 2, 3}; Volume(1) = {1};",
    );
    let tets = tets_of(&m, 1);
    assert!((volume_of(&m, &tets) - 2.0).abs() < 1e-12);
    assert_meet_at_the_wall(&tets, &sorted_tris(&m, &[1, 3]), &sorted_tris(&m, &[2]));
}

/// Every face of `tets` is inside (two tetrahedra), on the outer surface
/// `outer` (one) or on the wall `wall` (two: one on each side), as sorted
/// node triples: the solids meet node to node at the wall.
fn assert_meet_at_the_wall(tets: &[[u32; 4]], outer: &[[u32; 3]], wall: &[[u32; 3]]) {
    assert_eq!(boundary_faces(tets), outer);
    let mut count: HashMap<[u32; 3], usize> = HashMap::new();
    for t in tets {
        for skip in 0..4 {
            let mut f: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| t[k]).collect();
            f.sort_unstable();
            *count.entry([f[0], f[1], f[2]]).or_default() += 1;
        }
    }
    assert!(!wall.is_empty());
    for f in wall {
        assert_eq!(count.get(f), Some(&2), "wall face {f:?}");
    }
}

/// Two boxes in one binary STL, the face between them given once (as a
/// segmentation of two touching organs exports them), through the seed
/// script: Merge keeps the wall, the compound is remeshed in parts that
/// meet at its rim, and the one loop fills both solids: the tetrahedra
/// fill the volume the outer surface encloses and meet node to node at the
/// wall.
#[test]
fn two_solids_in_one_stl_sharing_a_wall_are_filled_through_the_seed_script() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = shapes::box_surface([0.0; 3], [1.0; 3], 6);
    let (b, _) = shapes::box_surface([0.0, 0.0, 1.0], [1.0, 1.0, 2.0], 6);
    write_shape(&dir.path().join("organs.stl"), &shapes::union(&a, &b));
    let m = mesh3(
        dir.path(),
        "Merge \"organs.stl\"; Mesh.MeshSizeMax = 0.2; Compound Surface(100) = {1};\
         Surface Loop(2) = {100}; Volume(3) = {2};",
    );
    let faces: Vec<[u32; 3]> = m
        .blocks
        .iter()
        .filter(|b| b.etype == ElementType::Triangle3 && b.tag == 100)
        .flat_map(|b| b.elements().map(|e| [e[0], e[1], e[2]]))
        .collect();
    let on_wall = |f: &[u32; 3]| {
        f.iter()
            .all(|&v| (m.nodes[v as usize][2] - 1.0).abs() < 1e-9)
    };
    let (wall, outer): (Vec<[u32; 3]>, Vec<[u32; 3]>) = faces.iter().partition(|f| on_wall(f));
    assert!(wall.len() > 20, "{}", wall.len());
    let enclosed: f64 = outer
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| m.nodes[v as usize]);
            tet_volume([0.0; 3], a, b, c)
        })
        .sum();
    let tets = tets_of(&m, 3);
    assert_positive(&m, &tets);
    assert!((volume_of(&m, &tets) - enclosed).abs() < 1e-9 * enclosed);
    let sorted = |tris: &[[u32; 3]]| {
        let mut v: Vec<[u32; 3]> = tris
            .iter()
            .map(|t| {
                let mut t = *t;
                t.sort_unstable();
                t
            })
            .collect();
        v.sort_unstable();
        v
    };
    assert_meet_at_the_wall(&tets, &sorted(&outer), &sorted(&wall));
}

#[test]
fn open_surface_is_named_with_its_boundary_loops() {
    let dir = fixture_dir();
    std::fs::write(
        dir.path().join("v.geo"),
        "Merge \"tube.stl\"; Surface Loop(1) = {1}; Volume(1) = {1};",
    )
    .unwrap();
    let o = run_cli(&["v.geo", "-3", "-o", "out.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("Surface Loop 1 is not closed: 2 boundary loop(s)"),
        "{err}"
    );
    assert!(
        err.contains("16 edges around (0.0000, 0.0000, 0.0000)"),
        "{err}"
    );
    assert!(!dir.path().join("out.msh").exists());
}

#[test]
fn missing_tetgen_says_how_to_install_it() {
    let dir = tempfile::tempdir().unwrap();
    write_shape(&dir.path().join("ball.stl"), &shapes::icosphere(1.0, 1));
    std::fs::write(
        dir.path().join("v.geo"),
        "Merge \"ball.stl\"; Surface Loop(1) = {1}; Volume(1) = {1};",
    )
    .unwrap();
    let o = harmesh()
        .args(["v.geo", "-3", "-o", "out.msh"])
        .current_dir(dir.path())
        .env("HARMESH_TETGEN", "/nonexistent/tetgen")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("tetgen not found") && err.contains("apt-get install tetgen"),
        "{err}"
    );
    assert!(!dir.path().join("out.msh").exists());
}

#[test]
fn self_intersecting_surface_is_reported() {
    // two overlapping closed spheres given as one surface loop
    let dir = tempfile::tempdir().unwrap();
    let a = shapes::icosphere(1.0, 2);
    let mut b = shapes::icosphere(1.0, 2);
    for p in b.nodes.iter_mut() {
        p[0] += 0.8;
    }
    let mut both = a.clone();
    let off = both.nodes.len() as u32;
    both.nodes.extend_from_slice(&b.nodes);
    both.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + off)));
    write_shape(&dir.path().join("x.stl"), &both);
    std::fs::write(
        dir.path().join("v.geo"),
        "Merge \"x.stl\"; Surface Loop(1) = {1}; Volume(1) = {1};",
    )
    .unwrap();
    let o = run_cli(&["v.geo", "-3", "-o", "out.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("intersects itself"), "{err}");
    assert!(err.contains("log:"), "{err}");
    assert!(!dir.path().join("out.msh").exists());
}
