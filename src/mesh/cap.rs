//! A cap over a closed loop of points (the open end of a vessel, a `Plane
//! Surface` over a curve loop): triangles that use the loop's points as they
//! are, and new points inside at the local mesh size.
//!
//! Method: the plane the loop best fits (Newell's normal through the
//! centroid); the loop in that plane's coordinates; interior points on a
//! hexagonal lattice at the size of the middle of the cap, kept where they
//! are at least 0.6 × the local size from the loop; the constrained Delaunay
//! triangulation of the loop and the points (`mesh::planar`); then rounds
//! of moving every interior point to the area-weighted centroid of the
//! triangles around it, and triangulating again, which evens the triangles
//! out. A loop that is planar within `PLANAR_TOLERANCE` × its diameter is
//! flattened onto the plane (its points move that little); otherwise the
//! loop stays and the interior points are lifted off the plane by the
//! harmonic interpolation of the loop's heights (a soap film over it).
//!
//! Input: the loop (3-D points, in order) and the size. Output: the interior
//! points and the triangles over loop indices 0..n and interior indices n..,
//! oriented so that each loop edge i → i+1 is traversed backwards (the
//! orientation of a cap closing a surface whose boundary runs i → i+1).

use crate::mesh::planar::{triangulate, ChartPoints};
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{add, cross, dot, norm, scale, sub, unit};

/// A loop whose points lie this close to their plane (× the loop's
/// diameter) is flattened onto it.
pub const PLANAR_TOLERANCE: f64 = 1e-3;
/// Rounds of smoothing and retriangulation.
const SMOOTHING_ROUNDS: usize = 20;
/// Rounds of moving the points of the worst triangles to better places.
const STAR_ROUNDS: usize = 6;
/// Triangles under this κ get their interior points moved.
const GOOD_KAPPA: f64 = 0.8;
/// Interior points keep at least this fraction of the local size from the loop.
const LOOP_CLEARANCE: f64 = 0.6;

#[derive(Debug, Clone)]
pub struct Cap {
    /// The loop's points, flattened onto the plane when the loop was planar.
    pub rim: Vec<Point>,
    /// The new points inside.
    pub interior: Vec<Point>,
    /// Triangles over rim indices 0..n and interior indices n.. .
    pub triangles: Vec<[u32; 3]>,
    /// The largest distance of a loop point from the fitted plane.
    pub flatness: f64,
    /// Whether the loop was flattened (planar within the tolerance).
    pub planar: bool,
}

