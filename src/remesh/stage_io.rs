//! What the surface pipeline (`surface.rs`, `initial/`) is asked and
//! what it tells: the options of one remesh and the report of its stages.

use crate::mesh::vec3::Point;
use crate::remesh::charts::atlas::{AtlasOptions, Timings};
use crate::remesh::multi::shared_lines::BoundaryPoints;
use crate::remesh::optimise::OptStats;
use crate::remesh::size::SizeField;

#[derive(Clone, Copy)]
pub struct RemeshOptions<'a> {
    pub atlas: AtlasOptions,
    /// Rounds of split/collapse/flip/relax.
    pub rounds: usize,
    /// Run the 3-D optimisation at all (off only to inspect the raw charts).
    pub optimise: bool,
    /// Dihedral angle (radians) above which an input edge is a feature line
    /// to keep; None: no feature lines.
    pub feature_angle: Option<f64>,
    /// Points the boundary must take where it is shared with a surface
    /// remeshed apart (`multi/shared_lines.rs`); None: all its own.
    pub boundary: Option<&'a BoundaryPoints>,
    /// δ as asked, before curvature, thickness and fidelity refinement: the
    /// Hausdorff target of the last fidelity step is measured against it.
    /// None: the size field the surface is remeshed with.
    pub requested: Option<&'a dyn SizeField>,
    /// End with `Optimiser::insert_far_input` (off where the size may not
    /// go below δ: `Mesh.MeshSizeMin` at δ asks for a uniform mesh).
    pub fidelity_insert: bool,
}

impl Default for RemeshOptions<'_> {
    fn default() -> Self {
        RemeshOptions {
            atlas: AtlasOptions::default(),
            rounds: 6,
            optimise: true,
            feature_angle: None,
            boundary: None,
            requested: None,
            fidelity_insert: true,
        }
    }
}

/// Seconds spent in each stage, and what came out of it.
#[derive(Debug, Clone, Default)]
pub struct RemeshReport {
    pub patches: usize,
    pub feature_lines: usize,
    /// Sharp edges were found everywhere (staircase noise) and ignored.
    pub features_ignored: bool,
    pub charts: usize,
    /// How many times the surface was cut into charts again because its
    /// charts did not mesh or stitch (see `initial_mesh`).
    pub atlas_recuts: usize,
    pub model_edges: usize,
    pub line_points: usize,
    pub samples: usize,
    pub initial_triangles: usize,
    /// Triangles of the coarse copy the atlas was built on (`charts/coarse.rs`);
    /// 0 when it was built on the input.
    pub coarse_triangles: usize,
    pub triangles: usize,
    pub nodes: usize,
    /// Samples added where a (u,v) triangle came out reversed in 3-D.
    pub unfold_samples: usize,
    /// Centroids of the faces of the result that still cross another (none
    /// unless the input is thinner than the mesh size somewhere and
    /// `untangle` could not help): where a thin wall needs the thickness
    /// bound (`control/`).
    pub crossing_at: Vec<Point>,
    /// Chart corners on a shared line with no point of it near them to take
    /// (`shared_corners`): there the two sides' meshes do not conform.
    pub unshared_corners: Vec<Point>,
    pub seconds_features: f64,
    pub seconds_atlas: f64,
    /// The atlas's own split of its time, summed over threads.
    pub atlas_cpu: Timings,
    pub seconds_lines: f64,
    pub seconds_sampling: f64,
    pub seconds_planar: f64,
    pub seconds_optimise: f64,
    pub optimiser: OptStats,
}

impl RemeshReport {
    /// Faces of the result that still cross another.
    pub fn crossing_faces(&self) -> usize {
        self.crossing_at.len()
    }
}
