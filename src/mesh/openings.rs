//! The geometry of a boundary loop seen as an opening (a vessel's inlet, a
//! cut end): its centre, the area it spans, the equivalent radius, the unit
//! normal pointing out of the surface, and its length; so that a user can
//! tell which curve is the inlet (`CreateTopology`, `harmesh stats`).
//!
//! Input: node coordinates, a closed loop of node indices, and the
//! triangles it bounds. The area is that of the loop's vector area
//! ½ Σ (pᵢ − c) × (pᵢ₊₁ − c), exact for a planar loop and the least area
//! any spanning surface has along its normal otherwise.

use crate::mesh::vec3::Point;
use crate::mesh::vec3::{add, cross, dot, norm, scale, sub};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opening {
    /// The length-weighted centre of the loop.
    pub centre: Point,
    pub area: f64,
    /// √(area / π): the radius of a circle of that area.
    pub radius: f64,
    /// Unit normal of the opening, pointing away from the surface
    /// (the outflow direction at an outlet).
    pub normal: Point,
    pub length: f64,
}

/// The opening of `loop_nodes` (closed, in order), bounding `tris`.
pub fn opening(nodes: &[Point], loop_nodes: &[u32], tris: &[[u32; 3]]) -> Opening {
    let n = loop_nodes.len();
    let at = |i: usize| nodes[loop_nodes[i % n] as usize];
    let mut centre = [0.0; 3];
    let mut length = 0.0;
    for i in 0..n {
        let (a, b) = (at(i), at(i + 1));
        let l = norm(sub(b, a));
        centre = add(centre, scale(add(a, b), 0.5 * l));
        length += l;
    }
    let centre = if length > 0.0 {
        scale(centre, 1.0 / length)
    } else {
        at(0)
    };
    let mut vector_area = [0.0; 3];
    for i in 0..n {
        vector_area = add(
            vector_area,
            scale(cross(sub(at(i), centre), sub(at(i + 1), centre)), 0.5),
        );
    }
    let area = norm(vector_area);
    let mut normal = if area > 0.0 {
        scale(vector_area, 1.0 / area)
    } else {
        [0.0; 3]
    };
    // the surface lies behind the opening: the triangles on the loop have
    // their centroids on the side opposite the normal
    let on_loop: rustc_hash::FxHashSet<u32> = loop_nodes.iter().copied().collect();
    let mut behind = [0.0; 3];
    for t in tris
        .iter()
        .filter(|t| t.iter().any(|v| on_loop.contains(v)))
    {
        let g = scale(
            add(
                add(nodes[t[0] as usize], nodes[t[1] as usize]),
                nodes[t[2] as usize],
            ),
            1.0 / 3.0,
        );
        behind = add(behind, sub(g, centre));
    }
    if dot(behind, normal) > 0.0 {
        normal = scale(normal, -1.0);
    }
    Opening {
        centre,
        area,
        radius: (area / std::f64::consts::PI).sqrt(),
        normal,
        length,
    }
}

/// The openings of every boundary loop of a triangle mesh.
pub fn openings(nodes: &[Point], tris: &[[u32; 3]]) -> Vec<Opening> {
    let topo = super::topology::EdgeTopology::build(tris);
    super::topology::boundary_loops(tris, &topo)
        .iter()
        .map(|l| opening(nodes, l, tris))
        .collect()
}

/// One line for a log or a table: centre, area, radius, normal (a centre
/// coordinate within a millionth of the loop's length of 0 is 0).
pub fn describe(o: &Opening) -> String {
    let s = crate::log::short;
    let c = o
        .centre
        .map(|x| if x.abs() <= 1e-6 * o.length { 0.0 } else { x });
    // rounded to the digits shown, without "-0.000"
    let n = o.normal.map(|x| (x * 1000.0).round() / 1000.0 + 0.0);
    format!(
        "centre ({}, {}, {}), opening area {} (radius {}), normal ({:.3}, {:.3}, {:.3})",
        s(c[0]),
        s(c[1]),
        s(c[2]),
        s(o.area),
        s(o.radius),
        n[0],
        n[1],
        n[2]
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn a_tube_s_two_ends_face_away_from_it_with_its_radius() {
        // radius 2, 64 sides: the polygon's area is 32 sin(2 pi / 64) x 4 / 2
        let s = shapes::open_cylinder(2.0, 10.0, 64, 20);
        let mut o = openings(&s.nodes, &s.triangles);
        o.sort_by(|a, b| a.centre[2].total_cmp(&b.centre[2]));
        assert_eq!(o.len(), 2);
        let polygon = 0.5 * 64.0 * 4.0 * (2.0 * std::f64::consts::PI / 64.0).sin();
        for (end, z, nz) in [(&o[0], 0.0, -1.0), (&o[1], 10.0, 1.0)] {
            assert!((end.area - polygon).abs() < 1e-9, "{}", end.area);
            assert!((end.radius - 2.0).abs() < 0.01);
            assert!(norm(sub(end.centre, [0.0, 0.0, z])) < 1e-9);
            assert!((end.normal[2] - nz).abs() < 1e-12, "{:?}", end.normal);
            assert!((end.length - 64.0 * 4.0 * (std::f64::consts::PI / 64.0).sin()).abs() < 1e-9);
        }
        // the same with the triangles reversed: the normals still face out
        let flipped: Vec<[u32; 3]> = s.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let mut o = openings(&s.nodes, &flipped);
        o.sort_by(|a, b| a.centre[2].total_cmp(&b.centre[2]));
        assert!(o[0].normal[2] < -0.99 && o[1].normal[2] > 0.99);
        assert!(openings(&s.nodes, &[]).is_empty());
        assert!(describe(&o[0]).starts_with("centre (0, 0, 0), opening area 12.55 (radius 1.998), normal (0.000, 0.000, -1.000)"), "{}", describe(&o[0]));
    }
}
