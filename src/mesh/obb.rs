//! Oriented bounding boxes: principal axes of the points (PCA) as the seed,
//! then refined by in-plane rotations that shrink the box volume. Used for the
//! aspect-ratio criterion η = H/D of the atlas (H: extent of a chart, D: extent
//! of its boundary).

use nalgebra::{Matrix3, Rotation3, SymmetricEigen, Vector3};

use crate::mesh::vec3::Point;

#[derive(Debug, Clone, PartialEq)]
pub struct Obb {
    pub centre: Point,
    /// Unit axes (columns), right-handed.
    pub axes: [Point; 3],
    /// Full side lengths along each axis, largest first.
    pub extents: [f64; 3],
}

impl Obb {
    /// Largest side: the "extent" of the point set.
    pub fn max_extent(&self) -> f64 {
        self.extents[0]
    }
    #[cfg(test)]
    fn volume(&self) -> f64 {
        self.extents.iter().product()
    }
}

fn extents_along(points: &[Point], axes: &Matrix3<f64>) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        let v = Vector3::new(p[0], p[1], p[2]);
        for k in 0..3 {
            let d = axes.column(k).dot(&v);
            lo[k] = lo[k].min(d);
            hi[k] = hi[k].max(d);
        }
    }
    (lo, hi)
}

/// The oriented bounding box of a point set (None for an empty set).
pub fn obb(points: &[Point]) -> Option<Obb> {
    if points.is_empty() {
        return None;
    }
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector3::zeros(), |acc, p| {
        acc + Vector3::new(p[0], p[1], p[2])
    }) / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = Vector3::new(p[0], p[1], p[2]) - mean;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov / n);
    let mut axes = eig.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let volume_of = |axes: &Matrix3<f64>| {
        let (lo, hi) = extents_along(points, axes);
        (0..3).map(|k| hi[k] - lo[k]).product::<f64>()
    };
    // refine: rotate about each axis while the volume shrinks (coarse to fine)
    let mut best = volume_of(&axes);
    let mut step = 10f64.to_radians();
    while step > 0.05f64.to_radians() {
        let mut improved = false;
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let axis = nalgebra::Unit::new_normalize(axes.column(k).into_owned());
                let r = Rotation3::from_axis_angle(&axis, sign * step);
                let cand = r.matrix() * axes;
                let v = volume_of(&cand);
                if v < best * (1.0 - 1e-12) {
                    best = v;
                    axes = cand;
                    improved = true;
                }
            }
        }
        if !improved {
            step /= 2.0;
        }
    }
    let (lo, hi) = extents_along(points, &axes);
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by(|&a, &b| (hi[b] - lo[b]).total_cmp(&(hi[a] - lo[a])));
    let centre_local = Vector3::new(
        (lo[0] + hi[0]) / 2.0,
        (lo[1] + hi[1]) / 2.0,
        (lo[2] + hi[2]) / 2.0,
    );
    let centre = axes * centre_local;
    let col = |k: usize| [axes[(0, k)], axes[(1, k)], axes[(2, k)]];
    Some(Obb {
        centre: [centre.x, centre.y, centre.z],
        axes: [col(order[0]), col(order[1]), col(order[2])],
        extents: [
            hi[order[0]] - lo[order[0]],
            hi[order[1]] - lo[order[1]],
            hi[order[2]] - lo[order[2]],
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate(p: Point, angle: f64) -> Point {
        // about the axis (1, 1, 1)/√3
        let r = Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 1.0)),
            angle,
        );
        let v = r * Vector3::new(p[0], p[1], p[2]);
        [v.x, v.y, v.z]
    }

    #[test]
    fn rotated_box_corners_give_the_box_back() {
        let mut pts = Vec::new();
        for x in [0.0, 4.0] {
            for y in [0.0, 2.0] {
                for z in [0.0, 1.0] {
                    pts.push(rotate([x, y, z], 0.7));
                }
            }
        }
        let b = obb(&pts).unwrap();
        for (e, want) in b.extents.iter().zip([4.0, 2.0, 1.0]) {
            assert!((e - want).abs() < 1e-3, "{:?}", b.extents);
        }
        let c = rotate([2.0, 1.0, 0.5], 0.7);
        assert!(
            (0..3).all(|k| (b.centre[k] - c[k]).abs() < 1e-3),
            "{:?}",
            b.centre
        );
    }

    #[test]
    fn a_long_thin_cylinder_has_its_length_as_extent() {
        let s = crate::mesh::shapes::open_cylinder(1.0, 20.0, 16, 40);
        let pts: Vec<Point> = s.nodes.iter().map(|p| rotate(*p, 1.1)).collect();
        let b = obb(&pts).unwrap();
        assert!((b.max_extent() - 20.0).abs() < 1e-6, "{:?}", b.extents);
        assert!(b.extents[1] < 2.01 && b.extents[2] < 2.01);
        // the PCA seed beats the axis-aligned box of the rotated points
        assert!(b.volume() < 4.1 * 20.0);
    }
}
