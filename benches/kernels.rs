//! Micro-benchmarks of the hot kernels, so that regressions show up:
//! `cargo bench --bench kernels` (criterion; reports go to target/criterion).
//!
//! Inputs are generated (icospheres, a hemisphere, a disk of points), so the
//! figures do not depend on ../shared.

use criterion::{black_box, criterion_group, criterion_main, Criterion};

use harmesh::io::stl::parse_stl;
use harmesh::mesh::grid::cell_size;
use harmesh::mesh::planar::{triangulate, ChartPoints};
use harmesh::mesh::shapes::{icosphere, Shape};
use harmesh::mesh::weld::weld;
use harmesh::model::Point;
use harmesh::remesh::charts::harmonic::{map_to_disk, Weights};
use harmesh::remesh::charts::linsolve::{solve, Kind};
use harmesh::remesh::charts::partition::split;
use harmesh::remesh::kernel::project::SurfaceProjector;

/// The lower half of an icosphere: a topological disk (nodes renumbered, as
/// the atlas hands charts to the map).
fn hemisphere(levels: usize) -> Shape {
    let s = icosphere(1.0, levels);
    let mut new_id = vec![u32::MAX; s.nodes.len()];
    let mut nodes = Vec::new();
    let triangles: Vec<[u32; 3]> = s
        .triangles
        .iter()
        .filter(|t| t.iter().map(|&v| s.nodes[v as usize][2]).sum::<f64>() < 0.0)
        .map(|t| {
            t.map(|v| {
                if new_id[v as usize] == u32::MAX {
                    new_id[v as usize] = nodes.len() as u32;
                    nodes.push(s.nodes[v as usize]);
                }
                new_id[v as usize]
            })
        })
        .collect();
    Shape { nodes, triangles }
}

/// A deterministic pseudo-random sequence in [0, 1).
fn uniform(n: usize, mut seed: u64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

fn stl_and_weld(c: &mut Criterion) {
    let s = icosphere(1.0, 6); // 81,920 triangles
    let bytes = harmesh::io::stl::to_bytes(&s);
    c.bench_function("stl parse 82k triangles", |b| {
        b.iter(|| parse_stl(black_box(&bytes)).unwrap())
    });
    let corners: Vec<Point> = s
        .triangles
        .iter()
        .flat_map(|t| t.map(|v| s.nodes[v as usize]))
        .collect();
    c.bench_function("weld 246k corners", |b| {
        b.iter(|| weld(black_box(&corners), 1e-9))
    });
}

fn partition(c: &mut Criterion) {
    let s = icosphere(1.0, 5); // 20,480 triangles
    c.bench_function("dual graph + METIS, 20k triangles into 8", |b| {
        b.iter(|| split(black_box(&s.nodes), black_box(&s.triangles), 8).unwrap())
    });
}

fn solves(c: &mut Criterion) {
    // the 5-point Laplacian of a 150 × 150 grid plus the identity: SPD
    let n = 150;
    let id = |i: usize, j: usize| i * n + j;
    let mut entries = Vec::new();
    for i in 0..n {
        for j in 0..n {
            entries.push((id(i, j), id(i, j), 5.0));
            if i + 1 < n {
                entries.push((id(i + 1, j), id(i, j), -1.0));
                entries.push((id(i, j), id(i + 1, j), -1.0));
            }
            if j + 1 < n {
                entries.push((id(i, j + 1), id(i, j), -1.0));
                entries.push((id(i, j), id(i, j + 1), -1.0));
            }
        }
    }
    let rhs = vec![uniform(n * n, 1), uniform(n * n, 2)];
    c.bench_function("sparse Cholesky, 22.5k unknowns, 2 right-hand sides", |b| {
        b.iter(|| solve(n * n, black_box(&entries), black_box(&rhs), Kind::Spd).unwrap())
    });
    let h = hemisphere(5);
    c.bench_function("harmonic disk map, hemisphere of 10k triangles", |b| {
        b.iter(|| {
            map_to_disk(
                black_box(&h.nodes),
                black_box(&h.triangles),
                Weights::Harmonic,
            )
            .unwrap()
        })
    });
}

fn point_location(c: &mut Criterion) {
    let s = icosphere(1.0, 5);
    let projector = SurfaceProjector::new(
        &s.nodes,
        &s.triangles,
        cell_size(&s.nodes, &s.triangles, 0.0),
    );
    let r = uniform(30_000, 3);
    let queries: Vec<Point> = r
        .chunks(3)
        .map(|x| {
            let p = [x[0] - 0.5, x[1] - 0.5, x[2] - 0.5];
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt().max(1e-9);
            let radius = 1.0 + 0.01 * (x[0] - 0.5);
            p.map(|c| c * radius / l)
        })
        .collect();
    c.bench_function(
        "closest point on a 20k-triangle surface, 10k queries",
        |b| {
            b.iter(|| {
                queries
                    .iter()
                    .map(|&q| projector.project(q, None).distance)
                    .sum::<f64>()
            })
        },
    );
}

fn planar(c: &mut Criterion) {
    // a unit disk: 400 boundary points as constraints, ~7,500 jittered interior points
    let m = 400;
    let mut uv: Vec<[f64; 2]> = (0..m)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / m as f64;
            [a.cos(), a.sin()]
        })
        .collect();
    let segments: Vec<[usize; 2]> = (0..m).map(|k| [k, (k + 1) % m]).collect();
    let g = 100;
    let jitter = uniform(2 * g * g, 4);
    for i in 0..g {
        for j in 0..g {
            let u =
                -1.0 + 2.0 * (i as f64 + 0.5 + 0.3 * (jitter[2 * (i * g + j)] - 0.5)) / g as f64;
            let v = -1.0
                + 2.0 * (j as f64 + 0.5 + 0.3 * (jitter[2 * (i * g + j) + 1] - 0.5)) / g as f64;
            if u * u + v * v < 0.97 {
                uv.push([u, v]);
            }
        }
    }
    let points = ChartPoints {
        ids: (0..uv.len() as u32).collect(),
        uv,
        segments,
    };
    c.bench_function("constrained Delaunay of a chart, 8k points", |b| {
        b.iter(|| triangulate(black_box(&points), 1.0).unwrap())
    });
}

criterion_group!(
    kernels,
    stl_and_weld,
    partition,
    solves,
    point_location,
    planar
);
criterion_main!(kernels);
