//! Element quality measures.
//!
//! κ (triangles) = 4 sin a sin b sin c / (sin a + sin b + sin c) = 2 r_in / R_circ:
//! 1 for the equilateral triangle, 0 for a degenerate one.
//! γ (tetrahedra) = 6√6 V / (Σ face areas · ℓ_max) = 2√6 r_in / ℓ_max: 1 for the
//! regular tetrahedron, 0 for a sliver, negative when inverted.

use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, norm, sub};

/// κ of a triangle, computed from edge lengths and area: κ = 16 A² / (l₀ l₁ l₂ (l₀+l₁+l₂))·... (see below).
pub fn kappa(a: Point, b: Point, c: Point) -> f64 {
    // With s_i = sin of the angles, sin a = 2A/(l_b l_c) etc.:
    // 4 Π s / Σ s = 4 (8A³/(l0² l1² l2²)) / (2A (l0+l1+l2)/(l0 l1 l2)) = 16 A² / (l0 l1 l2 (l0+l1+l2))
    let (l0, l1, l2) = (norm(sub(b, c)), norm(sub(c, a)), norm(sub(a, b)));
    let area2 = norm(cross(sub(b, a), sub(c, a))); // 2A
    let denom = l0 * l1 * l2 * (l0 + l1 + l2);
    if denom <= 0.0 {
        return 0.0;
    }
    4.0 * area2 * area2 / denom
}

/// κ of every triangle of a mesh.
pub fn triangle_kappas(points: &[Point], tris: &[[u32; 3]]) -> Vec<f64> {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| points[v as usize]);
            kappa(a, b, c)
        })
        .collect()
}

pub fn triangle_area(a: Point, b: Point, c: Point) -> f64 {
    0.5 * norm(cross(sub(b, a), sub(c, a)))
}

/// Angles of a triangle in degrees (at a, b, c).
pub fn triangle_angles(a: Point, b: Point, c: Point) -> [f64; 3] {
    let ang = |p: Point, q: Point, r: Point| {
        let (u, v) = (sub(q, p), sub(r, p));
        let d = norm(u) * norm(v);
        if d == 0.0 {
            0.0
        } else {
            (dot(u, v) / d).clamp(-1.0, 1.0).acos().to_degrees()
        }
    };
    [ang(a, b, c), ang(b, c, a), ang(c, a, b)]
}

/// Signed volume of a tetrahedron (positive when (b−a, c−a, d−a) is right-handed).
pub fn tet_volume(a: Point, b: Point, c: Point, d: Point) -> f64 {
    dot(sub(b, a), cross(sub(c, a), sub(d, a))) / 6.0
}

/// γ = 6√6 V / (Σ face areas · ℓ_max); negative for inverted tetrahedra.
pub fn gamma(a: Point, b: Point, c: Point, d: Point) -> f64 {
    // written out with shared edge vectors and one square root per area: this
    // is the inner loop of the tetrahedral optimisation
    let (ab, ac, ad) = (sub(b, a), sub(c, a), sub(d, a));
    let (bc, bd, cd) = (sub(c, b), sub(d, b), sub(d, c));
    let six_v = dot(ab, cross(ac, ad));
    let twice_areas =
        norm(cross(ab, ac)) + norm(cross(ab, ad)) + norm(cross(ac, ad)) + norm(cross(bc, bd));
    let lmax2 = [ab, ac, ad, bc, bd, cd]
        .into_iter()
        .map(|e| dot(e, e))
        .fold(0.0, f64::max);
    if twice_areas <= 0.0 || lmax2 <= 0.0 {
        return 0.0;
    }
    // 6√6 V / (S ℓmax) with V = six_v / 6 and S = twice_areas / 2
    2.0 * 6f64.sqrt() * six_v / (twice_areas * lmax2.sqrt())
}

/// Smallest dihedral angle of a tetrahedron, in degrees.
pub fn min_dihedral(p: [Point; 4]) -> f64 {
    let faces = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    let normals: Vec<Point> = faces
        .iter()
        .enumerate()
        .map(|(opp, f)| {
            let n = cross(sub(p[f[1]], p[f[0]]), sub(p[f[2]], p[f[0]]));
            // orient outward: away from the opposite vertex
            let s = if dot(n, sub(p[opp], p[f[0]])) > 0.0 {
                -1.0
            } else {
                1.0
            };
            let l = norm(n);
            if l == 0.0 {
                [0.0; 3]
            } else {
                n.map(|x| s * x / l)
            }
        })
        .collect();
    let mut min = 180.0f64;
    for i in 0..4 {
        for j in i + 1..4 {
            let ang = 180.0
                - dot(normals[i], normals[j])
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees();
            min = min.min(ang);
        }
    }
    min
}