/// Mesh a cap over `rim` (at least 3 points, in order) with triangles of
/// about `size(p)`.
pub fn mesh_cap(rim: &[Point], size: &dyn Fn(Point) -> f64) -> Result<Cap, String> {
    let n = rim.len();
    if n < 3 {
        return Err(format!("a loop of {n} points cannot be capped"));
    }
    let centroid = scale(rim.iter().fold([0.0; 3], |a, &p| add(a, p)), 1.0 / n as f64);
    // Newell's normal: the vector area of the loop
    let mut area = [0.0; 3];
    for i in 0..n {
        area = add(area, scale(cross(rim[i], rim[(i + 1) % n]), 0.5));
    }
    if norm(area) == 0.0 {
        return Err("the loop encloses no area (its points are collinear)".into());
    }
    let normal = unit(area);
    let d0 = sub(rim[0], centroid);
    let e1 = unit(sub(d0, scale(normal, dot(d0, normal))));
    let e1 = if norm(e1) == 0.0 {
        any_perpendicular(normal)
    } else {
        e1
    };
    let e2 = cross(normal, e1);
    let to_plane = |p: Point| {
        let d = sub(p, centroid);
        ([dot(d, e1), dot(d, e2)], dot(d, normal))
    };
    let (uv, heights): (Vec<[f64; 2]>, Vec<f64>) = rim.iter().map(|&p| to_plane(p)).unzip();
    let diameter = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .take(200_000)
        .map(|(i, j)| norm(sub(rim[i], rim[j])))
        .fold(0.0, f64::max);
    let flatness = heights.iter().fold(0.0f64, |m, h| m.max(h.abs()));
    let planar = flatness <= PLANAR_TOLERANCE * diameter;
    let lift = |q: [f64; 2], h: f64| {
        add(
            centroid,
            add(add(scale(e1, q[0]), scale(e2, q[1])), scale(normal, h)),
        )
    };
    let rim_out: Vec<Point> = if planar {
        uv.iter().map(|&q| lift(q, 0.0)).collect()
    } else {
        rim.to_vec()
    };
    // interior points: a hexagonal lattice at the size of the loop's edges
    // (the size the loop was discretised with), or at the size in the
    // middle where that is finer
    let mean_edge = (0..n)
        .map(|i| norm(sub(rim[i], rim[(i + 1) % n])))
        .sum::<f64>()
        / n as f64;
    let h = size(centroid).min(mean_edge);
    if !(h.is_finite() && h > 0.0) {
        return Err(format!("the mesh size at the cap's centre is {h}"));
    }
    let (lo, hi) = uv.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), q| {
            (
                [lo[0].min(q[0]), lo[1].min(q[1])],
                [hi[0].max(q[0]), hi[1].max(q[1])],
            )
        },
    );
    let cells = ((hi[0] - lo[0]) / h) * ((hi[1] - lo[1]) / h);
    if cells > 4e6 {
        return Err(format!(
            "the cap would need about {cells:.0} points: its size {h} is far below its width"
        ));
    }
    let row = h * 3f64.sqrt() / 2.0;
    let mut interior: Vec<[f64; 2]> = Vec::new();
    let mut j = 0usize;
    let mut y = lo[1] + 0.5 * row;
    while y < hi[1] {
        let shift = if j.is_multiple_of(2) { 0.0 } else { 0.5 * h };
        let mut x = lo[0] + 0.5 * h + shift;
        while x < hi[0] {
            let q = [x, y];
            let local = size(lift(q, 0.0)).clamp(0.25 * h, 4.0 * h);
            if winding(&uv, q) && distance_to_loop(&uv, q) >= LOOP_CLEARANCE * local {
                interior.push(q);
            }
            x += h;
        }
        y += row;
        j += 1;
    }
    let mut points = ChartPoints {
        ids: (0..(n + interior.len()) as u32).collect(),
        uv: uv.iter().copied().chain(interior.iter().copied()).collect(),
        segments: (0..n).map(|i| [i, (i + 1) % n]).collect(),
    };
    let mut tris = triangulate_all(&points)?;
    for _ in 0..SMOOTHING_ROUNDS {
        let moved = smooth(&mut points, &tris, n);
        tris = triangulate_all(&points)?;
        if moved < 1e-3 * h {
            break;
        }
    }
    for _ in 0..STAR_ROUNDS {
        if !improve_stars(&mut points.uv, &tris, n) {
            break;
        }
        tris = triangulate_all(&points)?;
    }
    // orientation: loop edge i -> i+1 is traversed backwards
    let forwards = tris
        .iter()
        .any(|t| (0..3).any(|k| t[k] == 0 && t[(k + 1) % 3] == 1));
    if forwards {
        for t in tris.iter_mut() {
            t.swap(1, 2);
        }
    }
    let interior_heights = if planar {
        vec![0.0; points.uv.len() - n]
    } else {
        harmonic_heights(&points.uv, &tris, &heights)
    };
    let interior: Vec<Point> = points.uv[n..]
        .iter()
        .zip(&interior_heights)
        .map(|(&q, &z)| lift(q, z))
        .collect();
    Ok(Cap {
        rim: rim_out,
        interior,
        triangles: tris,
        flatness,
        planar,
    })
}

fn any_perpendicular(n: Point) -> Point {
    let a = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    unit(cross(n, a))
}

fn triangulate_all(points: &ChartPoints) -> Result<Vec<[u32; 3]>, String> {
    let (tris, unused) =
        triangulate(points, 1.0).map_err(|e| format!("the cap's triangulation failed: {e}"))?;
    if unused.iter().any(|&i| (i as usize) < points.segments.len()) {
        return Err("a point of the loop is left out of the cap's triangulation".into());
    }
    Ok(tris)
}

/// Move each interior point (index ≥ n) to the area-weighted centroid of
/// its triangles; returns the largest move.
fn smooth(points: &mut ChartPoints, tris: &[[u32; 3]], n: usize) -> f64 {
    let m = points.uv.len();
    let mut sum = vec![[0.0; 2]; m];
    let mut weight = vec![0.0; m];
    for t in tris {
        let [a, b, c] = t.map(|v| points.uv[v as usize]);
        let area = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs() / 2.0;
        let g = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0];
        for &v in t {
            sum[v as usize][0] += area * g[0];
            sum[v as usize][1] += area * g[1];
            weight[v as usize] += area;
        }
    }
    let mut moved = 0.0f64;
    for i in n..m {
        if weight[i] > 0.0 {
            let target = [sum[i][0] / weight[i], sum[i][1] / weight[i]];
            let q = points.uv[i];
            moved = moved.max(((target[0] - q[0]).powi(2) + (target[1] - q[1]).powi(2)).sqrt());
            points.uv[i] = target;
        }
    }
    moved
}

