//! A volume mesh cut by a plane, as a picture shows it: the tetrahedra
//! whose centroids lie on the kept side (n · x ≤ offset) stay whole, and
//! the faces of that set seen from outside (each face of one kept
//! tetrahedron only) are drawn, coloured by the γ of their tetrahedron.
//! Whole elements, not sliced ones, so a sliver is seen as it is.

use crate::mesh::quality::gamma;
use crate::mesh::vec3::{dot, Point};

/// The exposed faces of the kept tetrahedra, and the γ of each face's one.
pub fn cut_faces(
    nodes: &[Point],
    tets: &[[u32; 4]],
    normal: Point,
    offset: f64,
) -> (Vec<[u32; 3]>, Vec<f64>) {
    let mut faces: rustc_hash::FxHashMap<[u32; 3], (usize, [u32; 3], f64)> = Default::default();
    for t in tets {
        let p = t.map(|v| nodes[v as usize]);
        let centroid = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k] + p[3][k]) / 4.0);
        if dot(centroid, normal) > offset {
            continue;
        }
        let g = gamma(p[0], p[1], p[2], p[3]);
        for f in [
            [t[0], t[1], t[2]],
            [t[0], t[1], t[3]],
            [t[0], t[2], t[3]],
            [t[1], t[2], t[3]],
        ] {
            let mut key = f;
            key.sort_unstable();
            let e = faces.entry(key).or_insert((0, f, g));
            e.0 += 1;
        }
    }
    let mut out: Vec<([u32; 3], f64)> = faces
        .into_values()
        .filter(|(n, _, _)| *n == 1)
        .map(|(_, f, g)| (f, g))
        .collect();
    out.sort_by_key(|f| f.0);
    out.into_iter().unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cut_cube_shows_the_faces_of_the_kept_half() {
        // a unit cube as 6 tetrahedra around its diagonal, doubled along x
        let mut nodes = Vec::new();
        for x in 0..3 {
            for y in 0..2 {
                for z in 0..2 {
                    nodes.push([x as f64, y as f64, z as f64]);
                }
            }
        }
        let id = |x: u32, y: u32, z: u32| x * 4 + y * 2 + z;
        let mut tets = Vec::new();
        for x in 0..2u32 {
            let c = |dx: u32, dy: u32, dz: u32| id(x + dx, dy, dz);
            let (a, g) = (c(0, 0, 0), c(1, 1, 1));
            for (p, q) in [
                (c(1, 0, 0), c(1, 1, 0)),
                (c(1, 1, 0), c(0, 1, 0)),
                (c(0, 1, 0), c(0, 1, 1)),
                (c(0, 1, 1), c(0, 0, 1)),
                (c(0, 0, 1), c(1, 0, 1)),
                (c(1, 0, 1), c(1, 0, 0)),
            ] {
                tets.push([a, p, q, g]);
            }
        }
        // keep x <= 1: one cube, whose boundary is 12 triangles
        let (faces, g) = cut_faces(&nodes, &tets, [1.0, 0.0, 0.0], 1.0);
        assert_eq!(faces.len(), 12);
        assert!(g.iter().all(|&x| x > 0.0 && x <= 1.0));
        assert!(faces.iter().flatten().all(|&v| nodes[v as usize][0] <= 1.0));
        // keep everything: the 2 x 1 x 1 box's 20 boundary triangles
        assert_eq!(cut_faces(&nodes, &tets, [1.0, 0.0, 0.0], 9.0).0.len(), 20);
    }
}
