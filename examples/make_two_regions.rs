//! Writes `examples/two_regions/phantom.stl`: an ellipsoid "organ" (120 ×
//! 70 × 60) parted by an internal wall into two regions, as three STL solids
//! that share their nodes along the rim of the wall: the upper shell, the
//! wall, the lower shell. The shells are a latitude–longitude grid, so their
//! triangles are as poor near the poles as a segmentation's; the wall is a
//! disk of rings. Ellipsoid axes scale a unit sphere.
//!
//! Run with `cargo run --example make_two_regions`.

use harmesh::mesh::shapes::uv_sphere;

fn main() {
    let (n_lat, n_lon, rings) = (16, 32, 4);
    let axes = [60.0, 35.0, 30.0];
    let sphere = uv_sphere(1.0, n_lat, n_lon);
    let mut nodes: Vec<[f64; 3]> = sphere
        .nodes
        .iter()
        .map(|p| [0, 1, 2].map(|k| p[k] * axes[k]))
        .collect();
    // the equator (z = 0) is latitude ring n_lat / 2
    let equator = |j: usize| (1 + (n_lat / 2 - 1) * n_lon + j % n_lon) as u32;
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    for t in &sphere.triangles {
        let z: f64 = t.iter().map(|&v| sphere.nodes[v as usize][2]).sum();
        if z > 0.0 {
            upper.push(*t)
        } else {
            lower.push(*t)
        }
    }
    // the wall: rings r = k / rings (k < rings) inside the equator, and the centre
    let mut ring_ids: Vec<Vec<u32>> = vec![(0..n_lon).map(equator).collect()];
    for k in (1..rings).rev() {
        let r = k as f64 / rings as f64;
        let ids = (0..n_lon)
            .map(|j| {
                let a = 2.0 * std::f64::consts::PI * j as f64 / n_lon as f64;
                nodes.push([axes[0] * r * a.cos(), axes[1] * r * a.sin(), 0.0]);
                (nodes.len() - 1) as u32
            })
            .collect();
        ring_ids.push(ids);
    }
    nodes.push([0.0, 0.0, 0.0]);
    let centre = (nodes.len() - 1) as u32;
    // facing -z: outward from the upper region (Surface Loop {1, 2})
    let mut wall = Vec::new();
    for w in ring_ids.windows(2) {
        let (out, inn) = (&w[0], &w[1]);
        for j in 0..n_lon {
            let (a, b) = (out[j], out[(j + 1) % n_lon]);
            let (c, d) = (inn[j], inn[(j + 1) % n_lon]);
            wall.push([a, c, b]);
            wall.push([b, c, d]);
        }
    }
    let last = ring_ids.last().expect("rings");
    for j in 0..n_lon {
        wall.push([last[j], centre, last[(j + 1) % n_lon]]);
    }
    let mut text = String::new();
    for (name, tris) in [
        ("upper_shell", &upper),
        ("wall", &wall),
        ("lower_shell", &lower),
    ] {
        text += &format!("solid {name}\n");
        for t in tris.iter() {
            text += " facet normal 0 0 0\n  outer loop\n";
            for &v in t {
                let p = nodes[v as usize];
                text += &format!("   vertex {:.6} {:.6} {:.6}\n", p[0], p[1], p[2]);
            }
            text += "  endloop\n endfacet\n";
        }
        text += &format!("endsolid {name}\n");
    }
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/two_regions/phantom.stl");
    std::fs::write(&path, text).expect("write phantom.stl");
    println!(
        "{}: {} + {} + {} triangles",
        path.display(),
        upper.len(),
        wall.len(),
        lower.len()
    );
}