/// Summary statistics of a quality sample, as reported by `stats`.
#[derive(Debug, Clone, PartialEq)]
pub struct QualityStats {
    pub count: usize,
    pub min: f64,
    pub p1: f64,
    pub p5: f64,
    pub mean: f64,
    pub max: f64,
    /// `HISTOGRAM_BINS` bins over [0, 1]; values below 0 go to the first,
    /// above 1 to the last.
    pub histogram: Vec<usize>,
}

/// Bins of a quality histogram: 0.025 wide, so that the good range
/// (0.9 to 1) shows its shape in four bars.
pub const HISTOGRAM_BINS: usize = 40;

impl QualityStats {
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        // linear-interpolated percentile (numpy's default)
        let pct = |p: f64| {
            let pos = p / 100.0 * (v.len() - 1) as f64;
            let (i, f) = (pos.floor() as usize, pos.fract());
            if i + 1 < v.len() {
                v[i] * (1.0 - f) + v[i + 1] * f
            } else {
                v[i]
            }
        };
        let mut histogram = vec![0usize; HISTOGRAM_BINS];
        let bins = HISTOGRAM_BINS as f64;
        for &x in &v {
            let b = ((x * bins).floor() as i64).clamp(0, HISTOGRAM_BINS as i64 - 1) as usize;
            histogram[b] += 1;
        }
        Some(QualityStats {
            count: v.len(),
            min: v[0],
            p1: pct(1.0),
            p5: pct(5.0),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            max: v[v.len() - 1],
            histogram,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilateral_kappa_is_one() {
        let k = kappa(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 3f64.sqrt() / 2.0, 0.0],
        );
        assert!((k - 1.0).abs() < 1e-14, "{k}");
    }

    #[test]
    fn kappa_matches_the_sine_formula() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.4, 1.3, 0.2]);
        let ang = triangle_angles(a, b, c).map(f64::to_radians);
        let (s0, s1, s2) = (ang[0].sin(), ang[1].sin(), ang[2].sin());
        let expect = 4.0 * s0 * s1 * s2 / (s0 + s1 + s2);
        assert!((kappa(a, b, c) - expect).abs() < 1e-12);
        // right isosceles: 4·1·(√2/2)²/(1+√2) = 2/(1+√2)
        let k = kappa([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!((k - 2.0 / (1.0 + 2f64.sqrt())).abs() < 1e-14);
    }

    #[test]
    fn degenerate_kappa_is_zero() {
        assert_eq!(kappa([0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]), 0.0);
        assert_eq!(kappa([0.0; 3], [0.0; 3], [0.0; 3]), 0.0);
    }

    #[test]
    fn regular_tet_gamma_is_one_and_inverted_is_negative() {
        let a = [1.0, 1.0, 1.0];
        let b = [1.0, -1.0, -1.0];
        let c = [-1.0, 1.0, -1.0];
        let d = [-1.0, -1.0, 1.0];
        let v = tet_volume(a, b, c, d);
        let (b2, c2) = if v < 0.0 { (c, b) } else { (b, c) };
        assert!((gamma(a, b2, c2, d) - 1.0).abs() < 1e-14);
        assert!((gamma(a, c2, b2, d) + 1.0).abs() < 1e-14);
        assert!((min_dihedral([a, b, c, d]) - (1.0f64 / 3.0).acos().to_degrees()).abs() < 1e-9);
    }

    #[test]
    fn sliver_gamma_is_near_zero() {
        let g = gamma(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 1e-6],
        );
        assert!(g.abs() < 1e-5, "{g}");
    }

    #[test]
    fn stats_percentiles_and_histogram() {
        let v: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let s = QualityStats::of(&v).unwrap();
        assert_eq!(s.min, 0.0);
        assert!((s.p5 - 0.05).abs() < 1e-12);
        assert!((s.mean - 0.5).abs() < 1e-12);
        assert_eq!(s.histogram.iter().sum::<usize>(), 101);
        assert_eq!(s.histogram.len(), 40);
        assert_eq!(s.histogram[39], 3); // 0.975..=1.00: 0.98, 0.99, 1.00
        assert_eq!(s.histogram[0], 3); // 0.00, 0.01, 0.02
    }
}
