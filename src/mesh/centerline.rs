//! Vessel centerlines: the polylines along the axis of a vessel tree, with
//! the vessel radius at each point, and the nearest-point queries the
//! Centerline size field and the wall layers ask of them.
//!
//! Read (`io::centerlines`) from the files VMTK and Gmsh write: legacy VTK (POLYDATA `LINES`, or
//! an UNSTRUCTURED_GRID of line cells, ASCII or binary) and MSH line
//! elements. A point array whose name contains "Radius" (VMTK's
//! `MaximumInscribedSphereRadius`) gives the radius; otherwise it is the
//! distance from each point to the nearest point of the vessel surface. The
//! root of the tree, where the inlet is, is the first point of the first line
//! (VMTK's lines all start there).

use crate::diag::{Error, Result};
use crate::mesh::nearest::NearestTree;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{norm, sub};

#[derive(Debug, Clone)]
pub struct Centerlines {
    pub points: Vec<Point>,
    /// Segments between consecutive points of a line.
    pub segments: Vec<[u32; 2]>,
    /// The radius at each point, when the file gives one.
    pub file_radius: Option<Vec<f64>>,
    /// The root of the tree (the first point of the first line).
    pub root: Point,
}

impl Centerlines {
    /// Centerlines from polylines over `points`.
    pub fn from_lines(
        points: Vec<Point>,
        lines: &[Vec<u32>],
        radius: Option<Vec<f64>>,
    ) -> Result<Self> {
        let mut segments: Vec<[u32; 2]> = lines
            .iter()
            .flat_map(|l| l.windows(2).map(|w| [w[0], w[1]]))
            .filter(|s| s[0] != s[1])
            .collect();
        // lines that share their first points (a trunk) share those segments
        let mut seen = std::collections::HashSet::new();
        segments.retain(|s| seen.insert([s[0].min(s[1]), s[0].max(s[1])]));
        let root_index = lines.iter().find_map(|l| l.first().copied());
        let (Some(root_index), false) = (root_index, segments.is_empty()) else {
            return Err(Error::other("the centerlines have no line segment"));
        };
        Ok(Centerlines {
            root: points[root_index as usize],
            points,
            segments,
            file_radius: radius,
        })
    }

    /// The radius at every point: the file's, or the distance to the
    /// nearest point of the surface `tris` over `nodes`.
    pub fn radii(&self, nodes: &[Point], tris: &[[u32; 3]]) -> Vec<f64> {
        if let Some(r) = &self.file_radius {
            return r.clone();
        }
        use crate::mesh::nearest::{NearestTree, Primitive};
        use rayon::prelude::*;
        let prims = tris.iter().map(|&t| Primitive::Triangle(t)).collect();
        let surface = NearestTree::new(nodes.to_vec(), prims);
        self.points
            .par_iter()
            .map(|&p| surface.nearest(p).map_or(f64::INFINITY, |h| h.distance))
            .collect()
    }

    /// Write as legacy VTK polydata (one line per segment) with the radius
    /// at each point as `MaximumInscribedSphereRadius`, as VMTK names it.
    pub fn write_vtk(&self, w: &mut dyn std::io::Write, radius: &[f64]) -> std::io::Result<()> {
        writeln!(
            w,
            "# vtk DataFile Version 3.0\ncenterlines by harmesh\nASCII\nDATASET POLYDATA"
        )?;
        writeln!(w, "POINTS {} double", self.points.len())?;
        for p in &self.points {
            writeln!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
        }
        writeln!(
            w,
            "LINES {} {}",
            self.segments.len(),
            3 * self.segments.len()
        )?;
        for s in &self.segments {
            writeln!(w, "2 {} {}", s[0], s[1])?;
        }
        writeln!(w, "POINT_DATA {}\nFIELD FieldData 1", self.points.len())?;
        writeln!(w, "MaximumInscribedSphereRadius 1 {} double", radius.len())?;
        for r in radius {
            writeln!(w, "{r:?}")?;
        }
        Ok(())
    }

    /// Total length of the segments.
    pub fn length(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| norm(sub(self.points[s[1] as usize], self.points[s[0] as usize])))
            .sum()
    }
}

/// The nearest point of the centerlines and the radius there.
#[derive(Debug, Clone, Copy)]
pub struct Nearest {
    pub point: Point,
    pub distance: f64,
    /// The radius, interpolated along the segment.
    pub radius: f64,
    pub segment: u32,
}

/// The centerline segments indexed for nearest-point queries.
pub struct CenterlineIndex {
    pub lines: Centerlines,
    pub radius: Vec<f64>,
    tree: NearestTree,
}

impl CenterlineIndex {
    pub fn new(lines: Centerlines, radius: Vec<f64>) -> Self {
        let tree = NearestTree::segments(lines.points.clone(), &lines.segments);
        CenterlineIndex {
            lines,
            radius,
            tree,
        }
    }

    /// The nearest point of the centerlines to `p`.
    pub fn nearest(&self, p: Point) -> Nearest {
        let n = self.tree.nearest(p).expect("centerlines have segments");
        let s = self.lines.segments[n.primitive as usize];
        let (ra, rb) = (self.radius[s[0] as usize], self.radius[s[1] as usize]);
        Nearest {
            point: n.point,
            distance: n.distance,
            radius: ra + n.t * (rb - ra),
            segment: n.primitive,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight() -> Centerlines {
        let points: Vec<Point> = (0..11).map(|i| [i as f64, 0.0, 0.0]).collect();
        let radius = Some(points.iter().map(|p| 1.0 + 0.1 * p[0]).collect());
        Centerlines::from_lines(points, &[(0..11).collect()], radius).unwrap()
    }

    #[test]
    fn the_nearest_point_and_its_radius_are_interpolated_along_the_segment() {
        let c = straight();
        let r = c.file_radius.clone().unwrap();
        let index = CenterlineIndex::new(c, r);
        let n = index.nearest([3.5, 2.0, 0.0]);
        assert!((n.distance - 2.0).abs() < 1e-12);
        assert!((n.point[0] - 3.5).abs() < 1e-12);
        assert!((n.radius - 1.35).abs() < 1e-12);
        // far away, beyond the grid's rings
        let n = index.nearest([-500.0, 0.0, 0.0]);
        assert!((n.distance - 500.0).abs() < 1e-9);
        assert_eq!(index.lines.root, [0.0; 3]);
    }

    #[test]
    fn the_radius_of_a_tube_is_its_distance_to_the_wall() {
        let tube = crate::mesh::shapes::open_cylinder(2.0, 10.0, 64, 20);
        let points: Vec<Point> = (1..10).map(|i| [0.0, 0.0, i as f64]).collect();
        // the tube's axis: z from 0 to 10
        let c = Centerlines::from_lines(points, &[(0..9).collect()], None).unwrap();
        let r = c.radii(&tube.nodes, &tube.triangles);
        // a 64-gon of radius 2: its faces are at 2 cos(pi/64)
        for x in r {
            assert!(
                (x - 2.0 * (std::f64::consts::PI / 64.0).cos()).abs() < 1e-9,
                "{x}"
            );
        }
    }
}
