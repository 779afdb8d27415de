//! The few 3-vector operations the geometry code needs, on plain `[f64; 3]`.

/// A point (or vector) in 3-D.
pub type Point = [f64; 3];

#[inline]
pub fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn add(a: Point, b: Point) -> Point {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn scale(a: Point, s: f64) -> Point {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a` scaled to length 1 (the zero vector stays zero).
#[inline]
pub fn unit(a: Point) -> Point {
    let l = norm(a);
    if l > 0.0 {
        scale(a, 1.0 / l)
    } else {
        a
    }
}

#[inline]
pub fn cross(a: Point, b: Point) -> Point {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn norm(a: Point) -> f64 {
    dot(a, a).sqrt()
}

#[inline]
pub fn dist(a: Point, b: Point) -> f64 {
    norm(sub(a, b))
}

/// The corners (lowest, highest) of the axis-aligned box around some
/// points; for none, a box whose low corner lies above its high one.
pub fn bounds(points: impl IntoIterator<Item = Point>) -> (Point, Point) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Per node, the sum of the (twice-area-scaled) normals of its triangles:
/// the area-weighted vertex normal, not yet unit.
pub fn area_weighted_normals(nodes: &[Point], tris: &[[u32; 3]]) -> Vec<Point> {
    let mut normal = vec![[0.0; 3]; nodes.len()];
    for t in tris {
        let [a, b, c] = t.map(|v| nodes[v as usize]);
        let m = cross(sub(b, a), sub(c, a));
        for &v in t {
            for k in 0..3 {
                normal[v as usize][k] += m[k];
            }
        }
    }
    normal
}