fn kappa2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area2 <= 0.0 {
        return 0.0;
    }
    crate::mesh::quality::kappa([a[0], a[1], 0.0], [b[0], b[1], 0.0], [c[0], c[1], 0.0])
}

/// Move the interior points (index ≥ n) of triangles under `GOOD_KAPPA`,
/// worst first, to the candidate place that gives their star the best worst
/// κ: the centroid of the ring, the apex of the equilateral triangle over
/// each opposite edge, and the mean of those apexes. Returns whether any moved.
fn improve_stars(uv: &mut [[f64; 2]], tris: &[[u32; 3]], n: usize) -> bool {
    let m = uv.len();
    let mut star: Vec<Vec<usize>> = vec![Vec::new(); m];
    for (i, t) in tris.iter().enumerate() {
        for &v in t {
            star[v as usize].push(i);
        }
    }
    let worst_of = |uv: &[[f64; 2]], v: usize| {
        star[v]
            .iter()
            .map(|&i| {
                let [a, b, c] = tris[i].map(|x| uv[x as usize]);
                kappa2(a, b, c)
            })
            .fold(1.0, f64::min)
    };
    let mut order: Vec<(f64, usize)> = (n..m)
        .map(|v| (worst_of(uv, v), v))
        .filter(|(k, _)| *k < GOOD_KAPPA)
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut moved = false;
    for (_, v) in order {
        let before = worst_of(uv, v);
        // the edge opposite v in each triangle of its star, oriented as in the triangle
        let opposite: Vec<([f64; 2], [f64; 2])> = star[v]
            .iter()
            .map(|&i| {
                let t = tris[i];
                let k = t
                    .iter()
                    .position(|&x| x as usize == v)
                    .expect("in its star");
                (uv[t[(k + 1) % 3] as usize], uv[t[(k + 2) % 3] as usize])
            })
            .collect();
        let apexes: Vec<[f64; 2]> = opposite
            .iter()
            .map(|&(b, c)| {
                // the apex a with (a, b, c) counter-clockwise and equilateral
                let mid = [(b[0] + c[0]) / 2.0, (b[1] + c[1]) / 2.0];
                let d = [c[0] - b[0], c[1] - b[1]];
                let h = 3f64.sqrt() / 2.0;
                [mid[0] - h * d[1], mid[1] + h * d[0]]
            })
            .collect();
        let mean = |ps: &[[f64; 2]]| {
            let s = ps.iter().fold([0.0; 2], |a, p| [a[0] + p[0], a[1] + p[1]]);
            [s[0] / ps.len() as f64, s[1] / ps.len() as f64]
        };
        let ring: Vec<[f64; 2]> = opposite.iter().flat_map(|&(b, c)| [b, c]).collect();
        let mut candidates = vec![mean(&ring), mean(&apexes)];
        candidates.extend(apexes.iter().copied());
        let original = uv[v];
        let mut best = (before, original);
        for q in candidates {
            for step in [1.0, 0.5, 0.25] {
                let p = [
                    original[0] + step * (q[0] - original[0]),
                    original[1] + step * (q[1] - original[1]),
                ];
                let k = opposite
                    .iter()
                    .map(|&(b, c)| kappa2(p, b, c))
                    .fold(1.0, f64::min);
                if k > best.0 + 1e-9 {
                    best = (k, p);
                }
            }
        }
        if best.1 != original {
            uv[v] = best.1;
            moved = true;
        }
    }
    moved
}

