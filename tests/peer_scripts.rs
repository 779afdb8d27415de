//! Golden test: every Gmsh script of `../shared/peer/gmsh/` (Gmsh 2.5, 2.16 and
//! 4.15 dialects) runs unmodified through harmesh.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use harmesh::io::msh_read::parse_msh;

fn peer() -> PathBuf {
    let p = shared_dir().join("peer/gmsh");
    assert!(p.is_dir(), "../shared/peer/gmsh is missing: these tests need the shared material next to the repository");
    p
}

/// `harmesh stats --json` of a mesh file.
fn stats_json(path: &std::path::Path) -> serde_json::Value {
    let o = harmesh()
        .args(["stats", "--json"])
        .arg(path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn geo_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            geo_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "geo") {
            out.push(p);
        }
    }
}

/// Expected outcome of `harmesh SCRIPT -2`.
#[derive(Clone, Copy)]
enum Expect {
    /// A Compound Surface script, whose output is checked for quality (κ mean
    /// ≥ 0.9; the targets are measured by scripts/check-remesh) instead of a count.
    Remeshed,
    /// This many triangles written.
    Triangles(usize),
    /// Meshed, no count checked.
    Meshed,
}
use Expect::*;

const EXPECTED: &[(&str, Expect)] = &[
    ("2.16/stl/skull.geo", Remeshed),
    ("2.16/stl/pelvis.geo", Remeshed),
    ("2.16/stl/artery.geo", Remeshed),
    ("2.16/stl/implant.geo", Remeshed),
    ("2.16/stl/BifurcationRemeshCurvature.geo", Remeshed),
    ("2.16/stl/multi_solid.geo", Triangles(376)),
    ("2.16/stl/sp2tmp01.geo", Triangles(353)),
    ("2.5/stl/skull.geo", Remeshed),
    ("2.5/stl/pelvis.geo", Remeshed),
    ("2.5/stl/artery.geo", Remeshed),
    ("4.15/tutorials/t13.geo", Meshed),
    ("4.15/extrude/aorta.geo", Remeshed),
    // everything is commented out: nothing to mesh, nothing written
    ("4.15/extrude/sphere_discrete.geo", Triangles(0)),
    ("2.16/centerlines/aorta_centerlines.geo", Remeshed),
    ("2.16/centerlines/bypass_centerlines.geo", Remeshed),
    ("2.16/centerlines/carotid_centerlines.geo", Remeshed),
    ("2.16/centerlines/cerebral_centerlines.geo", Remeshed),
    ("2.16/centerlines/patient_centerlines.geo", Remeshed),
];

#[test]
fn every_peer_script_runs_with_2() {
    let root = peer();
    let mut files = Vec::new();
    geo_files(&root, &mut files);
    files.sort();
    assert!(files.len() >= EXPECTED.len(), "{files:?}");
    let out = tempfile::tempdir().unwrap();
    for f in &files {
        let rel = f.strip_prefix(&root).unwrap().to_string_lossy().to_string();
        let expected = EXPECTED.iter().find(|(p, _)| *p == rel);
        let expected = expected
            .unwrap_or_else(|| panic!("new peer script {rel}: add it to EXPECTED"))
            .1;
        let target = out.path().join("out.msh");
        let _ = std::fs::remove_file(&target);
        let o = harmesh()
            .arg(f)
            .arg("-2")
            .arg("-o")
            .arg(&target)
            .arg("-v")
            .arg("2")
            .output()
            .unwrap();
        assert!(!stderr(&o).contains("panicked"), "{rel}: {}", stderr(&o));
        assert!(o.status.success(), "{rel}: {}", stderr(&o));
        let m = parse_msh(&std::fs::read_to_string(&target).unwrap()).unwrap();
        match expected {
            Remeshed => {
                let ks = harmesh::mesh::quality::triangle_kappas(&m.nodes, &m.triangles);
                let mean = ks.iter().sum::<f64>() / ks.len().max(1) as f64;
                assert!(mean >= 0.9, "{rel}: kappa mean {mean}");
            }
            Triangles(n) => assert_eq!(m.triangles.len(), n, "{rel}"),
            Meshed => {}
        }
    }
}

