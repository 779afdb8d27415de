//! Vessels for CFD (the Centerline field): caps, groups, the lumen volume,
//! prism layers inward and outward, computed centerlines, on generated
//! vessels and on Gmsh 2.16's own aorta benchmark.

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::*;
use harmesh::io::msh_read::{parse_msh, ReadMesh};

fn read(path: &Path) -> ReadMesh {
    parse_msh(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Physical names of an MSH 4.1 file: (dim, tag, name).
fn physical_names(path: &Path) -> Vec<(u8, i32, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let Some(block) = text.split("$PhysicalNames\n").nth(1) else {
        return Vec::new();
    };
    block
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with('$'))
        .map(|l| {
            let mut w = l.splitn(3, ' ');
            let dim = w.next().unwrap().parse().unwrap();
            let tag = w.next().unwrap().parse().unwrap();
            (dim, tag, w.next().unwrap().trim_matches('"').to_string())
        })
        .collect()
}

fn sorted<const N: usize>(mut f: [u32; N]) -> Vec<u32> {
    f.sort_unstable();
    f.to_vec()
}

/// The faces used by one cell only (the volume's boundary), as sorted node
/// lists; panics if a face is shared by more than two cells (cells that do
/// not conform).
fn boundary_faces(m: &ReadMesh) -> HashMap<Vec<u32>, usize> {
    let mut count: HashMap<Vec<u32>, usize> = HashMap::new();
    for t in &m.tetrahedra {
        for f in [
            [t[0], t[1], t[2]],
            [t[0], t[1], t[3]],
            [t[0], t[2], t[3]],
            [t[1], t[2], t[3]],
        ] {
            *count.entry(sorted(f)).or_default() += 1;
        }
    }
    for p in &m.prisms {
        *count.entry(sorted([p[0], p[1], p[2]])).or_default() += 1;
        *count.entry(sorted([p[3], p[4], p[5]])).or_default() += 1;
        for k in 0..3 {
            let j = (k + 1) % 3;
            *count
                .entry(sorted([p[k], p[j], p[j + 3], p[k + 3]]))
                .or_default() += 1;
        }
    }
    assert!(
        count.values().all(|&c| c <= 2),
        "a face of three or more cells"
    );
    count.retain(|_, c| *c == 1);
    count
}

fn kappa_min(m: &ReadMesh) -> f64 {
    harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles)
        .into_iter()
        .fold(1.0, f64::min)
}

fn example_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/vessel")
}

