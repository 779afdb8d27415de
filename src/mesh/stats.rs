//! Whole-mesh statistics: counts, topology per component, manifoldness and
//! quality, as printed by `harmesh stats` and written to JSON reports.

use serde_json::{json, Value};

use super::quality::{self, QualityStats};
use super::topology::{self, EdgeTopology};
use crate::mesh::vec3::{dist, Point};

/// Lengths of the edges of a triangle mesh (each edge once).
pub fn edge_lengths(nodes: &[Point], tris: &[[u32; 3]]) -> Vec<f64> {
    EdgeTopology::build(tris)
        .edges
        .iter()
        .map(|e| {
            let (a, b) = (nodes[e[0] as usize], nodes[e[1] as usize]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .collect()
}

/// The mean edge length of `tris`, every triangle's three edges counted
/// (an edge of two triangles twice; 0 when there are none).
pub fn mean_edge(nodes: &[Point], tris: &[[u32; 3]]) -> f64 {
    let mut sum = 0.0;
    for t in tris {
        for k in 0..3 {
            sum += dist(nodes[t[k] as usize], nodes[t[(k + 1) % 3] as usize]);
        }
    }
    sum / (3 * tris.len()).max(1) as f64
}

/// The median edge length of at most 4,096 triangles spread evenly over
/// `tris` (0 when there are none): a scale for grids and pictures that
/// costs the same whatever the mesh size.
pub fn median_edge(nodes: &[Point], tris: &[[u32; 3]]) -> f64 {
    let step = tris.len().div_ceil(4096).max(1);
    let mut lens: Vec<f64> = tris
        .iter()
        .step_by(step)
        .flat_map(|t| {
            [(0, 1), (1, 2), (2, 0)].map(|(a, b)| dist(nodes[t[a] as usize], nodes[t[b] as usize]))
        })
        .collect();
    if lens.is_empty() {
        return 0.0;
    }
    let mid = lens.len() / 2;
    *lens.select_nth_unstable_by(mid, f64::total_cmp).1
}

#[derive(Debug, Clone)]
pub struct MeshStats {
    pub vertices: usize,
    pub triangles: usize,
    pub tetrahedra: usize,
    pub components: Vec<topology::ComponentTopology>,
    pub boundary_loops: usize,
    /// Every boundary loop as an opening (centre, area, radius, normal).
    pub openings: Vec<super::openings::Opening>,
    pub non_manifold_edges: usize,
    pub non_manifold_vertices: usize,
    /// Manifold edges whose two triangles disagree on orientation.
    pub inconsistent_edges: usize,
    pub duplicate_triangles: usize,
    pub degenerate_triangles: usize,
    pub kappa: Option<QualityStats>,
    /// Smallest and largest triangle angle, degrees.
    pub angle_range_deg: Option<(f64, f64)>,
    /// Edge lengths (each edge once).
    pub edge_length: Option<QualityStats>,
    pub gamma: Option<QualityStats>,
    /// Total triangle area.
    pub area: f64,
    /// Axis-aligned bounding box (min, max) of the used nodes.
    pub bbox: Option<(Point, Point)>,
    /// Side lengths of the oriented bounding box, largest first.
    pub obb_extents: Option<[f64; 3]>,
    pub inverted_tets: usize,
    pub min_dihedral_deg: Option<f64>,
}

/// Statistics of raw lengths (QualityStats is for [0, 1] measures: its histogram
/// is meaningless here but min/percentiles/mean are right).
fn edge_length_stats(lengths: &[f64]) -> Option<QualityStats> {
    QualityStats::of(lengths)
}

impl MeshStats {
    pub fn compute(nodes: &[Point], tris: &[[u32; 3]], tets: &[[u32; 4]]) -> Self {
        let used: std::collections::HashSet<u32> = tris
            .iter()
            .flatten()
            .chain(tets.iter().flatten())
            .copied()
            .collect();
        let topo = EdgeTopology::build(tris);
        let components = topology::component_topology(tris, &topo);
        let mut sorted: Vec<[u32; 3]> = tris
            .iter()
            .map(|t| {
                let mut s = *t;
                s.sort_unstable();
                s
            })
            .collect();
        sorted.sort_unstable();
        let duplicate_triangles = sorted.windows(2).filter(|w| w[0] == w[1]).count();
        let p = |i: u32| nodes[i as usize];
        let kappas: Vec<f64> = tris
            .iter()
            .map(|t| quality::kappa(p(t[0]), p(t[1]), p(t[2])))
            .collect();
        let degenerate_triangles = tris
            .iter()
            .filter(|t| quality::triangle_area(p(t[0]), p(t[1]), p(t[2])) == 0.0)
            .count();
        let gammas: Vec<f64> = tets
            .iter()
            .map(|t| quality::gamma(p(t[0]), p(t[1]), p(t[2]), p(t[3])))
            .collect();
        let min_dihedral_deg = tets
            .iter()
            .map(|t| quality::min_dihedral(t.map(p)))
            .reduce(f64::min);
        let angles = tris
            .iter()
            .map(|t| quality::triangle_angles(p(t[0]), p(t[1]), p(t[2])))
            .fold(None, |acc: Option<(f64, f64)>, a| {
                let (lo, hi) = (
                    a.iter().copied().fold(180.0, f64::min),
                    a.iter().copied().fold(0.0, f64::max),
                );
                Some(match acc {
                    None => (lo, hi),
                    Some((l, h)) => (l.min(lo), h.max(hi)),
                })
            });
        let lengths: Vec<f64> = topo
            .edges
            .iter()
            .map(|e| {
                let (a, b) = (p(e[0]), p(e[1]));
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .collect();
        let used_points: Vec<Point> = used.iter().map(|&i| nodes[i as usize]).collect();
        let bbox = used_points
            .iter()
            .fold(None, |acc: Option<(Point, Point)>, p| {
                Some(match acc {
                    None => (*p, *p),
                    Some((lo, hi)) => (
                        [0, 1, 2].map(|k| lo[k].min(p[k])),
                        [0, 1, 2].map(|k| hi[k].max(p[k])),
                    ),
                })
            });
        MeshStats {
            area: tris
                .iter()
                .map(|t| quality::triangle_area(p(t[0]), p(t[1]), p(t[2])))
                .sum(),
            bbox,
            obb_extents: super::obb::obb(&used_points).map(|b| b.extents),
            vertices: used.len(),
            triangles: tris.len(),
            tetrahedra: tets.len(),
            boundary_loops: components.iter().map(|c| c.boundary_loops).sum(),
            openings: if topo.non_manifold_edges().next().is_none() {
                super::openings::openings(nodes, tris)
            } else {
                Vec::new()
            },
            components,
            non_manifold_edges: topo.non_manifold_edges().count(),
            non_manifold_vertices: topology::non_manifold_vertices(tris, &topo),
            inconsistent_edges: topology::inconsistent_edges(tris, &topo),
            angle_range_deg: angles,
            edge_length: edge_length_stats(&lengths),
            duplicate_triangles,
            degenerate_triangles,
            kappa: QualityStats::of(&kappas),
            inverted_tets: gammas.iter().filter(|g| **g <= 0.0).count(),
            gamma: QualityStats::of(&gammas),
            min_dihedral_deg,
        }
    }

    pub fn genus(&self) -> f64 {
        self.components.iter().map(|c| c.genus).sum()
    }

    pub fn to_json(&self) -> Value {
        let q = |s: &Option<QualityStats>| match s {
            None => Value::Null,
            Some(s) => {
                json!({"min": s.min, "p1": s.p1, "p5": s.p5, "mean": s.mean, "max": s.max, "histogram": s.histogram})
            }
        };
        json!({
            "vertices": self.vertices,
            "triangles": self.triangles,
            "tetrahedra": self.tetrahedra,
            "components": self.components.len(),
            "genus": self.genus(),
            "boundary_loops": self.boundary_loops,
            "openings": self.openings.iter().map(|o| json!({
                "centre": o.centre, "area": o.area, "radius": o.radius,
                "normal": o.normal, "length": o.length})).collect::<Vec<_>>(),
            "edge_manifold": self.non_manifold_edges == 0,
            "non_manifold_edges": self.non_manifold_edges,
            "non_manifold_vertices": self.non_manifold_vertices,
            "inconsistently_oriented_edges": self.inconsistent_edges,
            "consistently_oriented": self.inconsistent_edges == 0,
            "angle_min_deg": self.angle_range_deg.map(|a| a.0),
            "angle_max_deg": self.angle_range_deg.map(|a| a.1),
            "area": self.area,
            "bbox": self.bbox.map(|(lo, hi)| json!({"min": lo, "max": hi})),
            "obb_extents": self.obb_extents,
            "edge_length": self.edge_length.as_ref().map(|e| json!({"min": e.min, "p1": e.p1, "p5": e.p5, "mean": e.mean, "max": e.max})),
            "duplicate_triangles": self.duplicate_triangles,
            "degenerate_triangles": self.degenerate_triangles,
            "per_component": self.components.iter().map(|c| json!({
                "triangles": c.triangles, "vertices": c.vertices, "edges": c.edges,
                "boundary_loops": c.boundary_loops, "euler": c.euler, "genus": c.genus})).collect::<Vec<_>>(),
            "kappa": q(&self.kappa),
            "gamma": q(&self.gamma),
            "inverted_tets": self.inverted_tets,
            "min_dihedral_deg": self.min_dihedral_deg,
        })
    }

    /// Edge lengths relative to a target size δ: the fraction within [0.7 δ, 1.4 δ],
    /// and the triangle count against area / (√3/4 · δ²).
    pub fn size_report(&self, lengths: &[f64], delta: f64) -> Value {
        let within = lengths
            .iter()
            .filter(|&&l| l >= 0.7 * delta && l <= 1.4 * delta)
            .count();
        let ideal = self.area / (3f64.sqrt() / 4.0 * delta * delta);
        json!({
            "target": delta,
            "edges_within_0.7_1.4": within as f64 / lengths.len().max(1) as f64,
            "triangles_over_ideal": self.triangles as f64 / ideal.max(f64::MIN_POSITIVE),
        })
    }

    /// A human-readable table.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        s += &format!("vertices            {}\n", self.vertices);
        s += &format!("triangles           {}\n", self.triangles);
        if self.tetrahedra > 0 {
            s += &format!("tetrahedra          {}\n", self.tetrahedra);
        }
        s += &format!("components          {}\n", self.components.len());
        let genera: Vec<String> = self
            .components
            .iter()
            .map(|c| format!("{}", c.genus))
            .collect();
        s += &format!(
            "genus               {} (per component: {})\n",
            self.genus(),
            genera.join(", ")
        );
        s += &format!("boundary loops      {}\n", self.boundary_loops);
        let mut by_area: Vec<&super::openings::Opening> = self.openings.iter().collect();
        by_area.sort_by(|a, b| b.area.total_cmp(&a.area));
        for (i, o) in by_area.iter().take(10).enumerate() {
            s += &format!(
                "  opening {}         {}\n",
                i + 1,
                super::openings::describe(o)
            );
        }
        if by_area.len() > 10 {
            s += &format!(
                "  ... {} more openings (--json lists them all)\n",
                by_area.len() - 10
            );
        }
        s += &format!(
            "edge-manifold       {}\n",
            if self.non_manifold_edges == 0 {
                "yes".to_string()
            } else {
                format!("no ({} non-manifold edges)", self.non_manifold_edges)
            }
        );
        s += &format!("non-manifold verts  {}\n", self.non_manifold_vertices);
        s += &format!(
            "orientation         {}\n",
            if self.inconsistent_edges == 0 {
                "consistent".to_string()
            } else {
                format!("{} inconsistently oriented edges", self.inconsistent_edges)
            }
        );
        s += &format!("duplicate triangles {}\n", self.duplicate_triangles);
        s += &format!("zero-area triangles {}\n", self.degenerate_triangles);
        s += &format!("area                {:.6e}\n", self.area);
        if let Some(e) = self.obb_extents {
            s += &format!(
                "oriented box        {:.4e} x {:.4e} x {:.4e}\n",
                e[0], e[1], e[2]
            );
        }
        let q = |name: &str, st: &Option<QualityStats>| {
            match st {
            None => String::new(),
            Some(st) => format!(
                "{name:<20}min {:.4}  p1 {:.4}  p5 {:.4}  mean {:.4}  max {:.4}\n{:<20}histogram {:?}\n",
                st.min, st.p1, st.p5, st.mean, st.max, "", st.histogram
            ),
        }
        };
        s += &q("kappa", &self.kappa);
        if let Some((lo, hi)) = self.angle_range_deg {
            s += &format!("angles              min {lo:.2} deg  max {hi:.2} deg\n");
        }
        if let Some(e) = &self.edge_length {
            s += &format!(
                "edge length         min {:.4e}  p5 {:.4e}  mean {:.4e}  max {:.4e}\n",
                e.min, e.p5, e.mean, e.max
            );
        }
        s += &q("gamma", &self.gamma);
        if self.tetrahedra > 0 {
            s += &format!("inverted tets       {}\n", self.inverted_tets);
            if let Some(d) = self.min_dihedral_deg {
                s += &format!("min dihedral        {d:.2} deg\n");
            }
        }
        s
    }
}