#[test]
fn skull_216_keeps_entity_200_and_physical_501() {
    let out = tempfile::tempdir().unwrap();
    let target = out.path().join("s.msh");
    let o = harmesh()
        .arg(peer().join("2.16/stl/skull.geo"))
        .args(["-2", "-o"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&target).unwrap();
    let entities = text.split("$Entities\n").nth(1).unwrap();
    // 0 points, 0 curves, 1 surface (tag 200, in physical 501)
    assert!(entities.starts_with("0 0 1 0\n200 "), "{entities}");
    assert!(
        entities.lines().nth(1).unwrap().ends_with(" 1 501 0"),
        "{entities}"
    );
}

#[test]
fn volume_scripts_with_3() {
    let out = tempfile::tempdir().unwrap();
    // pelvis builds Volume 301 in Physical Volume 502 (and Physical Surface 501)
    let target = out.path().join("p.msh");
    let o = harmesh()
        .arg(peer().join("2.16/stl/pelvis.geo"))
        .args(["-3", "-o"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&target).unwrap();
    let m = parse_msh(&text).unwrap();
    // remeshed at the script's size (the input has 4334 triangles)
    assert!(m.triangles.len() > 4334, "{}", m.triangles.len());
    assert!(m.tetrahedra.len() > 1000);
    let entities = text.split("$Entities\n").nth(1).unwrap();
    assert!(entities.starts_with("0 0 1 1\n"), "{entities}");
    assert!(
        entities.lines().nth(2).unwrap().contains(" 1 502 1 200"),
        "{entities}"
    );
    // the raw skullU STL intersects itself, and TetGen refuses it; the
    // remeshed compound does not, so the paper's skull script meshes in 3-D
    let o = harmesh()
        .arg(peer().join("2.5/stl/skull.geo"))
        .args(["-3", "-o"])
        .arg(out.path().join("s.msh"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let m = parse_msh(&std::fs::read_to_string(out.path().join("s.msh")).unwrap()).unwrap();
    assert!(m.tetrahedra.len() > 10_000, "{}", m.tetrahedra.len());
}

#[test]
fn the_commented_out_caps_of_gmsh_4s_aorta_example_close_it_into_a_volume() {
    // aorta.geo's commented-out part caps the five ends with Line Loop and
    // Plane Surface and fills the lumen: uncommented, it runs as it is
    let src = std::fs::read_to_string(peer().join("4.15/extrude/aorta.geo")).unwrap();
    let src: String = src
        .lines()
        .map(|l| {
            l.strip_prefix("//")
                .filter(|r| !r.starts_with("Mesh."))
                .unwrap_or(l)
        })
        .collect::<Vec<_>>()
        .join("\n");
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        peer().join("4.15/extrude/aorta2.stl"),
        dir.path().join("aorta2.stl"),
    )
    .unwrap();
    std::fs::write(dir.path().join("aorta.geo"), src).unwrap();
    let o = run_cli(
        &["aorta.geo", "-3", "-o", "a.msh", "-clscale", "0.3"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let m = parse_msh(&std::fs::read_to_string(dir.path().join("a.msh")).unwrap()).unwrap();
    let topo = harmesh::mesh::topology::EdgeTopology::build(&m.triangles);
    assert_eq!(
        topo.boundary_edges().count(),
        0,
        "five caps close the aorta"
    );
    assert!(m.tetrahedra.len() > 1000, "{}", m.tetrahedra.len());
    for cap in [61, 63, 65, 67, 69] {
        assert!(m.triangle_entity.contains(&cap), "Plane Surface {cap}");
    }
}

/// The hip implant's stem, remeshed at 1 % of the diagonal, used to come out
/// with (u,v) triangles reversed in 3-D and a surface that intersects itself,
/// which TetGen refuses; the reversed triangles now get a point at their (u,v)
/// centroid, and the volume meshes.
#[test]
fn the_remeshed_implant_does_not_fold_and_meshes_in_3d() {
    let out = tempfile::tempdir().unwrap();
    let geo = out.path().join("implant.geo");
    std::fs::write(
        &geo,
        format!(
            "Merge \"{}\";\nCompound Surface(100) = {{Surface{{:}}}};\nSurface Loop(1) = {{100}};\nVolume(1) = {{1}};\n",
            peer().join("2.16/stl/implant.stl").display()
        ),
    )
    .unwrap();
    let target = out.path().join("i.msh");
    let o = harmesh()
        .arg(&geo)
        .args(["-3", "-clscale", "0.1", "-o"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let m = parse_msh(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert!(m.tetrahedra.len() > 1000, "{}", m.tetrahedra.len());
}

/// Gmsh's `object.stl` (4.15 api) is a faceted sphere with a conical groove
/// whose rims are sharp (> 60°) except near its two tips. The rims used to
/// bound nothing: the remesh cut across them and the remesh loop refined a
/// third of the edges for it. Joined across the tips, the groove
/// is a patch of its own, and the first mesh already follows the input.
#[test]
fn object_stl_groove_with_fading_rims_is_a_patch_of_its_own() {
    let out = tempfile::tempdir().unwrap();
    let geo = out.path().join("object.geo");
    std::fs::write(
        &geo,
        format!(
            "Merge \"{}\";\nCompound Surface(100) = {{Surface{{:}}}};\n",
            peer().join("4.15/api/object.stl").display()
        ),
    )
    .unwrap();
    let report = out.path().join("r.json");
    let o = harmesh()
        .arg(&geo)
        .args(["-2", "-clscale", "0.1", "-o"])
        .arg(out.path().join("o.msh"))
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let c = &r["compounds"][0];
    assert_eq!(c["patches"].as_u64(), Some(2), "{c}");
    assert_eq!(c["remeshes"].as_u64(), Some(1), "{c}");
    assert!(c["kappa"]["min"].as_f64().unwrap() >= 0.65, "{c}");
}

/// Compounds remeshed apart meet node to node along the lines they share
/// with each other and with surfaces kept as they are (multi_solid's four
/// surfaces meet along one curve: the output is one component, no
/// boundary). Surfaces 2 and 3 are the same wall given twice (the same 23
/// triangles): they share inner nodes, not a boundary line, and a warning
/// names them with a place. One compound over one closed surface says
/// nothing.
#[test]
fn compounds_remeshed_apart_share_lines_and_overlaps_are_named() {
    let out = tempfile::tempdir().unwrap();
    let run = |script: &str| {
        let geo = out.path().join("s.geo");
        std::fs::write(&geo, script).unwrap();
        let o = harmesh()
            .arg(&geo)
            .args(["-2", "-clscale", "0.2", "-o"])
            .arg(out.path().join("s.msh"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let ms = peer().join("2.16/stl/multi_solid.stl");
    let err = run(&format!(
        "Merge \"{}\";\nCompound Surface{{1}};\nCompound Surface{{2}};\n",
        ms.display()
    ));
    assert!(
        !err.contains("Compound Surface 1 and Compound Surface 2 share"),
        "{err}"
    );
    assert!(
        err.contains("Compound Surface 2 and Surface 3 share 6 input node(s)")
            && err.contains("not be conforming"),
        "{err}"
    );
    let v = stats_json(&out.path().join("s.msh"));
    assert_eq!(
        (&v["components"], &v["boundary_loops"]),
        (&1.into(), &0.into()),
        "{v}"
    );
    let err = run(&format!(
        "Merge \"{}\";\nCompound Surface(100) = {{1}};\n",
        peer().join("2.16/stl/skull.stl").display()
    ));
    assert!(!err.contains("remeshed apart"), "{err}");
}

/// multi_solid.stl under one compound over all its surfaces: two solids and
/// the wall between them (given twice, as surfaces 2 and 3) meet at the
/// wall's rim, edges of three triangles. The compound is remeshed in three
/// parts that meet node to node there, the repeated wall once, with a
/// warning; in place (`Compound Surface{Surface{:}}`) both volumes of the
/// script's loops fill, and as a 2.x compound the one output surface has
/// no boundary, only the rim's edges of three triangles.
#[test]
fn one_compound_over_multi_solid_is_remeshed_in_parts_and_fills_both_volumes() {
    let out = tempfile::tempdir().unwrap();
    let ms = peer().join("2.16/stl/multi_solid.stl");
    let run = |script: &str, dim: &str| {
        let geo = out.path().join("m.geo");
        std::fs::write(&geo, format!("Merge \"{}\";\n{script}", ms.display())).unwrap();
        let o = harmesh()
            .arg(&geo)
            .args([dim, "-clscale", "0.2", "-o"])
            .arg(out.path().join("m.msh"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let err = run(
        "Compound Surface{Surface{:}};\nSurface Loop(1) = {1, 2};\nSurface Loop(2) = {-2, 4};\n\
         Volume(1) = {1};\nVolume(2) = {2};\n",
        "-3",
    );
    assert!(
        err.contains(
            "Surface 3 is the same 23 triangles as Surface 2 (one wall given twice): meshed once"
        ),
        "{err}"
    );
    assert!(err.contains("remeshed in 3 parts, {1}, {2}, {4}"), "{err}");
    assert!(
        err.contains("Volume 1:") && err.contains("Volume 2:"),
        "{err}"
    );
    run("Compound Surface(100) = {Surface{:}};\n", "-2");
    let v = stats_json(&out.path().join("m.msh"));
    assert_eq!(
        (&v["components"], &v["boundary_loops"]),
        (&1.into(), &0.into()),
        "{v}"
    );
    assert!(v["non_manifold_edges"].as_u64().unwrap() > 0, "{v}");
}

/// The 2.16 sp2tmp01 example (three STL surfaces, two volumes sharing the
/// middle one) remeshed surface by surface, by one compound per surface or
/// by Gmsh 4's `ClassifySurfaces; CreateGeometry;`: the three meet node to
/// node along their common curve, so both surface loops close and TetGen
/// fills both volumes (without shared lines the loops are open and `-3`
/// fails).
#[test]
fn a_two_region_model_remeshed_surface_by_surface_fills_both_volumes() {
    let out = tempfile::tempdir().unwrap();
    let dir = peer().join("2.16/stl");
    let merges: String = (1..=3)
        .map(|i| {
            format!(
                "Merge \"{}\";\n",
                dir.join(format!("sp2tmp01_{i}.stl")).display()
            )
        })
        .collect();
    for remesh in [
        "Compound Surface{1};\nCompound Surface{2};\nCompound Surface{3};\n",
        "ClassifySurfaces{Pi, 1, 1, Pi};\nCreateGeometry;\n",
    ] {
        let geo = out.path().join("sp.geo");
        std::fs::write(
            &geo,
            format!(
                "Mesh.CharacteristicLengthFactor = 0.2;\n{merges}Coherence Mesh;\n{remesh}\
                 Surface Loop(1) = {{1, 2}};\nSurface Loop(2) = {{-2, 3}};\n\
                 Volume(1) = {{1}};\nVolume(2) = {{2}};\n"
            ),
        )
        .unwrap();
        let msh = out.path().join("sp.msh");
        let o = harmesh()
            .arg(&geo)
            .args(["-3", "-o"])
            .arg(&msh)
            .output()
            .unwrap();
        assert!(o.status.success(), "{remesh}{}", stderr(&o));
        let err = stderr(&o);
        assert!(!err.contains("not be conforming"), "{err}");
        let volumes = err
            .lines()
            .filter(|l| l.contains("tetrahedra, gamma"))
            .count();
        assert_eq!(volumes, 2, "{err}");
        let v = stats_json(&msh);
        assert_eq!(
            (&v["components"], &v["boundary_loops"]),
            (&1.into(), &0.into()),
            "{v}"
        );
        assert!(v["kappa"]["min"].as_f64().unwrap() > 0.65, "{remesh}{v}");
        assert!(v["gamma"]["min"].as_f64().unwrap() > 0.25, "{remesh}{v}");
    }
}

/// squirrel.stl (a scan, closed, genus 2.5 as counted with its one edge of
/// four triangles): `Mesh.RepairNonManifold = 1` drops the flap folded
/// into the surface there and closes the hole it leaves, so the surface
/// stays closed and is one manifold of genus 2 (it had a boundary loop,
/// and genus 3, when the hole was left open).
#[test]
fn squirrel_repaired_at_its_non_manifold_edge_stays_closed_with_genus_2() {
    let out = tempfile::tempdir().unwrap();
    let geo = out.path().join("s.geo");
    std::fs::write(
        &geo,
        format!(
            "Mesh.RepairNonManifold = 1;\nMerge \"{}\";\n",
            peer().join("2.16/stl/squirrel.stl").display()
        ),
    )
    .unwrap();
    let msh = out.path().join("s.msh");
    let o = harmesh()
        .arg(&geo)
        .args(["-2", "-o"])
        .arg(&msh)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains("2 triangles dropped at non-manifold edges, 1 holes left by them filled"),
        "{}",
        stderr(&o)
    );
    let v = stats_json(&msh);
    assert_eq!(
        (
            &v["triangles"],
            &v["boundary_loops"],
            &v["non_manifold_edges"],
            &v["genus"]
        ),
        (&20000.into(), &0.into(), &0.into(), &2.0.into()),
        "{v}"
    );
}