/// Heights of the interior points (index ≥ n): the harmonic interpolation of
/// the loop's, by Gauss–Seidel on the graph Laplacian of the triangulation.
fn harmonic_heights(uv: &[[f64; 2]], tris: &[[u32; 3]], rim: &[f64]) -> Vec<f64> {
    let n = rim.len();
    let m = uv.len();
    let mut z: Vec<f64> = rim
        .iter()
        .copied()
        .chain(std::iter::repeat_n(0.0, m - n))
        .collect();
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); m];
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
    }
    for list in neighbours.iter_mut() {
        list.sort_unstable();
        list.dedup();
    }
    for _ in 0..500 {
        let mut change = 0.0f64;
        for i in n..m {
            let nb = &neighbours[i];
            if nb.is_empty() {
                continue;
            }
            let new = nb.iter().map(|&j| z[j as usize]).sum::<f64>() / nb.len() as f64;
            change = change.max((new - z[i]).abs());
            z[i] = new;
        }
        if change < 1e-12 {
            break;
        }
    }
    z[n..].to_vec()
}

/// Whether q is inside the polygon (non-zero winding number).
fn winding(poly: &[[f64; 2]], q: [f64; 2]) -> bool {
    let mut w = 0i32;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let side = (b[0] - a[0]) * (q[1] - a[1]) - (q[0] - a[0]) * (b[1] - a[1]);
        if a[1] <= q[1] {
            if b[1] > q[1] && side > 0.0 {
                w += 1;
            }
        } else if b[1] <= q[1] && side < 0.0 {
            w -= 1;
        }
    }
    w != 0
}

fn distance_to_loop(poly: &[[f64; 2]], q: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let ab = [b[0] - a[0], b[1] - a[1]];
            let l2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = if l2 > 0.0 {
                (((q[0] - a[0]) * ab[0] + (q[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = [a[0] + t * ab[0], a[1] + t * ab[1]];
            ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::quality::kappa;

    fn circle(n: usize, r: f64, wobble: f64) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                [r * a.cos(), r * a.sin(), wobble * (3.0 * a).sin()]
            })
            .collect()
    }

    fn all_points(cap: &Cap) -> Vec<Point> {
        cap.rim.iter().chain(&cap.interior).copied().collect()
    }

    #[test]
    fn a_planar_circle_is_capped_with_good_triangles_covering_its_area() {
        let n = 40;
        let rim = circle(n, 1.0, 0.0);
        let h = 2.0 * std::f64::consts::PI / n as f64;
        let cap = mesh_cap(&rim, &|_| h).unwrap();
        assert!(cap.planar);
        let pts = all_points(&cap);
        let ks: Vec<f64> = cap
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| pts[v as usize]);
                kappa(a, b, c)
            })
            .collect();
        let min = ks.iter().cloned().fold(1.0, f64::min);
        let mean = ks.iter().sum::<f64>() / ks.len() as f64;
        assert!(min >= 0.7 && mean >= 0.93, "kappa min {min} mean {mean}");
        // the triangles tile the 40-gon: its area, every interior point used
        let area: f64 = cap
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| pts[v as usize]);
                crate::mesh::quality::triangle_area(a, b, c)
            })
            .sum();
        let polygon = 0.5 * n as f64 * (2.0 * std::f64::consts::PI / n as f64).sin();
        assert!((area - polygon).abs() < 1e-9, "{area} vs {polygon}");
        // each loop edge i -> i+1 runs backwards in the cap
        for i in 0..n as u32 {
            let j = (i + 1) % n as u32;
            assert!(cap
                .triangles
                .iter()
                .any(|t| (0..3).any(|k| t[k] == j && t[(k + 1) % 3] == i)));
        }
    }

    #[test]
    fn a_loop_off_its_plane_keeps_its_points_and_gets_a_film_between_them() {
        let rim = circle(48, 1.0, 0.1);
        let cap = mesh_cap(&rim, &|_| 0.13).unwrap();
        assert!(!cap.planar);
        assert_eq!(cap.rim, rim);
        // the film's heights stay within the loop's
        for p in &cap.interior {
            assert!(p[2].abs() <= 0.1 + 1e-12);
        }
        assert!((cap.flatness - 0.1).abs() < 1e-3);
    }

    #[test]
    fn a_nearly_planar_loop_is_flattened() {
        let rim = circle(30, 1.0, 1e-5);
        let cap = mesh_cap(&rim, &|_| 0.2).unwrap();
        assert!(cap.planar);
        for p in &cap.rim {
            assert!(p[2].abs() < 1e-12);
        }
    }

    #[test]
    fn degenerate_loops_are_refused() {
        assert!(mesh_cap(&[[0.0; 3], [1.0, 0.0, 0.0]], &|_| 0.1).is_err());
        assert!(mesh_cap(&[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], &|_| 0.1).is_err());
    }
}