#[test]
fn the_bundled_bifurcation_gets_a_lumen_of_prism_layers_and_tetrahedra_that_conform() {
    let out = tempfile::tempdir().unwrap();
    let target = out.path().join("bif.msh");
    let o = harmesh()
        .arg(example_dir().join("lumen.geo"))
        .args(["-3", "-o"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let m = read(&target);
    let names: Vec<String> = physical_names(&target).into_iter().map(|p| p.2).collect();
    for n in ["wall", "inlet", "outlets", "lumenVolume"] {
        assert!(names.contains(&n.to_string()), "{names:?}");
    }
    assert_eq!(m.prisms.len() % 3, 0, "three layers over the wall");
    assert!(!m.prisms.is_empty() && !m.tetrahedra.is_empty());
    assert_eq!(
        harmesh::vessel::layers::inverted_prisms(&m.nodes, &m.prisms.concat()),
        0
    );
    // the volume's boundary is exactly the wall, the caps and the layers' rings
    let boundary = boundary_faces(&m);
    let mut surface: HashMap<Vec<u32>, usize> = HashMap::new();
    for t in &m.triangles {
        *surface.entry(sorted(*t)).or_default() += 1;
    }
    for q in &m.quadrangles {
        *surface.entry(sorted(*q)).or_default() += 1;
    }
    assert_eq!(boundary.len(), surface.len());
    assert!(surface.keys().all(|f| boundary.contains_key(f)));
    // quality of the written triangles (wall and caps) and of the tetrahedra
    assert!(kappa_min(&m) >= 0.7, "{}", kappa_min(&m));
    let gmin = m
        .tetrahedra
        .iter()
        .map(|t| {
            let [a, b, c, d] = t.map(|v| m.nodes[v as usize]);
            harmesh::mesh::quality::gamma(a, b, c, d)
        })
        .fold(1.0, f64::min);
    assert!(gmin >= 0.25, "gamma min {gmin}");
}

#[test]
fn the_wall_extruded_outward_is_a_volume_of_valid_prisms_with_its_rings() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        example_dir().join("bifurcation.stl"),
        dir.path().join("b.stl"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("w.geo"),
        "Merge \"b.stl\";\nField[1] = Centerline;\nField[1].nbPoints = 16;\nField[1].reMesh = 1;\n\
         Field[1].closeVolume = 1;\nField[1].extrudeWall = 1;\nField[1].nbElemLayer = 2;\nField[1].hLayer = 0.25;\n\
         Field[1].run;\nBackground Field = 1;\n",
    )
    .unwrap();
    let o = run_cli(&["w.geo", "-3", "-o", "w.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let path = dir.path().join("w.msh");
    let m = read(&path);
    let names: Vec<(u8, i32, String)> = physical_names(&path);
    for (dim, tag, name) in [
        (2, 5, "outerWall"),
        (3, 6, "wallVolume"),
        (2, 7, "inletRing"),
        (2, 8, "outletRings"),
    ] {
        assert!(names.contains(&(dim, tag, name.to_string())), "{names:?}");
    }
    assert_eq!(
        harmesh::vessel::layers::inverted_prisms(&m.nodes, &m.prisms.concat()),
        0
    );
    // 2 layers: every wall triangle (surface 1) is the bottom of a column of two prisms
    let wall_tris = m.triangle_entity.iter().filter(|&&e| e == 1).count();
    assert!(wall_tris > 0);
    assert_eq!(m.prisms.len(), 2 * wall_tris);
    // the rings: one quad per rim edge and layer
    assert!(!m.quadrangles.is_empty());
}

#[test]
fn the_size_along_a_tube_is_two_pi_r_over_nb_points_from_a_centerline_file() {
    let dir = tempfile::tempdir().unwrap();
    let tube = harmesh::mesh::shapes::open_cylinder(1.0, 8.0, 48, 60);
    write_shape(&dir.path().join("tube.stl"), &tube);
    // the axis, as VMTK writes centerlines, with a constant radius array
    let mut vtk = String::from(
        "# vtk DataFile Version 3.0\nvtk output\nASCII\nDATASET POLYDATA\nPOINTS 9 float\n",
    );
    for i in 0..9 {
        vtk += &format!("0 0 {i}\n");
    }
    vtk += "LINES 1 10\n9 0 1 2 3 4 5 6 7 8\nPOINT_DATA 9\nFIELD FieldData 1\nMaximumInscribedSphereRadius 1 9 double\n";
    vtk += &"1 ".repeat(9);
    vtk += "\n";
    std::fs::write(dir.path().join("axis.vtk"), vtk).unwrap();
    std::fs::write(
        dir.path().join("t.geo"),
        "Merge \"tube.stl\";\nField[1] = Centerline;\nField[1].FileName = \"axis.vtk\";\nField[1].nbPoints = 20;\n\
         Field[1].reMesh = 1;\nField[1].run;\nBackground Field = 1;\n",
    )
    .unwrap();
    let o = run_cli(&["t.geo", "-2", "-o", "t.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let m = read(&dir.path().join("t.msh"));
    let mut lengths: Vec<f64> = m
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| harmesh::mesh::vec3::dist(m.nodes[a as usize], m.nodes[b as usize]))
        .collect();
    lengths.sort_by(f64::total_cmp);
    let median = lengths[lengths.len() / 2];
    let expected = 2.0 * std::f64::consts::PI * 1.0 / 20.0;
    assert!(
        (median / expected - 1.0).abs() < 0.15,
        "median edge {median}, expected {expected}"
    );
}

#[test]
fn a_missing_centerline_file_is_replaced_by_the_one_with_the_other_extension() {
    let dir = tempfile::tempdir().unwrap();
    let tube = harmesh::mesh::shapes::open_cylinder(1.0, 6.0, 32, 30);
    write_shape(&dir.path().join("tube.stl"), &tube);
    // the axis as MSH line elements; the script asks for axis.vtk
    let mut msh = String::from("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n7\n");
    for i in 0..7 {
        msh += &format!("{} 0 0 {i}\n", i + 1);
    }
    msh += "$EndNodes\n$Elements\n6\n";
    for i in 0..6 {
        msh += &format!("{} 1 2 1 1 {} {}\n", i + 1, i + 1, i + 2);
    }
    msh += "$EndElements\n";
    std::fs::write(dir.path().join("axis.msh"), msh).unwrap();
    std::fs::write(
        dir.path().join("t.geo"),
        "Merge \"tube.stl\";\nField[1] = Centerline;\nField[1].FileName = \"axis.vtk\";\nField[1].reMesh = 1;\n\
         Field[1].closeVolume = 1;\nField[1].run;\nBackground Field = 1;\n",
    )
    .unwrap();
    let o = run_cli(&["t.geo", "-2", "-o", "t.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("axis.msh' is read instead"),
        "{}",
        stderr(&o)
    );
    // wall and two caps close the tube
    let m = read(&dir.path().join("t.msh"));
    let topo = harmesh::mesh::topology::EdgeTopology::build(&m.triangles);
    assert_eq!(topo.boundary_edges().count(), 0);
    // with neither file, a located error
    std::fs::remove_file(dir.path().join("axis.msh")).unwrap();
    let o = run_cli(&["t.geo", "-2", "-o", "u.msh"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("t.geo:3:"), "{}", stderr(&o));
}

#[test]
fn gmsh_216_aorta_benchmark_makes_a_closed_lumen_with_its_groups() {
    let script = shared_dir().join("peer/gmsh/2.16/centerlines/aorta_centerlines.geo");
    let out = tempfile::tempdir().unwrap();
    let target = out.path().join("a.msh");
    let o = harmesh()
        .arg(&script)
        .args(["-3", "-o"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // RecombineAll = 1 is said to have no effect
    assert!(stderr(&o).contains("Mesh.RecombineAll"), "{}", stderr(&o));
    let m = read(&target);
    let names = physical_names(&target);
    assert!(names.contains(&(2, 1, "wall".into())));
    assert!(names.contains(&(2, 2, "inlet".into())));
    assert!(names.contains(&(2, 3, "outlets".into())));
    assert!(names.contains(&(3, 4, "lumenVolume".into())));
    let boundary = boundary_faces(&m);
    assert_eq!(boundary.len(), m.triangles.len());
    assert!(kappa_min(&m) >= 0.7);
}

#[test]
fn flow_extensions_lengthen_each_end_by_the_radii_asked_before_capping() {
    let dir = tempfile::tempdir().unwrap();
    let tube = harmesh::mesh::shapes::open_cylinder(1.0, 6.0, 32, 30);
    write_shape(&dir.path().join("tube.stl"), &tube);
    std::fs::write(
        dir.path().join("t.geo"),
        "Merge \"tube.stl\";\nField[1] = Centerline;\nField[1].nbPoints = 16;\nField[1].reMesh = 1;\n\
         Field[1].closeVolume = 1;\nField[1].FlowExtension = 2;\nField[1].run;\nBackground Field = 1;\n",
    )
    .unwrap();
    let o = run_cli(&["t.geo", "-3", "-o", "t.msh"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 open end(s) extended by 2 radii"),
        "{}",
        stderr(&o)
    );
    let m = read(&dir.path().join("t.msh"));
    let zs: Vec<f64> = m
        .triangles
        .iter()
        .flatten()
        .map(|&v| m.nodes[v as usize][2])
        .collect();
    let (lo, hi) = zs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    // a 32-gon's area has a radius just under 1: each end moves out by about 2
    assert!(
        (lo + 2.0).abs() < 0.05 && (hi - 8.0).abs() < 0.05,
        "{lo} {hi}"
    );
    assert_eq!(boundary_faces(&m).len(), m.triangles.len());
}
