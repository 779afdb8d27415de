//! Writes `examples/phantom/phantom.stl`: a genus-2 closed surface about the size
//! of the paper's skull (diagonal ~1.1), made by marching tetrahedra so that
//! its triangles are as poor as those of a segmented CT scan.
//!
//! Run with `cargo run --example make_phantom`.

use harmesh::mesh::shapes::{implicit, torus_fn};

fn main() {
    let s = 0.22; // scale: overall diagonal about 1.1
    let f = |p: [f64; 3]| {
        let q = [p[0] / s, p[1] / s, p[2] / s];
        let base =
            torus_fn(q, [-1.0, 0.0, 0.0], 1.0, 0.45).min(torus_fn(q, [1.0, 0.0, 0.0], 1.0, 0.45));
        // gentle bumps, like bone relief
        base + 0.04 * (3.0 * q[0]).sin() * (4.0 * q[1]).cos()
    };
    let shape = implicit(
        f,
        [-2.7 * s, -1.7 * s, -0.7 * s],
        [2.7 * s, 1.7 * s, 0.7 * s],
        [45, 29, 13],
    );
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/phantom/phantom.stl");
    std::fs::write(&path, harmesh::io::stl::to_bytes(&shape)).expect("write phantom.stl");
    println!("{}: {} triangles", path.display(), shape.triangles.len());
}
