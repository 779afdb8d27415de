//! Writes a generated test surface as a binary STL:
//! `cargo run --example write_shape -- icosphere OUT.stl [levels]` (also: torus, double_torus, cylinder, ytube, sphere).

use harmesh::mesh::shapes;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!(
            "usage: write_shape icosphere|torus|double_torus|cylinder|ytube|bifurcation|sphere OUT.stl [level]"
        );
        std::process::exit(2);
    }
    let level: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let s = match args[1].as_str() {
        "icosphere" => shapes::icosphere(1.0, level),
        "torus" => shapes::torus(2.0, 0.5, 8 * level, 3 * level),
        "double_torus" => shapes::double_torus(4 * level),
        "cylinder" => shapes::open_cylinder(1.0, 40.0, 8 * level, 32 * level),
        "ytube" => shapes::y_tube(4 * level),
        "bifurcation" => shapes::bifurcation(4 * level),
        _ => shapes::uv_sphere(1.0, 4 * level, 8 * level),
    };
    std::fs::write(&args[2], harmesh::io::stl::to_bytes(&s)).expect("write");
    println!("{}: {} triangles", args[2], s.triangles.len());
}
